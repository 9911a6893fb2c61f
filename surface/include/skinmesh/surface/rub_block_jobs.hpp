// Meshing in blocks as separate jobs (processes, on one machine or many; surface/distributed-blocks.md):
// the grid rub_mesh would take is planned once; each block's first sampling runs as a job of its
// own, in 8 rounds by colour, reading the results of its finished neighbours (those of lower
// colour); a merge runs the repairs, recomputes the stale triangles and assembles the mesh. The
// mesh is the one rub_mesh makes in one process with the same parameters, bit for bit.
//
// A job's result is a byte string (its samples, its owned triangles, its statistics) that
// carries the fingerprint of the skin, the mesher parameters and the grid it was made for:
// results of another molecule, other parameters or another plan are refused.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::surface {

// The grid of blocks: interior cuts along x, y and z, ascending (none along an axis not cut).
// Block (i, j, k) is number i + n_x (j + n_y k).
struct BlockGrid {
  std::array<std::vector<double>, 3> cuts;
  std::size_t size() const;                   // number of blocks
  int colour(std::size_t block) const;        // 0..7: the round its job runs in
  std::vector<std::size_t> of_colour(int colour) const;  // ascending
};

// A result the jobs or the merge cannot use (not a block result, truncated, made for another
// skin, parameters or grid, or a block's result missing): what is wrong, for the caller to name
// the file.
struct BlockJobError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The grid rub_mesh takes for this skin and these parameters. Throws std::invalid_argument when
// it is one block (nothing to split: the molecule is small, block_width < 0, or
// retain_triangulation), and as rub_mesh does for bad parameters or a singular skin.
BlockGrid plan_block_grid(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params);

// What the jobs' results are checked against: a 64-bit hash of the skin's balls and parameters,
// the mesher parameters that change the mesh (epsilon, gamma, placement factor, scaffold and its
// clearance, the insertion bound) and the grid's cuts.
std::uint64_t block_job_fingerprint(const SkinModel& skin, const RubParameters& params, const BlockGrid& grid);

// The blocks whose results block b's job reads: its neighbours of lower colour, ascending.
std::vector<std::size_t> blocks_read_by(const BlockGrid& grid, std::size_t block);

// Runs block b's first sampling. result_of(k) gives the result block k's job returned, for each
// k of blocks_read_by(grid, b). Returns b's result. Throws BlockJobError for a result that does
// not fit, std::invalid_argument for b out of range or a grid this skin cannot take.
std::string run_block_job(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                          const BlockGrid& grid, std::size_t block,
                          const std::function<std::string(std::size_t)>& result_of);

// The mesh from every block's result (result_of(k) for k = 0 .. grid.size() - 1, each asked once,
// in order): the repairs, the stale triangles, the assembled mesh, and as rub_mesh the whole skin
// again in one triangulation when the blocks' mesh is not closed. Throws as run_block_job does.
RubResult merge_block_jobs(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                           const BlockGrid& grid, const std::function<std::string(std::size_t)>& result_of);

}  // namespace skinmesh::surface
