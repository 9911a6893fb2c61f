// Tests of meshing in blocks (RubParameters::block_width, block_axes, rub_blocks.cpp): blocks of
// a grid (cubes, or slabs when one axis is cut) sampled in their own triangulations,
// concurrently, and stitched at their seams. At the narrowest blocks the skin allows (the most
// seams), the mesh must pass every check the one-triangulation mesh
// passes (closed, manifold, oriented, one component per shell with the skin's Euler
// characteristic, no self-intersection, every gamma-ball empty, every triangle restricted
// Delaunay, the angle bound), have the same shells, and be the same for any thread count.
// The probe-0 case (64 shells, about 600,000 triangles) takes about a minute.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/grid/hash_grid.hpp"
#include "skinmesh/surface/rub_block_jobs.hpp"
#include "support/rub_checks.hpp"

using namespace skinmesh::test;
using skinmesh::surface::compute_topology;
using skinmesh::surface::RubStats;
using skinmesh::surface::Shell;
using skinmesh::surface::SurfaceProbe;
using skinmesh::surface::min_block_width;
using skinmesh::surface::rub_mesh;
using skinmesh::surface::shell_points;

namespace {

// Blocks as narrow as the skin allows along `axes` axes (3: cubes, 1: slabs), surface only
// (blocks are not used when the triangulation is retained for the volume stage).
RubParameters narrowest_blocks(const SkinModel& skin, int threads, int axes = 3) {
  RubParameters rp;
  rp.retain_triangulation = false;
  rp.block_width = min_block_width(skin);
  rp.block_axes = axes;
  rp.threads = threads;
  return rp;
}

// The topology with no seed below the first cut of the longest axis plus `margin` (no shell
// seed, no probe of a ball there): the first layer of blocks finds no skin of its own, as when
// a block's faces cut a piece of skin off from every probe that would seed it. That layer is a
// whole width wide.
SkinTopology without_first_slab_seeds(const SkinModel& skin, SkinTopology topo, double width, double margin) {
  const auto box = skin.bounding_box();
  int axis = 0;
  (box[1] - box[0]).maxCoeff(&axis);
  const double to = box[0][axis] + width + margin;  // the first cut, as choose_blocks makes it
  for (Shell& shell : topo.shells)
    if (shell.seed[axis] < to) shell.seed_cell = -1;
  std::vector<SurfaceProbe> kept;
  for (const SurfaceProbe& p : topo.probes)
    if (skin.ball_center(static_cast<std::size_t>(p.ball))[axis] >= to) kept.push_back(p);
  topo.probes = kept;
  return topo;
}

// Meshes the molecule in blocks and serially; checks the blocked mesh fully and holds its
// shells and topology against the serial one's. strip_margin >= 0: the blocks see the topology
// without_first_slab_seeds (with that margin). The blocks' statistics go to *stats when given.
void check_blocked_against_serial(const std::string& file, double probe, int axes, std::size_t min_blocks,
                                  double strip_margin = -1, RubStats* stats = nullptr) {
  SCOPED_TRACE(file + " probe " + std::to_string(probe) + ", " + std::to_string(axes) + " axes cut");
  const Atoms atoms = load_molecule(file);
  const SkinParameters sp{probe, kShrink};
  const SkinModel skin(atoms.centers, atoms.radii, sp);
  const SkinTopology topo = compute_topology(skin);
  const RubParameters rp = narrowest_blocks(skin, 2, axes);
  if (stats) *stats = RubStats();
  const SkinTopology seeds = strip_margin >= 0 ? without_first_slab_seeds(skin, topo, rp.block_width, strip_margin) : topo;
  Meshed blocked{SkinModel(atoms.centers, atoms.radii, sp), topo, rub_mesh(skin, seeds, rp)};
  if (stats) *stats = blocked.result.stats;
  ASSERT_GE(blocked.result.stats.blocks, min_blocks) << "the skin was not cut into blocks";
  EXPECT_GT(blocked.result.stats.halo_insertions, 0u);
  expect_no_warnings(blocked, file);  // a fallback to one triangulation would warn
  CheckOptions opt;
  opt.full_restricted_delaunay = blocked.result.mesh.vertices.size() <= 20000;
  const Summary s = check_mesh(blocked.skin, blocked.topo, blocked.result.mesh, rp, file + " in blocks", opt);

  RubParameters serial_params;
  serial_params.retain_triangulation = false;
  serial_params.block_width = -1;
  const RubResult serial = rub_mesh(skin, topo, serial_params);
  EXPECT_EQ(serial.stats.blocks, 1u);
  EXPECT_EQ(s.shells_with_triangles, topo.shells.size());
  Meshed serial_meshed{SkinModel(atoms.centers, atoms.radii, sp), topo, serial};
  const Summary ss = check_mesh(serial_meshed.skin, serial_meshed.topo, serial.mesh, serial_params, file + " serial",
                                CheckOptions{false, false});
  EXPECT_EQ(s.shells_with_triangles, ss.shells_with_triangles);
  EXPECT_EQ(s.analysis.euler(), ss.analysis.euler());
  EXPECT_EQ(s.analysis.components.size(), ss.analysis.components.size());
  // The same sampling density: the sample counts differ only at the seams (on 2lzt in the
  // narrowest cubes 0.7 to 1.1 % fewer, as the block width and the front's order vary).
  const double ratio = static_cast<double>(blocked.result.mesh.vertices.size()) / serial.mesh.vertices.size();
  EXPECT_NEAR(ratio, 1.0, 0.015) << blocked.result.mesh.vertices.size() << " vertices in blocks, "
                                << serial.mesh.vertices.size() << " serially";
  print_row(file + " blocks", atoms.centers.size(), blocked, s);
  const RubStats& bs = blocked.result.stats;
  std::printf("  %zu blocks, %zu wide, %zu repaired, %zu rebuilt, %zu halo insertions\n", bs.blocks, bs.wide_blocks,
              bs.repaired_blocks, bs.rebuilt_blocks, bs.halo_insertions);
  // Triangles come from the blocks' own triangulations unless samples may have come after.
  if (bs.wide_blocks == 0 && bs.repaired_blocks == 0) {
    EXPECT_EQ(bs.rebuilt_blocks, 0u);
  }
}

}  // namespace

