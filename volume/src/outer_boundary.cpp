// Triangulations of the outer boundary: a geodesic sphere or the six faces of a box, with
// nearly uniform edges of a requested length so both backends start from well-shaped
// boundary triangles they do not need to split.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "domain.hpp"

namespace skinmesh::volume::detail {

namespace {

// Icosahedron edge length over circumradius.
constexpr double kIcosahedronEdge = 1.0514622242382672;

// Shared vertices of the subdivided faces are found again through a key that does not depend
// on the face: the nonzero barycentric weights on the icosahedron's vertex ids, sorted by id.
using LatticeKey = std::array<int, 6>;

LatticeKey lattice_key(std::array<std::pair<int, int>, 3> weights) {
  std::sort(weights.begin(), weights.end());
  LatticeKey key{-1, 0, -1, 0, -1, 0};
  int slot = 0;
  for (const auto& [vertex, weight] : weights) {
    if (weight == 0) continue;
    key[2 * slot] = vertex;
    key[2 * slot + 1] = weight;
    ++slot;
  }
  return key;
}

void orient_outwards(OuterBoundary& boundary, const Vec3& centre) {
  for (auto& t : boundary.triangles) {
    const Vec3& a = boundary.points[t[0]];
    const Vec3 normal = (boundary.points[t[1]] - a).cross(boundary.points[t[2]] - a);
    if (normal.dot(a - centre) < 0.0) std::swap(t[1], t[2]);
  }
}

std::vector<std::array<int, 3>> convex_hull_triangles(const std::vector<Vec3>& points) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  std::vector<Kernel::Point_3> input;
  std::map<std::array<double, 3>, int> index_of;
  for (std::size_t i = 0; i < points.size(); ++i) {
    input.emplace_back(points[i].x(), points[i].y(), points[i].z());
    index_of.emplace(std::array<double, 3>{points[i].x(), points[i].y(), points[i].z()}, static_cast<int>(i));
  }
  Mesh hull;
  CGAL::convex_hull_3(input.begin(), input.end(), hull);
  std::vector<std::array<int, 3>> triangles;
  for (const Mesh::Face_index f : hull.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const Kernel::Point_3& p = hull.point(v);
      t[k++] = index_of.at({p.x(), p.y(), p.z()});
    }
    triangles.push_back(t);
  }
  return triangles;
}

}  // namespace

OuterBoundary sphere_boundary(const Vec3& centre, double radius, double edge) {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const std::array<Vec3, 12> ico = {
      Vec3(-1, phi, 0), Vec3(1, phi, 0),  Vec3(-1, -phi, 0), Vec3(1, -phi, 0),
      Vec3(0, -1, phi), Vec3(0, 1, phi),  Vec3(0, -1, -phi), Vec3(0, 1, -phi),
      Vec3(phi, 0, -1), Vec3(phi, 0, 1),  Vec3(-phi, 0, -1), Vec3(-phi, 0, 1)};
  const std::array<std::array<int, 3>, 20> faces = {{
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};
  // Projection stretches the middle of each face; the frequency is chosen so the longest
  // projected edges (about 1.2x the flat ones) stay near the requested length.
  const int frequency =
      std::max(1, static_cast<int>(std::ceil(1.15 * kIcosahedronEdge * radius / edge)));

  OuterBoundary boundary;
  std::map<LatticeKey, int> index_of;
  auto vertex = [&](const std::array<int, 3>& f, int i, int j) {
    const int k = frequency - i - j;
    const LatticeKey key = lattice_key({{{f[0], k}, {f[1], i}, {f[2], j}}});
    const auto found = index_of.find(key);
    if (found != index_of.end()) return found->second;
    const Vec3 flat = (k * ico[f[0]] + i * ico[f[1]] + j * ico[f[2]]) / frequency;
    const int id = static_cast<int>(boundary.points.size());
    boundary.points.push_back(centre + radius * flat.normalized());
    index_of.emplace(key, id);
    return id;
  };
  for (const auto& f : faces) {
    for (int i = 0; i <= frequency; ++i) {
      for (int j = 0; i + j <= frequency; ++j) vertex(f, i, j);
    }
  }
  // The subdivided faces' own triangles can leave a slightly reflex edge here and there once
  // projected; the convex hull's triangles (the points' Delaunay triangulation on the
  // sphere) never do, and they are the hull facets a Delaunay-based backend sees.
  boundary.triangles = convex_hull_triangles(boundary.points);
  orient_outwards(boundary, centre);
  return boundary;
}

OuterBoundary box_boundary(const Vec3& lo, const Vec3& hi, double edge) {
  std::array<int, 3> cells{};
  for (int k = 0; k < 3; ++k) {
    cells[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / edge)));
  }
  OuterBoundary boundary;
  // Points on a global lattice, keyed by their integer coordinates so faces share edges.
  std::map<std::array<int, 3>, int> index_of;
  auto vertex = [&](const std::array<int, 3>& g) {
    const auto found = index_of.find(g);
    if (found != index_of.end()) return found->second;
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * g[k] / cells[k];
    const int id = static_cast<int>(boundary.points.size());
    boundary.points.push_back(p);
    index_of.emplace(g, id);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < cells[u]; ++i) {
        for (int j = 0; j < cells[v]; ++j) {
          std::array<int, 3> g{};
          g[axis] = side * cells[axis];
          auto at = [&](int di, int dj) {
            g[u] = i + di;
            g[v] = j + dj;
            return vertex(g);
          };
          const int a = at(0, 0), b = at(1, 0), c = at(1, 1), d = at(0, 1);
          // Alternate the diagonals like a checkerboard so no direction is favoured.
          if ((i + j) % 2 == 0) {
            boundary.triangles.push_back({a, b, c});
            boundary.triangles.push_back({a, c, d});
          } else {
            boundary.triangles.push_back({a, b, d});
            boundary.triangles.push_back({b, c, d});
          }
        }
      }
    }
  }
  orient_outwards(boundary, 0.5 * (lo + hi));
  return boundary;
}

double outer_inradius(const Domain& domain) {
  double inradius = std::numeric_limits<double>::infinity();
  for (std::size_t t = domain.outer_first; t < domain.triangles.size(); ++t) {
    const auto& tri = domain.triangles[t];
    const Vec3& a = domain.points[tri[0]];
    const Vec3 n = (domain.points[tri[1]] - a).cross(domain.points[tri[2]] - a).normalized();
    inradius = std::min(inradius, std::abs(n.dot(a - domain.info.centre)));
  }
  return inradius * (1.0 - 1e-9);
}

bool strictly_inside_outer(const Domain& domain, double inradius, const Vec3& x) {
  const DomainInfo& info = domain.info;
  if (info.shape == OuterShape::sphere) return (x - info.centre).norm() < inradius;
  const Vec3 margin = Vec3::Constant(1e-9 * (info.box_max - info.box_min).maxCoeff());
  return (x - info.box_min - margin).minCoeff() > 0.0 && (info.box_max - margin - x).minCoeff() > 0.0;
}

}  // namespace skinmesh::volume::detail
