// Builds the domain: which surface triangles stay (filled cavities drop out), the outer
// boundary's placement and size, the target edge lengths and the region seeds.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "domain.hpp"

namespace skinmesh::volume::detail {

namespace {

// Default outer boundary: at least this many molecule radii from the centre ...
constexpr double kDefaultRadii = 3.0;
// ... and at least this far (A) from every surface point.
constexpr double kDefaultClearance = 20.0;
// Longest outer-boundary edge relative to the sphere's radius (the box's half-width).
constexpr double kOuterEdgeFraction = 0.3;

// Mean length of the edges at each kept vertex (0 for vertices on no kept triangle).
std::vector<double> mean_incident_edge(const std::vector<Vec3>& points,
                                       const std::vector<std::array<int, 3>>& triangles) {
  std::vector<double> sum(points.size(), 0.0);
  std::vector<int> count(points.size(), 0);
  // Every interior edge is seen twice (once per triangle); that weights all edges alike.
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const double length = (points[a] - points[b]).norm();
      sum[a] += length;
      sum[b] += length;
      ++count[a];
      ++count[b];
    }
  }
  for (std::size_t i = 0; i < sum.size(); ++i) {
    if (count[i] > 0) sum[i] /= count[i];
  }
  return sum;
}

double enclosed_volume(const std::vector<Vec3>& points,
                       const std::vector<std::array<int, 3>>& triangles, std::size_t first,
                       const Vec3& origin) {
  // Signed tet volumes from an origin near the boundary's centre keep the rounding small.
  double six_volume = 0.0;
  for (std::size_t i = first; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    six_volume += (points[t[0]] - origin).dot((points[t[1]] - origin).cross(points[t[2]] - origin));
  }
  return six_volume / 6.0;
}

// Union-find over the body and complement components of the skin.
int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

double regular_tet_edge(double volume) { return std::cbrt(6.0 * std::sqrt(2.0) * volume); }

SurfaceSides surface_sides(const surface::Shell& shell, CavityMode cavities) {
  SurfaceSides sides;
  if (!shell.cavity) return sides;  // molecule behind, bulk solvent in front
  switch (cavities) {
    case CavityMode::molecule:
      sides.kept = false;
      break;
    case CavityMode::solvent:
      sides.front = kRegionSolvent;
      break;
    case CavityMode::separate:
      sides.marker = kBoundaryCavitySurface;
      sides.front = kRegionCavity;
      break;
  }
  return sides;
}