TEST(RubBlocks, PeptideAtTheNarrowestCubes) { check_blocked_against_serial("pept.pdb", 1.4, 3, 2); }

TEST(RubBlocks, LysozymeAtTheNarrowestSlabs) { check_blocked_against_serial("2lzt.pqr", 1.4, 1, 3); }

// Cut along x, y and z: seams meet at edges and corners shared by four and eight blocks.
TEST(RubBlocks, LysozymeAtTheNarrowestCubes) { check_blocked_against_serial("2lzt.pqr", 1.4, 3, 8); }

// 64 shells, 63 of them voids; the narrow blocks cut many voids apart.
TEST(RubBlocks, LysozymeProbe0EveryVoidAcrossTheSeams) { check_blocked_against_serial("2lzt.pqr", 0.0, 3, 27); }

namespace {

// check_blocked_against_serial on the narrowest cubes with the first layer of blocks left
// without seeds (12 A past the first cut); the blocks' statistics.
RubStats with_first_layer_unseeded(const std::string& file, std::size_t min_blocks) {
  RubStats stats;
  check_blocked_against_serial(file, 1.4, 3, min_blocks, 12.0, &stats);
  EXPECT_GE(stats.repaired_blocks, 1u);
  EXPECT_GE(stats.rebuilt_blocks, 1u);
  return stats;
}

}  // namespace

// Skin the first layer of blocks left unsampled is found by its neighbours, beyond their reach,
// and sampled by running those blocks again from the front the neighbours leave: the mesh is
// then as complete as without the cut, with no fallback to one triangulation.
TEST(RubBlocks, SkinABlockLeftUnsampledIsRepaired) {
  const RubStats stats = with_first_layer_unseeded("2lzt.pqr", 8);
  EXPECT_GE(stats.wide_blocks, 1u);
  EXPECT_GE(stats.rebuilt_blocks, stats.repaired_blocks);
}

