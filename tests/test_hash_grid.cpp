// The spatial hash grid (grid/include/skinmesh/grid/hash_grid.hpp) held against brute force:
// a query visits every point within reach, exactly once, for random points spread over
// negative and positive coordinates and for cells much smaller than the spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "skinmesh/grid/hash_grid.hpp"

namespace {

using Point = std::array<double, 3>;
using skinmesh::grid::HashGrid;

double distance2(const Point& a, const Point& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

std::vector<Point> random_points(std::size_t n, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<Point> points(n);
  for (Point& p : points) p = {u(rng), u(rng), u(rng)};
  return points;
}

// The points within reach of q found through the grid (each visited index checked for
// distance, and none visited twice) and by brute force.
void expect_same_as_brute_force(const std::vector<Point>& points, double h, const std::vector<Point>& queries,
                                double reach) {
  HashGrid grid(h);
  for (std::size_t i = 0; i < points.size(); ++i) grid.insert(static_cast<int>(i), points[i]);
  ASSERT_EQ(grid.size(), points.size());
  std::size_t found_total = 0;
  for (const Point& q : queries) {
    std::vector<int> visited;
    const bool stopped = grid.visit(q, reach, [&](int i) {
      visited.push_back(i);
      return false;
    });
    EXPECT_FALSE(stopped);
    const std::set<int> unique(visited.begin(), visited.end());
    EXPECT_EQ(unique.size(), visited.size()) << "an index was visited twice";
    std::set<int> near_grid, near_brute;
    for (int i : visited)
      if (distance2(points[static_cast<std::size_t>(i)], q) <= reach * reach) near_grid.insert(i);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (distance2(points[i], q) <= reach * reach) near_brute.insert(static_cast<int>(i));
    EXPECT_EQ(near_grid, near_brute);
    found_total += near_brute.size();
  }
  EXPECT_GT(found_total, 0u) << "the queries found nothing: the test checks nothing";
}

TEST(HashGrid, NeighboursMatchBruteForce) {
  const auto points = random_points(2000, -10.0, 10.0, 1);
  const auto queries = random_points(200, -12.0, 12.0, 2);
  expect_same_as_brute_force(points, 2.0, queries, 1.5);
  expect_same_as_brute_force(points, 2.0, queries, 4.5);  // reach over two cells
}

TEST(HashGrid, NegativeCoordinates) {
  // All points in the negative octant, some on cell boundaries (multiples of h).
  auto points = random_points(1000, -50.0, -0.001, 3);
  for (int k = 0; k < 50; ++k) points.push_back({-1.0 * k, -0.5 * k, -2.0});
  const auto queries = random_points(100, -52.0, 2.0, 4);
  expect_same_as_brute_force(points, 1.0, queries, 3.0);
  expect_same_as_brute_force(points, 0.5, points, 0.5);  // queries on the points themselves
}

TEST(HashGrid, CellsMuchSmallerThanTheSpread) {
  // Cells 1/1000 of the spread and a reach of several cells.
  const auto points = random_points(3000, -100.0, 100.0, 5);
  const auto queries = random_points(100, -100.0, 100.0, 6);
  expect_same_as_brute_force(points, 0.2, queries, 8.0);
}

TEST(HashGrid, VisitStopsAndKeepsInsertionOrderInACell) {
  HashGrid grid(10.0);
  for (int i = 0; i < 5; ++i) grid.insert(i, Point{1.0 + i, 1.0, 1.0});  // all in one cell
  std::vector<int> order;
  EXPECT_FALSE(grid.visit(Point{0.0, 0.0, 0.0}, 0.0, [&](int i) {
    order.push_back(i);
    return false;
  }));
  EXPECT_EQ(order, (std::vector<int>{4, 3, 2, 1, 0}));  // the last inserted first
  int seen = 0;
  EXPECT_TRUE(grid.visit(Point{0.0, 0.0, 0.0}, 0.0, [&](int i) {
    ++seen;
    return i == 2;
  }));
  EXPECT_EQ(seen, 3);
}

TEST(HashGrid, BoxInsertionPutsAnIndexInEveryCellItMeets) {
  HashGrid grid(1.0);
  grid.insert(7, Point{0.0, 0.0, 0.0}, 1.5);  // cells -2..1 on each axis
  EXPECT_EQ(grid.size(), 64u);
  auto hits = [&](const Point& p) {
    int n = 0;
    grid.visit(p, 0.0, [&](int i) {
      n += i == 7;
      return false;
    });
    return n;
  };
  EXPECT_EQ(hits({-1.9, 1.9, 0.1}), 1);
  EXPECT_EQ(hits({-2.1, 0.0, 0.0}), 0);
  EXPECT_EQ(hits({0.0, 2.0, 0.0}), 0);
}

TEST(HashGrid, AbsurdCoordinatesDoNotOverflow) {
  HashGrid grid(1e-3);
  grid.insert(0, Point{1e300, -1e300, 0.0});
  grid.insert(1, Point{std::nan(""), 0.0, 0.0});
  int n = 0;
  grid.visit(Point{1e300, -1e300, 0.0}, 0.0, [&](int i) {
    n += i == 0;
    return false;
  });
  EXPECT_EQ(n, 1);
}

}  // namespace
