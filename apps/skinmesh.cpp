// skinmesh: the command-line program. One function adds each subcommand and one runs it, so
// later subcommands (surface, volume, compare) slot in next to `info` the same way.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "block_jobs.hpp"
#include "cli_checks.hpp"
#include "huge_pages.hpp"
#include "mesh_pieces.hpp"
#include "mesher_options.hpp"
#include "molecule_input.hpp"
#include "output_paths.hpp"
#include "peak_memory.hpp"
#include "progress.hpp"
#include "size_guard.hpp"
#include "stopwatch.hpp"
#include "surface_pipeline.hpp"
#include "volume_command.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/surface_quality.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/volume.hpp"

#ifndef SKINMESH_VERSION
#error "SKINMESH_VERSION must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace {

using skinmesh::apps::atom_centres;
using skinmesh::apps::build_skin_model;
using skinmesh::apps::check_output_folder;
using skinmesh::apps::option_text;
using skinmesh::apps::MoleculeInput;
using skinmesh::apps::Progress;
using skinmesh::surface::Vec3;
using Json = nlohmann::ordered_json;  // keys in the order written: program and version first

constexpr const char* kProgram = "skinmesh";

// Exit codes, also listed in `skinmesh --help`.
constexpr int kExitInternalError = 1;
constexpr int kExitInputError = 2;
constexpr int kExitOutputError = 3;

// Shells are listed one per line with their seed point up to this many; more would flood the
// screen (probe 0 on a protein gives dozens of cavities). --json always lists them all.
constexpr std::size_t kMaxShellsListed = 10;

// A parsed subcommand, ready to run; it returns the exit code.
using Runner = std::function<int()>;

// ---------------------------------------------------------------------------------------------
// Options that every reporting subcommand has besides the molecule input.

struct OutputOptions {
  bool json = false;
  bool quiet = false;
};

void add_output_options(CLI::App& command, OutputOptions& output) {
  command.add_flag("--json", output.json,
                   "Print the report as one JSON object on stdout instead of text");
  command.add_flag("-q,--quiet", output.quiet,
                   "No progress lines and no reader warnings on stderr (errors still show)");
}

// ---------------------------------------------------------------------------------------------
// skinmesh info

struct InfoOptions {
  MoleculeInput input;
  OutputOptions output;
};

// Every figure `info` reports, gathered first so text and JSON print the same numbers.
struct InfoReport {
  MoleculeInput input;
  std::string format;  // the format actually read
  std::size_t atoms_read = 0;
  std::size_t atoms_with_ball = 0;
  std::size_t atoms_dropped = 0;  // radius 0 with probe 0: no ball
  std::size_t hidden_balls = 0;
  std::size_t duplicates_merged = 0;
  std::size_t waters_dropped = 0;
  std::size_t altlocs_skipped = 0;
  double radius_min = 0.0;
  double radius_max = 0.0;
  std::array<Vec3, 2> centre_box;  // atom centres
  std::array<Vec3, 2> ball_box;    // skin balls: the skin lies inside it
  std::array<std::size_t, 4> cells{};  // mixed cells by simplex dimension
  skinmesh::surface::SkinTopology topology;
  double read_seconds = 0.0;
  double model_seconds = 0.0;
  double topology_seconds = 0.0;
  double peak_memory_mb = 0.0;
  std::vector<std::string> warnings;
};

std::array<Vec3, 2> bounding_box(const std::vector<Vec3>& points) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::array<Vec3, 2> box{Vec3::Constant(inf), Vec3::Constant(-inf)};
  for (const Vec3& p : points) {
    box[0] = box[0].cwiseMin(p);
    box[1] = box[1].cwiseMax(p);
  }
  return box;
}

std::size_t count_cavities(const skinmesh::surface::SkinTopology& topology) {
  return static_cast<std::size_t>(
      std::count_if(topology.shells.begin(), topology.shells.end(),
                    [](const skinmesh::surface::Shell& shell) { return shell.cavity; }));
}

void fill_molecule_figures(const skinmesh::io::Molecule& molecule, InfoReport& report) {
  report.format = molecule.format;
  report.atoms_read = molecule.size();
  report.duplicates_merged = molecule.duplicates_merged;
  report.waters_dropped = molecule.waters_dropped;
  report.altlocs_skipped = molecule.altlocs_skipped;
  report.warnings = molecule.warnings;
  const auto& radii = molecule.radii;
  const auto [smallest, largest] = std::minmax_element(radii.begin(), radii.end());
  report.radius_min = smallest == radii.end() ? 0.0 : *smallest;
  report.radius_max = largest == radii.end() ? 0.0 : *largest;
}

void fill_model_figures(const skinmesh::surface::SkinModel& model, InfoReport& report) {
  report.atoms_with_ball = model.num_balls();
  report.atoms_dropped = model.dropped_atoms();
  report.hidden_balls = model.hidden_balls();
  report.ball_box = model.bounding_box();
  for (int dim = 0; dim < 4; ++dim) report.cells[dim] = model.num_cells(dim);
}

InfoReport make_info_report(const InfoOptions& options, Progress& progress) {
  InfoReport report;
  report.input = options.input;

  progress.begin("reading " + options.input.path);
  const skinmesh::io::Molecule molecule = skinmesh::apps::read_input_molecule(options.input);
  report.read_seconds = progress.end();
  if (!options.output.quiet) skinmesh::apps::print_warnings(molecule, kProgram);
  fill_molecule_figures(molecule, report);

  const std::vector<Vec3> centres = atom_centres(molecule);
  report.centre_box = bounding_box(centres);

  progress.begin("building the skin model");
  const skinmesh::surface::SkinModel model =
      build_skin_model(molecule, centres, options.input.skin_parameters());
  report.model_seconds = progress.end();
  fill_model_figures(model, report);

  progress.begin("computing the topology");
  report.topology = skinmesh::surface::compute_topology(model);
  report.topology_seconds = progress.end();

  report.peak_memory_mb = skinmesh::apps::peak_memory_mb();
  return report;
}

