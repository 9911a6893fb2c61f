#include "finish_mesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <string>

#include "tet_faces.hpp"

namespace skinmesh::volume::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 to_point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

// Positive orientation by CGAL's exact predicate: the sign of a sliver's determinant in
// doubles can be wrong, and a wrong sign would flip which side of the surface a tet is on.
std::size_t orient_positively(const std::vector<Vec3>& points, std::vector<std::array<int, 4>>& tets) {
  std::size_t flat = 0;
  for (auto& t : tets) {
    const CGAL::Orientation o = CGAL::orientation(to_point(points[t[0]]), to_point(points[t[1]]),
                                                  to_point(points[t[2]]), to_point(points[t[3]]));
    if (o == CGAL::NEGATIVE) std::swap(t[2], t[3]);
    if (o == CGAL::COPLANAR) ++flat;
  }
  return flat;
}

// Flood-fill regions; returns false (with a reason) when the domain triangles do not close
// the components or give a component two regions.
bool flood_fill_regions(const Domain& domain, const std::vector<std::array<int, 4>>& tets,
                        const TetFaces& faces, std::vector<int>& region, std::string& reason) {
  const std::size_t n = tets.size();
  std::vector<std::array<char, 4>> blocked(n, {0, 0, 0, 0});
  std::vector<int> side_region(n, 0);  // region a domain triangle demands for this tet
  std::size_t missing = 0;
  for (std::size_t t = 0; t < domain.triangles.size(); ++t) {
    const auto& tri = domain.triangles[t];
    const std::vector<int> found = faces.find(tri[0], tri[1], tri[2]);
    if (found.empty()) {
      // Outer triangles only give the solvent its id; a backend may triangulate the outer
      // boundary's planar parts differently (CGAL takes the convex hull's facets).
      if (t < domain.outer_first) ++missing;
      continue;
    }
    for (int face : found) {
      const int tet = face / 4, f = face % 4;
      blocked[tet][f] = 1;
      const bool behind = tet_behind(outward_face(tets[tet], f), tri);
      const int wanted = behind ? domain.back_region[t] : domain.front_region[t];
      if (wanted == 0) {
        reason = "a tet lies outside the outer boundary";
        return false;
      }
      if (side_region[tet] != 0 && side_region[tet] != wanted) {
        reason = "a tet lies on two sides of the surface";
        return false;
      }
      side_region[tet] = wanted;
    }
  }
  if (missing > 0) {
    reason = std::to_string(missing) + " surface triangles are not faces of the mesh";
    return false;
  }

  region.assign(n, 0);
  std::vector<int> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (region[seed] != 0) continue;
    // Collect the component, then give it the one region its walls ask for.
    std::vector<int> component{static_cast<int>(seed)};
    region[seed] = -1;
    stack.assign(1, static_cast<int>(seed));
    int wanted = 0;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      if (side_region[t] != 0) {
        if (wanted != 0 && wanted != side_region[t]) {
          reason = "a connected part of the mesh touches two regions (surface not closed)";
          return false;
        }
        wanted = side_region[t];
      }
      for (int f = 0; f < 4; ++f) {
        const int next = faces.neighbor(t, f);
        if (next < 0 || blocked[t][f] || region[next] != 0) continue;
        region[next] = -1;
        stack.push_back(next);
        component.push_back(next);
      }
    }
    if (wanted == 0) {
      reason = "a connected part of the mesh touches no surface";
      return false;
    }
    for (int t : component) region[t] = wanted;
  }
  return true;
}

// Boundary and interface triangles, each once, in marker order 1, 3, 2.
void extract_boundary(VolumeMesh& mesh, const TetFaces& faces, std::vector<std::string>& warnings) {
  std::size_t solvent_cavity_faces = 0;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const int n = faces.neighbor(t, f);
      const int here = mesh.tet_region[t];
      int marker = 0;
      if (n < 0) {
        marker = kBoundaryOuter;  // oriented out of the domain
      } else {
        const int there = mesh.tet_region[n];
        if (here == there) continue;
        if (here == kRegionMolecule) {
          // Out of the molecule, into the solvent or the cavity.
          marker = there == kRegionCavity ? kBoundaryCavitySurface : kBoundaryMolecularSurface;
        } else if (here == kRegionSolvent && there == kRegionCavity) {
          marker = kBoundaryCavitySurface;
          ++solvent_cavity_faces;
        } else {
          continue;  // taken from the other side
        }
      }
      mesh.boundary_triangles.push_back(outward_face(mesh.tets[t], f));
      mesh.boundary_marker.push_back(marker);
    }
  }
  if (solvent_cavity_faces > 0) {
    warnings.push_back(std::to_string(solvent_cavity_faces) +
                       " faces separate solvent from a cavity directly");
  }
  // Stable sort by marker rank so the molecular surface comes first, the outer boundary last.
  auto rank = [](int marker) {
    return marker == kBoundaryMolecularSurface ? 0 : marker == kBoundaryCavitySurface ? 1 : 2;
  };
  std::vector<std::size_t> order(mesh.boundary_triangles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return rank(mesh.boundary_marker[a]) < rank(mesh.boundary_marker[b]);
  });
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> markers;
  for (std::size_t i : order) {
    triangles.push_back(mesh.boundary_triangles[i]);
    markers.push_back(mesh.boundary_marker[i]);
  }
  mesh.boundary_triangles = std::move(triangles);
  mesh.boundary_marker = std::move(markers);
}

}  // namespace

VolumeMesh finish_mesh(RawMesh raw, const Domain& domain, std::vector<std::string>& warnings) {
  VolumeMesh mesh;
  mesh.points = std::move(raw.points);
  mesh.surface_points = domain.surface_points;
  mesh.surface_vertex = domain.surface_vertex;
  mesh.tets = std::move(raw.tets);

  const std::size_t flat = orient_positively(mesh.points, mesh.tets);
  if (flat > 0) warnings.push_back(std::to_string(flat) + " tets are flat (zero volume)");

  const TetFaces faces(mesh.tets);
  if (faces.overshared_faces() > 0) {
    throw VolumeError("the backend's mesh is not a valid tet mesh: " +
                      std::to_string(faces.overshared_faces()) + " faces shared by 3+ tets");
  }

  std::vector<int> region;
  std::string reason;
  if (flood_fill_regions(domain, mesh.tets, faces, region, reason)) {
    if (!raw.region.empty()) {
      std::size_t disagree = 0;
      for (std::size_t t = 0; t < region.size(); ++t) disagree += region[t] != raw.region[t];
      if (disagree > 0) {
        warnings.push_back("the backend's region ids differ from the surface's sides on " +
                           std::to_string(disagree) + " tets (the surface's sides are used)");
      }
    }
    mesh.tet_region = std::move(region);
  } else if (!raw.region.empty()) {
    warnings.push_back("regions taken from the backend: " + reason);
    mesh.tet_region = std::move(raw.region);
    for (int r : mesh.tet_region) {
      if (r != kRegionMolecule && r != kRegionSolvent && r != kRegionCavity) {
        throw VolumeError("the backend left tets without a region (" + reason + ")");
      }
    }
  } else {
    throw VolumeError("cannot assign regions: " + reason);
  }
  extract_boundary(mesh, faces, warnings);
  return mesh;
}

}  // namespace skinmesh::volume::detail
