// --scaling: `skinmesh surface` as a user runs it, molecule by molecule, at each thread count of
// --threads-list; the table has its phases, peak memory (per sample), and whether the mesh
// passed every check, and the goals for large molecules (goals.hpp) are checked against it.
//
// Each run is the program itself in a child process (its own peak memory, its own report), with
// the mesh written as binary PLY to a scratch folder and removed after the run.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "bench/common.hpp"
#include "bench/goals.hpp"

#ifndef SKINMESH_CLI_PATH
#error "SKINMESH_CLI_PATH must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace skinmesh::bench {

namespace {

struct ScalingRun {
  int threads = 0;
  bool ran = false;  // the program exited and left a report
  int exit_code = -1;
  Json report;  // skinmesh surface's JSON report
  double seconds(const char* phase) const { return report["timings"].value(phase, 0.0); }
  double meshing() const { return seconds("meshing"); }
  double total() const { return report.value("seconds", 0.0); }
  double peak_mb() const { return report.value("peak_memory_mb", 0.0); }
  std::size_t samples() const { return report.value("vertices", std::size_t{0}); }
  bool passed() const { return ran && exit_code == 0 && report.value("checks_passed", false); }
};

struct ScalingRow {
  RowMolecule molecule;
  std::vector<ScalingRun> runs;  // in --threads-list order
};

// Runs skinmesh surface once; waits for it.
ScalingRun run_surface(const fs::path& molecule, int threads, const BenchOptions& options, const fs::path& scratch) {
  ScalingRun run;
  run.threads = threads;
  const fs::path mesh = scratch / "mesh.ply", report = scratch / "report.json";
  std::vector<std::string> args = {SKINMESH_CLI_PATH, "surface", molecule.string(), "-o", mesh.string(),
                                   "--report", report.string(), "--quiet", "--threads", std::to_string(threads),
                                   "--epsilon", std::to_string(options.rub.epsilon), "--gamma",
                                   std::to_string(options.rub.gamma), "--probe", std::to_string(options.probe), "--shrink", std::to_string(options.shrink),
                                   "--block-width", std::to_string(options.rub.block_width), "--block-axes",
                                   std::to_string(options.rub.block_axes)};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::error_code ignored;
  fs::remove(report, ignored);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // The table is the benchmark's output; the program's own text report goes nowhere.
    const int null_fd = open("/dev/null", O_WRONLY);
    if (null_fd >= 0) dup2(null_fd, STDOUT_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream in(report);
  if (in) {
    try {
      in >> run.report;
      run.ran = true;
    } catch (const std::exception&) {
      run.ran = false;
    }
  }
  fs::remove(mesh, ignored);
  fs::remove(report, ignored);
  return run;
}

// The fastest of `repeat` runs (by meshing time); a failed run ends the repetitions.
ScalingRun measure(const fs::path& molecule, int threads, const BenchOptions& options, const fs::path& scratch) {
  ScalingRun best = run_surface(molecule, threads, options, scratch);
  for (int k = 1; k < options.repeat && best.passed(); ++k) {
    ScalingRun next = run_surface(molecule, threads, options, scratch);
    if (!next.passed() || next.meshing() < best.meshing()) best = next;
  }
  return best;
}

std::string bytes_per_sample(const ScalingRun& r) {
  return r.samples() ? decimal(r.peak_mb() * 1048576.0 / static_cast<double>(r.samples()), 0) : "-";
}

void print_scaling_header() {
  std::cout << "| molecule | atoms | threads | blocks | triangles | model s | topology s | meshing s | speed-up | "
               "quality s | write s | total s | peak MB | B/sample | min angle | checks |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

void print_scaling_row(const ScalingRow& row) {
  const ScalingRun* first = row.runs.empty() ? nullptr : &row.runs.front();
  for (const ScalingRun& r : row.runs) {
    std::cout << "| " << row.molecule.name << " | " << integer_text(row.molecule.atoms) << " | " << r.threads << " | ";
    if (!r.ran) {
      std::cout << "failed (exit " << r.exit_code << ") | | | | | | | | | | | | |\n";
      continue;
    }
    const Json& q = r.report;
    // Against the first thread count's meshing; with one count alone there is nothing to compare.
    const std::string speedup = first && first->ran && row.runs.size() > 1 && r.meshing() > 0
                                    ? decimal(first->meshing() / r.meshing(), 2)
                                    : std::string("-");
    std::cout << q["mesher"].value("blocks", 1) << " | " << integer_text(q.value("triangles", std::size_t{0})) << " | "
              << decimal(r.seconds("model"), 1) << " | " << decimal(r.seconds("topology"), 1) << " | "
              << decimal(r.meshing(), 1) << " | " << speedup << " | " << decimal(r.seconds("quality"), 1)
              << " | " << decimal(r.seconds("write"), 1) << " | " << decimal(r.total(), 1) << " | "
              << decimal(r.peak_mb(), 0) << " | " << bytes_per_sample(r) << " | "
              << decimal(q["angles"].value("min", 0.0), 2) << " | " << (r.passed() ? "pass" : "FAIL") << " |\n";
  }
}

const ScalingRun* run_with(const ScalingRow& row, int threads) {
  for (const ScalingRun& r : row.runs)
    if (r.threads == threads) return &r;
  return nullptr;
}

struct ScalingGoalChecks {
  GoalCheck large_time, large_memory, efficiency, bytes_per_sample, assemblies;
};

ScalingGoalChecks check_scaling_goals(const std::vector<ScalingRow>& rows) {
  const ScalingGoals& g = kScalingGoals;
  ScalingGoalChecks c;
  for (const ScalingRow& row : rows) {
    const ScalingRun* one = run_with(row, 1);
    const ScalingRun* two = run_with(row, 2);
    const bool timed = row.molecule.name == g.timed_molecule;
    if (timed && two && two->passed()) {
      c.large_time = {true, two->total() < g.timed_seconds,
                      decimal(two->total(), 1) + " s on 2 threads (goal " + decimal(g.timed_seconds, 0) + " s)"};
      c.large_memory = {true, two->peak_mb() < g.timed_mb,
                        decimal(two->peak_mb(), 0) + " MB (goal " + decimal(g.timed_mb, 0) + " MB)"};
      const double b = two->peak_mb() * 1048576.0 / static_cast<double>(std::max<std::size_t>(1, two->samples()));
      c.bytes_per_sample = {true, b <= g.bytes_per_sample,
                            decimal(b, 0) + " B a sample (goal " + decimal(g.bytes_per_sample, 0) + ")"};
    }
    if (std::find(std::begin(g.efficiency_molecules), std::end(g.efficiency_molecules), row.molecule.name) !=
            std::end(g.efficiency_molecules) &&
        one && two && one->passed() && two->passed()) {
      const double e = one->meshing() / two->meshing();
      const bool met = e >= g.efficiency && (!c.efficiency.checked || c.efficiency.met);
      c.efficiency.detail += (c.efficiency.detail.empty() ? "" : ", ") + row.molecule.name + " " + decimal(e, 2) + "x";
      c.efficiency.checked = true;
      c.efficiency.met = met;
    }
    if (std::find(std::begin(g.assemblies), std::end(g.assemblies), row.molecule.name) != std::end(g.assemblies)) {
      const ScalingRun* any = two ? two : (row.runs.empty() ? nullptr : &row.runs.back());
      const bool met = any && any->passed() && any->peak_mb() <= g.assembly_mb;
      c.assemblies.detail += (c.assemblies.detail.empty() ? "" : ", ") + row.molecule.name + " " +
                             (any && any->ran ? decimal(any->peak_mb(), 0) + " MB" : std::string("failed")) +
                             (any && any->passed() ? "" : " (checks failed)");
      c.assemblies.met = (!c.assemblies.checked || c.assemblies.met) && met;
      c.assemblies.checked = true;
    }
  }
  if (c.efficiency.checked) c.efficiency.detail += " (goal " + decimal(g.efficiency, 1) + "x, meshing phase)";
  if (c.assemblies.checked) c.assemblies.detail += " (goal: every check, within " + decimal(g.assembly_mb, 0) + " MB)";
  return c;
}

void print_scaling_goals(const ScalingGoalChecks& c) {
  const ScalingGoals& g = kScalingGoals;
  const std::pair<const char*, const GoalCheck*> goals[] = {{g.timed_key, &c.large_time},
                                                            {g.timed_mb_key, &c.large_memory},
                                                            {g.bytes_key, &c.bytes_per_sample},
                                                            {g.efficiency_key, &c.efficiency},
                                                            {g.assemblies_key, &c.assemblies}};
  std::cout << "\nGoals:\n";
  for (const auto& [key, goal] : goals) std::cout << "  " << key << ": " << verdict(*goal) << "  " << goal->detail << '\n';
}

Json scaling_report_json(const BenchOptions& options, const std::vector<ScalingRow>& rows,
                         const ScalingGoalChecks& c) {
  Json jrows = Json::array();
  for (const ScalingRow& row : rows) {
    Json j = row_molecule_json(row.molecule);
    Json runs = Json::array();
    for (const ScalingRun& r : row.runs)
      runs.push_back({{"threads", r.threads}, {"exit_code", r.exit_code}, {"passed", r.passed()},
                      {"report", r.ran ? r.report : Json(nullptr)}});
    j["runs"] = runs;
    jrows.push_back(j);
  }
  const ScalingGoals& g = kScalingGoals;
  Json report = report_json("scaling", meshing_options_json(options), jrows);
  report["goals"] = {{g.timed_key, goal_json(c.large_time)},
                     {g.timed_mb_key, goal_json(c.large_memory)},
                     {g.bytes_key, goal_json(c.bytes_per_sample)},
                     {g.efficiency_key, goal_json(c.efficiency)},
                     {g.assemblies_key, goal_json(c.assemblies)}};
  return report;
}

}  // namespace

int run_scaling_bench(const BenchOptions& options) {
  const std::vector<fs::path> paths = resolve_molecules(options);
  const fs::path scratch = fs::temp_directory_path() / ("skinmesh_bench_scaling_" + std::to_string(getpid()));
  fs::create_directories(scratch);
  std::vector<ScalingRow> rows;
  int code = 0;
  print_scaling_header();
  for (const fs::path& path : paths) {
    ScalingRow row;
    io::Molecule molecule;
    if (!read_row_molecule(path, row.molecule, molecule)) {
      std::cerr << kProgram << ": " << row.molecule.read_error << '\n';
      code = 1;
      continue;
    }
    molecule = io::Molecule();
    for (int threads : options.threads_list) {
      if (!options.quiet) std::cerr << kProgram << ": " << row.molecule.name << " on " << threads << " threads\n";
      row.runs.push_back(measure(path, threads, options, scratch));
      if (!row.runs.back().passed()) code = 1;
    }
    print_scaling_row(row);
    rows.push_back(std::move(row));
    write_json_report(options, scaling_report_json(options, rows, check_scaling_goals(rows)));
  }
  std::error_code ignored;
  fs::remove_all(scratch, ignored);
  const ScalingGoalChecks goals = check_scaling_goals(rows);
  print_scaling_goals(goals);
  write_json_report(options, scaling_report_json(options, rows, goals));
  return code;
}

}  // namespace skinmesh::bench
