#include "size_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>

namespace skinmesh::apps {

namespace {

// Directions spread evenly over the sphere (golden-angle spiral), enough to tell a buried
// atom from an exposed one to a few percent.
constexpr int kDirections = 64;

std::vector<surface::Vec3> sphere_directions() {
  std::vector<surface::Vec3> dirs;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kDirections;
    const double r = std::sqrt(1.0 - z * z);
    dirs.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return dirs;
}

std::string rounded(double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  return text.str();
}

}  // namespace

double estimate_surface_samples(const surface::SkinModel& model, double gamma) {
  const std::size_t n = model.num_balls();
  if (n == 0 || !(gamma > 0)) return 0;
  const double root_s = std::sqrt(model.parameters().shrink);
  std::vector<double> radius(n);
  double r_max = 0;
  for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, radius[i] = root_s * model.ball_radius(i));
  // Patch spheres into a grid of cells 2 r_max wide: overlapping spheres are in neighbouring cells.
  const double h = 2.0 * r_max;
  auto key = [h](const surface::Vec3& p, int dx, int dy, int dz) {
    const auto c = [h](double x, int d) { return static_cast<std::int64_t>(std::floor(x / h)) + d; };
    return (c(p.x(), dx) * 73856093) ^ (c(p.y(), dy) * 19349663) ^ (c(p.z(), dz) * 83492791);
  };
  std::unordered_multimap<std::int64_t, std::size_t> grid;
  for (std::size_t i = 0; i < n; ++i) grid.emplace(key(model.ball_center(i), 0, 0, 0), i);
  const std::vector<surface::Vec3> dirs = sphere_directions();
  double samples = 0;
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < n; ++i) {
    const surface::Vec3 c = model.ball_center(i);
    near.clear();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto range = grid.equal_range(key(c, dx, dy, dz));
          for (auto it = range.first; it != range.second; ++it) {
            const std::size_t j = it->second;
            if (j != i && (model.ball_center(j) - c).norm() < radius[i] + radius[j]) near.push_back(j);
          }
        }
    int exposed = 0;
    for (const surface::Vec3& d : dirs) {
      const surface::Vec3 p = c + radius[i] * d;
      bool inside = false;
      for (const std::size_t j : near) {
        if ((p - model.ball_center(j)).squaredNorm() < radius[j] * radius[j]) {
          inside = true;
          break;
        }
      }
      exposed += !inside;
    }
    // area_i / (gamma r_i)^2 = 4 pi f_i / gamma^2: the patch radius cancels.
    samples += 4.0 * M_PI * exposed / kDirections / (gamma * gamma);
  }
  return samples;
}

double estimate_min_tets(const surface::SkinModel& model, const volume::VolumeParameters& params) {
  if (!(params.max_volume > 0) || model.num_balls() == 0) return 0;
  const auto box = model.bounding_box();
  const double molecule_radius = 0.5 * (box[1] - box[0]).maxCoeff();
  const double margin = params.margin > 0 ? params.margin : 20.0;
  const double outer = molecule_radius + margin;
  return 4.0 / 3.0 * M_PI * outer * outer * outer / params.max_volume;
}

void check_run_size(const surface::SkinModel& model, const surface::RubParameters& rub,
                    const volume::VolumeParameters* volume, bool force) {
  if (force) return;
  const double samples = estimate_surface_samples(model, rub.gamma);
  if (samples > kMaxSurfaceSamples)
    throw CLI::ValidationError("--epsilon/--gamma",
                               "the surface would need about " + rounded(samples) + " samples (gamma " +
                                   rounded(rub.gamma) + "), more than the " + rounded(kMaxSurfaceSamples) +
                                   " that fit in memory (about 1.6 kB each); raise --epsilon/--gamma, "
                                   "or --force to try anyway");
  if (volume == nullptr) return;
  const double tets = estimate_min_tets(model, *volume);
  if (tets > kMaxTets)
    throw CLI::ValidationError("--max-volume",
                               "the volume mesh would need at least " + rounded(tets) + " tets (domain / " +
                                   rounded(volume->max_volume) + " A^3), more than the " + rounded(kMaxTets) +
                                   " that fit in memory (about 0.4 kB each); raise --max-volume, or --force "
                                   "to try anyway");
}

}  // namespace skinmesh::apps
