// skinmesh volume and skinmesh compare: molecule -> skin model -> topology -> RUB surface ->
// volume stage, with every knob of VolumeParameters on the command line (same names, same
// defaults), the outputs of mesh-conventions.md and the reports.
#include "volume_command.hpp"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_checks.hpp"
#include "compare_backends.hpp"
#include "mesh_pieces.hpp"
#include "mesher_options.hpp"
#include "molecule_input.hpp"
#include "output_paths.hpp"
#include "peak_memory.hpp"
#include "progress.hpp"
#include "size_guard.hpp"
#include "skinmesh/io/histogram_svg.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"
#include "skinmesh/io/volume_mesh_io.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/report.hpp"
#include "skinmesh/volume/report_json.hpp"
#include "skinmesh/volume/tet_mesh_data.hpp"
#include "skinmesh/volume/volume.hpp"
#include "surface_pipeline.hpp"

#ifndef SKINMESH_VERSION
#error "SKINMESH_VERSION must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace skinmesh::apps {

namespace {

using Json = nlohmann::ordered_json;
using volume::Backend;
using volume::CavityMode;
using volume::OuterShape;
using volume::VolumeParameters;

constexpr const char* kProgram = "skinmesh";

// Options shared by both subcommands.
struct CommonOptions {
  MoleculeInput input;
  // Names as typed; turned into VolumeParameters' enums by check_common.
  std::string backend = "rub", cavities = "separate", outer = "sphere";
  surface::RubParameters rub;  // the surface mesher's options
  VolumeParameters volume;
  std::string report_path;
  bool json = false;
  bool quiet = false;
  bool force = false;  // --force: mesh even when a size estimate is above its bound (size_guard.hpp)
};

struct VolumeOptions {
  CommonOptions common;
  std::vector<std::string> outputs;
  bool keep_failed = false;  // --keep-failed: write a mesh that fails its checks, as NAME.failed.EXT
  int pieces = 0;  // --pieces of the .pvtu outputs; 0 when not given (then kDefaultPieces)
};

struct CompareOptions {
  CommonOptions common;
  std::string svg_path;  // "" = MOLECULE's stem + ".dihedral.svg" in the current folder
};

// The surface the volume stage starts from, with the figures the reports quote.
struct SurfaceStage {
  io::Molecule molecule;
  std::optional<surface::SkinModel> model;  // kept for curving (--order 2)
  surface::RubResult rub;
  std::size_t shells = 0, cavities = 0;
  double seconds_read = 0, seconds_model = 0, seconds_topology = 0, seconds_surface = 0;
};

SurfaceStage make_surface(const CommonOptions& options, Progress& progress) {
  SurfaceStage stage;
  progress.begin("reading " + options.input.path);
  stage.molecule = read_input_molecule(options.input);
  stage.seconds_read = progress.end();
  if (!options.quiet) print_warnings(stage.molecule, kProgram);

  SurfacePipelineHooks hooks;
  hooks.progress = &progress;
  hooks.check_model = [&](const surface::SkinModel& model) {
    check_run_size(model, options.rub, &options.volume, options.force);
  };
  hooks.keep_model = options.volume.order == 2;
  SkinSurface surface = mesh_molecule_surface(stage.molecule, options.input.skin_parameters(), options.rub, hooks);
  stage.rub = std::move(surface.rub);
  stage.model = std::move(surface.model);
  stage.seconds_model = surface.seconds.model;
  stage.seconds_topology = surface.seconds.topology;
  stage.seconds_surface = surface.seconds.mesh;
  // A shell the mesher could not seed or close would be meshed around silently otherwise.
  if (!options.quiet)
    for (const std::string& w : stage.rub.warnings) std::cerr << kProgram << ": warning: surface: " << w << '\n';
  stage.shells = stage.rub.mesh.shells.size();
  for (const auto& shell : stage.rub.mesh.shells) stage.cavities += shell.cavity;
  return stage;
}

// The reader's warnings and the surface mesher's, for the report.
std::vector<std::string> stage_warnings(const SurfaceStage& s) {
  std::vector<std::string> all(s.molecule.warnings.begin(), s.molecule.warnings.end());
  for (const std::string& w : s.rub.warnings) all.push_back("surface: " + w);
  return all;
}

Json surface_json(const SurfaceStage& s) {
  return Json{{"vertices", s.rub.mesh.vertices.size()},
              {"triangles", s.rub.mesh.triangles.size()},
              {"shells", s.shells},
              {"cavities", s.cavities},
              {"timings",
               {{"read", s.seconds_read},
                {"model", s.seconds_model},
                {"topology", s.seconds_topology},
                {"surface", s.seconds_surface}}}};
}

// The fields both reports start with, in this order: the input as every command reports it,
// then the volume stage's options with the surface mesher's under "mesher".
Json report_header(const char* command, const CommonOptions& o, const SurfaceStage& s) {
  Json options = volume::parameters_json(o.volume);
  options["mesher"] = mesher_options_json(o.rub);
  return Json{{"program", kProgram},
              {"version", SKINMESH_VERSION},
              {"command", command},
              {"input", input_json(o.input, s.molecule.format, s.molecule.size())},
              {"options", options}};
}

void write_report(const std::string& path, const Json& json) {
  if (!path.empty()) io::write_text_file(path, json.dump(2) + "\n");
}

// --- volume ---

// The checks a volume mesh must pass to be written under the asked names: the surface kept
// (unless Steiner points on it were allowed), no tet of volume <= 0, every curved tet valid.
// One line per failed check; empty when all pass. Missed quality targets are reported, not failed.
std::vector<std::string> failed_checks(const volume::VolumeResult& r, const volume::VolumeParameters& params) {
  std::vector<std::string> failed;
  if (!r.conformity.surface_exact && !params.allow_surface_steiner) {
    failed.push_back("the molecular surface is not kept exactly (see the report's conformity)");
  }
  if (r.quality.nonpositive_volumes > 0) {
    failed.push_back(std::to_string(r.quality.nonpositive_volumes) + " tets have a volume <= 0");
  }
  if (r.curving.invalid_tets > 0) {
    failed.push_back(std::to_string(r.curving.invalid_tets) + " curved tets have a Jacobian <= 0");
  }
  return failed;
}

// Writes one output: a .pvtu in slabs of equal tet counts (mesh_pieces.hpp) with its boundary
// file, any other format by write_volume_mesh. Returns the files written (a .pvtu's pieces not
// listed: the index names them).
std::vector<std::string> write_volume_output(const std::string& path, const io::TetMeshData& data, int pieces) {
  if (!io::is_partitioned_volume_path(path)) return io::write_volume_mesh(path, data);
  const int n = pieces == 0 ? kDefaultPieces : pieces;
  io::write_partitioned_vtu(path, data, slab_pieces(data, n), n);
  return {path, io::boundary_path_for(path, data.order)};
}

int run_volume(const VolumeOptions& options) {
  const CommonOptions& o = options.common;
  for (const std::string& path : options.outputs) check_output_folder(path);
  if (!o.report_path.empty()) check_output_folder(o.report_path);
  Progress progress(kProgram, o.quiet);
  const SurfaceStage stage = make_surface(o, progress);

  progress.begin(std::string("meshing the volume (") + volume::to_string(o.volume.backend) + ")");
  // A backend's refusal names the molecule it came from (the triangles are in the message).
  const volume::VolumeResult result = [&] {
    try {
      return volume::mesh_volume(stage.rub, o.volume, &*stage.model);
    } catch (const volume::VolumeError& e) {
      throw volume::VolumeError(o.input.path + ": volume mesh failed: " + e.what(), e.offending_triangles());
    }
  }();
  progress.end();

  // A mesh that fails its checks is not written under the asked names: kept only on request,
  // under names that say so.
  const std::vector<std::string> failed = failed_checks(result, o.volume);
  std::vector<std::string> written;
  progress.begin("writing");
  if (failed.empty() || options.keep_failed) {
    const io::TetMeshData data = volume::to_tet_mesh_data(result);
    for (const std::string& path : options.outputs) {
      const std::string target = failed.empty() ? path : failed_output_path(path);
      for (const std::string& file : write_volume_output(target, data, options.pieces)) written.push_back(file);
    }
  }
  const double seconds_write = progress.end();

  Json json = report_header("volume", o, stage);
  json["outputs"] = written;
  json["checks_passed"] = failed.empty();
  json["failed_checks"] = failed;
  json["surface"] = surface_json(stage);
  json["volume"] = volume::result_json(result);
  json["seconds_write"] = seconds_write;
  json["peak_memory_mb"] = peak_memory_mb();
  json["warnings"] = stage_warnings(stage);
  write_report(o.report_path, json);
  if (o.json) {
    std::cout << json.dump(2) << '\n';
  } else {
    std::cout << std::left << std::setw(14) << "molecule" << o.input.path << " (" << stage.molecule.size()
              << " atoms); surface " << stage.rub.mesh.triangles.size() << " triangles, " << stage.shells
              << " shells (" << stage.cavities << " cavities)\n";
    volume::print_result(std::cout, result);
    for (const std::string& file : written) std::cout << std::left << std::setw(14) << "wrote" << file << '\n';
    std::cout << std::left << std::setw(14) << "peak memory" << std::fixed << std::setprecision(1)
              << peak_memory_mb() << " MB\n";
  }
  if (!failed.empty()) {
    for (const std::string& f : failed) std::cerr << kProgram << ": error: " << o.input.path << ": " << f << '\n';
    std::cerr << kProgram << ": error: the volume mesh fails its checks; "
              << (options.keep_failed ? "written as NAME.failed.EXT" : "not written (--keep-failed keeps it as "
                                                                       "NAME.failed.EXT)")
              << '\n';
    return kExitFailedChecks;
  }
  return 0;
}

// --- compare ---

std::string cell(double value, int precision) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(precision) << value;
  return text.str();
}

