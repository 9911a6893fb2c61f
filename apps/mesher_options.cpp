#include "mesher_options.hpp"

#include <stdexcept>
#include <string>

#include "cli_checks.hpp"

namespace skinmesh::apps {

void add_mesher_options(CLI::App& command, surface::RubParameters& params) {
  command
      .add_option("--epsilon", params.epsilon,
                  "Sampling density: every skin point lies within epsilon times the local length "
                  "scale of a vertex; 0 < epsilon < 0.279 (smaller = finer mesh)")
      ->check(number_check([](double v) { return v > 0.0 && v < 0.279; }, "(0,0.279)",
                           "must be strictly between 0 and 0.279"))
      ->capture_default_str();
  command
      .add_option("--gamma", params.gamma,
                  "Radius factor of the mesher's empty balls; 0 < gamma <= epsilon / (1 + epsilon)")
      ->check(positive())
      ->capture_default_str();
  command
      .add_option("--placement-factor", params.placement_factor,
                  "New points at this multiple of the gamma-ball crossing's distance from a front edge "
                  "(the paper's (1 + sqrt 3)/2); 1 < factor <= 3, nearer 1 = denser mesh")
      ->check(number_check([](double v) { return v > 1.0 && v <= 3.0; }, "(1,3]", "must satisfy 1 < factor <= 3"))
      ->capture_default_str();
  command
      .add_option("--scaffold-clearance", params.scaffold_clearance,
                  "Least distance, in local length scales, a sample keeps from the scaffold points (atom "
                  "centres, solvent lattice) the mesher puts into its triangulation; nearer, and it meshes "
                  "again without them (0.6 = what the guarantee needs; 0.6 <= c <= 10)")
      ->check(number_check([](double v) { return v >= 0.6 && v <= 10.0; }, "[0.6,10]", "must satisfy 0.6 <= c <= 10"))
      ->capture_default_str();
  command.add_flag(
      "--no-scaffold", [&params](std::int64_t) { params.scaffold = false; },
      "Do not put the scaffold (atom centres, solvent lattice) into the mesher's Delaunay triangulation "
      "(it only speeds it up: the mesh is the same kind, its triangulation then holds the samples alone)");
}

void check_mesher_options(const surface::RubParameters& params) {
  try {
    surface::validate(params);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError(std::string("invalid --epsilon/--gamma/--placement-factor: ") + e.what());
  }
}

nlohmann::ordered_json mesher_options_json(const surface::RubParameters& params) {
  return {{"epsilon", params.epsilon},
          {"gamma", params.gamma},
          {"placement_factor", params.placement_factor},
          {"scaffold", params.scaffold},
          {"scaffold_clearance", params.scaffold_clearance}};
}

}  // namespace skinmesh::apps
