// The restricted-union-of-balls (RUB) Delaunay skin mesher of Cheng and Shi
// (../shared/papers/rub-skin-meshing.md, Algorithms 1 and 2). For each shell it grows the union
// of empty gamma-balls along the skin from a seed, keeps the Delaunay triangulation of all
// samples, and outputs the restricted Delaunay triangles of the final epsilon-sampling.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::surface {

// Meshing in blocks is chosen (RubParameters::block_width 0) from this many estimated samples on:
// below it one triangulation is faster on two cores, above it blocks take half the memory.
constexpr double kBlockedFromSamples = 1e6;

struct RubParameters {
  double epsilon = 0.18;  // sampling density: every skin point within epsilon rho of a sample; 0 < eps < 0.279
  double gamma = 0.15;    // gamma-ball radius factor; 0 < gamma <= epsilon / (1 + epsilon)
  // Point placement (Section 3.3): v' = t + placement_factor |tm'| along w'y'. The paper's
  // choice (1 + sqrt 3)/2; values nearer 1 sample more densely (must stay > 1).
  double placement_factor = 1.3660254037844386;
  // Put a scaffold into the Delaunay triangulation before the first sample: the atom centres and
  // a coarse lattice in the solvent (0.7 to 1.7 patch radii outside the skin balls). It keeps each
  // insertion's conflict region small (1.4-2x faster on proteins) and changes no decision of the
  // mesher while every sample keeps 0.6 rho from it; if one does not, the mesher starts over
  // without it (RubStats::scaffold_dropped).
  bool scaffold = true;
  // Least distance, in units of rho(a), a sample a keeps from every scaffold point; 0.6 is what
  // the guarantee needs (a larger value only makes the fallback more likely). 0.6 <= c <= 10.
  double scaffold_clearance = 0.6;
  // Hand the mesher's Delaunay triangulation out in RubResult::delaunay, for the volume stage
  // (16 bytes a cell, held beside the triangulation itself during the clean-up); a surface
  // alone does not need it.
  bool retain_triangulation = true;
  // Meshing in blocks (a grid over the skin, its blocks meshed concurrently, each in its own
  // triangulation; rub_blocks.cpp): the width of a block along each axis cut, in Angstrom, at
  // least min_block_width. 0 picks the grid from the skin: one block (the whole skin in one
  // triangulation, as the paper has it) below kBlockedFromSamples estimated samples, else blocks
  // of similar sample counts (about 200,000 each where the skin is wide enough). < 0 never
  // splits, and neither does retain_triangulation (the volume stage starts from one
  // triangulation). The mesh depends on the blocks, never on the thread count.
  double block_width = 0;
  // How many axes the grid cuts, longest first: 1 gives slabs (the fewest seams on a small
  // skin), 3 cubes (the smallest triangulations, and the fewest halo samples, on a large one).
  int block_axes = 3;
  // Threads for meshing in blocks; 0 uses every core.
  int threads = 0;
  // Blocks whose mesh is not closed (a seam or a slab's repairs failed) make the whole skin be
  // meshed again in one triangulation, with a warning; above this many estimated samples
  // (estimate_samples) that is an error instead, since one triangulation would not fit in memory.
  // 0: no bound.
  double max_fallback_samples = 0;
  // estimate_samples(skin, gamma) for the skin and gamma meshed, when the caller has worked it
  // out already (a size check); 0: the mesher works it out where it needs it.
  double estimated_samples = 0;
  // Upper bound on sample insertions; 0 derives one from the skin's area and gamma.
  std::size_t max_insertions = 0;
  // Called now and then with (samples so far, parts done, parts in all), parts being the shells,
  // or the blocks when meshing in blocks (then from one thread at a time); may be empty.
  std::function<void(std::size_t, std::size_t, std::size_t)> progress;
};

// Throws std::invalid_argument naming the parameter when epsilon or gamma is out of range.
void validate(const RubParameters& params);

