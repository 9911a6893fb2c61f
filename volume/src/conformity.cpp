// Conformity check: is the molecular surface in the tet mesh exactly? Every kept surface
// triangle must be a face of two tets, the molecule behind it and the solvent (or cavity) in
// front; no other face may separate regions; the surface vertices must be where they were.
#include <set>
#include <string>

#include "domain.hpp"
#include "tet_faces.hpp"

namespace skinmesh::volume {

ConformityReport check_conformity(const VolumeMesh& mesh, const surface::SurfaceMesh& surface,
                                  CavityMode cavities) {
  ConformityReport report;
  std::vector<int> point_of_vertex(surface.vertices.size(), -1);
  for (std::size_t i = 0; i < mesh.surface_points && i < mesh.surface_vertex.size(); ++i) {
    const int v = mesh.surface_vertex[i];
    if (v < 0 || static_cast<std::size_t>(v) >= surface.vertices.size()) continue;
    point_of_vertex[v] = static_cast<int>(i);
    if (mesh.points[i] != surface.vertices[v]) ++report.surface_points_moved;
  }

  const detail::TetFaces faces(mesh.tets);
  std::size_t correct = 0;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const detail::SurfaceSides sides =
        detail::surface_sides(surface.shells[surface.triangle_shell[t]], cavities);
    if (!sides.kept) continue;
    ++report.surface_triangles;
    std::array<int, 3> tri{};
    bool mapped = true;
    for (int k = 0; k < 3; ++k) {
      tri[k] = point_of_vertex[surface.triangles[t][k]];
      mapped = mapped && tri[k] >= 0;
    }
    const std::vector<int> found = mapped ? faces.find(tri[0], tri[1], tri[2]) : std::vector<int>{};
    if (found.empty()) {
      ++report.triangles_missing;
      continue;
    }
    bool back_ok = false, front_ok = false;
    for (int face : found) {
      const int tet = face / 4;
      const bool behind = detail::tet_behind(detail::outward_face(mesh.tets[tet], face % 4), tri);
      const int region = mesh.tet_region[tet];
      if (behind) back_ok = back_ok || region == sides.back;
      if (!behind) front_ok = front_ok || region == sides.front;
    }
    if (found.size() == 2 && back_ok && front_ok) {
      ++report.triangles_present;
      ++correct;
    } else {
      ++report.triangles_wrong_sides;
    }
  }

  // Region interfaces (faces between tets of different regions), each counted once.
  std::size_t interfaces = 0;
  std::set<int> interface_points;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const int n = faces.neighbor(t, f);
      if (n < 0 || static_cast<std::size_t>(n) < t) continue;
      if (mesh.tet_region[n] == mesh.tet_region[t]) continue;
      ++interfaces;
      for (int v : detail::outward_face(mesh.tets[t], f)) interface_points.insert(v);
    }
  }
  report.extra_interface_faces = interfaces > correct ? interfaces - correct : 0;
  for (int v : interface_points) {
    report.surface_steiner_points += static_cast<std::size_t>(v) >= mesh.surface_points;
  }

  auto problem = [&](std::size_t count, const std::string& what) {
    if (count > 0) report.problems.push_back(std::to_string(count) + " " + what);
  };
  problem(report.triangles_missing, "surface triangles are not faces of the mesh");
  problem(report.triangles_wrong_sides,
          "surface triangles lack a molecule tet behind or a solvent/cavity tet in front");
  problem(report.extra_interface_faces, "region interfaces are not surface triangles");
  problem(report.surface_points_moved, "surface vertices moved");
  problem(report.surface_steiner_points, "new points lie on the molecular surface");
  report.surface_exact = report.problems.empty();
  return report;
}

}  // namespace skinmesh::volume
