// The RUB mesher's knobs on the command line, declared once for `skinmesh surface`, `volume`,
// `compare` and skinmesh_bench: --epsilon, --gamma, --placement-factor, --scaffold-clearance and
// --no-scaffold, each bound to its field of surface::RubParameters (whose comments are the
// documentation).
#pragma once

#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh::apps {

void add_mesher_options(CLI::App& command, surface::RubParameters& params);

// --block-width and --threads (meshing in blocks), for the commands that mesh a surface alone:
// a volume mesh starts from one retained triangulation, which blocks do not make.
void add_block_options(CLI::App& command, surface::RubParameters& params);

// --threads alone (part of add_block_options).
void add_threads_option(CLI::App& command, surface::RubParameters& params);

// A --block-width above 0 but below what this skin needs (surface::min_block_width) as a CLI11
// validation error; called once the model is built.
void check_block_width(const surface::SkinModel& model, const surface::RubParameters& params);

// Ranges that depend on two options (gamma's bound depends on epsilon), checked by the mesher's
// own validate() and reported as a CLI11 validation error.
void check_mesher_options(const surface::RubParameters& params);

// {"epsilon", "gamma", "placement_factor", "scaffold", "scaffold_clearance"} for the JSON reports.
nlohmann::ordered_json mesher_options_json(const surface::RubParameters& params);

}  // namespace skinmesh::apps
