// The rub backend: the RUB mesher's retained Delaunay triangulation, the outer boundary added,
// refined by our own Delaunay refinement with every RUB triangle's protecting ball kept empty,
// then improved until the tets meet the dihedral and radius-edge targets wherever an operation
// that keeps the surface can get them there.
#include <chrono>
#include <string>

#include "rub_triangulation.hpp"

namespace skinmesh::volume::detail {

RawMesh run_rub(const Domain& domain, const surface::RubResult& rub_result, const VolumeParameters& params) {
  RawMesh mesh;
  auto start = std::chrono::steady_clock::now();
  auto phase_done = [&mesh, &start](const char* name) {
    mesh.phases.emplace_back(name, seconds_since(start));
    start = std::chrono::steady_clock::now();
  };
  rub::Seeded seeded;
  rub::seed_from_retained(domain, rub_result, seeded);
  phase_done("hand-off");
  const rub::RefineStats refined = rub::refine(domain, params, seeded);
  phase_done("refine");

  mesh.points = std::move(seeded.points);
  for (auto c = seeded.dt.finite_cells_begin(); c != seeded.dt.finite_cells_end(); ++c) {
    mesh.tets.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
  }
  seeded.dt.clear();
  const std::size_t fixed = seeded.fixed_points;
  const rub::ImproveStats improved = rub::improve(domain, params, fixed, mesh.points, mesh.tets);
  phase_done("improve");

  mesh.settings = "rub: retained Delaunay triangulation, Delaunay refinement (radius-edge " +
                  format_number(params.radius_edge) + ", circumradius 0.8 h(x), " +
                  std::to_string(refined.inserted) + " points; " + std::to_string(refined.rejected_protected) +
                  " circumcentres in protecting balls, " + std::to_string(refined.rejected_outside) +
                  " outside), improvement toward dihedral " + format_number(params.min_dihedral) + "-" +
                  format_number(params.max_dihedral) + " deg (" + std::to_string(improved.passes) + " passes: " +
                  std::to_string(improved.edge_removals) + " edge removals, " + std::to_string(improved.face_flips) +
                  " 2-3 flips, " + std::to_string(improved.smoothings) + " smoothings, " + std::to_string(improved.collapses) + " collapses, " +
                  std::to_string(improved.insertions) + " insertions; tets missing a target " +
                  std::to_string(improved.bad_before) + " -> " + std::to_string(improved.bad_after) + ")";
  if (params.allow_surface_steiner) {
    mesh.warnings.push_back("the rub backend always keeps the surface; allow_surface_steiner is ignored");
  }
  return mesh;
}

}  // namespace skinmesh::volume::detail
