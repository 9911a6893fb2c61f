// The default table: building our SkinModel (and its topology) next to CGAL::Skin_surface_3 on
// the same balls, molecule by molecule, then the speed goals (goals.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/cgal_skin.hpp"
#include "bench/common.hpp"
#include "bench/goals.hpp"
#include "molecule_input.hpp"
#include "progress.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "stopwatch.hpp"

namespace skinmesh::bench {

namespace {

using apps::Progress;
using apps::Stopwatch;

// What a child sends back.
struct ChildResult {
  double seconds[2] = {0.0, 0.0};  // phase 0 (construction), phase 1 (ours: topology)
  double peak_mb[2] = {0.0, 0.0};  // peak RSS after each phase
  double baseline_mb = 0.0;
  int betti[3] = {0, 0, 0};  // ours only, as a sanity column
};
using ModelMeasurement = Measurement<ChildResult>;

// Keeps the fastest time of each phase over repetitions (the least disturbed run) and the
// largest peak memory.
void merge_repetition(ModelMeasurement& best, const ModelMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  for (int phase = 0; phase < 2; ++phase) {
    best.result.seconds[phase] = std::min(best.result.seconds[phase], next.result.seconds[phase]);
    best.result.peak_mb[phase] = std::max(best.result.peak_mb[phase], next.result.peak_mb[phase]);
  }
}

ModelMeasurement measure(const std::function<void(ChildResult&)>& work, int repeat,
                         const volume::IsolationLimits& limits) {
  const ChildWork<ChildResult> without_checkpoints = [&](ChildResult& r, const Checkpoint&) { work(r); };
  return measure_repeated(without_checkpoints, repeat, limits, merge_repetition);
}

void build_ours(const std::vector<surface::Vec3>& centres, const std::vector<double>& radii,
                const surface::SkinParameters& params, ChildResult& result) {
  Stopwatch clock;
  const surface::SkinModel model(centres, radii, params);
  result.seconds[0] = clock.seconds();
  result.peak_mb[0] = apps::peak_memory_mb();

  clock.restart();
  const surface::SkinTopology topology = surface::compute_topology(model);
  result.seconds[1] = clock.seconds();
  result.peak_mb[1] = apps::peak_memory_mb();
  result.betti[0] = topology.b0;
  result.betti[1] = topology.b1;
  result.betti[2] = topology.b2;
}

void build_cgal(const std::vector<CgalWeightedPoint>& points, double shrink, ChildResult& result) {
  if (points.empty()) throw std::invalid_argument("no balls");
  Stopwatch clock;
  CgalSkin skin(points.begin(), points.end(), shrink, /*grow_balls=*/false);
  result.seconds[0] = clock.seconds();
  result.peak_mb[0] = apps::peak_memory_mb();
  // Keeps the construction from being optimised away and checks it built something.
  if (skin.regular().number_of_vertices() == 0) throw std::runtime_error("empty triangulation");
}

struct Row : RowMolecule {
  ModelMeasurement ours;
  ModelMeasurement cgal;
};

double ratio(const Row& row) {
  if (row.ours.status != ModelMeasurement::Status::ok || row.cgal.status != ModelMeasurement::Status::ok) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return row.cgal.result.seconds[0] / std::max(row.ours.result.seconds[0], 1e-9);
}

void measure_cgal(const io::Molecule& molecule, const BenchOptions& options, Row& row, Progress& progress) {
  row.cgal.note = cgal_skip_reason(options, row);
  if (!row.cgal.note.empty()) return;
  const std::vector<CgalWeightedPoint> points = cgal_balls(molecule, options.probe);
  progress.begin(row.name + ": CGAL Skin_surface_3");
  const volume::IsolationLimits limits{options.cgal_timeout, options.memory_limit_mb};
  row.cgal = measure([&](ChildResult& r) { build_cgal(points, options.shrink, r); }, options.repeat, limits);
  progress.end();
}

Row measure_molecule(const fs::path& path, const BenchOptions& options, Progress& progress) {
  Row row;
  io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return row;
  const std::vector<surface::Vec3> centres = apps::atom_centres(molecule);
  const surface::SkinParameters params{options.probe, options.shrink};

  progress.begin(row.name + ": SkinModel + topology");
  row.ours = measure([&](ChildResult& r) { build_ours(centres, molecule.radii, params, r); }, options.repeat,
                     volume::IsolationLimits{0, options.memory_limit_mb});
  progress.end();
  measure_cgal(molecule, options, row, progress);
  return row;
}

// ---------------------------------------------------------------------------------------------
// Table.

void print_table_header() {
  std::printf("%-15s %7s %9s %9s %9s %9s %10s %10s  %s\n", "molecule", "atoms", "ours(s)",
              "topo(s)", "CGAL(s)", "CGAL/ours", "ours(MB)", "CGAL(MB)", "betti / notes");
}

std::string cell(const ModelMeasurement& m, int phase, bool memory) {
  if (m.status == ModelMeasurement::Status::skipped) return "-";
  if (m.status == ModelMeasurement::Status::failed) return "FAIL";
  char text[32];
  if (memory) {
    std::snprintf(text, sizeof text, "%.1f", m.result.peak_mb[phase]);
  } else {
    std::snprintf(text, sizeof text, "%.4f", m.result.seconds[phase]);
  }
  return text;
}

std::string row_notes(const Row& row) {
  std::string notes;
  if (row.ours.status == ModelMeasurement::Status::ok) {
    const int* betti = row.ours.result.betti;
    notes = std::to_string(betti[0]) + " " + std::to_string(betti[1]) + " " +
            std::to_string(betti[2]);
  } else if (!row.ours.note.empty()) {
    notes = "ours: " + row.ours.note;
  }
  if (row.cgal.status == ModelMeasurement::Status::failed) notes += "; CGAL: " + row.cgal.note;
  if (row.cgal.status == ModelMeasurement::Status::skipped && !row.cgal.note.empty()) {
    notes += "; CGAL skipped: " + row.cgal.note;
  }
  return notes;
}

void print_row(const Row& row) {
  if (!row.read_error.empty()) {
    std::printf("%-15s cannot read: %s\n", row.name.c_str(), row.read_error.c_str());
    std::fflush(stdout);
    return;
  }
  const double r = ratio(row);
  char ratio_text[32] = "-";
  if (!std::isnan(r)) std::snprintf(ratio_text, sizeof ratio_text, "%.1f", r);
  // Peak memory of ours is the whole child, model and topology (phase 1 includes phase 0).
  std::printf("%-15s %7zu %9s %9s %9s %9s %10s %10s  %s\n", row.name.c_str(), row.atoms,
              cell(row.ours, 0, false).c_str(), cell(row.ours, 1, false).c_str(),
              cell(row.cgal, 0, false).c_str(), ratio_text, cell(row.ours, 1, true).c_str(),
              cell(row.cgal, 0, true).c_str(), row_notes(row).c_str());
  std::fflush(stdout);  // rows appear as they finish, also in a log file
}

// ---------------------------------------------------------------------------------------------
// Goals.

GoalCheck check_speedup(const std::vector<Row>& rows) {
  GoalCheck goal;
  std::size_t compared = 0;
  double worst = std::numeric_limits<double>::infinity();
  std::string worst_name;
  std::vector<std::string> missing;
  for (const Row& row : rows) {
    const double r = ratio(row);
    if (std::isnan(r)) {
      missing.push_back(row.name);
      continue;
    }
    ++compared;
    if (r < worst) {
      worst = r;
      worst_name = row.name;
    }
  }
  goal.checked = compared > 0;
  goal.met = goal.checked && missing.empty() && worst >= kModelGoals.speedup;
  char text[160] = "no molecule has both timings";
  if (goal.checked) {
    std::snprintf(text, sizeof text, "smallest CGAL/ours %.1fx (%s) over %zu molecules", worst,
                  worst_name.c_str(), compared);
  }
  goal.detail = text;
  if (!missing.empty()) {
    goal.detail += "; not compared:";
    for (const std::string& name : missing) goal.detail += " " + name;
  }
  return goal;
}

GoalCheck check_large_molecule(const std::vector<Row>& rows) {
  const char* molecule = kModelGoals.large_molecule;
  GoalCheck goal;
  goal.detail = std::string(molecule) + " not in this run";
  for (const Row& row : rows) {
    if (row.name != molecule || row.ours.status != ModelMeasurement::Status::ok) continue;
    const double seconds = row.ours.result.seconds[0] + row.ours.result.seconds[1];
    goal.checked = true;
    goal.met = seconds < kModelGoals.large_seconds;
    char text[96];
    std::snprintf(text, sizeof text, "%s model + topology %.3f s", molecule, seconds);
    goal.detail = text;
  }
  return goal;
}

void print_goals(const GoalCheck& speedup, const GoalCheck& large) {
  const ModelGoals& g = kModelGoals;
  std::printf("\ngoal: ours >= %gx faster than CGAL on every molecule; %s under %g s\n", g.speedup,
              g.large_molecule, g.large_seconds);
  std::printf("  speed-up (model build, topology not included): %s -- %s\n", verdict(speedup),
              speedup.detail.c_str());
  std::printf("  %s under %g s: %s -- %s\n", g.large_molecule, g.large_seconds, verdict(large),
              large.detail.c_str());
}

// ---------------------------------------------------------------------------------------------
// JSON.

Json measurement_json(const ModelMeasurement& m, bool with_topology) {
  Json j = status_json(m);
  if (m.status != ModelMeasurement::Status::ok) return j;
  j["seconds"] = m.result.seconds[0];
  j["peak_memory_mb"] = m.result.peak_mb[0];
  j["baseline_memory_mb"] = m.result.baseline_mb;
  if (with_topology) {
    j["topology_seconds"] = m.result.seconds[1];
    j["peak_memory_mb_with_topology"] = m.result.peak_mb[1];
    j["betti"] = Json::array({m.result.betti[0], m.result.betti[1], m.result.betti[2]});
  }
  return j;
}

Json row_json(const Row& row) {
  Json j = row_molecule_json(row);
  if (!row.read_error.empty()) return j;
  j["ours"] = measurement_json(row.ours, true);
  j["cgal"] = measurement_json(row.cgal, false);
  const double r = ratio(row);
  j["cgal_over_ours"] = std::isnan(r) ? Json(nullptr) : Json(r);
  return j;
}

Json bench_json(const BenchOptions& options, const std::vector<Row>& rows) {
  Json table = Json::array();
  for (const Row& row : rows) table.push_back(row_json(row));
  const Json bench_options{{"directory", options.directory},
                           {"probe", options.probe},
                           {"shrink", options.shrink},
                           {"repeat", options.repeat},
                           {"skip_cgal", options.skip_cgal},
                           {"cgal_max_atoms", options.cgal_max_atoms},
                           {"cgal_timeout_seconds", options.cgal_timeout},
                           {"memory_limit_mb", options.memory_limit_mb}};
  Json report = report_json("", bench_options, table);
  report["goals"] = {{kModelGoals.speedup_key, goal_json(check_speedup(rows))},
                     {kModelGoals.large_key, goal_json(check_large_molecule(rows))}};
  return report;
}

}  // namespace

int run_model_bench(const BenchOptions& options) {
  const std::vector<fs::path> paths = resolve_molecules(options);
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s: probe %g A, shrink %g, repeat %d (fastest kept); each construction in its "
              "own process, MB = its peak RSS\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.repeat);
  print_table_header();
  std::vector<Row> rows;
  for (const fs::path& path : paths) {
    rows.push_back(measure_molecule(path, options, progress));
    print_row(rows.back());
    write_json_report(options, bench_json(options, rows));  // after every row
  }
  print_goals(check_speedup(rows), check_large_molecule(rows));
  const bool all_read = std::all_of(rows.begin(), rows.end(), [](const Row& row) {
    return row.read_error.empty() && row.ours.status == ModelMeasurement::Status::ok;
  });
  return all_read ? 0 : 1;
}

}  // namespace skinmesh::bench