// Rows of the side-by-side table: label and one text per backend run.
void print_table(std::ostream& out, const std::vector<BackendRun>& runs) {
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;
  auto row = [&](const std::string& name, auto value) {
    std::vector<std::string> cells;
    for (const auto& run : runs) cells.push_back(run.ok ? value(run.result) : std::string("-"));
    rows.emplace_back(name, cells);
  };
  row("tets", [](const volume::VolumeResult& r) { return std::to_string(r.quality.tets); });
  row("vertices", [](const volume::VolumeResult& r) { return std::to_string(r.quality.vertices); });
  row("time (s)", [](const volume::VolumeResult& r) { return cell(r.seconds(), 2); });
  row("min dihedral", [](const volume::VolumeResult& r) { return cell(r.quality.min_dihedral.min, 2); });
  row("max dihedral", [](const volume::VolumeResult& r) { return cell(r.quality.max_dihedral.max, 2); });
  row("radius-edge max", [](const volume::VolumeResult& r) { return cell(r.quality.radius_edge.max, 3); });
  row("tets < 5 deg", [](const volume::VolumeResult& r) { return std::to_string(r.quality.dihedral_below_5); });
  row("tets < 10 deg", [](const volume::VolumeResult& r) { return std::to_string(r.quality.dihedral_below_10); });
  row("tets < 15 deg", [](const volume::VolumeResult& r) { return std::to_string(r.quality.dihedral_below_15); });
  row("tets > 165 deg", [](const volume::VolumeResult& r) { return std::to_string(r.quality.dihedral_above_165); });
  row("molecule A^3", [](const volume::VolumeResult& r) { return cell(r.quality.region_volume[1], 2); });
  row("solvent A^3", [](const volume::VolumeResult& r) { return cell(r.quality.region_volume[2], 2); });
  row("cavity A^3", [](const volume::VolumeResult& r) { return cell(r.quality.region_volume[3], 2); });
  row("surface exact", [](const volume::VolumeResult& r) { return std::string(r.conformity.surface_exact ? "yes" : "NO"); });
  row("targets met", [](const volume::VolumeResult& r) { return std::string(r.targets_met() ? "yes" : "NO"); });

  constexpr int kLabel = 18, kColumn = 16;
  out << std::left << std::setw(kLabel) << "" << std::right;
  for (const auto& run : runs) out << std::setw(kColumn) << volume::to_string(run.backend);
  out << '\n';
  for (const auto& [name, cells] : rows) {
    out << std::left << std::setw(kLabel) << name << std::right;
    for (const auto& text : cells) out << std::setw(kColumn) << text;
    out << '\n';
  }
  for (const auto& run : runs) {
    if (!run.ok) out << volume::to_string(run.backend) << " failed: " << run.error << '\n';
  }
}

