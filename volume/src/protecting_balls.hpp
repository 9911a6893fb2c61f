// The protecting balls of the kept surface: for each RUB triangle the smallest empty sphere
// through its vertices. A Delaunay refinement that never inserts a point inside one keeps every
// RUB triangle a Delaunay facet, so the surface stays in the mesh exactly (cgal and rub backends).
#pragma once

#include <string>
#include <vector>

#include "domain.hpp"
#include "skinmesh/grid/hash_grid.hpp"
#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume::detail {

// Circumcentre and circumradius of triangle abc (a degenerate triangle: its longest edge).
Vec3 triangle_circumcentre(const Vec3& a, const Vec3& b, const Vec3& c);
double triangle_circumradius(const Vec3& a, const Vec3& b, const Vec3& c);

// The smallest sphere through a, b, c that is empty in a Delaunay triangulation where abc is a
// facet whose dual Voronoi edge runs from z1 to z2 (the circumcentres of its two cells): centred
// at the point of that edge nearest the triangle's circumcentre.
struct Ball {
  Vec3 centre;
  double radius = 0.0;
};
Ball smallest_empty_ball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& z1, const Vec3& z2);

// Open balls no new point may enter, looked up through a uniform grid that holds each ball in
// every cell its bounding box meets, so a point asks only its own cell.
class ProtectingBalls {
 public:
  void add(const Ball& ball);
  void build();  // after the last add, before contains
  bool contains(const Vec3& p) const;
  std::size_t size() const { return balls_.size(); }

 private:
  std::vector<Ball> balls_;
  grid::HashGrid grid_;
};

// The facet of each kept surface triangle (domain.triangles before outer_first) in tr, as
// (cell, index) with finite cells on both sides; vertex[d] is the handle of domain point d.
// Throws a VolumeError counting the triangles that are not such facets and naming the first;
// `who` and `triangulation` say whose triangulation it is, for the message.
template <class Tr, class VertexHandles>
std::vector<typename Tr::Facet> kept_facets(const Tr& tr, const Domain& domain, const VertexHandles& vertex,
                                            const std::string& who, const std::string& triangulation) {
  std::vector<typename Tr::Facet> facets;
  facets.reserve(domain.outer_first);
  std::size_t missing = 0;
  int first_missing = -1;
  for (std::size_t t = 0; t < domain.outer_first; ++t) {
    const auto& tri = domain.triangles[t];
    typename Tr::Cell_handle cell;
    int i = 0, j = 0, k = 0;
    if (tr.is_facet(vertex[tri[0]], vertex[tri[1]], vertex[tri[2]], cell, i, j, k)) {
      const int f = 6 - i - j - k;
      if (!tr.is_infinite(cell) && !tr.is_infinite(cell->neighbor(f))) {
        facets.emplace_back(cell, f);
        continue;
      }
    }
    if (missing++ == 0) first_missing = domain.surface_triangle[t];
    facets.emplace_back(typename Tr::Cell_handle(), -1);
  }
  if (missing > 0) {
    throw VolumeError(who + ": " + std::to_string(missing) + " surface triangles are not inner facets of " +
                          triangulation + " (first: surface triangle " + std::to_string(first_missing) + ")",
                      {first_missing});
  }
  return facets;
}

// The protecting balls of the kept facets (kept_facets' result); centre(cell) is a cell's
// circumcentre (weighted, for a regular triangulation) as a Vec3.
template <class Facet, class Centre>
ProtectingBalls protecting_balls_of(const Domain& domain, const std::vector<Facet>& facets, Centre centre) {
  ProtectingBalls balls;
  for (std::size_t t = 0; t < facets.size(); ++t) {
    const auto& tri = domain.triangles[t];
    const auto c1 = facets[t].first, c2 = c1->neighbor(facets[t].second);
    balls.add(smallest_empty_ball(domain.points[tri[0]], domain.points[tri[1]], domain.points[tri[2]], centre(c1),
                                  centre(c2)));
  }
  balls.build();
  return balls;
}

}  // namespace skinmesh::volume::detail
