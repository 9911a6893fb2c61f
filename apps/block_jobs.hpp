// Meshing a surface in block jobs (surface/distributed-blocks.md, surface::run_block_job): the
// files of a plan folder and the `skinmesh blocks plan` and `blocks job` commands (`blocks
// merge` is the surface command's, in skinmesh.cpp).
//
// A plan folder holds plan.json (the molecule, its options and the mesher's, the grid and the
// fingerprint the results are checked against), rounds.txt (one line a round: the blocks whose
// jobs may run at once, for a launcher) and block_K.bin (block K's result). Each file is written
// to a temporary name and renamed, so a job killed half-way leaves no result that looks whole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "molecule_input.hpp"
#include "skinmesh/surface/rub_block_jobs.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::apps {

struct BlockPlan {
  MoleculeInput input;         // the molecule's path made absolute, so jobs may run anywhere
  surface::RubParameters rub;  // the mesher and block options the plan was made with
  surface::BlockGrid grid;
  std::uint64_t fingerprint = 0;  // surface::block_job_fingerprint of the plan's model, options and grid
};

std::string block_plan_path(const std::string& dir);                    // DIR/plan.json
std::string block_result_path(const std::string& dir, std::size_t block);  // DIR/block_K.bin

// Reads DIR/plan.json; InputError naming it when missing or not a plan.
BlockPlan read_block_plan(const std::string& dir);

// The mesh from the plan's block results in dir (surface::merge_block_jobs), for `blocks merge`'s
// pipeline; InputError naming the file of a missing or unusable result, or the plan when the
// molecule or options differ from it.
surface::RubResult merge_block_results(const std::string& dir, const BlockPlan& plan, const surface::SkinModel& model,
                                       const surface::SkinTopology& topology, const surface::RubParameters& params);

// skinmesh blocks plan MOLECULE DIR [options] and skinmesh blocks job DIR K: registered under the
// `blocks` command; their callbacks store the runner in selected.
void add_block_plan_command(CLI::App& blocks, std::function<int()>& selected);
void add_block_job_command(CLI::App& blocks, std::function<int()>& selected);

}  // namespace skinmesh::apps