// The 1-degree histogram merged into 2-degree bins, enough resolution for a picture.
std::vector<std::size_t> coarser(const std::vector<std::size_t>& counts) {
  std::vector<std::size_t> merged((counts.size() + 1) / 2, 0);
  for (std::size_t i = 0; i < counts.size(); ++i) merged[i / 2] += counts[i];
  return merged;
}

std::string svg_output_path(const CompareOptions& options) {
  return !options.svg_path.empty() ? options.svg_path
                                   : std::filesystem::path(options.common.input.path).stem().string() + ".dihedral.svg";
}

int run_compare(const CompareOptions& options) {
  const CommonOptions& o = options.common;
  if (!options.svg_path.empty()) check_output_folder(options.svg_path);
  if (!o.report_path.empty()) check_output_folder(o.report_path);
  Progress progress(kProgram, o.quiet);
  const SurfaceStage stage = make_surface(o, progress);
  progress.begin("meshing the volume with " + volume::backend_names());
  const std::vector<BackendRun> runs = compare_backends(stage.rub, o.volume);
  progress.end();

  const std::string svg = svg_output_path(options);
  std::vector<io::HistogramSeries> series;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].ok) continue;
    series.push_back({std::string(volume::to_string(runs[i].backend)) + " (" +
                          std::to_string(runs[i].result.quality.tets) + " tets)",
                      colours[i % std::size(colours)], coarser(runs[i].result.quality.dihedral_histogram.counts)});
  }
  if (!series.empty()) {
    io::write_histogram_svg(svg, "Dihedral angles: " + std::filesystem::path(o.input.path).filename().string(),
                            "dihedral angle (degrees)", 0.0, 180.0, series);
  }

  Json backends = Json::array();
  for (const auto& run : runs) {
    Json entry{{"backend", volume::to_string(run.backend)}, {"ok", run.ok}, {"seconds", run.seconds}};
    if (run.ok) entry["result"] = volume::result_json(run.result);
    else entry["error"] = run.error;
    backends.push_back(entry);
  }
  Json json = report_header("compare", o, stage);
  json["histogram_svg"] = series.empty() ? Json(nullptr) : Json(svg);
  json["surface"] = surface_json(stage);
  json["backends"] = backends;
  json["peak_memory_mb"] = peak_memory_mb();
  json["warnings"] = stage_warnings(stage);
  write_report(o.report_path, json);
  if (o.json) {
    std::cout << json.dump(2) << '\n';
  } else {
    std::cout << o.input.path << ": surface " << stage.rub.mesh.triangles.size() << " triangles; targets radius-edge "
              << o.volume.radius_edge << ", min dihedral " << o.volume.min_dihedral << " deg, grading "
              << o.volume.grading << "\n\n";
    print_table(std::cout, runs);
    if (!series.empty()) std::cout << "\ndihedral histogram: " << svg << '\n';
  }
  const bool all_ok = std::all_of(runs.begin(), runs.end(), [](const auto& run) { return run.ok; });
  return all_ok ? 0 : 1;
}