// A triangle mesh of the skin: all shells together, triangles oriented with normals out of the
// skin body (into the solvent; for a cavity shell, into the cavity).
struct SurfaceMesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;                 // unit skin normal at each vertex
  std::vector<double> local_length_scale;    // rho at each vertex
  std::vector<int> vertex_shell;             // shell index of each vertex
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_shell;           // shell index of each triangle
  std::vector<Shell> shells;                 // as computed by compute_topology
};

// The Delaunay triangulation the mesher kept, for the volume stage, complete: every finite cell
// of the mesher's triangulation. Vertex i < n (n = number of samples) is SurfaceMesh::vertices[i],
// vertex n + k is scaffold_points[k] (atom centres inside the molecule, lattice points in the
// solvent; none when RubParameters::scaffold is off or was dropped), vertex n + s + k is
// far_points[k] (the eight corners of the cube that bounds the triangulation, far outside the
// molecule). The tetrahedra are positively oriented and tile the cube (their union is the convex
// hull of the far points), so a refinement can start from them without re-triangulating; every
// mesh triangle is a face of them.
struct SampleDelaunay {
  std::vector<std::array<int, 4>> tetrahedra;
  std::vector<Vec3> scaffold_points;
  std::vector<Vec3> far_points;
};

struct RubStats {
  std::size_t insertions = 0;        // samples inserted by point placement
  std::size_t rejected_points = 0;   // placements inside the restricted union of balls
  std::size_t front_edges_processed = 0;
  std::size_t seeds = 0;
  std::size_t scaffold_points = 0;   // atom centres and solvent points in the triangulation
  bool scaffold_dropped = false;     // a sample came within scaffold_clearance rho of one: meshed again without
  double seconds_topology = 0, seconds_meshing = 0, seconds_cleanup = 0;
  double seconds_delaunay = 0;       // part of meshing spent in Delaunay insertion (summed over threads)
  std::size_t blocks = 1;            // slabs meshed in their own triangulations
  std::size_t halo_insertions = 0;   // neighbours' samples inserted by second-phase blocks
  std::size_t wide_blocks = 0;       // blocks that widened to the wide reach at an alarm
  std::size_t repaired_blocks = 0;   // block runs that sampled skin a neighbour found left unsampled
  std::size_t rebuilt_blocks = 0;    // blocks that computed some triangles again from the final samples
  std::size_t peak_block_cells = 0;  // cells of the largest block's triangulation
};

struct RubResult {
  SurfaceMesh mesh;
  SampleDelaunay delaunay;  // empty unless RubParameters::retain_triangulation
  RubStats stats;
  std::vector<std::string> warnings;  // e.g. a shell that could not be seeded
};

// The number of samples rub_mesh will place at this gamma, estimated from the balls' exposed
// patch areas before meshing (2lzt: 32,987 estimated, 30,075 placed; the 1oel assembly: 1.44
// million, about 1.9 million).
double estimate_samples(const SkinModel& skin, double gamma);
// RubParameters::estimated_samples when set, else estimate_samples(skin, params.gamma).
double estimate_samples(const SkinModel& skin, const RubParameters& params);

// The least RubParameters::block_width the skin allows (Angstrom): twice how far a slab's
// second-phase block may place samples past it, plus the skin's largest local length scale.
double min_block_width(const SkinModel& skin);

// Whether rub_mesh will mesh in blocks: block_width > 0, or 0 with at least kBlockedFromSamples
// estimated samples on a skin at least two least block widths long; never with
// retain_triangulation or block_width < 0.
bool meshes_in_blocks(const SkinModel& skin, const RubParameters& params, double estimated_samples);

// Meshes every shell of the skin. Throws std::runtime_error when the insertion bound is hit, and
// std::invalid_argument for a block_width below min_block_width.
RubResult rub_mesh(const SkinModel& skin, const SkinTopology& topology, const RubParameters& params = {});

}  // namespace skinmesh::surface
