// Meshing in blocks (rub_blocks.cpp), shared by rub_mesh, which runs every block in one process,
// and the block jobs (rub_block_jobs.cpp), which run each block's first sampling as a job of its
// own and merge the results: both call the same functions, so they give the same mesh.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rub_state.hpp"

namespace skinmesh::surface::rub {

// rub_blocks.cpp: the sampling and the restricted Delaunay triangles computed in blocks of a
// grid over the skin (slabs when one axis is cut), meshed concurrently; used when choose_blocks
// finds more than one.
struct BlockLayout {
  // How far past its box a block that has a finished neighbour may place samples, how far a
  // placement it would make beyond that is an alarm, and how much of its neighbours it sees
  // beyond its box: first narrow, then (from an alarm on) wide.
  struct Reach {
    double reach = 0, alarm = 0, halo = 0;
  };
  Reach narrow, wide;
  // How far from a triangle's least vertex (lexicographically) the samples that decide it may
  // lie: the restricted Delaunay test sees 0.57 rho of a vertex (rub_scaffold.cpp).
  double triangle_halo = 0;
  // A triangle belongs to the block of highest colour whose box grown by owner_margin (the
  // narrow reach plus triangle_halo) holds its least vertex: every block that may place a
  // sample deciding it runs no later than that one (triangle_owner).
  double owner_margin = 0;
  double min_width = 0;      // of a block, along each axis cut
  // Interior cuts along x, y and z, ascending; the outer blocks are unbounded. Block (i, j, k)
  // has number i + n_x (j + n_y k).
  std::array<std::vector<double>, 3> cuts;

  std::array<int, 3> dims() const;
  std::size_t size() const;
  std::array<int, 3> coords(std::size_t b) const;
  std::size_t index(const std::array<int, 3>& c) const;  // the block at grid coordinates c
  int coordinate(int axis, double x) const;              // the grid coordinate of x along axis
  Box box(std::size_t b) const;
  std::size_t block_of(const Vec3& x) const;  // the block whose box holds x
  // The parity of the block's coordinates (0..7): blocks of one colour are never neighbours.
  int color(std::size_t b) const;
  std::vector<std::size_t> of_color(int color) const;  // ascending
  // The blocks whose coordinates differ from b's by at most 1 each, b excluded, ascending.
  std::vector<std::size_t> neighbours(std::size_t b) const;
  // The block a triangle with least vertex p belongs to (see owner_margin). Per axis the boxes
  // grown by owner_margin that hold p are one or two consecutive ones (blocks are wider than
  // twice the margin); the odd one of two gives the highest colour, and it is unique.
  std::size_t triangle_owner(const Vec3& p) const;
};
// Skin left unsampled that repairs did not close (rub_blocks.cpp).
struct BlockOverflow {};
BlockLayout choose_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params);
struct MeshedSamples {
  std::vector<Vec3> pos, normal;
  std::vector<double> rho;
  std::vector<int> shell;
  std::vector<std::array<int, 3>> triangles;  // restricted Delaunay, oriented out of the body
  std::vector<std::string> warnings;
};
MeshedSamples mesh_in_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                             const BlockLayout& layout, RubStats& stats);

// A sample of a block or of one of its neighbours: the neighbour's offset in the grid (0..26,
// the block itself 13) and the sample's index in that block's arrays, in 4 bytes (a triangle's
// corner before the samples are numbered globally).
using SampleRef = std::uint32_t;

// What one block's sampling produced: its own samples (not the neighbours' it inserted). A
// sample's normal and local length scale are functions of its position and mixed cell, computed
// where they are needed (add_sample computes them the same way): 32 bytes a sample, not 64.
struct BlockSamples {
  std::vector<Vec3> pos;
  std::vector<CellId> cell;
  std::vector<int> shell;
  RubStats stats;
  std::size_t cells = 0;  // of its triangulation at the end
  std::vector<Vec3> overflow_points;  // placements in finished blocks beyond the wide reach
  // The triangles it owns, from its triangulation at the end of its first sampling.
  std::vector<std::array<SampleRef, 3>> triangles;
};

// The grid with these interior cuts and the reaches, halo and margins of this skin. Throws
// std::invalid_argument when the cuts along an axis are not ascending or two are closer than
// min_width.
BlockLayout layout_with_cuts(const SkinModel& skin, const std::array<std::vector<double>, 3>& cuts);

// The neighbours of b of lower colour, ascending: the blocks finished before b's first sampling.
std::vector<std::size_t> finished_neighbours(const BlockLayout& layout, std::size_t b);

// Block b's first sampling, given the results of finished_neighbours(b) in blocks (the other
// entries may be empty). The same in a job of its own as in mesh_in_blocks.
BlockSamples sample_block_first(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                                const BlockLayout& layout, std::size_t b, const ScaffoldPoints* scaffold,
                                const std::vector<BlockSamples>& blocks);

// After every block's first sampling: the repairs, the stale triangles computed again, and the
// samples and triangles numbered in block order. Frees the blocks (and the scaffold, once the
// repairs are done) as it goes. Throws BlockOverflow when repairs do not close.
MeshedSamples finish_blocks(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            const BlockLayout& layout, std::optional<ScaffoldPoints>& scaffold,
                            std::vector<BlockSamples>& blocks, RubStats& stats);

// The first block with a triangle whose corner is not a sample of it or of a neighbour, or
// blocks.size() when there is none (a result read from a damaged file).
std::size_t block_with_bad_triangle(const BlockLayout& layout, const std::vector<BlockSamples>& blocks);

// rub_mesher.cpp: what rub_mesh refuses before meshing (parameters out of range, no balls, a
// singular skin), as std::invalid_argument or std::runtime_error.
void check_mesher_input(const SkinModel& skin, const RubParameters& params);

// rub_mesher.cpp: the mesh of in_blocks (meshing in blocks of the layout) when it is closed,
// else the whole skin again in one triangulation where it fits (RubParameters::max_fallback_samples).
RubResult mesh_or_fall_back(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params,
                            const BlockLayout& layout, const std::function<MeshedSamples(RubStats&)>& in_blocks);

}  // namespace skinmesh::surface::rub
