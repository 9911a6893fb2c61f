// The number of samples the RUB mesher will place, estimated before meshing: per ball, the
// exposed share of its patch sphere (64 directions tested against the overlapping spheres)
// times 4 pi / gamma^2 (area / (gamma r)^2, the patch radius cancels).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "rub_state.hpp"

namespace skinmesh::surface {

namespace {

// Directions spread evenly over the sphere (golden-angle spiral), enough to tell a buried
// atom from an exposed one to a few percent.
constexpr int kDirections = 64;

std::vector<Vec3> sphere_directions() {
  std::vector<Vec3> dirs;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections;
    const double r = std::sqrt(1.0 - z * z);
    dirs.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return dirs;
}

}  // namespace

double estimate_samples(const SkinModel& skin, double gamma) {
  const std::size_t n = skin.num_balls();
  if (n == 0 || !(gamma > 0)) return 0;
  std::vector<double> radius(n);
  double r_max = 0;
  for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, radius[i] = rub::patch_radius(skin, i));
  grid::HashGrid spheres(std::max(2.0 * r_max, 1e-3));
  for (std::size_t i = 0; i < n; ++i) spheres.insert(static_cast<int>(i), skin.ball_center(i));
  const std::vector<Vec3> dirs = sphere_directions();
  // Exposed directions per ball, in parallel; their integer sum is the same on any thread count.
  std::vector<int> exposed(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    // The overlapping spheres' centres and squared radii, copied: each is tested 64 times.
    std::vector<std::pair<Vec3, double>> near;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 c = skin.ball_center(i);
      near.clear();
      spheres.visit(c, radius[i] + r_max, [&](int j) {
        if (j == static_cast<int>(i)) return false;
        const Vec3 cj = skin.ball_center(static_cast<std::size_t>(j));
        if ((cj - c).norm() < radius[i] + radius[j]) near.emplace_back(cj, radius[j] * radius[j]);
        return false;
      });
      for (const Vec3& d : dirs) {
        const Vec3 p = c + radius[i] * d;
        exposed[i] += std::none_of(near.begin(), near.end(),
                                   [&](const std::pair<Vec3, double>& s) { return (p - s.first).squaredNorm() < s.second; });
      }
    }
  });
  std::int64_t total = 0;
  for (const int e : exposed) total += e;
  const double samples = 4.0 * M_PI * static_cast<double>(total) / kDirections / (gamma * gamma);
  return samples;
}

double estimate_samples(const SkinModel& skin, const RubParameters& params) {
  return params.estimated_samples > 0 ? params.estimated_samples : estimate_samples(skin, params.gamma);
}

}  // namespace skinmesh::surface
