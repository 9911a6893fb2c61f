// Delaunay refinement (Shewchuk 1998, Ruppert-style circumcentre insertion) of the seeded
// triangulation: the worst cell first, its circumcentre inserted unless that would enter a
// protecting ball (the RUB triangle must stay) or leave the outer boundary; such cells stay as
// they are and are left to the improvement.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rub_triangulation.hpp"

namespace skinmesh::volume::detail::rub {

namespace {

using Cell_handle = DT::Cell_handle;

// A cell is too big when its circumradius exceeds this times the target edge length h at its
// circumcentre. Refined Delaunay cells have a mean radius-edge ratio of about 0.82 (measured on
// 2lzt), so their edges come out near h; the regular tet's 0.612 would make them a quarter
// shorter (1.5 M tets on 2lzt instead of 0.73 M; TetGen makes 1.06 M at the same field).
constexpr double kRadiusPerEdge = 0.8;

struct Assessment {
  double badness = 0.0;  // > 1: misses a target by this factor; 0: good
  Vec3 centre;
};

// Radius-edge ratio, size and volume (max_volume > 0) against the targets; the circumcentre
// comes along.
Assessment assess(const DT& dt, const Cell_handle& c, double radius_edge, double grading, double max_volume,
                  const std::vector<double>& vertex_size) {
  Assessment a;
  if (dt.is_infinite(c)) return a;
  std::array<Vec3, 4> p;
  for (int i = 0; i < 4; ++i) p[i] = to_vec(c->vertex(i)->point());
  const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0], e3 = p[3] - p[0];
  const double det = e1.dot(e2.cross(e3));
  if (!(std::abs(det) > 0.0)) return a;
  const Vec3 offset = (e1.squaredNorm() * e2.cross(e3) + e2.squaredNorm() * e3.cross(e1) +
                       e3.squaredNorm() * e1.cross(e2)) / (2.0 * det);
  a.centre = p[0] + offset;
  const double radius = offset.norm();
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) shortest = std::min(shortest, (p[i] - p[j]).squaredNorm());
  }
  a.badness = radius / std::sqrt(shortest) / radius_edge;
  // The field at the circumcentre, interpolated from its values at the cell's vertices (each at
  // distance `radius`): h is `grading`-Lipschitz, so this is its least upper bound from them.
  double h = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) h = std::min(h, vertex_size[c->vertex(i)->info()] + grading * radius);
  a.badness = std::max(a.badness, radius / (kRadiusPerEdge * h));
  // The size rule alone lets a cell of circumradius 0.8 h reach twice the volume of the regular
  // tet of edge h, so the volume bound is a criterion of its own.
  if (max_volume > 0.0) a.badness = std::max(a.badness, std::abs(det) / 6.0 / max_volume);
  if (a.badness <= 1.0) a.badness = 0.0;
  return a;
}

struct Item {
  Cell_handle cell;
  unsigned stamp;
  Vec3 centre;
};

// Bad cells by how badly they miss (buckets of powers of 2^(1/4)), worst bucket first: nearly
// the order of a priority queue at the cost of a stack.
class BadCells {
 public:
  void push(double badness, const Item& item) {
    const int b = std::min(kBuckets - 1, static_cast<int>(4.0 * std::log2(badness)));
    buckets_[b].push_back(item);
    top_ = std::max(top_, b);
  }
  bool pop(Item& item) {
    while (top_ >= 0 && buckets_[top_].empty()) --top_;
    if (top_ < 0) return false;
    item = buckets_[top_].back();
    buckets_[top_].pop_back();
    return true;
  }

 private:
  static constexpr int kBuckets = 64;
  std::array<std::vector<Item>, kBuckets> buckets_;
  int top_ = -1;
};

}  // namespace

RefineStats refine(const Domain& domain, const VolumeParameters& params, Seeded& seeded) {
  DT& dt = seeded.dt;
  const SizingField& sizing = *domain.sizing;
  RefineStats stats;
  // The field's target edge length at every vertex, for the bounds in assess.
  std::vector<double> vertex_size;
  vertex_size.reserve(seeded.points.size());
  for (const Vec3& x : seeded.points) vertex_size.push_back(sizing(x));
  unsigned stamp = 0;
  BadCells queue;
  auto consider = [&](const Cell_handle& c) {
    c->info() = ++stamp;
    const Assessment a = assess(dt, c, params.radius_edge, domain.grading, params.max_volume, vertex_size);
    if (a.badness > 0.0) queue.push(a.badness, {c, c->info(), a.centre});
  };
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) consider(c);

  // Refinement with a radius-edge bound >= 1 and a graded size terminates; the bound guards
  // against a sizing field that asks for more than the machine holds.
  const std::size_t limit = 50 * dt.number_of_vertices() + 10'000'000;
  std::vector<Cell_handle> created;
  Item item;
  while (queue.pop(item)) {
    if (!dt.tds().cells().is_used(item.cell) || item.cell->info() != item.stamp) continue;  // destroyed since
    if (!strictly_inside_outer(domain, seeded.outer_inradius, item.centre)) {
      ++stats.rejected_outside;
      continue;
    }
    if (seeded.protecting.contains(item.centre)) {
      ++stats.rejected_protected;
      continue;
    }
    const std::size_t before = dt.number_of_vertices();
    const DT::Vertex_handle v = dt.insert(to_point(item.centre), item.cell);
    if (dt.number_of_vertices() != before + 1) continue;  // on an existing vertex (rounding)
    v->info() = static_cast<int>(seeded.points.size());
    seeded.points.push_back(item.centre);
    vertex_size.push_back(sizing(item.centre));
    if (++stats.inserted > limit) {
      throw VolumeError("rub: the refinement inserted more than " + std::to_string(limit) +
                        " points; the sizing asks for more tets than can be made");
    }
    created.clear();
    dt.incident_cells(v, std::back_inserter(created));
    for (const Cell_handle& c : created) consider(c);
  }
  return stats;
}

}  // namespace skinmesh::volume::detail::rub
