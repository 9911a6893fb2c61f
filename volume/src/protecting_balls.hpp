// The protecting balls of the kept surface: for each RUB triangle the smallest empty sphere
// through its vertices. A Delaunay refinement that never inserts a point inside one keeps every
// RUB triangle a Delaunay facet, so the surface stays in the mesh exactly (cgal and rub backends).
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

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

// Open balls no new point may enter, looked up through a uniform grid.
class ProtectingBalls {
 public:
  void add(const Ball& ball);
  void build();  // after the last add, before contains
  bool contains(const Vec3& p) const;
  std::size_t size() const { return balls_.size(); }

 private:
  std::array<std::int64_t, 3> cell_of(const Vec3& p) const;
  static std::int64_t key(const std::array<std::int64_t, 3>& c);

  std::vector<Ball> balls_;
  double cell_ = 1.0;
  std::unordered_map<std::int64_t, std::vector<int>> grid_;
};

}  // namespace skinmesh::volume::detail
