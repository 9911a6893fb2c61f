// skinmesh: the command-line program. One function adds each subcommand and one runs it, so
// later subcommands (surface, volume, compare) slot in next to `info` the same way.
#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "molecule_input.hpp"
#include "peak_memory.hpp"
#include "progress.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/volume.hpp"

#ifndef SKINMESH_VERSION
#error "SKINMESH_VERSION must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace {

using skinmesh::apps::MoleculeInput;
using skinmesh::apps::Progress;
using skinmesh::surface::Vec3;
using Json = nlohmann::ordered_json;  // keys in the order written: program and version first

constexpr const char* kProgram = "skinmesh";

// Exit codes, also listed in `skinmesh --help`.
constexpr int kExitInternalError = 1;
constexpr int kExitInputError = 2;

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

std::vector<Vec3> atom_centres(const skinmesh::io::Molecule& molecule) {
  std::vector<Vec3> centres;
  centres.reserve(molecule.size());
  for (const auto& p : molecule.positions) centres.emplace_back(p[0], p[1], p[2]);
  return centres;
}

std::array<Vec3, 2> bounding_box(const std::vector<Vec3>& points) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::array<Vec3, 2> box{Vec3::Constant(inf), Vec3::Constant(-inf)};
  for (const Vec3& p : points) {
    box[0] = box[0].cwiseMin(p);
    box[1] = box[1].cwiseMax(p);
  }
  return box;
}

// The model's constructor rejects inputs that leave no ball (every atom of radius 0 with
// probe 0) with std::invalid_argument; that is the input's fault, so report it against the file.
skinmesh::surface::SkinModel build_skin_model(const skinmesh::io::Molecule& molecule,
                                              const std::vector<Vec3>& centres,
                                              const skinmesh::surface::SkinParameters& params) {
  try {
    return skinmesh::surface::SkinModel(centres, molecule.radii, params);
  } catch (const std::invalid_argument& e) {
    throw skinmesh::io::InputError(molecule.source, 0,
                                   std::string("cannot build a skin: ") + e.what());
  }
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

Json input_json(const InfoReport& r) {
  return Json{{"path", r.input.path},          {"format", r.format},
              {"format_option", r.input.format}, {"keep_water", r.input.keep_water},
              {"model", r.input.model},         {"probe", r.input.probe},
              {"shrink", r.input.shrink}};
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
      {"input", input_json(r)},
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

std::string version_text() {
  return std::string(kProgram) + " " + SKINMESH_VERSION +
         " (volume stage: " + skinmesh::volume::stage_status() + ")";
}

void print_error(const std::string& message) {
  std::cerr << kProgram << ": error: " << message << '\n';
}

// Every failure ends here as one line on stderr and an exit code, never as a crash.
int run_reporting_errors(const Runner& run) {
  try {
    return run();
  } catch (const skinmesh::io::InputError& e) {
    print_error(e.what());
    return kExitInputError;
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
  CLI::App app(
      "skinmesh: surface and volume meshes of molecular skin surfaces.\n"
      "The skin surface is the smooth closed surface wrapping a molecule: a sphere of radius "
      "r + probe around each atom, joined by hyperboloid and concave sphere patches "
      "(Edelsbrunner's skin). All lengths are in Angstrom.",
      kProgram);
  app.footer(
      "Run 'skinmesh COMMAND --help' for a command's options.\n"
      "Exit codes: 0 success, 1 internal error, 2 bad input file; others are command-line "
      "errors.");
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);

  Runner selected;
  add_info_command(app, selected);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return run_reporting_errors(selected);
}
