// Tet shape measures, their summary, and the check of the quality targets.
#include <algorithm>
#include <cmath>
#include <limits>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = 180.0 / kPi;

struct TetShape {
  double min_dihedral = 0.0, max_dihedral = 0.0;
  double radius_edge = 0.0, radius_ratio = 0.0, volume = 0.0;
  std::array<double, 6> dihedral{};
};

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
  if (params.min_dihedral > 0.0) check("min_dihedral", params.min_dihedral, quality.min_dihedral, false);
  if (params.max_volume > 0.0) check("max_volume", params.max_volume, quality.volume, true);
  return checks;
}

bool VolumeResult::targets_met() const {
  return std::all_of(targets.begin(), targets.end(), [](const TargetCheck& c) { return c.met; });
}

}  // namespace skinmesh::volume
