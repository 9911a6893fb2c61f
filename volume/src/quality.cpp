// Tet shape measures, their summary, and the check of the quality targets.
#include <algorithm>
#include <cmath>
#include <limits>

#include "skinmesh/volume/volume.hpp"
#include "tet_shape.hpp"

namespace skinmesh::volume {

namespace {

using detail::tet_shape;
using detail::TetShape;

std::array<Vec3, 4> corners(const VolumeMesh& mesh, std::size_t t) {
  const auto& v = mesh.tets[t];
  return {mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]};
}

Statistic statistic(const std::vector<double>& values) {
  Statistic s;
  if (values.empty()) return s;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  return s;
}

void add_to_histogram(Histogram& h, double value) {
  const double width = (h.hi - h.lo) / static_cast<double>(h.counts.size());
  const double position = std::floor((value - h.lo) / width);
  const auto last = static_cast<double>(h.counts.size() - 1);
  h.counts[static_cast<std::size_t>(std::clamp(position, 0.0, last))] += 1;
}

// Number of the tet's vertices that are surface points.
int surface_vertices(const VolumeMesh& mesh, std::size_t t) {
  int count = 0;
  for (int v : mesh.tets[t]) count += static_cast<std::size_t>(v) < mesh.surface_points;
  return count;
}

}  // namespace

TetQuality measure_tets(const VolumeMesh& mesh) {
  TetQuality q;
  const std::size_t n = mesh.tets.size();
  q.min_dihedral.resize(n);
  q.max_dihedral.resize(n);
  q.radius_edge.resize(n);
  q.radius_ratio.resize(n);
  q.volume.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const TetShape s = tet_shape(corners(mesh, t));
    q.min_dihedral[t] = s.min_dihedral;
    q.max_dihedral[t] = s.max_dihedral;
    q.radius_edge[t] = s.radius_edge;
    q.radius_ratio[t] = s.radius_ratio;
    q.volume[t] = s.volume;
  }
  return q;
}

QualityReport summarize_quality(const VolumeMesh& mesh, const TetQuality& quality,
                                double domain_volume) {
  QualityReport r;
  r.tets = mesh.tets.size();
  r.vertices = mesh.points.size();
  r.min_dihedral = statistic(quality.min_dihedral);
  r.max_dihedral = statistic(quality.max_dihedral);
  r.radius_edge = statistic(quality.radius_edge);
  r.radius_ratio = statistic(quality.radius_ratio);
  r.volume = statistic(quality.volume);
  r.dihedral_histogram = {0.0, 180.0, std::vector<std::size_t>(180, 0)};
  r.radius_edge_histogram = {0.5, 3.5, std::vector<std::size_t>(60, 0)};
  r.domain_volume = domain_volume;
  for (std::size_t t = 0; t < r.tets; ++t) {
    r.dihedral_below_5 += quality.min_dihedral[t] < 5.0;
    r.dihedral_below_10 += quality.min_dihedral[t] < 10.0;
    r.dihedral_below_15 += quality.min_dihedral[t] < 15.0;
    r.dihedral_above_165 += quality.max_dihedral[t] > 165.0;
    r.nonpositive_volumes += !(quality.volume[t] > 0.0);
    for (double angle : tet_shape(corners(mesh, t)).dihedral) {
      add_to_histogram(r.dihedral_histogram, angle);
    }
    add_to_histogram(r.radius_edge_histogram, quality.radius_edge[t]);
    const int region = mesh.tet_region[t];
    if (region >= 1 && region <= 3) {
      r.region_volume[region] += quality.volume[t];
      r.region_tets[region] += 1;
    }
    r.total_volume += quality.volume[t];
  }
  return r;
}

std::vector<TargetCheck> check_targets(const VolumeMesh& mesh, const TetQuality& quality,
                                       const VolumeParameters& params) {
  // A rounding-level slack so a target hit exactly (TetGen stops at the bound) counts as met.
  constexpr double kSlack = 1e-9;
  std::vector<TargetCheck> checks;
  auto check = [&](const char* name, double target, const std::vector<double>& values,
                   bool upper_bound) {
    TargetCheck c;
    c.name = name;
    c.target = target;
    c.achieved = upper_bound ? -std::numeric_limits<double>::infinity()
                             : std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < values.size(); ++t) {
      const double v = values[t];
      c.achieved = upper_bound ? std::max(c.achieved, v) : std::min(c.achieved, v);
      const bool bad = upper_bound ? v > target * (1.0 + kSlack) : v < target * (1.0 - kSlack);
      if (bad) {
        ++c.violating_tets;
        const int on_surface = surface_vertices(mesh, t);
        c.violating_at_surface += on_surface > 0;
        c.violating_all_surface += on_surface == 4;
      }
    }
    if (values.empty()) c.achieved = 0.0;
    c.met = c.violating_tets == 0;
    checks.push_back(c);
  };
  check("radius_edge", params.radius_edge, quality.radius_edge, true);
  if (params.max_dihedral > 0.0) check("max_dihedral", params.max_dihedral, quality.max_dihedral, true);
  if (params.min_dihedral > 0.0) check("min_dihedral", params.min_dihedral, quality.min_dihedral, false);
  if (params.max_volume > 0.0) check("max_volume", params.max_volume, quality.volume, true);
  return checks;
}

bool VolumeResult::targets_met() const {
  return std::all_of(targets.begin(), targets.end(), [](const TargetCheck& c) { return c.met; });
}

}  // namespace skinmesh::volume