// --- JSON ---

Json to_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json box_json(const std::array<Vec3, 2>& box) {
  return Json{{"min", to_json(box[0])}, {"max", to_json(box[1])}};
}

Json shells_json(const skinmesh::surface::SkinTopology& topology) {
  Json shells = Json::array();
  for (const skinmesh::surface::Shell& shell : topology.shells) {
    shells.push_back(Json{{"body_component", shell.body_component},
                          {"cavity", shell.cavity},
                          {"complement_component", shell.complement_component},
                          {"seed", to_json(shell.seed)},
                          {"seed_cell", shell.seed_cell}});
  }
  return shells;
}

Json info_json(const InfoReport& r) {
  const auto& t = r.topology;
  const std::size_t total_cells = r.cells[0] + r.cells[1] + r.cells[2] + r.cells[3];
  return Json{
      {"program", kProgram},
      {"version", SKINMESH_VERSION},
      {"command", "info"},
      {"input", skinmesh::apps::input_json(r.input, r.format, r.atoms_read)},
      {"atoms", r.atoms_read},
      {"atom_counts",
       {{"read", r.atoms_read},
        {"with_ball", r.atoms_with_ball},
        {"dropped_radius_zero", r.atoms_dropped},
        {"hidden_balls", r.hidden_balls},
        {"duplicates_merged", r.duplicates_merged},
        {"waters_dropped", r.waters_dropped},
        {"altlocs_skipped", r.altlocs_skipped}}},
      {"radii", {{"min", r.radius_min}, {"max", r.radius_max}}},
      {"bounding_box",
       {{"atom_centres", box_json(r.centre_box)}, {"skin_balls", box_json(r.ball_box)}}},
      {"components", t.b0},
      {"betti", Json::array({t.b0, t.b1, t.b2})},
      {"euler_characteristic", t.euler_characteristic},
      {"shells", t.shells.size()},
      {"cavities", count_cavities(t)},
      {"shell_list", shells_json(t)},
      {"mixed_cells",
       {{"sphere", r.cells[0]},
        {"edge", r.cells[1]},
        {"triangle", r.cells[2]},
        {"tetrahedron", r.cells[3]},
        {"total", total_cells}}},
      {"alpha_complex", t.complex_counts},
      {"seconds", r.read_seconds + r.model_seconds + r.topology_seconds},
      {"timings",
       {{"read", r.read_seconds}, {"model", r.model_seconds}, {"topology", r.topology_seconds}}},
      {"peak_memory_mb", r.peak_memory_mb},
      {"warnings", r.warnings}};
}

// --- text ---

std::string format_point(const Vec3& p) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3);
  out << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return out.str();
}

// Label column of the text report, so the figures line up.
std::ostream& label(std::ostream& out, const char* name) {
  return out << std::left << std::setw(14) << name << std::right;
}

void print_atom_lines(const InfoReport& r, std::ostream& out) {
  label(out, "molecule") << r.input.path << " (" << r.format << ")\n";
  label(out, "atoms") << r.atoms_read << " read, " << r.atoms_with_ball << " with a ball, "
                      << r.atoms_dropped << " dropped (radius 0), " << r.hidden_balls
                      << " hidden balls\n";
  label(out, "") << r.duplicates_merged << " duplicates merged, " << r.waters_dropped
                 << " waters dropped, " << r.altlocs_skipped << " alternate locations skipped\n";
  label(out, "radii") << std::fixed << std::setprecision(3) << r.radius_min << " .. "
                      << r.radius_max << " A\n";
  label(out, "skin") << "probe " << r.input.probe << " A, shrink " << r.input.shrink
                     << " (ball radius sqrt(2) (r + probe))\n";
  label(out, "bounding box") << format_point(r.centre_box[0]) << " .. "
                             << format_point(r.centre_box[1]) << " A (atom centres)\n";
  label(out, "") << format_point(r.ball_box[0]) << " .. " << format_point(r.ball_box[1])
                 << " A (skin balls)\n";
}

void print_shell_lines(const skinmesh::surface::SkinTopology& t, std::ostream& out) {
  label(out, "components") << t.b0 << '\n';
  label(out, "betti") << "b0 " << t.b0 << "  b1 " << t.b1 << "  b2 " << t.b2
                      << "  (components, tunnels, cavities)\n";
  label(out, "shells") << t.shells.size() << " (" << count_cavities(t) << " cavities)\n";
  if (t.shells.size() > kMaxShellsListed) return;
  for (std::size_t i = 0; i < t.shells.size(); ++i) {
    const skinmesh::surface::Shell& shell = t.shells[i];
    label(out, "") << "shell " << i << ": " << (shell.cavity ? "cavity in" : "outer boundary of")
                   << " component " << shell.body_component << ", seed "
                   << format_point(shell.seed) << '\n';
  }
}

void print_cost_lines(const InfoReport& r, std::ostream& out) {
  label(out, "mixed cells") << "sphere " << r.cells[0] << ", edge " << r.cells[1]
                            << ", triangle " << r.cells[2] << ", tetrahedron " << r.cells[3]
                            << '\n';
  label(out, "time") << std::fixed << std::setprecision(3) << "read " << r.read_seconds
                     << " s, model " << r.model_seconds << " s, topology "
                     << r.topology_seconds << " s\n";
  label(out, "peak memory") << std::setprecision(1) << r.peak_memory_mb << " MB\n";
}

void print_info_text(const InfoReport& report, std::ostream& out) {
  print_atom_lines(report, out);
  print_shell_lines(report.topology, out);
  print_cost_lines(report, out);
}

