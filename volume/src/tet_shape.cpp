#include "tet_shape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinmesh::volume::detail {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = 180.0 / kPi;

}  // namespace

TetShape tet_shape(const std::array<Vec3, 4>& p) {
  TetShape shape;
  const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0], e3 = p[3] - p[0];
  const double det = e1.dot(e2.cross(e3));
  shape.volume = det / 6.0;

  // Face normals (area vectors) pointing out of the tet, face k opposite vertex k; the sign
  // is fixed by the orientation so the angles are right for either orientation.
  const double sign = det < 0.0 ? -1.0 : 1.0;
  const std::array<Vec3, 4> n = {sign * (p[2] - p[1]).cross(p[3] - p[1]),
                                 sign * (p[3] - p[0]).cross(p[2] - p[0]),
                                 sign * (p[1] - p[0]).cross(p[3] - p[0]),
                                 sign * (p[2] - p[0]).cross(p[1] - p[0])};
  // The dihedral angle at the edge shared by faces k and l is pi minus the angle between
  // their outward normals.
  int e = 0;
  shape.min_dihedral = 180.0;
  for (int k = 0; k < 4; ++k) {
    for (int l = k + 1; l < 4; ++l) {
      const double denominator = n[k].norm() * n[l].norm();
      double c = denominator > 0.0 ? n[k].dot(n[l]) / denominator : 1.0;
      c = std::clamp(c, -1.0, 1.0);
      const double angle = 180.0 - std::acos(c) * kDegrees;
      shape.dihedral[e++] = angle;
      shape.min_dihedral = std::min(shape.min_dihedral, angle);
      shape.max_dihedral = std::max(shape.max_dihedral, angle);
    }
  }

  // Circumradius from the closed form |a^2 (b x c) + b^2 (c x a) + c^2 (a x b)| / (2 |det|).
  const Vec3 numerator = e1.squaredNorm() * e2.cross(e3) + e2.squaredNorm() * e3.cross(e1) +
                         e3.squaredNorm() * e1.cross(e2);
  const double circumradius =
      det != 0.0 ? numerator.norm() / (2.0 * std::abs(det)) : std::numeric_limits<double>::infinity();
  double shortest = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) shortest = std::min(shortest, (p[a] - p[b]).norm());
  }
  shape.radius_edge = circumradius / shortest;
  double area = 0.0;
  for (const Vec3& normal : n) area += 0.5 * normal.norm();
  const double inradius = 3.0 * std::abs(shape.volume) / area;
  shape.radius_ratio = std::isfinite(circumradius) ? 3.0 * inradius / circumradius : 0.0;
  return shape;
}


}  // namespace skinmesh::volume::detail