Domain build_domain(const surface::SurfaceMesh& surface, const VolumeParameters& params) {
  if (surface.triangles.empty()) throw VolumeError("the surface mesh has no triangles");
  if (surface.triangle_shell.size() != surface.triangles.size()) {
    throw VolumeError("the surface mesh has no shell index per triangle");
  }
  Domain domain;
  domain.grading = params.grading;
  domain.max_edge = params.max_volume > 0.0 ? regular_tet_edge(params.max_volume) : 0.0;

  // Kept triangles and the vertices they use, renumbered in surface-mesh order.
  const int n_vertices = static_cast<int>(surface.vertices.size());
  std::vector<int> new_index(surface.vertices.size(), -1);
  std::vector<SurfaceSides> triangle_sides;
  std::vector<int> shell_used(surface.shells.size(), 0);
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const int shell = surface.triangle_shell[t];
    if (shell < 0 || shell >= static_cast<int>(surface.shells.size())) {
      throw VolumeError("surface triangle " + std::to_string(t) + " has no valid shell");
    }
    const SurfaceSides sides = surface_sides(surface.shells[shell], params.cavities);
    if (!sides.kept) continue;
    for (int v : surface.triangles[t]) {
      if (v < 0 || v >= n_vertices) {
        throw VolumeError("surface triangle " + std::to_string(t) + " has a bad vertex index");
      }
      new_index[v] = 0;
    }
    shell_used[shell] = 1;
    domain.surface_triangle.push_back(static_cast<int>(t));
    triangle_sides.push_back(sides);
  }
  for (int v = 0; v < n_vertices; ++v) {
    if (new_index[v] < 0) continue;
    new_index[v] = static_cast<int>(domain.points.size());
    domain.points.push_back(surface.vertices[v]);
    domain.surface_vertex.push_back(v);
  }
  domain.surface_points = domain.points.size();
  for (std::size_t k = 0; k < domain.surface_triangle.size(); ++k) {
    const auto& t = surface.triangles[domain.surface_triangle[k]];
    domain.triangles.push_back({new_index[t[0]], new_index[t[1]], new_index[t[2]]});
    domain.marker.push_back(triangle_sides[k].marker);
    domain.back_region.push_back(triangle_sides[k].back);
    domain.front_region.push_back(triangle_sides[k].front);
  }
  domain.outer_first = domain.triangles.size();

  // Parts: body components and complement components, a dropped (filled) cavity shell joining
  // its body to its cavity.
  int bodies = 0, complements = 0;
  for (const surface::Shell& shell : surface.shells) {
    bodies = std::max(bodies, shell.body_component + 1);
    complements = std::max(complements, shell.complement_component + 1);
  }
  complements = std::max(complements, 1);  // the bulk solvent is always there
  std::vector<int> parent(static_cast<std::size_t>(bodies + complements));
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  for (const surface::Shell& shell : surface.shells) {
    if (shell.body_component < 0 || shell.complement_component < 0) {
      throw VolumeError("a surface shell has no body or complement component");
    }
    if (!surface_sides(shell, params.cavities).kept) {
      parent[find_root(parent, shell.body_component)] = find_root(parent, bodies + shell.complement_component);
    }
  }
  std::vector<int> part_of_root(parent.size(), -1);
  auto part = [&](int node) {
    int& id = part_of_root[find_root(parent, node)];
    if (id < 0) {
      id = static_cast<int>(domain.part_region.size());
      domain.part_region.push_back(0);
    }
    return id;
  };
  for (std::size_t k = 0; k < domain.surface_triangle.size(); ++k) {
    const int shell_index = surface.triangle_shell[domain.surface_triangle[k]];
    const surface::Shell& shell = surface.shells[shell_index];
    domain.triangle_shell.push_back(shell_index);
    domain.back_part.push_back(part(shell.body_component));
    domain.front_part.push_back(part(bodies + shell.complement_component));
    domain.part_region[domain.back_part.back()] = domain.back_region[k];
    domain.part_region[domain.front_part.back()] = domain.front_region[k];
  }
  const int solvent_part = part(bodies);  // complement component 0
  domain.part_region[solvent_part] = kRegionSolvent;

  DomainInfo& info = domain.info;
  info.shape = params.outer_shape;
  info.shells_kept = static_cast<std::size_t>(std::count(shell_used.begin(), shell_used.end(), 1));
  info.surface_triangles = domain.outer_first;

  // Sizes on the surface: the surface mesh's own edge lengths.
  domain.point_size = mean_incident_edge(domain.points, domain.triangles);
  double edge_sum = 0.0;
  for (double h : domain.point_size) edge_sum += h;
  info.surface_edge_mean = edge_sum / static_cast<double>(domain.surface_points);
  domain.sizing = std::make_shared<const SizingField>(
      std::vector<Vec3>(domain.points.begin(), domain.points.end()), domain.point_size,
      params.grading, domain.max_edge);

  // Centre and radius of the molecule from its surface points.
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 lo = Vec3::Constant(inf), hi = Vec3::Constant(-inf);
  for (std::size_t i = 0; i < domain.surface_points; ++i) {
    lo = lo.cwiseMin(domain.points[i]);
    hi = hi.cwiseMax(domain.points[i]);
  }
  info.centre = 0.5 * (lo + hi);
  for (std::size_t i = 0; i < domain.surface_points; ++i) {
    info.molecule_radius = std::max(info.molecule_radius, (domain.points[i] - info.centre).norm());
  }
  const double r_mol = info.molecule_radius;

  // Outer boundary placement and its clearance to the nearest surface point.
  if (params.outer_shape == OuterShape::sphere) {
    info.radius = params.margin > 0.0 ? r_mol + params.margin
                                      : std::max(kDefaultRadii * r_mol, r_mol + kDefaultClearance);
    info.min_clearance = info.radius - r_mol;
  } else {
    const Vec3 half = 0.5 * (hi - lo);
    Vec3 extent;
    for (int k = 0; k < 3; ++k) {
      extent[k] = params.margin > 0.0
                      ? half[k] + params.margin
                      : std::max(kDefaultRadii * r_mol, half[k] + kDefaultClearance);
    }
    info.box_min = info.centre - extent;
    info.box_max = info.centre + extent;
    info.min_clearance = inf;
    for (std::size_t i = 0; i < domain.surface_points; ++i) {
      const Vec3& p = domain.points[i];
      info.min_clearance = std::min(
          {info.min_clearance, (p - info.box_min).minCoeff(), (info.box_max - p).minCoeff()});
    }
  }

  // The outer boundary carries the graded size reached at its distance from the molecule,
  // but stays fine enough to follow its own shape: the backends keep its triangles, and tets
  // resting on a few huge triangles cannot be refined to the quality targets.
  const double boundary_scale =
      params.outer_shape == OuterShape::sphere
          ? info.radius
          : (info.box_max - info.box_min).minCoeff() / 2.0;
  double outer_edge = info.surface_edge_mean + params.grading * info.min_clearance;
  outer_edge = std::min(outer_edge, kOuterEdgeFraction * boundary_scale);
  if (domain.max_edge > 0.0) outer_edge = std::min(outer_edge, domain.max_edge);
  info.outer_edge = outer_edge;
  const OuterBoundary outer = params.outer_shape == OuterShape::sphere
                                  ? sphere_boundary(info.centre, info.radius, outer_edge)
                                  : box_boundary(info.box_min, info.box_max, outer_edge);
  const int offset = static_cast<int>(domain.points.size());
  for (const Vec3& p : outer.points) {
    domain.points.push_back(p);
    domain.point_size.push_back(outer_edge);
  }
  for (const auto& t : outer.triangles) {
    domain.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    domain.marker.push_back(kBoundaryOuter);
    domain.back_region.push_back(kRegionSolvent);
    domain.front_region.push_back(0);
    domain.surface_triangle.push_back(-1);
    domain.triangle_shell.push_back(-1);
    domain.back_part.push_back(solvent_part);
    domain.front_part.push_back(-1);
  }
  info.outer_triangles = outer.triangles.size();
  info.volume = enclosed_volume(domain.points, domain.triangles, domain.outer_first, info.centre);

  domain.seeds = region_seeds(domain, surface);
  return domain;
}

}  // namespace skinmesh::volume::detail