int run_info(const InfoOptions& options) {
  Progress progress(kProgram, options.output.quiet);
  const InfoReport report = make_info_report(options, progress);
  if (options.output.json) {
    std::cout << info_json(report).dump(2) << '\n';
  } else {
    print_info_text(report, std::cout);
  }
  return 0;
}

void add_info_command(CLI::App& app, Runner& selected) {
  CLI::App* command = app.add_subcommand(
      "info",
      "Read a molecule, build its skin model and print atom counts, bounding box, Betti "
      "numbers (components, tunnels, cavities), shells and mixed-cell counts");
  command->footer(
      "Lengths are in Angstrom. Example: skinmesh info 2lzt.pqr --probe 0 --json");
  // Shared so the callback, which runs during parsing, can hand the parsed values to the runner.
  auto options = std::make_shared<InfoOptions>();
  skinmesh::apps::add_molecule_options(*command, options->input);
  add_output_options(*command, options->output);
  command->callback([options, &selected] { selected = [options] { return run_info(*options); }; });
}

// ---------------------------------------------------------------------------------------------
// skinmesh surface

struct SurfaceOptions {
  MoleculeInput input;
  OutputOptions output;
  std::string mesh_path;
  std::string report_path;  // "" = no JSON report file
  skinmesh::surface::RubParameters rub;  // the mesher options (mesher_options.hpp)
  bool skip_self_intersection = false;  // --no-self-intersection-check
  bool force = false;  // --force: mesh even when the size estimate is above its bound (size_guard.hpp)
  bool keep_failed = false;  // --keep-failed: write a mesh that fails its checks, as NAME.failed.EXT
  int pieces = 0;  // --pieces of a .pvtp output; 0 when not given (then kDefaultPieces)
  // `blocks merge`: the plan's folder and the plan (whose molecule and options are input and rub).
  std::string block_dir;
  std::optional<skinmesh::apps::BlockPlan> plan;
};


// Wall time of each phase, in seconds.
struct SurfaceTimings {
  double read = 0.0;
  double model = 0.0;
  double topology = 0.0;
  double meshing = 0.0;
  double quality = 0.0;  // surface_quality and the self-intersection test
  double write = 0.0;
  double total() const { return read + model + topology + meshing + quality + write; }
};

// Peak resident memory when each phase ended, in MB (SurfacePipelinePeaks): running peaks, so
// each covers its phase and every one before it.
struct SurfacePeaks {
  double read = 0.0, model = 0.0, topology = 0.0, meshing = 0.0, quality = 0.0, write = 0.0;
};

// Every figure `surface` reports, gathered first so text and JSON print the same numbers.
struct SurfaceReport {
  SurfaceOptions options;
  std::string format;  // the molecule format actually read
  std::size_t atoms_read = 0;
  std::size_t atoms_with_ball = 0;
  skinmesh::surface::SkinTopology topology;
  skinmesh::surface::RubStats mesher;
  skinmesh::surface::SurfaceQuality quality;
  std::optional<bool> self_intersects;  // unset when the test was skipped
  SurfaceTimings seconds;
  SurfacePeaks peak_mb_after;
  double peak_memory_mb = 0.0;
  std::vector<std::string> warnings;
  bool checks_passed = false;
  std::string mesh_file;  // where the mesh was written; empty when it failed and was not kept
};

// --- checks ---

// Shells whose triangles are missing or do not make one closed oriented manifold piece.
std::size_t count_bad_shells(const skinmesh::surface::SurfaceQuality& quality) {
  return static_cast<std::size_t>(std::count_if(
      quality.shells.begin(), quality.shells.end(), [](const skinmesh::surface::ShellQuality& s) {
        return !s.topology.genus.has_value() || s.topology.components != 1;
      }));
}

// Sum of the shells' genera; unset when a shell has no genus (not a closed oriented manifold).
std::optional<int> total_genus(const skinmesh::surface::SurfaceQuality& quality) {
  int total = 0;
  for (const skinmesh::surface::ShellQuality& shell : quality.shells) {
    if (!shell.topology.genus) return std::nullopt;
    total += *shell.topology.genus;
  }
  return total;
}

// The mesh has the skin's topology when it has one closed oriented manifold piece per shell and
// the genera add up to b1: a compact body in R^3 has as many tunnels as its boundary has handles.
bool matches_topology(const SurfaceReport& r) {
  return r.quality.shells.size() == r.topology.shells.size() && count_bad_shells(r.quality) == 0 &&
         total_genus(r.quality) == r.topology.b1;
}

bool mesh_is_sound(const SurfaceReport& r) {
  return matches_topology(r) && r.quality.topology.vertex_manifold && r.quality.degenerate_triangles == 0 &&
         r.self_intersects != std::optional<bool>(true);
}

// --- the pipeline ---

// The mesher's mesh as the writers read it, in place: Eigen's Vector3d is three packed doubles
// and std::array<int, 3> three ints, so each vector is one flat run of numbers.
skinmesh::io::TriangleMeshView surface_mesh_view(const skinmesh::surface::SurfaceMesh& mesh) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  static_assert(sizeof(std::array<int, 3>) == 3 * sizeof(int), "a triangle must be three packed ints");
  const std::size_t n = mesh.vertices.size();
  if ((!mesh.normals.empty() && mesh.normals.size() != n) ||
      (!mesh.local_length_scale.empty() && mesh.local_length_scale.size() != n) ||
      (!mesh.triangle_shell.empty() && mesh.triangle_shell.size() != mesh.triangles.size())) {
    throw std::logic_error("surface mesh: a per-vertex or per-triangle array of the wrong size");
  }
  skinmesh::io::TriangleMeshView view;
  view.vertex_count = n;
  view.xyz = n == 0 ? nullptr : mesh.vertices[0].data();
  view.triangle_count = mesh.triangles.size();
  view.triangles = mesh.triangles.empty() ? nullptr : mesh.triangles[0].data();
  view.normals = mesh.normals.empty() ? nullptr : mesh.normals[0].data();
  view.local_length_scale = mesh.local_length_scale.empty() ? nullptr : mesh.local_length_scale.data();
  view.shell = mesh.triangle_shell.empty() ? nullptr : mesh.triangle_shell.data();
  return view;
}