// Past the reach of the repaired and wide blocks, blocks keep the triangles they took at the
// end of their sampling; the triangles computed again from the final samples meet those, and
// the mesh checks see every such seam.
TEST(RubBlocks, RecomputedTrianglesMeetTheTrianglesBlocksKept) {
  const RubStats stats = with_first_layer_unseeded("actin-dimer.pqr", 27);
  EXPECT_LT(stats.rebuilt_blocks, stats.blocks);
}

// A mesh in blocks that is not closed is meshed again in one triangulation only below
// max_fallback_samples; above, the run ends with an error that says why (on a 10^6-atom
// assembly one triangulation would not fit in memory). Here no block has a seed at all.
TEST(RubBlocks, FailedBlocksAboveTheFallbackBoundAreAnError) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  SkinTopology topo = compute_topology(skin);
  topo.probes.clear();
  for (Shell& shell : topo.shells) shell.seed_cell = -1;
  RubParameters rp = narrowest_blocks(skin, 2);
  rp.max_fallback_samples = 1;
  try {
    rub_mesh(skin, topo, rp);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("blocks left a shell open"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("would not fit in memory"), std::string::npos) << e.what();
  }
}

// The blocks' result depends on the grid alone: one thread and two give the same bits.
TEST(RubBlocks, SameMeshForOneAndTwoThreads) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  const RubResult one = rub_mesh(skin, topo, narrowest_blocks(skin, 1));
  const RubResult two = rub_mesh(skin, topo, narrowest_blocks(skin, 2));
  ASSERT_GT(one.stats.blocks, 1u);
  expect_same_mesh(one, two, "1 and 2 threads");
  expect_same_mesh(two, rub_mesh(skin, topo, narrowest_blocks(skin, 2)), "2 threads twice");
}

TEST(RubBlocks, WidthBelowTheSkinsLeastIsRefused) {
  const Atoms atoms = load_molecule("pept.pdb");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  RubParameters rp = narrowest_blocks(skin, 1);
  rp.block_width *= 0.99;
  EXPECT_THROW(rub_mesh(skin, topo, rp), std::invalid_argument);
}

// The volume stage starts from one triangulation: with it retained, no blocks.
TEST(RubBlocks, RetainedTriangulationMeansOneBlock) {
  const Atoms atoms = load_molecule("pept.pdb");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  RubParameters rp = narrowest_blocks(skin, 2);
  rp.retain_triangulation = true;
  const RubResult r = rub_mesh(skin, topo, rp);
  EXPECT_EQ(r.stats.blocks, 1u);
  EXPECT_FALSE(r.delaunay.tetrahedra.empty());
}

// The blocks are chosen from the sample estimate the caller gives when it gives one: 2lzt's own
// (33,000) is one triangulation, a million-sample estimate cuts it.
TEST(RubBlocks, GivenSampleEstimateChoosesTheBlocks) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  RubParameters rp;
  rp.retain_triangulation = false;
  EXPECT_EQ(rub_mesh(skin, topo, rp).stats.blocks, 1u);
  rp.estimated_samples = 1e6;
  EXPECT_GT(rub_mesh(skin, topo, rp).stats.blocks, 1u);
  rp.estimated_samples = estimate_samples(skin, rp.gamma);
  EXPECT_EQ(rub_mesh(skin, topo, rp).stats.blocks, 1u);
}

