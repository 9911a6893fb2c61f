#include "mesher_options.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cli_checks.hpp"
#include "skinmesh/surface/rub_limits.hpp"

namespace skinmesh::apps {


void add_mesher_options(CLI::App& command, surface::RubParameters& params) {
  using surface::bound_text;
  const std::string max_epsilon = bound_text(surface::kMaxEpsilon);
  command
      .add_option("--epsilon", params.epsilon,
                  "Sampling density: every skin point lies within epsilon times the local length "
                  "scale of a vertex; 0 < epsilon < " + max_epsilon + " (smaller = finer mesh)")
      ->check(number_check([](double v) { return v > 0.0 && v < surface::kMaxEpsilon; }, "(0," + max_epsilon + ")",
                           "must be strictly between 0 and " + max_epsilon))
      ->capture_default_str();
  command
      .add_option("--gamma", params.gamma,
                  "Radius factor of the mesher's empty balls; 0 < gamma <= epsilon / (1 + epsilon)")
      ->check(positive())
      ->capture_default_str();
  const std::string factor_range = bound_text(surface::kMinPlacementFactor) + " < factor <= " +
                                   bound_text(surface::kMaxPlacementFactor);
  command
      .add_option("--placement-factor", params.placement_factor,
                  "New points at this multiple of the gamma-ball crossing's distance from a front edge "
                  "(the paper's (1 + sqrt 3)/2); " + factor_range + ", nearer 1 = denser mesh")
      ->check(number_check(
          [](double v) { return v > surface::kMinPlacementFactor && v <= surface::kMaxPlacementFactor; },
          "(" + bound_text(surface::kMinPlacementFactor) + "," + bound_text(surface::kMaxPlacementFactor) + "]",
          "must satisfy " + factor_range))
      ->capture_default_str();
  const std::string min_clearance = bound_text(surface::kMinScaffoldClearance);
  const std::string clearance_range = min_clearance + " <= c <= " + bound_text(surface::kMaxScaffoldClearance);
  command
      .add_option("--scaffold-clearance", params.scaffold_clearance,
                  "Least distance, in local length scales, a sample keeps from the scaffold points (atom "
                  "centres, solvent lattice) the mesher puts into its triangulation; nearer, and it meshes "
                  "again without them (" + min_clearance + " = what the guarantee needs; " + clearance_range + ")")
      ->check(number_check(
          [](double v) { return v >= surface::kMinScaffoldClearance && v <= surface::kMaxScaffoldClearance; },
          "[" + min_clearance + "," + bound_text(surface::kMaxScaffoldClearance) + "]", "must satisfy " + clearance_range))
      ->capture_default_str();
  command.add_flag(
      "--no-scaffold", [&params](std::int64_t) { params.scaffold = false; },
      "Do not put the scaffold (atom centres, solvent lattice) into the mesher's Delaunay triangulation "
      "(it only speeds it up: the mesh is the same kind, its triangulation then holds the samples alone)");
}

void add_block_options(CLI::App& command, surface::RubParameters& params) {
  command
      .add_option("--block-width", params.block_width,
                  "Mesh the surface in blocks of this width (Angstrom) along each axis cut, concurrently, each in "
                  "its own triangulation; 0 = chosen from the molecule (one block below about a million samples), "
                  "< 0 = never; the mesh depends on the blocks, not on --threads")
      ->check(number_check([](double v) { return std::isfinite(v); }, "FINITE", "must be a finite number"))
      ->capture_default_str();
  command
      .add_option("--block-axes", params.block_axes,
                  "How many axes the blocks cut, longest first: 1 = slabs, 3 = cubes (the smallest triangulations "
                  "on a large assembly)")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  add_threads_option(command, params);
}

void add_threads_option(CLI::App& command, surface::RubParameters& params) {
  command
      .add_option("--threads", params.threads, "Threads for every parallel phase (skin model, meshing in blocks, checks); 0 = every core")
      ->check(number_check([](double v) { return v >= 0 && v <= 4096; }, "[0,4096]", "must be between 0 and 4096"))
      ->capture_default_str();
}

void check_block_width(const surface::SkinModel& model, const surface::RubParameters& params) {
  const double min_width = surface::min_block_width(model);
  if (params.block_width > 0 && params.block_width < min_width)
    throw CLI::ValidationError("--block-width", "is " + option_text(params.block_width) + " A, below the " +
                                                    option_text(std::ceil(min_width * 10) / 10) +
                                                    " A this molecule needs (about 5 ball radii)");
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