// The number of pieces of a .pvtp output: --pieces, or kDefaultPieces when not given.
int output_pieces(const SurfaceOptions& options) {
  return options.pieces == 0 ? skinmesh::apps::kDefaultPieces : options.pieces;
}

// A .pvtp in slabs of equal triangle counts (mesh_pieces.hpp), any other format whole.
void write_mesh(const std::string& path, const skinmesh::surface::SurfaceMesh& mesh, const SurfaceOptions& options) {
  const skinmesh::io::TriangleMeshView view = surface_mesh_view(mesh);
  if (skinmesh::io::is_partitioned_surface_path(path)) {
    const int pieces = output_pieces(options);
    skinmesh::io::write_partitioned_vtp(path, view, skinmesh::apps::slab_pieces(view, pieces), pieces);
  } else {
    skinmesh::io::write_surface_mesh(path, view);
  }
}

// Progress of the mesher on the open "meshing" line: the samples so far and the part (shell, or
// block when meshing in blocks) being meshed, a few times a second. Empty (no output) when progress lines are off.
std::function<void(std::size_t, std::size_t, std::size_t)> meshing_progress(const std::string& phase,
                                                                             bool quiet) {
  if (quiet || isatty(STDERR_FILENO) != 1) return {};
  auto since_shown = std::make_shared<skinmesh::apps::Stopwatch>();
  return [phase, since_shown](std::size_t samples, std::size_t shells_done, std::size_t shells) {
    if (since_shown->seconds() < 0.2) return;
    since_shown->restart();
    const std::size_t current = std::min(shells_done + 1, shells);
    std::fprintf(stderr, "\r%s: %s ... %zu samples (part %zu of %zu)", kProgram, phase.c_str(), samples,
                 current, shells);
    std::fflush(stderr);
  };
}

// The molecule's skin model, topology and surface mesh (surface_pipeline.hpp), with the figures
// the report quotes; a run too large for the machine is refused before the topology.
skinmesh::surface::SurfaceMesh mesh_skin(const SurfaceOptions& options, const skinmesh::io::Molecule& molecule,
                                         SurfaceReport& report, Progress& progress) {
  skinmesh::surface::RubParameters params = options.rub;
  params.retain_triangulation = false;  // only the volume stage starts from it
  params.progress = meshing_progress("meshing the surface", options.output.quiet);
  skinmesh::apps::SurfacePipelineHooks hooks;
  hooks.progress = &progress;
  if (options.plan) {
    hooks.mesh_phase = "merging the blocks of " + options.block_dir;
    hooks.mesh = [&options](const skinmesh::surface::SkinModel& model, const skinmesh::surface::SkinTopology& topology,
                            const skinmesh::surface::RubParameters& p) {
      return skinmesh::apps::merge_block_results(options.block_dir, *options.plan, model, topology, p);
    };
  }
  hooks.check_model = [&](const skinmesh::surface::SkinModel& model) {
    // Worked out once, for the size check and the mesher's choice of blocks.
    params.estimated_samples = skinmesh::surface::estimate_samples(model, params.gamma);
    skinmesh::apps::check_run_size(model, params, nullptr, options.force);
    // params is the object mesh_molecule_surface meshes with: the bound applies to this run
    // (at least 1, since 0 would mean no bound).
    if (!options.force) params.max_fallback_samples = std::max(1.0, skinmesh::apps::max_samples_in_one_triangulation(model));
    skinmesh::apps::check_block_width(model, params);
  };
  skinmesh::apps::SkinSurface surface =
      skinmesh::apps::mesh_molecule_surface(molecule, options.input.skin_parameters(), params, hooks);
  report.atoms_with_ball = surface.balls;
  report.topology = std::move(surface.topology);
  report.seconds.model = surface.seconds.model;
  report.seconds.topology = surface.seconds.topology;
  report.seconds.meshing = surface.seconds.mesh;
  report.peak_mb_after.model = surface.peak_mb.model;
  report.peak_mb_after.topology = surface.peak_mb.topology;
  report.peak_mb_after.meshing = surface.peak_mb.mesh;
  report.mesher = surface.rub.stats;
  for (const std::string& warning : surface.rub.warnings) {
    if (!options.output.quiet) std::cerr << kProgram << ": warning: " << warning << '\n';
    report.warnings.push_back(warning);
  }
  return std::move(surface.rub.mesh);
}

void check_mesh(const skinmesh::surface::SurfaceMesh& mesh, const SurfaceOptions& options,
                SurfaceReport& report, Progress& progress) {
  progress.begin("checking the mesh");
  report.quality = skinmesh::surface::surface_quality(mesh);
  if (!options.skip_self_intersection) report.self_intersects = skinmesh::surface::self_intersects(mesh, report.quality);
  report.seconds.quality = progress.end();
  report.peak_mb_after.quality = skinmesh::apps::peak_memory_mb();
}

