// Region seeds: a point strictly inside each region, as TetGen's region list needs. A seed is
// taken a short step off a surface triangle, on the side of the region wanted, and accepted
// only when ray casting confirms the side, so a thin part of the molecule or a second sheet
// of surface close by cannot put it in the wrong region.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>

#include "domain.hpp"

namespace skinmesh::volume::detail {

namespace {

// Off-triangle step as a fraction of the triangle's shortest edge: well inside the region
// for any triangle of a sampling as fine as the RUB mesher's.
constexpr double kStepFraction = 0.25;
// Triangles tried per shell before giving up.
constexpr int kMaxAttempts = 50;

// Crossings of the ray from p along d with a set of triangles, or nullopt when the ray passes
// too close to an edge or vertex to count reliably.
std::optional<int> count_crossings(const Domain& domain, const std::vector<int>& triangles,
                                   const Vec3& p, const Vec3& d) {
  constexpr double kEdgeTolerance = 1e-9;
  int crossings = 0;
  for (int t : triangles) {
    const auto& tri = domain.triangles[t];
    const Vec3& a = domain.points[tri[0]];
    const Vec3 e1 = domain.points[tri[1]] - a;
    const Vec3 e2 = domain.points[tri[2]] - a;
    // Moller-Trumbore: solve p + s d = a + u e1 + v e2.
    const Vec3 q = d.cross(e2);
    const double det = e1.dot(q);
    const double scale = e1.norm() * e2.norm();
    if (std::abs(det) <= 1e-12 * scale) continue;  // ray parallel to the triangle's plane
    const Vec3 w = p - a;
    const double u = w.dot(q) / det;
    const Vec3 r = w.cross(e1);
    const double v = d.dot(r) / det;
    const double s = e2.dot(r) / det;
    if (s <= 0.0) continue;
    if (u < -kEdgeTolerance || v < -kEdgeTolerance || u + v > 1.0 + kEdgeTolerance) continue;
    if (u < kEdgeTolerance || v < kEdgeTolerance || u + v > 1.0 - kEdgeTolerance) {
      return std::nullopt;
    }
    ++crossings;
  }
  return crossings;
}

// Parity of the crossings, agreed on by three unrelated directions; nullopt when they
// disagree or one of them grazes an edge.
std::optional<bool> inside_parity(const Domain& domain, const std::vector<int>& triangles,
                                  const Vec3& p) {
  static const std::array<Vec3, 3> directions = {Vec3(0.5773, 0.6143, 0.5379).normalized(),
                                                 Vec3(-0.3217, 0.8779, -0.3547).normalized(),
                                                 Vec3(0.7071, -0.2011, -0.6780).normalized()};
  std::optional<bool> parity;
  for (const Vec3& d : directions) {
    const std::optional<int> count = count_crossings(domain, triangles, p, d);
    if (!count) return std::nullopt;
    const bool odd = (*count % 2) == 1;
    if (parity && *parity != odd) return std::nullopt;
    parity = odd;
  }
  return parity;
}

struct Candidate {
  Vec3 behind, in_front;
};

Candidate off_triangle_points(const Domain& domain, int t) {
  const auto& tri = domain.triangles[t];
  const Vec3& a = domain.points[tri[0]];
  const Vec3& b = domain.points[tri[1]];
  const Vec3& c = domain.points[tri[2]];
  const double shortest = std::min({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  const Vec3 normal = (b - a).cross(c - a).normalized();
  const Vec3 centroid = (a + b + c) / 3.0;
  const double step = kStepFraction * shortest;
  return {centroid - step * normal, centroid + step * normal};
}

// The shell's triangles, largest first: big triangles sit on the smooth, roomy parts.
std::vector<int> triangles_by_area(const Domain& domain, const std::vector<int>& shell_triangles) {
  std::vector<std::pair<double, int>> by_area;
  for (int t : shell_triangles) {
    const auto& tri = domain.triangles[t];
    const Vec3& a = domain.points[tri[0]];
    const double area = (domain.points[tri[1]] - a).cross(domain.points[tri[2]] - a).norm();
    by_area.emplace_back(-area, t);
  }
  std::sort(by_area.begin(), by_area.end());
  std::vector<int> order;
  for (const auto& entry : by_area) order.push_back(entry.second);
  return order;
}

}  // namespace

std::vector<RegionSeed> region_seeds(const Domain& domain, const surface::SurfaceMesh& surface) {
  std::vector<int> all_surface(domain.outer_first);
  std::iota(all_surface.begin(), all_surface.end(), 0);
  std::vector<std::vector<int>> by_shell(surface.shells.size());
  for (std::size_t t = 0; t < domain.outer_first; ++t) {
    by_shell[surface.triangle_shell[domain.surface_triangle[t]]].push_back(static_cast<int>(t));
  }

  std::vector<RegionSeed> seeds;
  for (std::size_t s = 0; s < surface.shells.size(); ++s) {
    if (by_shell[s].empty()) continue;  // dropped (a filled cavity)
    const bool cavity = surface.shells[s].cavity;
    const std::vector<int> order = triangles_by_area(domain, by_shell[s]);
    bool found = false;
    for (int attempt = 0; attempt < kMaxAttempts && attempt < static_cast<int>(order.size());
         ++attempt) {
      const int t = order[attempt];
      const Candidate candidate = off_triangle_points(domain, t);
      if (!cavity) {
        // The molecule behind an outer shell: inside an odd number of surface sheets.
        const std::optional<bool> odd = inside_parity(domain, all_surface, candidate.behind);
        if (odd && *odd) {
          seeds.push_back({candidate.behind, domain.back_region[t]});
          found = true;
        }
      } else {
        // The cavity in front of a cavity shell: inside that shell, outside the molecule.
        const std::optional<bool> in_shell = inside_parity(domain, by_shell[s], candidate.in_front);
        const std::optional<bool> odd = inside_parity(domain, all_surface, candidate.in_front);
        if (in_shell && *in_shell && odd && !*odd) {
          seeds.push_back({candidate.in_front, domain.front_region[t]});
          found = true;
        }
      }
      if (found) break;
    }
    if (!found) {
      throw VolumeError("no seed point found inside the region next to shell " +
                        std::to_string(s) + " (surface too thin or not closed)");
    }
  }

  // The solvent: next to the outer boundary, far from the molecule, a small step inwards.
  const auto& outer = domain.triangles[domain.outer_first];
  const Vec3& a = domain.points[outer[0]];
  const Vec3& b = domain.points[outer[1]];
  const Vec3& c = domain.points[outer[2]];
  const Vec3 normal = (b - a).cross(c - a).normalized();
  const double step = kStepFraction * std::min({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  seeds.push_back({(a + b + c) / 3.0 - step * normal, kRegionSolvent});
  return seeds;
}

}  // namespace skinmesh::volume::detail