// --- options ---

void add_common_options(CLI::App& command, CommonOptions& o) {
  add_molecule_options(command, o.input);
  VolumeParameters& v = o.volume;
  add_mesher_options(command, o.rub);
  command
      .add_option("--cavities", o.cavities,
                  "Buried cavities: their own region 3 (separate), solvent (region 2), or filled "
                  "as part of the molecule (molecule)")
      ->check(CLI::IsMember({"separate", "solvent", "molecule"}))
      ->capture_default_str();
  command.add_option("--outer", o.outer, "Outer boundary of the solvent: sphere or (axis-aligned) box")
      ->check(CLI::IsMember({"sphere", "box"}))
      ->capture_default_str();
  command
      .add_option("--margin", v.margin,
                  "Distance from the molecular surface to the outer boundary, A; 0 = at least 3 "
                  "molecule radii from the centre and at least 20 A from every surface point")
      ->check(non_negative())
      ->capture_default_str();
  command.add_option("--radius-edge", v.radius_edge, "Quality target: largest circumradius / shortest edge")
      ->check(number_check([](double x) { return x >= 1.0; }, ">= 1", "must be >= 1"))
      ->capture_default_str();
  command.add_option("--min-dihedral", v.min_dihedral, "Quality target: smallest dihedral angle, degrees")
      ->check(number_check([](double x) { return x >= 0.0 && x < 70.0; }, "[0,70)", "must be in [0, 70)"))
      ->capture_default_str();
  command.add_option("--max-dihedral", v.max_dihedral, "Quality target: largest dihedral angle, degrees (0 = none)")
      ->check(number_check([](double x) { return x == 0.0 || (x > 70.5 && x < 180.0); }, "0 or (70.5,180)",
                           "must be in (70.5, 180), or 0"))
      ->capture_default_str();
  command.add_option("--rub-improvement-passes", v.rub_improvement_passes,
                     "rub: passes of the improvement (edge removal, flips, smoothing, insertion) over the tets "
                     "that miss a target")
      ->capture_default_str();
  command.add_option("--max-volume", v.max_volume, "Largest tet volume, A^3 (0 = no bound)")
      ->check(non_negative())
      ->capture_default_str();
  command
      .add_option("--grading", v.grading,
                  "Growth of the target edge length per A of distance from the molecular surface "
                  "(0 = uniform)")
      ->check(number_check([](double x) { return x >= 0.0 && x <= 10.0; }, "[0,10]", "must be in [0, 10]"))
      ->capture_default_str();
  command.add_flag("--allow-surface-steiner", v.allow_surface_steiner,
                   "Let TetGen split molecular-surface triangles (the surface is then no longer the "
                   "RUB mesh itself; the cgal and gmsh backends always keep it)");
  command
      .add_option("--tetgen-max-dihedral", v.tetgen_max_dihedral,
                  "TetGen: its optimizer (flips, smoothing) works on tets with a dihedral angle above "
                  "this, degrees (TetGen's -o/; its own default 165; 0 = that default). Lower removes "
                  "more slivers but leaves more tets above the radius-edge target")
      ->check(number_check([](double x) { return x == 0.0 || (x > 90.0 && x < 180.0); }, "0 or (90,180)",
                           "must be in (90, 180), or 0"))
      ->capture_default_str();
  command.add_option("--tetgen-switches", v.tetgen_switches, "Extra TetGen switches appended (e.g. V or O7)")
      ->check(tetgen_switch_check());
  command.add_flag("--cgal-odt", v.cgal_odt, "CGAL: run ODT smoothing before perturb and exude");
  command.add_flag("--cgal-lloyd", v.cgal_lloyd, "CGAL: run Lloyd smoothing before perturb and exude");
  command.add_flag("!--no-cgal-perturb", v.cgal_perturb, "CGAL: skip sliver perturbation");
  command.add_flag("!--no-cgal-exude", v.cgal_exude, "CGAL: skip sliver exudation");
  command.add_option("--cgal-optimizer-seconds", v.cgal_optimizer_seconds,
                     "CGAL: time limit of each optimizer, s (0 = none)")
      ->check(non_negative())
      ->capture_default_str();
  command
      .add_option("--gmsh-optimize-threshold", v.gmsh_optimize_threshold,
                  "gmsh: its optimizer reworks tets of quality (gamma) below this (Mesh.OptimizeThreshold; "
                  "0 = no optimizer). Higher removes more slivers and takes much longer")
      ->check(number_check([](double x) { return x >= 0.0 && x < 1.0; }, "[0,1)", "must be in [0, 1)"))
      ->capture_default_str();
  command.add_option("--gmsh-threads", v.gmsh_threads, "gmsh: threads for HXT and its optimizer (General.NumThreads)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  command.add_flag("--backend-log", v.backend_log,
                   "Print the backend's own messages (TetGen, gmsh) on stderr after it ran");
  command.add_option("--report", o.report_path, "Also write the report as JSON to this file");
  command.add_flag("--json", o.json, "Print the report as one JSON object on stdout instead of text");
  command.add_flag("-q,--quiet", o.quiet, "No progress lines and no reader warnings on stderr (errors still show)");
  command.add_flag("--force", o.force,
                   "Mesh even when the estimated size is above what fits in memory (10 million surface samples, "
                   "40 million tets)");
}