SurfaceReport make_surface_report(const SurfaceOptions& options, Progress& progress) {
  check_output_folder(options.mesh_path);
  if (!options.report_path.empty()) check_output_folder(options.report_path);
  SurfaceReport report;
  report.options = options;

  progress.begin("reading " + options.input.path);
  const skinmesh::io::Molecule molecule = skinmesh::apps::read_input_molecule(options.input);
  report.seconds.read = progress.end();
  report.peak_mb_after.read = skinmesh::apps::peak_memory_mb();
  if (!options.output.quiet) skinmesh::apps::print_warnings(molecule, kProgram);
  report.format = molecule.format;
  report.atoms_read = molecule.size();
  report.warnings = molecule.warnings;

  const skinmesh::surface::SurfaceMesh mesh = mesh_skin(options, molecule, report, progress);
  check_mesh(mesh, options, report, progress);

  // A mesh that fails its checks is not written under the asked name: kept only on request,
  // under a name that says so.
  report.checks_passed = mesh_is_sound(report);
  if (report.checks_passed || options.keep_failed) {
    report.mesh_file = report.checks_passed ? options.mesh_path : skinmesh::apps::failed_output_path(options.mesh_path);
    progress.begin("writing " + report.mesh_file);
    write_mesh(report.mesh_file, mesh, options);
    report.seconds.write = progress.end();
  }

  report.peak_memory_mb = report.peak_mb_after.write = skinmesh::apps::peak_memory_mb();
  return report;
}

// --- JSON ---

