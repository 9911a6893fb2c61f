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
  cell_ = sorted.empty() ? 1.0 : std::max(2.0 * sorted[sorted.size() / 2], 1e-3);
  grid_.clear();
  for (std::size_t i = 0; i < balls_.size(); ++i) {
    const auto lo = cell_of(balls_[i].centre - Vec3::Constant(balls_[i].radius));
    const auto hi = cell_of(balls_[i].centre + Vec3::Constant(balls_[i].radius));
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z) grid_[key({x, y, z})].push_back(static_cast<int>(i));
      }
    }
  }
}

bool ProtectingBalls::contains(const Vec3& p) const {
  const auto found = grid_.find(key(cell_of(p)));
  if (found == grid_.end()) return false;
  for (int i : found->second) {
    const Ball& b = balls_[i];
    // A point on the sphere would make it cospherical: a rounding margin keeps it out too.
    if ((p - b.centre).squaredNorm() < b.radius * b.radius * (1.0 + 1e-9)) return true;
  }
  return false;
}

std::array<std::int64_t, 3> ProtectingBalls::cell_of(const Vec3& p) const {
  return {static_cast<std::int64_t>(std::floor(p.x() / cell_)), static_cast<std::int64_t>(std::floor(p.y() / cell_)),
          static_cast<std::int64_t>(std::floor(p.z() / cell_))};
}

std::int64_t ProtectingBalls::key(const std::array<std::int64_t, 3>& c) {
  // 21 bits per axis: 2 million cells each way, far beyond any molecule's domain.
  constexpr std::int64_t mask = (1 << 21) - 1;
  return ((c[0] & mask) << 42) | ((c[1] & mask) << 21) | (c[2] & mask);
}

}  // namespace skinmesh::volume::detail