// Ranges that depend on two options, checked by the stage's own validators.
void check_common(CommonOptions& o) {
  o.volume.backend = volume::backend_from_string(o.backend);  // checked by backend_choice()
  o.volume.cavities = o.cavities == "solvent"    ? CavityMode::solvent
                      : o.cavities == "molecule" ? CavityMode::molecule
                                                 : CavityMode::separate;
  o.volume.outer_shape = o.outer == "box" ? OuterShape::box : OuterShape::sphere;
  check_mesher_options(o.rub);
  try {
    volume::validate(o.volume);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError(e.what());
  }
}

// --backend NAME: one of the backend table's names; anything else is a command-line error
// that lists them (never a fallback to another backend).
CLI::Validator backend_choice() {
  return CLI::Validator(
      [](std::string& name) -> std::string {
        try {
          volume::backend_from_string(name);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      "{" + volume::backend_names("|") + "}");
}

// The backends' one-line descriptions, for --help.
std::string backend_help() {
  std::string text = "Mesher:";
  for (const volume::BackendInfo& info : volume::backends()) {
    text += std::string("\n  ") + info.name + ": " + info.description;
  }
  return text;
}

CLI::Validator volume_mesh_extension() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        if (io::is_volume_mesh_path(path) || io::is_partitioned_volume_path(path)) return {};
        return "unknown volume mesh extension in '" + path + "' (supported: .vtu, .msh, .mesh, .pvtu)";
      },
      "FILE.{vtu,msh,mesh,pvtu}");
}

}  // namespace