// Infinite or NaN figures (an edge ratio over a zero-length edge) become null.
Json finite_or_null(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

Json optional_json(const std::optional<int>& value) { return value ? Json(*value) : Json(nullptr); }

Json mesh_topology_json(const skinmesh::surface::MeshTopologyFigures& f) {
  return Json{{"vertices", f.vertices},
              {"edges", f.edges},
              {"triangles", f.triangles},
              {"components", f.components},
              {"euler_characteristic", f.euler_characteristic},
              {"genus", optional_json(f.genus)},
              {"closed", f.closed},
              {"edge_manifold", f.edge_manifold},
              {"vertex_manifold", f.vertex_manifold},
              {"consistently_oriented", f.consistently_oriented},
              {"boundary_edges", f.boundary_edges},
              {"non_manifold_edges", f.non_manifold_edges},
              {"non_manifold_vertices", f.non_manifold_vertices},
              {"misoriented_edges", f.misoriented_edges}};
}

Json shell_list_json(const SurfaceReport& r) {
  Json shells = Json::array();
  for (const skinmesh::surface::ShellQuality& q : r.quality.shells) {
    const bool known = static_cast<std::size_t>(q.shell) < r.topology.shells.size();
    Json shell{{"shell", q.shell}, {"cavity", known ? Json(r.topology.shells[q.shell].cavity) : Json(nullptr)}};
    shell.update(mesh_topology_json(q.topology));
    shell["area"] = q.area;
    shell["volume"] = q.volume;
    shells.push_back(std::move(shell));
  }
  return shells;
}

Json angles_json(const skinmesh::surface::SurfaceQuality& q) {
  return Json{{"min", q.min_angle},
              {"max", q.max_angle},
              {"mean_min", q.mean_min_angle},
              {"min_angle_histogram",
               {{"bin_degrees", skinmesh::surface::kMinAngleBinWidth}, {"counts", q.min_angle_histogram}}},
              {"percent_min_below_20", q.percent_min_angle_below_20},
              {"percent_min_below_30", q.percent_min_angle_below_30}};
}

Json checks_json(const SurfaceReport& r) {
  const auto& t = r.quality.topology;
  return Json{{"sound", mesh_is_sound(r)},
              {"matches_topology", matches_topology(r)},
              {"total_genus", optional_json(total_genus(r.quality))},
              {"closed", t.closed},
              {"edge_manifold", t.edge_manifold},
              {"vertex_manifold", t.vertex_manifold},
              {"consistently_oriented", t.consistently_oriented},
              {"self_intersects", r.self_intersects ? Json(*r.self_intersects) : Json(nullptr)},
              {"degenerate_triangles", r.quality.degenerate_triangles},
              {"unused_vertices", r.quality.unused_vertices}};
}

Json surface_options_json(const SurfaceOptions& o) {
  Json j = skinmesh::apps::mesher_options_json(o.rub);
  j["block_width"] = o.rub.block_width;
  j["block_axes"] = o.rub.block_axes;
  j["threads"] = o.rub.threads;
  j["output"] = o.mesh_path;
  j["report"] = o.report_path;
  j["self_intersection_check"] = !o.skip_self_intersection;
  j["keep_failed"] = o.keep_failed;
  j["pieces"] = skinmesh::io::is_partitioned_surface_path(o.mesh_path) ? Json(output_pieces(o)) : Json(nullptr);
  return j;
}

Json surface_json(const SurfaceReport& r) {
  const auto& o = r.options;
  const auto& t = r.topology;
  const auto& q = r.quality;
  return Json{
      {"program", kProgram},
      {"version", SKINMESH_VERSION},
      {"command", "surface"},
      {"input", skinmesh::apps::input_json(o.input, r.format, r.atoms_read)},
      {"options", surface_options_json(o)},
      {"atoms", r.atoms_read},
      {"atoms_with_ball", r.atoms_with_ball},
      {"betti", Json::array({t.b0, t.b1, t.b2})},
      {"shells", t.shells.size()},
      {"cavities", count_cavities(t)},
      {"vertices", q.vertices},
      {"triangles", q.topology.triangles},
      {"edges", q.topology.edges},
      {"euler_characteristic", q.topology.euler_characteristic},
      {"checks", checks_json(r)},
      {"checks_passed", r.checks_passed},
      {"mesh_file", r.mesh_file.empty() ? Json(nullptr) : Json(r.mesh_file)},
      {"shell_list", shell_list_json(r)},
      {"angles", angles_json(q)},
      {"max_edge_ratio", finite_or_null(q.max_edge_ratio)},
      {"surface_area", q.area},
      {"enclosed_volume", q.volume},
      {"mesher",
       {{"insertions", r.mesher.insertions},
        {"rejected_points", r.mesher.rejected_points},
        {"scaffold_points", r.mesher.scaffold_points},
        {"scaffold_dropped", r.mesher.scaffold_dropped},
        {"front_edges_processed", r.mesher.front_edges_processed},
        {"seeds", r.mesher.seeds},
        {"blocks", r.mesher.blocks},
        {"halo_insertions", r.mesher.halo_insertions},
        {"wide_blocks", r.mesher.wide_blocks},
        {"repaired_blocks", r.mesher.repaired_blocks},
        {"rebuilt_blocks", r.mesher.rebuilt_blocks},
        {"peak_block_cells", r.mesher.peak_block_cells},
        {"seconds_sampling", r.mesher.seconds_meshing},
        {"seconds_restricted_triangles", r.mesher.seconds_cleanup}}},
      {"seconds", r.seconds.total()},
      {"timings",
       {{"read", r.seconds.read},
        {"model", r.seconds.model},
        {"topology", r.seconds.topology},
        {"meshing", r.seconds.meshing},
        {"quality", r.seconds.quality},
        {"write", r.seconds.write}}},
      {"peak_memory_mb", r.peak_memory_mb},
      {"peak_memory_mb_after",
       {{"read", r.peak_mb_after.read},
        {"model", r.peak_mb_after.model},
        {"topology", r.peak_mb_after.topology},
        {"meshing", r.peak_mb_after.meshing},
        {"quality", r.peak_mb_after.quality},
        {"write", r.peak_mb_after.write}}},
      {"warnings", r.warnings}};
}

// --- text ---

const char* yes_no(bool value) { return value ? "yes" : "NO"; }

std::string genus_text(const std::optional<int>& genus) { return genus ? std::to_string(*genus) : "-"; }

void print_surface_input_lines(const SurfaceReport& r, std::ostream& out) {
  const auto& t = r.topology;
  label(out, "molecule") << r.options.input.path << " (" << r.format << "), " << r.atoms_read
                         << " atoms, " << r.atoms_with_ball << " with a ball\n";
  label(out, "skin") << "probe " << option_text(r.options.input.probe) << " A, shrink "
                     << option_text(r.options.input.shrink) << "; betti b0 " << t.b0 << "  b1 " << t.b1
                     << "  b2 " << t.b2 << '\n';
  label(out, "mesher") << "epsilon " << option_text(r.options.rub.epsilon) << ", gamma "
                       << option_text(r.options.rub.gamma) << ", placement factor "
                       << option_text(r.options.rub.placement_factor) << "; "
                       << r.mesher.insertions << " insertions, " << r.mesher.rejected_points
                       << " rejected points; scaffold "
                       << (!r.options.rub.scaffold      ? std::string("off")
                           : r.mesher.scaffold_dropped ? std::string("dropped (a sample came nearer a scaffold point than the clearance)")
                                                       : std::to_string(r.mesher.scaffold_points) + " points (atom centres, solvent lattice)")
                       << (r.mesher.blocks > 1 ? "; " + std::to_string(r.mesher.blocks) + " blocks" : std::string())
                       << '\n';
}

void print_shell_quality_lines(const SurfaceReport& r, std::ostream& out) {
  label(out, "mesh") << (r.mesh_file.empty() ? r.options.mesh_path + " (not written: it fails its checks)"
                                            : r.mesh_file + (r.checks_passed ? "" : " (FAILED its checks)"))
                     << ": " << r.quality.vertices << " vertices, "
                     << r.quality.topology.triangles << " triangles, " << r.quality.topology.edges
                     << " edges\n";
  label(out, "shells") << r.topology.shells.size() << " (" << count_cavities(r.topology) << " cavities)";
  if (r.quality.shells.size() > kMaxShellsListed) {
    out << ", " << count_bad_shells(r.quality) << " not a closed oriented manifold piece\n";
    return;
  }
  out << '\n';
  for (const skinmesh::surface::ShellQuality& q : r.quality.shells) {
    const auto& f = q.topology;
    const bool cavity = static_cast<std::size_t>(q.shell) < r.topology.shells.size() &&
                        r.topology.shells[q.shell].cavity;
    label(out, "") << "shell " << q.shell << (cavity ? " (cavity)" : "") << ": V " << f.vertices
                   << ", E " << f.edges << ", F " << f.triangles << ", chi " << f.euler_characteristic
                   << ", genus " << genus_text(f.genus) << ", pieces " << f.components << ", area "
                   << std::setprecision(1) << q.area << " A^2, volume " << q.volume << " A^3\n";
  }
}

void print_check_lines(const SurfaceReport& r, std::ostream& out) {
  const auto& t = r.quality.topology;
  label(out, "checks") << "closed " << yes_no(t.closed) << ", edge-manifold " << yes_no(t.edge_manifold)
                       << ", vertex-manifold " << yes_no(t.vertex_manifold) << ", oriented "
                       << yes_no(t.consistently_oriented) << ", self-intersections "
                       << (!r.self_intersects ? "not checked" : *r.self_intersects ? "YES" : "none") << '\n';
  label(out, "") << "total genus " << genus_text(total_genus(r.quality)) << " (skin b1 " << r.topology.b1
                 << "): topology " << (matches_topology(r) ? "matches" : "DOES NOT MATCH") << "; "
                 << r.quality.degenerate_triangles << " degenerate triangles, " << r.quality.unused_vertices
                 << " unused vertices\n";
}

void print_histogram_lines(const skinmesh::surface::SurfaceQuality& q, std::ostream& out) {
  const std::size_t triangles = std::max<std::size_t>(q.topology.triangles, 1);
  constexpr int kBarWidth = 40;
  for (int bin = 0; bin < skinmesh::surface::kMinAngleBins; ++bin) {
    const std::size_t count = q.min_angle_histogram[bin];
    const double share = static_cast<double>(count) / static_cast<double>(triangles);
    const int lower = static_cast<int>(bin * skinmesh::surface::kMinAngleBinWidth);
    label(out, bin == 0 ? "min angles" : "")
        << std::setw(2) << lower << "-" << std::setw(2) << lower + 5 << " deg " << std::setw(9) << count
        << ' ' << std::setw(5) << std::setprecision(1) << 100.0 * share << " % "
        << std::string(static_cast<std::size_t>(std::lround(kBarWidth * share)), '#') << '\n';
  }
}

void print_shape_lines(const skinmesh::surface::SurfaceQuality& q, std::ostream& out) {
  label(out, "angles") << std::setprecision(2) << "min " << q.min_angle << ", max " << q.max_angle
                       << ", mean of triangle minima " << q.mean_min_angle << " deg\n";
  label(out, "") << "triangles with min angle < 20 deg: " << q.percent_min_angle_below_20
                 << " %, < 30 deg: " << q.percent_min_angle_below_30 << " %\n";
  print_histogram_lines(q, out);
  label(out, "edge ratio") << "max " << std::setprecision(3) << q.max_edge_ratio
                           << " (longest / shortest edge of a triangle)\n";
  label(out, "area") << std::setprecision(2) << q.area << " A^2\n";
  label(out, "volume") << q.volume << " A^3 (enclosed: body minus cavities)\n";
}

void print_surface_cost_lines(const SurfaceReport& r, std::ostream& out) {
  const SurfaceTimings& s = r.seconds;
  label(out, "time") << std::setprecision(3) << "read " << s.read << " s, model " << s.model
                     << " s, topology " << s.topology << " s, meshing " << s.meshing << " s\n";
  label(out, "") << "quality " << s.quality << " s, write " << s.write << " s; total " << s.total()
                 << " s\n";
  const SurfacePeaks& p = r.peak_mb_after;
  label(out, "peak memory") << std::setprecision(1) << r.peak_memory_mb << " MB; by the end of read " << p.read
                            << ", model " << p.model << ", topology " << p.topology << ", meshing " << p.meshing
                            << ", quality " << p.quality << " MB\n";
}

void print_surface_text(const SurfaceReport& r, std::ostream& out) {
  out << std::fixed;
  print_surface_input_lines(r, out);
  print_shell_quality_lines(r, out);
  print_check_lines(r, out);
  print_shape_lines(r.quality, out);
  print_surface_cost_lines(r, out);
}

int run_surface(const SurfaceOptions& options) {
  // --threads bounds every TBB phase, not the blocks alone, so a one-thread run is one thread.
  std::optional<tbb::global_control> threads;
  if (options.rub.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(options.rub.threads));
  Progress progress(kProgram, options.output.quiet);
  const SurfaceReport report = make_surface_report(options, progress);
  const Json json = surface_json(report);
  if (!options.report_path.empty()) skinmesh::io::write_text_file(options.report_path, json.dump(2) + "\n");
  if (options.output.json) {
    std::cout << json.dump(2) << '\n';
  } else {
    print_surface_text(report, std::cout);
  }
  if (!report.checks_passed) {
    std::cerr << kProgram << ": error: " << options.input.path << ": the mesh fails its checks (see the report); "
              << (report.mesh_file.empty() ? "not written (--keep-failed keeps it as " + skinmesh::apps::failed_output_path(options.mesh_path) + ")"
                                           : "kept as " + report.mesh_file)
              << '\n';
    return skinmesh::apps::kExitFailedChecks;
  }
  return 0;
}

// --- options ---

CLI::Validator surface_mesh_extension() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        if (skinmesh::io::is_surface_mesh_path(path) || skinmesh::io::is_partitioned_surface_path(path)) return {};
        std::string list;
        for (const std::string& e : skinmesh::io::surface_mesh_extensions()) list += (list.empty() ? "" : ", ") + e;
        return "unknown surface mesh extension in '" + path + "' (supported: " + list + ", .pvtp)";
      },
      "FILE.{off,ply,stl,obj,vtp,pvtp}");
}