// The seeds of the blocks: points on the skin, each on the shell it names, every shell reached.
TEST(RubBlocks, ShellPointsLieOnTheirShells) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, SkinParameters{0.0, kShrink});
  const SkinTopology topo = compute_topology(skin);
  const auto points = shell_points(skin, topo, Vec3::Constant(-HUGE_VAL), Vec3::Constant(HUGE_VAL));
  ASSERT_FALSE(points.empty());
  std::set<int> shells;
  for (const auto& sp : points) {
    ASSERT_GE(sp.shell, 0);
    shells.insert(sp.shell);
    // On the skin: |f| is about rounding (f is in A^2, of the order of the squared radii).
    EXPECT_LT(std::abs(skin.value(sp.point, sp.cell)), 1e-8);
  }
  EXPECT_EQ(shells.size(), topo.shells.size());
  // On the shell named: the serial mesh's nearest vertex to each point belongs to it.
  RubParameters rp;
  rp.retain_triangulation = false;
  const RubResult r = rub_mesh(skin, topo, rp);
  skinmesh::grid::HashGrid grid(1.0);
  for (std::size_t i = 0; i < r.mesh.vertices.size(); ++i) grid.insert(static_cast<int>(i), r.mesh.vertices[i]);
  std::size_t checked = 0;
  for (std::size_t k = 0; k < points.size(); k += 7) {
    int nearest = -1;
    double best = HUGE_VAL;
    grid.visit(points[k].point, 1.0, [&](int v) {
      const double d = (r.mesh.vertices[v] - points[k].point).squaredNorm();
      if (d < best) {
        best = d;
        nearest = v;
      }
      return false;
    });
    if (nearest < 0) continue;
    EXPECT_EQ(r.mesh.vertex_shell[nearest], points[k].shell) << "shell point " << k;
    ++checked;
  }
  EXPECT_GT(checked, points.size() / 14);
}

// ---------------------------------------------------------------------------------------------
// Block jobs (rub_block_jobs.hpp): each block's first sampling run on its own from the bytes of
// its finished neighbours, then merged, must give the mesh of rub_mesh in one process, bit for bit.

namespace {

using skinmesh::surface::BlockGrid;
using skinmesh::surface::BlockJobError;
using skinmesh::surface::blocks_read_by;
using skinmesh::surface::merge_block_jobs;
using skinmesh::surface::plan_block_grid;
using skinmesh::surface::run_block_job;

// Every block's job, round by round, each given only the results it asks for.
std::map<std::size_t, std::string> run_all_jobs(const SkinModel& skin, const SkinTopology& topo, const RubParameters& rp,
                                                const BlockGrid& grid) {
  std::map<std::size_t, std::string> results;
  for (int colour = 0; colour < 8; ++colour)
    for (const std::size_t b : grid.of_colour(colour)) {
      const std::vector<std::size_t> reads = blocks_read_by(grid, b);
      results[b] = run_block_job(skin, topo, rp, grid, b, [&](std::size_t k) {
        EXPECT_TRUE(std::find(reads.begin(), reads.end(), k) != reads.end()) << "block " << b << " asked for " << k;
        EXPECT_LT(grid.colour(k), colour);
        return results.at(k);
      });
    }
  return results;
}

void expect_jobs_give_the_mesh_of_one_process(const SkinModel& skin, const SkinTopology& topo, const RubParameters& rp) {
  const BlockGrid grid = plan_block_grid(skin, topo, rp);
  const RubResult one = rub_mesh(skin, topo, rp);
  ASSERT_EQ(grid.size(), one.stats.blocks);
  const std::map<std::size_t, std::string> results = run_all_jobs(skin, topo, rp, grid);
  // A job run again gives the same bytes (a result holds no times).
  const std::size_t last = grid.of_colour(7).empty() ? 0 : grid.of_colour(7).back();
  EXPECT_TRUE(run_block_job(skin, topo, rp, grid, last, [&](std::size_t k) { return results.at(k); }) == results.at(last));
  const RubResult merged = merge_block_jobs(skin, topo, rp, grid, [&](std::size_t k) { return results.at(k); });
  EXPECT_TRUE(merged.warnings.empty()) << merged.warnings.front();
  expect_same_mesh(one, merged, "one process and block jobs");
  EXPECT_TRUE(one.mesh.vertex_shell == merged.mesh.vertex_shell);
  EXPECT_EQ(std::memcmp(one.mesh.local_length_scale.data(), merged.mesh.local_length_scale.data(),
                        one.mesh.local_length_scale.size() * sizeof(double)),
            0);
  EXPECT_EQ(one.stats.insertions, merged.stats.insertions);
  EXPECT_EQ(one.stats.halo_insertions, merged.stats.halo_insertions);
  EXPECT_EQ(one.stats.wide_blocks, merged.stats.wide_blocks);
  EXPECT_EQ(one.stats.repaired_blocks, merged.stats.repaired_blocks);
  EXPECT_EQ(one.stats.rebuilt_blocks, merged.stats.rebuilt_blocks);
}

}  // namespace

