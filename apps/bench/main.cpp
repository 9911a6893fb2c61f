// skinmesh_bench: times building our SkinModel (and its topology) next to CGAL::Skin_surface_3
// on the same balls, molecule by molecule, and prints a table plus the project's speed goals
// (model_table.cpp). With --mesh it times surface meshing instead: our RUB mesher next to CGAL's
// skin mesher (marching tetrahedra plus 1 and 2 subdivision steps) and next to a plain Delaunay
// triangulation of our own final samples, the floor for any Delaunay-based mesher
// (mesh_table.cpp). With --volume it meshes the volume around each molecule's RUB surface with
// every backend of the volume stage's table (TetGen, CGAL Mesh_3, gmsh HXT, ...) at the same
// quality targets and compares size, time, memory and tet quality (volume_table.cpp). The goals
// are one table (goals.hpp).
//
// Each construction runs in a forked child process (volume's run_isolated) that reports its
// wall time and peak RSS and exits: peak memory is per process, so this is the only way to get a
// separate peak for each construction in one run, and a CGAL crash (or a timeout) costs one
// table cell instead of the whole table.
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/common.hpp"
#include "cli_checks.hpp"
#include "huge_pages.hpp"
#include "mesher_options.hpp"
#include "skinmesh/volume/volume.hpp"

#ifndef SKINMESH_SHARED_DIR
#error "SKINMESH_SHARED_DIR must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace {

using skinmesh::bench::BenchOptions;
using skinmesh::bench::kProgram;

const std::vector<std::string> kDefaultMolecules = {
    "born-ion", "gly", "membrane-helix", "pept", "1hpv", "2lzt", "1a63", "actin-dimer", "achbp"};
const std::vector<std::string> kDefaultVolumeMolecules = {"2lzt", "1a63", "actin-dimer"};

BenchOptions default_options() {
  BenchOptions options;
  options.molecules = kDefaultMolecules;
  options.directory =
      (std::filesystem::path(SKINMESH_SHARED_DIR) / "data" / "molecules").lexically_normal().string();
  return options;
}

void add_bench_options(CLI::App& app, BenchOptions& options) {
  app.add_option("MOLECULE", options.molecules,
                 "Molecules to run: names looked up in --dir (e.g. 2lzt) or file paths (--volume: "
                 "2lzt 1a63 actin-dimer unless given)")
      ->capture_default_str();
  app.add_option("--dir", options.directory, "Folder the molecule names are looked up in")
      ->capture_default_str();
  app.add_option("--probe", options.probe, "Probe radius, Angstrom")
      ->check(skinmesh::apps::non_negative())
      ->capture_default_str();
  app.add_option("--shrink", options.shrink, "Shrink factor s")
      ->check(skinmesh::apps::open_unit_interval())
      ->capture_default_str();
  app.add_flag("--skip-cgal", options.skip_cgal, "Time only our model, not CGAL");
  app.add_option("--cgal-max-atoms", options.cgal_max_atoms,
                 "Skip CGAL on molecules with more atoms than this")
      ->capture_default_str();
  app.add_option("--cgal-timeout", options.cgal_timeout,
                 "Stop a CGAL construction (with --volume: the CGAL backend) after this many seconds "
                 "(0 = no limit)")
      ->capture_default_str();
  app.add_option("--memory-limit", options.memory_limit_mb,
                 "Fail a construction (ours or CGAL) that needs more than this many MB "
                 "(0 = no limit)")
      ->capture_default_str();
  app.add_option("--repeat", options.repeat,
                 "Run each construction this many times; the table keeps the fastest")
      ->check(skinmesh::apps::positive())
      ->capture_default_str();
  app.add_option("--json", options.json_path, "Also write the table as JSON to this file");
  app.add_flag("-q,--quiet", options.quiet, "No progress lines on stderr");
  auto* mesh = app.add_flag("--mesh", options.mesh,
                            "Surface-meshing table instead: our RUB mesher vs CGAL's skin mesher (1 and 2 "
                            "subdivisions) vs a plain Delaunay triangulation of our samples");
  auto* volume = app.add_flag("--volume", options.volume,
                              "Volume-backend table instead: every volume backend (" +
                                  skinmesh::volume::backend_names() + ") around the RUB surface, at "
                              "the same (default) quality targets");
  auto* scaling = app.add_flag("--scaling", options.scaling,
                               "Scaling table instead: skinmesh surface (in blocks when the molecule is large) at each "
                               "thread count of --threads-list, with its phases, peak memory and checks");
  mesh->excludes(volume);
  scaling->excludes(mesh)->excludes(volume);
  app.add_option("--threads-list", options.threads_list, "--scaling: the thread counts to run")
      ->delimiter(',')
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--block-width", options.rub.block_width,
                 "--scaling: skinmesh surface's --block-width (0 = chosen from the molecule, < 0 = one block)")
      ->capture_default_str();
  app.add_option("--block-axes", options.rub.block_axes, "--scaling: skinmesh surface's --block-axes")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  skinmesh::apps::add_mesher_options(app, options.rub);  // --mesh, --volume, --scaling
  app.add_option("--mesh-timeout", options.mesh_timeout,
                 "--mesh: stop our mesher after this many seconds (0 = no limit)")
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  skinmesh::apps::restart_with_huge_pages(argv);
  CLI::App app(
      "skinmesh_bench: time our SkinModel (and its topology) against CGAL::Skin_surface_3 on the "
      "same skin balls, radius sqrt(2)(r + probe), and check the speed goals.",
      kProgram);
  app.footer(
      "CGAL's Skin_surface_3 is slow: about 9 s for 2lzt (2,000 atoms) and 60 s for 5,500 atoms; "
      "achbp (16,000 atoms) may take several minutes. Leave it out with --skip-cgal or "
      "--cgal-max-atoms N. CGAL's skin mesher (--mesh) adds marching tetrahedra and subdivision: "
      "about 18 s for 1hpv before subdivision. The CGAL volume backend (--volume) takes minutes: about "
      "110 s for 2lzt, 7.5 min for actin-dimer. Exit code 1 when a molecule could not be read or our model (with --mesh, our "
      "mesher; with --volume, the surface or a backend) failed.");
  BenchOptions options = default_options();
  add_bench_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (options.volume && app.get_option("MOLECULE")->count() == 0) options.molecules = kDefaultVolumeMolecules;
  try {
    if (options.volume) return skinmesh::bench::run_volume_bench(options);
    if (options.scaling) return skinmesh::bench::run_scaling_bench(options);
    return options.mesh ? skinmesh::bench::run_mesh_bench(options) : skinmesh::bench::run_model_bench(options);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": error: " << e.what() << '\n';
    return 2;
  }
}