void check_surface_options(const SurfaceOptions& options) {
  skinmesh::apps::check_mesher_options(options.rub);
  skinmesh::apps::check_partitioned_outputs({options.mesh_path}, options.pieces,
                                            skinmesh::io::is_partitioned_surface_path, ".pvtp");
  std::vector<skinmesh::apps::NamedPath> outputs = {{"--output", options.mesh_path}};
  if (!options.report_path.empty()) outputs.push_back({"--report", options.report_path});
  skinmesh::apps::check_output_paths({{"MOLECULE", options.input.path}}, outputs);
}

// The options of what is done with a mesh: where it goes, its report and checks.
void add_surface_output_options(CLI::App& command, SurfaceOptions& options) {
  command.add_option("-o,--output", options.mesh_path, "Surface mesh file; its extension picks the format")
      ->required()
      ->check(surface_mesh_extension());
  command.add_option("--pieces", options.pieces,
                     "Pieces of a .pvtp output (default " + std::to_string(skinmesh::apps::kDefaultPieces) +
                         "): slabs of equal triangle counts along the mesh's longest axis")
      ->check(skinmesh::apps::pieces_range());
  command.add_option("--report", options.report_path, "Also write the report as JSON to this file");
  command.add_flag("--no-self-intersection-check", options.skip_self_intersection,
                   "Skip the exact self-intersection test of the mesh (it takes a while on large meshes)");
  command.add_flag("--force", options.force,
                   "Mesh even when the estimated size is above what fits in memory (10 million samples)");
  command.add_flag("--keep-failed", options.keep_failed,
                   "Write a mesh that fails its checks all the same, as NAME.failed.EXT (the exit code stays 4)");
}