TEST(RubBlockJobs, JobsAndMergeGiveTheMeshOfOneProcess) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  expect_jobs_give_the_mesh_of_one_process(skin, topo, narrowest_blocks(skin, 2));
}

// With the first layer unseeded, the merge repairs blocks and computes stale triangles again,
// from the jobs' results, as one process does.
TEST(RubBlockJobs, RepairsInTheMergeGiveTheMeshOfOneProcess) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const RubParameters rp = narrowest_blocks(skin, 2);
  const SkinTopology topo = without_first_slab_seeds(skin, compute_topology(skin), rp.block_width, 12.0);
  const RubResult one = rub_mesh(skin, topo, rp);
  ASSERT_GE(one.stats.repaired_blocks, 1u);
  expect_jobs_give_the_mesh_of_one_process(skin, topo, rp);
}

// A result made for other options, of another block, truncated or not a result at all is
// refused with what is wrong, never meshed.
TEST(RubBlockJobs, ResultsThatDoNotFitAreRefused) {
  const Atoms atoms = load_molecule("2lzt.pqr");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  const SkinTopology topo = compute_topology(skin);
  const RubParameters rp = narrowest_blocks(skin, 1, 1);  // slabs: block 1 reads block 0
  const BlockGrid grid = plan_block_grid(skin, topo, rp);
  ASSERT_GE(grid.size(), 3u);
  ASSERT_EQ(blocks_read_by(grid, 1), std::vector<std::size_t>({0, 2}));
  const auto first = [&](const RubParameters& p) {
    return run_block_job(skin, topo, p, grid, 0, [](std::size_t) -> std::string { throw std::logic_error("read"); });
  };
  const std::string block0 = first(rp);
  const std::string block2 = run_block_job(skin, topo, rp, grid, 2, [](std::size_t) -> std::string { throw std::logic_error("read"); });
  const auto expect_refused = [&](const std::string& as_block0, const std::string& what) {
    try {
      run_block_job(skin, topo, rp, grid, 1, [&](std::size_t k) { return k == 0 ? as_block0 : block2; });
      ADD_FAILURE() << "accepted: " << what;
    } catch (const BlockJobError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  RubParameters other = rp;
  other.gamma = 0.14;
  expect_refused(first(other), "another molecule, other mesher options or another block grid");
  expect_refused(block2, "the result of block 2");
  expect_refused(block0 + "x", "damaged");
  expect_refused(block0.substr(0, block0.size() - 1), "truncated");
  expect_refused(block0.substr(0, block0.size() / 2), "truncated");
  expect_refused("P 1.0 2.0 3.0\n", "not a SkinMesh block result");
  EXPECT_NO_THROW(run_block_job(skin, topo, rp, grid, 1, [&](std::size_t k) { return k == 0 ? block0 : block2; }));
  EXPECT_THROW(run_block_job(skin, topo, rp, grid, grid.size(), [&](std::size_t) { return block0; }), std::invalid_argument);
}

// A molecule meshed in one triangulation has no blocks to plan.
TEST(RubBlockJobs, OneBlockIsNotPlanned) {
  const Atoms atoms = load_molecule("pept.pdb");
  const SkinModel skin(atoms.centers, atoms.radii, default_skin());
  RubParameters rp;
  rp.retain_triangulation = false;
  EXPECT_THROW(plan_block_grid(skin, compute_topology(skin), rp), std::invalid_argument);
}
