#include "protecting_balls.hpp"

#include <algorithm>
#include <cmath>

namespace skinmesh::volume::detail {

Vec3 triangle_circumcentre(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a, n = u.cross(v);
  return a + (u.squaredNorm() * v.cross(n) + v.squaredNorm() * n.cross(u)) / (2.0 * n.squaredNorm());
}

double triangle_circumradius(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  const double area2 = (b - a).cross(c - a).norm();  // twice the area
  return area2 > 0.0 ? ab * bc * ca / (2.0 * area2) : std::max({ab, bc, ca});
}

Ball smallest_empty_ball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& z1, const Vec3& z2) {
  const Vec3 centre = triangle_circumcentre(a, b, c);
  const Vec3 d = z2 - z1;
  const double s = d.squaredNorm() > 0.0 ? std::clamp((centre - z1).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  const Vec3 best = z1 + s * d;
  return {best, (best - a).norm()};
}

void ProtectingBalls::add(const Ball& ball) { balls_.push_back(ball); }

void ProtectingBalls::build() {
  std::vector<double> sorted;
  sorted.reserve(balls_.size());
  for (const Ball& b : balls_) sorted.push_back(b.radius);
  std::sort(sorted.begin(), sorted.end());
  grid_.reset(sorted.empty() ? 1.0 : std::max(2.0 * sorted[sorted.size() / 2], 1e-3));
  for (std::size_t i = 0; i < balls_.size(); ++i) grid_.insert(static_cast<int>(i), balls_[i].centre, balls_[i].radius);
}

bool ProtectingBalls::contains(const Vec3& p) const {
  return grid_.visit(p, 0.0, [&](int i) {
    const Ball& b = balls_[static_cast<std::size_t>(i)];
    // A point on the sphere would make it cospherical: a rounding margin keeps it out too.
    return (p - b.centre).squaredNorm() < b.radius * b.radius * (1.0 + 1e-9);
  });
}

}  // namespace skinmesh::volume::detail