void add_surface_options(CLI::App& command, SurfaceOptions& options) {
  add_surface_output_options(command, options);
  skinmesh::apps::add_mesher_options(command, options.rub);
  skinmesh::apps::add_block_options(command, options.rub);
}

void add_surface_command(CLI::App& app, Runner& selected) {
  CLI::App* command = app.add_subcommand(
      "surface",
      "Mesh the skin surface of a molecule (restricted-union-of-balls Delaunay mesher): one closed "
      "triangulated shell per surface component, cavities included, oriented out of the molecule; "
      "writes the mesh and prints its quality report");
  command->footer(
      "Formats: .off, .ply (binary), .stl (binary), .obj, .vtp (VTK XML with point data normal, "
      "local_length_scale and cell data shell), .pvtp (VTK parallel PolyData: --pieces pieces as "
      "NAME_pieces/NAME_K.vtp, each with its own vertices and their global_id). Lengths in Angstrom.\n"
      "Exit code 4: the mesh fails its own checks (not closed, not manifold, topology other than the "
      "skin's, self-intersecting); it is then not written unless --keep-failed.\n"
      "Example: skinmesh surface 2lzt.pqr -o 2lzt.vtp --report 2lzt.json");
  auto options = std::make_shared<SurfaceOptions>();
  skinmesh::apps::add_molecule_options(*command, options->input);
  add_surface_options(*command, *options);
  add_output_options(*command, options->output);
  command->callback([options, &selected] {
    check_surface_options(*options);
    selected = [options] { return run_surface(*options); };
  });
}

// ---------------------------------------------------------------------------------------------
// skinmesh blocks plan | job | merge

void add_blocks_command(CLI::App& app, Runner& selected) {
  CLI::App* blocks = app.add_subcommand(
      "blocks",
      "Mesh a surface in block jobs, each a process of its own (on this machine or others sharing a folder): "
      "`plan` chooses the blocks, `job` samples one, `merge` makes the mesh; the mesh is the one `surface` "
      "makes with the same options and --block-width");
  blocks->require_subcommand(1);
  blocks->footer(
      "Example (scripts/mesh-in-block-jobs.sh runs it with a job per core):\n"
      "  skinmesh blocks plan 1f2n.xyzr.gz plan\n"
      "  while read -r ids; do for k in $ids; do skinmesh blocks job plan $k; done; done < plan/rounds.txt\n"
      "  skinmesh blocks merge plan -o 1f2n.pvtp");
  skinmesh::apps::add_block_plan_command(*blocks, selected);
  skinmesh::apps::add_block_job_command(*blocks, selected);
  CLI::App* merge = blocks->add_subcommand(
      "merge",
      "Merge the results of every block of the plan in DIR into the surface mesh, check it and write it (as `surface` does)");
  auto options = std::make_shared<SurfaceOptions>();
  merge->add_option("DIR", options->block_dir, "The plan's folder, with every block's result")->required();
  add_surface_output_options(*merge, *options);
  skinmesh::apps::add_threads_option(*merge, options->rub);
  add_output_options(*merge, options->output);
  merge->callback([options, &selected] {
    selected = [options] {
      SurfaceOptions o = *options;
      o.plan = skinmesh::apps::read_block_plan(o.block_dir);
      o.input = o.plan->input;
      o.rub = o.plan->rub;
      o.rub.threads = options->rub.threads;
      check_surface_options(o);
      return run_surface(o);
    };
  });
}

// ---------------------------------------------------------------------------------------------

std::string version_text() {
  return std::string(kProgram) + " " + SKINMESH_VERSION +
         " (volume backends: " + skinmesh::volume::backend_names() + ")";
}

void print_error(const std::string& message) {
  std::cerr << kProgram << ": error: " << message << '\n';
}

// Every failure ends here as one line on stderr and an exit code, never as a crash.
int run_reporting_errors(const Runner& run) {
  try {
    const int code = run();
    // A report that never reached stdout (> /dev/full, a closed pipe) is an output error too.
    std::cout.flush();
    if (!std::cout) throw skinmesh::io::OutputError("standard output", "write failed (disk full, closed pipe or I/O error)");
    return code;
  } catch (const skinmesh::io::InputError& e) {
    print_error(e.what());
    return kExitInputError;
  } catch (const skinmesh::io::OutputError& e) {
    print_error(e.what());
    return kExitOutputError;
  } catch (const CLI::Error& e) {  // a check that needs the input (size_guard.hpp): still the options' fault
    print_error(e.what());
    return e.get_exit_code();
  } catch (const std::exception& e) {
    print_error(e.what());
    return kExitInternalError;
  } catch (...) {
    print_error("unknown internal error");
    return kExitInternalError;
  }
}

}  // namespace

int main(int argc, char** argv) {
  skinmesh::apps::restart_with_huge_pages(argv);
  CLI::App app(
      "skinmesh: surface and volume meshes of molecular skin surfaces.\n"
      "The skin surface is the smooth closed surface wrapping a molecule: a sphere of radius "
      "r + probe around each atom, joined by hyperboloid and concave sphere patches "
      "(Edelsbrunner's skin). All lengths are in Angstrom.",
      kProgram);
  app.footer(
      "Run 'skinmesh COMMAND --help' for a command's options.\n"
      "Exit codes: 0 success, 1 internal error, 2 bad input file, 3 cannot write an output "
      "file; others are command-line errors.");
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);

  Runner selected;
  add_info_command(app, selected);
  add_surface_command(app, selected);
  add_blocks_command(app, selected);
  skinmesh::apps::add_volume_command(app, selected);
  skinmesh::apps::add_compare_command(app, selected);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return run_reporting_errors(selected);
}
