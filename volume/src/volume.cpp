// The stage's entry point: validate, build the domain, run the chosen backend, then orient,
// label, check and measure the mesh the same way whichever backend made it.
#include "skinmesh/volume/volume.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "backends.hpp"
#include "finish_mesh.hpp"

namespace skinmesh::volume {

namespace {

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw std::invalid_argument(field + ": " + rule);
}

}  // namespace

namespace detail {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace detail

const char* to_string(CavityMode mode) {
  switch (mode) {
    case CavityMode::solvent: return "solvent";
    case CavityMode::molecule: return "molecule";
    case CavityMode::separate: return "separate";
  }
  return "?";
}

const char* to_string(OuterShape shape) { return shape == OuterShape::sphere ? "sphere" : "box"; }

void validate(const VolumeParameters& p) {
  auto finite = [](double v) { return std::isfinite(v); };
  require(finite(p.margin) && p.margin >= 0.0, "margin", "must be >= 0 (0 = default rule)");
  // TetGen's Delaunay refinement terminates for radius-edge bounds above about 1; below
  // that no mesher can promise anything.
  require(finite(p.radius_edge) && p.radius_edge >= 1.0, "radius_edge", "must be >= 1");
  require(finite(p.min_dihedral) && p.min_dihedral >= 0.0 && p.min_dihedral < 70.0,
          "min_dihedral", "must be in [0, 70) degrees");
  require(finite(p.max_volume) && p.max_volume >= 0.0, "max_volume", "must be >= 0 (0 = none)");
  require(finite(p.max_dihedral) && (p.max_dihedral == 0.0 || (p.max_dihedral > 70.5 && p.max_dihedral < 180.0)),
          "max_dihedral", "must be in (70.5, 180) degrees, or 0 for no target");
  require(finite(p.grading) && p.grading >= 0.0 && p.grading <= 10.0, "grading",
          "must be in [0, 10]");
  require(finite(p.cgal_optimizer_seconds) && p.cgal_optimizer_seconds >= 0.0,
          "cgal_optimizer_seconds", "must be >= 0");
  require(finite(p.gmsh_optimize_threshold) && p.gmsh_optimize_threshold >= 0.0 &&
              p.gmsh_optimize_threshold < 1.0,
          "gmsh_optimize_threshold", "must be in [0, 1) (0 = no optimizer)");
  // Measured: gmsh 4.8's HXT crashes recovering the box's facets (gmsh_backend.cpp).
  require(!(p.backend == Backend::gmsh && p.outer_shape == OuterShape::box), "outer_shape",
          "the gmsh backend takes the sphere only (gmsh 4.8's HXT crashes recovering the box's facets)");
  require(p.order == 1 || p.order == 2, "order", "must be 1 (linear tets) or 2 (ten-node curved tets)");
  require(p.gmsh_threads >= 1 && p.gmsh_threads <= 1024, "gmsh_threads", "must be in [1, 1024]");
  require(finite(p.tetgen_max_dihedral) && (p.tetgen_max_dihedral == 0.0 ||
                                            (p.tetgen_max_dihedral > 90.0 && p.tetgen_max_dihedral < 180.0)),
          "tetgen_max_dihedral", "must be in (90, 180) degrees, or 0 for TetGen's default");
  const std::string& sw = p.tetgen_switches;
  for (std::size_t i = 0; i < sw.size(); ++i) {
    const char c = sw[i];
    // The stage's own switches decide the input (p), numbering (z) and outputs: switches
    // that change those would break reading the result back. 'o/' (optimizer's largest
    // dihedral) is fine; 'o2' (quadratic tets) is not.
    const bool quadratic = c == 'o' && (i + 1 >= sw.size() || sw[i + 1] != '/');
    require(c != 'r' && c != 'z' && !quadratic && c != 'w' && c != 'k' && c != 'g' && c != 'd',
            "tetgen_switches", std::string("switch '") + c + "' is not allowed here");
  }
}

VolumeResult mesh_volume(const surface::RubResult& rub, const VolumeParameters& params,
                         const surface::SkinModel* skin) {
  validate(params);
  require(params.order == 1 || skin != nullptr, "order",
          "2 needs the skin model the surface was meshed from (mesh_volume's skin argument)");
  backend_info(params.backend);  // throws for an id outside the table
  const surface::SurfaceMesh& surface = rub.mesh;
  VolumeResult result;
  result.backend = params.backend;

  auto start = std::chrono::steady_clock::now();
  const detail::Domain domain = detail::build_domain(surface, params);
  result.domain = domain.info;
  result.seconds_domain = detail::seconds_since(start);

  start = std::chrono::steady_clock::now();
  detail::RawMesh raw = detail::run_backend(params.backend, domain, rub, params);
  result.seconds_backend = detail::seconds_since(start);
  result.backend_settings = raw.settings;
  result.warnings = raw.warnings;
  result.backend_phases = raw.phases;

  start = std::chrono::steady_clock::now();
  result.mesh = detail::finish_mesh(std::move(raw), domain, result.warnings);
  result.tet_quality = measure_tets(result.mesh);
  result.quality = summarize_quality(result.mesh, result.tet_quality, domain.info.volume);
  result.conformity = check_conformity(result.mesh, surface, params.cavities);
  result.targets = check_targets(result.mesh, result.tet_quality, params);
  result.seconds_checks = detail::seconds_since(start);

  // Curving works on the finished, checked straight mesh, so it is the same for every backend.
  if (params.order == 2) {
    start = std::chrono::steady_clock::now();
    result.curved = curve_mesh(result.mesh, result.domain, *skin, result.curving);
    result.curving.seconds = detail::seconds_since(start);
  }
  return result;
}

}  // namespace skinmesh::volume