void add_volume_command(CLI::App& app, std::function<int()>& selected) {
  CLI::App* command = app.add_subcommand(
      "volume",
      "Mesh a molecule's skin surface and the volume around it: tets of the molecule (region 1), "
      "the solvent up to an outer boundary (2) and buried cavities (3), the surface kept exactly");
  command->footer(
      "Outputs by extension: .vtu (VTK, with NAME.boundary.vtp of the boundary triangles; "
      "NAME.boundary.vtu with --order 2), .msh (Gmsh 4.1 with physical groups), .mesh (MEDIT), .pvtu (VTK "
      "parallel UnstructuredGrid: --pieces pieces as NAME_pieces/NAME_K.vtu with their points' global_id, "
      "and the whole boundary file); -o may be repeated.\n"
      "Example: skinmesh volume 2lzt.pqr -o 2lzt.vtu -o 2lzt.msh --report 2lzt.json");
  auto options = std::make_shared<VolumeOptions>();
  command->add_option("-o,--output", options->outputs, "Volume mesh file(s); the extension picks the format")
      ->required()
      ->check(volume_mesh_extension());
  command->add_option("--backend", options->common.backend, backend_help())
      ->check(backend_choice())
      ->capture_default_str();
  command
      ->add_option("--order", options->common.volume.order,
                   "Geometric order: 1 linear tets, 2 ten-node tets with their surface edges' nodes on the "
                   "skin and outer-sphere edges' on the sphere (.vtu: VTK_QUADRATIC_TETRA, boundary in "
                   "NAME.boundary.vtu; .msh: tet10/triangle6; .mesh: TetrahedraP2/TrianglesP2)")
      ->check(CLI::IsMember({1, 2}))
      ->capture_default_str();
  command->add_flag("--keep-failed", options->keep_failed,
                    "Write a mesh that fails its own checks (surface not kept, a tet of volume <= 0, an invalid "
                    "curved tet) as NAME.failed.EXT; the exit code is 4 either way");
  command->add_option("--pieces", options->pieces,
                      "Pieces of a .pvtu output (default " + std::to_string(kDefaultPieces) +
                          "): slabs of equal tet counts along the mesh's longest axis")
      ->check(pieces_range());
  add_common_options(*command, options->common);
  command->callback([command, options, &selected] {
    check_common(options->common);
    check_backend_options(*command, options->common.backend);
    check_partitioned_outputs(options->outputs, options->pieces, io::is_partitioned_volume_path, ".pvtu");
    std::vector<NamedPath> outputs;
    for (const std::string& path : options->outputs) outputs.push_back({"--output", path});
    if (!options->common.report_path.empty()) outputs.push_back({"--report", options->common.report_path});
    check_output_paths({{"MOLECULE", options->common.input.path}}, outputs, options->common.volume.order);
    selected = [options] { return run_volume(*options); };
  });
}

void add_compare_command(CLI::App& app, std::function<int()>& selected) {
  CLI::App* command = app.add_subcommand(
      "compare",
      "Mesh a molecule's volume with every backend (" + volume::backend_names() +
          ") at the same targets, each in its own process, and print them side by side: tets, "
          "vertices, time, dihedral angles, radius-edge, bad tets, region volumes; writes a "
          "dihedral-angle histogram of all of them as SVG");
  command->footer("Example: skinmesh compare 2lzt.pqr --svg 2lzt-dihedral.svg --report compare.json");
  auto options = std::make_shared<CompareOptions>();
  command->add_option("--svg", options->svg_path,
                      "Dihedral-angle histogram picture (default: MOLECULE's name + .dihedral.svg)");
  add_common_options(*command, options->common);
  command->callback([options, &selected] {
    check_common(options->common);
    std::vector<NamedPath> outputs = {{"--svg", svg_output_path(*options)}};
    if (!options->common.report_path.empty()) outputs.push_back({"--report", options->common.report_path});
    check_output_paths({{"MOLECULE", options->common.input.path}}, outputs);
    selected = [options] { return run_compare(*options); };
  });
}

}  // namespace skinmesh::apps
