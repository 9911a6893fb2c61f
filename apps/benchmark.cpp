// skinmesh_bench: times building our SkinModel (and its topology) next to CGAL::Skin_surface_3
// on the same balls, molecule by molecule, and prints a table plus the project's speed goals.
//
// Each construction runs in a forked child process that reports its wall time and peak RSS
// through a pipe and exits: peak memory is per process, so this is the only way to get a
// separate peak for each construction in one run, and a CGAL crash (or a timeout) costs one
// table cell instead of the whole table.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_traits_3.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"
#include "peak_memory.hpp"
#include "progress.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "stopwatch.hpp"

#ifndef SKINMESH_VERSION
#error "SKINMESH_VERSION must be defined by the build (apps/CMakeLists.txt)"
#endif
#ifndef SKINMESH_SHARED_DIR
#error "SKINMESH_SHARED_DIR must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace {

namespace fs = std::filesystem;
using skinmesh::apps::Progress;
using skinmesh::apps::Stopwatch;
using skinmesh::surface::Vec3;
using Json = nlohmann::ordered_json;  // keys in the order written: program and version first

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalSkin = CGAL::Skin_surface_3<CGAL::Skin_surface_traits_3<Kernel>>;
using CgalWeightedPoint = CgalSkin::Weighted_point;
using CgalPoint = CgalWeightedPoint::Point;

constexpr const char* kProgram = "skinmesh_bench";

// The project's goals, printed and checked at the end of every run.
constexpr double kGoalSpeedup = 10.0;
constexpr const char* kGoalLargeMolecule = "achbp";
constexpr double kGoalLargeSeconds = 2.0;

const std::vector<std::string> kDefaultMolecules = {
    "born-ion", "gly", "membrane-helix", "pept", "1hpv", "2lzt", "1a63", "actin-dimer", "achbp"};

// Suffixes tried, in order, when a molecule is given by name rather than by path.
const std::vector<std::string> kMoleculeSuffixes = {
    ".pqr", ".pdb", ".cif", ".mmcif", ".xyzr", ".pqr.gz", ".pdb.gz", ".cif.gz", ".xyzr.gz"};

struct BenchOptions {
  std::vector<std::string> molecules = kDefaultMolecules;
  std::string directory =
      (fs::path(SKINMESH_SHARED_DIR) / "data" / "molecules").lexically_normal().string();
  double probe = 1.4;
  double shrink = 0.5;
  bool skip_cgal = false;
  std::size_t cgal_max_atoms = 10'000'000;
  unsigned cgal_timeout = 0;  // seconds; 0 = no limit
  std::size_t memory_limit_mb = 0;  // per construction; 0 = no limit
  int repeat = 1;
  std::string json_path;
  bool quiet = false;
};

// ---------------------------------------------------------------------------------------------
// Running one construction in a child process.

// What a child sends back. Plain bytes over a pipe, so it must stay trivially copyable; it is
// smaller than PIPE_BUF, so the single write() is atomic.
struct ChildResult {
  int ok = 0;
  double seconds[2] = {0.0, 0.0};   // phase 0 (construction), phase 1 (ours: topology)
  double peak_mb[2] = {0.0, 0.0};   // peak RSS after each phase
  double baseline_mb = 0.0;         // peak RSS on entry: the parent's pages counted at fork
  int betti[3] = {0, 0, 0};         // ours only, as a sanity column
  char message[400] = {};
};
static_assert(std::is_trivially_copyable_v<ChildResult>);

// One measured construction as the table sees it.
struct Measurement {
  enum class Status { ok, failed, skipped } status = Status::skipped;
  std::string note;  // why it failed or was skipped
  ChildResult result;
};

// Limits on one child. CGAL needs 0.3-0.7 MB per atom and the machine has no swap, so a
// large molecule could otherwise drive the whole machine into the OOM killer.
struct ChildLimits {
  unsigned seconds = 0;       // 0 = none
  std::size_t memory_mb = 0;  // address space; 0 = none
};

void copy_message(ChildResult& result, const std::string& text) {
  std::snprintf(result.message, sizeof result.message, "%s", text.c_str());
}

void apply_limits(const ChildLimits& limits) {
  if (limits.seconds > 0) alarm(limits.seconds);  // SIGALRM's default action ends the child
  if (limits.memory_mb > 0) {
    // Allocation beyond it throws std::bad_alloc, which the child reports as a failure.
    const rlim_t bytes = static_cast<rlim_t>(limits.memory_mb) * 1024 * 1024;
    const rlimit limit{bytes, bytes};
    setrlimit(RLIMIT_AS, &limit);
  }
}

// Child side: run the work, never let an exception escape, write the result and _exit (no
// atexit handlers or stdio flushes of buffers inherited from the parent).
[[noreturn]] void run_child(int write_fd, const std::function<void(ChildResult&)>& work,
                            const ChildLimits& limits) {
  apply_limits(limits);
  ChildResult result;
  result.baseline_mb = skinmesh::apps::peak_memory_mb();
  try {
    work(result);
    result.ok = 1;
  } catch (const std::bad_alloc&) {
    copy_message(result, "out of memory");  // what() would only say "std::bad_alloc"
  } catch (const std::exception& e) {
    copy_message(result, e.what());
  } catch (...) {
    copy_message(result, "unknown exception");
  }
  const ssize_t written = write(write_fd, &result, sizeof result);
  _exit(written == static_cast<ssize_t>(sizeof result) ? 0 : 1);
}

// Reads exactly one ChildResult, or fewer bytes when the child died before writing it.
std::size_t read_result(int read_fd, ChildResult& result) {
  auto* bytes = reinterpret_cast<char*>(&result);
  std::size_t got = 0;
  while (got < sizeof result) {
    const ssize_t n = read(read_fd, bytes + got, sizeof result - got);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  return got;
}

std::string describe_exit(int status, const ChildLimits& limits) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGALRM && limits.seconds > 0) {
      return "timed out after " + std::to_string(limits.seconds) + " s";
    }
    return std::string("crashed (signal ") + std::to_string(sig) + ", " + strsignal(sig) + ")";
  }
  return "exited with status " + std::to_string(WEXITSTATUS(status)) + " without a result";
}

Measurement run_isolated(const std::function<void(ChildResult&)>& work, const ChildLimits& limits) {
  Measurement m;
  m.status = Measurement::Status::failed;
  int fds[2];
  if (pipe(fds) != 0) {
    m.note = std::string("pipe: ") + std::strerror(errno);
    return m;
  }
  // Unflushed output would otherwise be written twice, once by each process.
  std::fflush(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) {
    m.note = std::string("fork: ") + std::strerror(errno);
    close(fds[0]);
    close(fds[1]);
    return m;
  }
  if (pid == 0) {
    close(fds[0]);
    run_child(fds[1], work, limits);
  }
  close(fds[1]);
  const std::size_t got = read_result(fds[0], m.result);
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (got != sizeof m.result) {
    m.note = describe_exit(status, limits);
  } else if (!m.result.ok) {
    m.note = m.result.message;
  } else {
    m.status = Measurement::Status::ok;
  }
  return m;
}

// Keeps the fastest time of each phase over repetitions (the least disturbed run) and the
// largest peak memory.
void merge_repetition(Measurement& best, const Measurement& next) {
  if (best.status != Measurement::Status::ok) {
    best = next;
    return;
  }
  if (next.status != Measurement::Status::ok) return;
  for (int phase = 0; phase < 2; ++phase) {
    best.result.seconds[phase] = std::min(best.result.seconds[phase], next.result.seconds[phase]);
    best.result.peak_mb[phase] = std::max(best.result.peak_mb[phase], next.result.peak_mb[phase]);
  }
}

Measurement run_repeated(const std::function<void(ChildResult&)>& work, int repeat,
                         const ChildLimits& limits) {
  Measurement best = run_isolated(work, limits);
  for (int i = 1; i < repeat && best.status == Measurement::Status::ok; ++i) {
    merge_repetition(best, run_isolated(work, limits));
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The two constructions.

struct Balls {
  std::vector<Vec3> centres;
  std::vector<double> atom_radii;
};

Balls balls_of(const skinmesh::io::Molecule& molecule) {
  Balls balls;
  balls.centres.reserve(molecule.size());
  for (const auto& p : molecule.positions) balls.centres.emplace_back(p[0], p[1], p[2]);
  balls.atom_radii = molecule.radii;
  return balls;
}

void build_ours(const Balls& balls, const skinmesh::surface::SkinParameters& params,
                ChildResult& result) {
  Stopwatch clock;
  const skinmesh::surface::SkinModel model(balls.centres, balls.atom_radii, params);
  result.seconds[0] = clock.seconds();
  result.peak_mb[0] = skinmesh::apps::peak_memory_mb();

  clock.restart();
  const skinmesh::surface::SkinTopology topology = skinmesh::surface::compute_topology(model);
  result.seconds[1] = clock.seconds();
  result.peak_mb[1] = skinmesh::apps::peak_memory_mb();
  result.betti[0] = topology.b0;
  result.betti[1] = topology.b1;
  result.betti[2] = topology.b2;
}

// CGAL gets exactly our balls: centre z_i, weight w_i = R_i^2 with R_i = sqrt(2)(r_i + probe).
// Skin_surface_base_3.h inserts weight / s when grow_balls is true; for s = 1/2 that turns the
// usual (r + probe)^2 into our weight, but for other s it would not, so we pass our weights and
// grow_balls = false. Atoms without a ball in our model (radius 0 with probe 0) are left out.
std::vector<CgalWeightedPoint> cgal_balls(const Balls& balls, double probe) {
  std::vector<CgalWeightedPoint> points;
  points.reserve(balls.centres.size());
  for (std::size_t i = 0; i < balls.centres.size(); ++i) {
    const double r = balls.atom_radii[i] + probe;
    if (r <= 0.0) continue;
    const Vec3& c = balls.centres[i];
    points.emplace_back(CgalPoint(c.x(), c.y(), c.z()), 2.0 * r * r);
  }
  return points;
}

void build_cgal(const std::vector<CgalWeightedPoint>& points, double shrink, ChildResult& result) {
  if (points.empty()) throw std::invalid_argument("no balls");
  Stopwatch clock;
  CgalSkin skin(points.begin(), points.end(), shrink, /*grow_balls=*/false);
  result.seconds[0] = clock.seconds();
  result.peak_mb[0] = skinmesh::apps::peak_memory_mb();
  // Keeps the construction from being optimised away and checks it built something.
  if (skin.regular().number_of_vertices() == 0) throw std::runtime_error("empty triangulation");
}

// ---------------------------------------------------------------------------------------------
// Molecules and rows.

std::string molecule_name(const fs::path& path) {
  std::string name = path.filename().string();
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
  return fs::path(name).stem().string();
}

// A molecule is a path when such a file exists, else a name looked up in the directory.
fs::path resolve_molecule(const std::string& given, const std::string& directory) {
  if (fs::is_regular_file(given)) return given;
  for (const std::string& suffix : kMoleculeSuffixes) {
    const fs::path candidate = fs::path(directory) / (given + suffix);
    if (fs::is_regular_file(candidate)) return candidate;
  }
  throw std::runtime_error("no molecule file for '" + given + "' (tried it as a path and as " +
                           given + ".pqr/.pdb/.cif/.xyzr[.gz] in " + directory + ")");
}

struct Row {
  std::string name;
  std::string path;
  std::size_t atoms = 0;
  std::string read_error;  // non-empty when the file could not be read
  Measurement ours;
  Measurement cgal;
};

double ratio(const Row& row) {
  if (row.ours.status != Measurement::Status::ok || row.cgal.status != Measurement::Status::ok) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return row.cgal.result.seconds[0] / std::max(row.ours.result.seconds[0], 1e-9);
}

void measure_cgal(const Balls& balls, const BenchOptions& options, Row& row, Progress& progress) {
  if (options.skip_cgal) {
    row.cgal.note = "--skip-cgal";
    return;
  }
  if (row.atoms > options.cgal_max_atoms) {
    row.cgal.note = std::to_string(row.atoms) + " atoms > --cgal-max-atoms";
    return;
  }
  const std::vector<CgalWeightedPoint> points = cgal_balls(balls, options.probe);
  progress.begin(row.name + ": CGAL Skin_surface_3");
  const ChildLimits limits{options.cgal_timeout, options.memory_limit_mb};
  row.cgal = run_repeated([&](ChildResult& r) { build_cgal(points, options.shrink, r); },
                          options.repeat, limits);
  progress.end();
}

Row measure_molecule(const fs::path& path, const BenchOptions& options, Progress& progress) {
  Row row;
  row.name = molecule_name(path);
  row.path = path.string();
  skinmesh::io::Molecule molecule;
  try {
    molecule = skinmesh::io::read_molecule(row.path);
  } catch (const std::exception& e) {
    row.read_error = e.what();
    return row;
  }
  row.atoms = molecule.size();
  const Balls balls = balls_of(molecule);
  const skinmesh::surface::SkinParameters params{options.probe, options.shrink};

  progress.begin(row.name + ": SkinModel + topology");
  row.ours = run_repeated([&](ChildResult& r) { build_ours(balls, params, r); }, options.repeat,
                          ChildLimits{0, options.memory_limit_mb});
  progress.end();
  measure_cgal(balls, options, row, progress);
  return row;
}

// ---------------------------------------------------------------------------------------------
// Table.

void print_table_header() {
  std::printf("%-15s %7s %9s %9s %9s %9s %10s %10s  %s\n", "molecule", "atoms", "ours(s)",
              "topo(s)", "CGAL(s)", "CGAL/ours", "ours(MB)", "CGAL(MB)", "betti / notes");
}

std::string cell(const Measurement& m, int phase, bool memory) {
  if (m.status == Measurement::Status::skipped) return "-";
  if (m.status == Measurement::Status::failed) return "FAIL";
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
  if (row.ours.status == Measurement::Status::ok) {
    const int* betti = row.ours.result.betti;
    notes = std::to_string(betti[0]) + " " + std::to_string(betti[1]) + " " +
            std::to_string(betti[2]);
  } else if (!row.ours.note.empty()) {
    notes = "ours: " + row.ours.note;
  }
  if (row.cgal.status == Measurement::Status::failed) notes += "; CGAL: " + row.cgal.note;
  if (row.cgal.status == Measurement::Status::skipped && !row.cgal.note.empty()) {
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

struct GoalCheck {
  bool checked = false;
  bool met = false;
  std::string detail;
};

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
  goal.met = goal.checked && missing.empty() && worst >= kGoalSpeedup;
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
  GoalCheck goal;
  goal.detail = std::string(kGoalLargeMolecule) + " not in this run";
  for (const Row& row : rows) {
    if (row.name != kGoalLargeMolecule || row.ours.status != Measurement::Status::ok) continue;
    const double seconds = row.ours.result.seconds[0] + row.ours.result.seconds[1];
    goal.checked = true;
    goal.met = seconds < kGoalLargeSeconds;
    char text[96];
    std::snprintf(text, sizeof text, "%s model + topology %.3f s", kGoalLargeMolecule, seconds);
    goal.detail = text;
  }
  return goal;
}

const char* verdict(const GoalCheck& goal) {
  if (!goal.checked) return "NOT CHECKED";
  return goal.met ? "MET" : "NOT MET";
}

void print_goals(const GoalCheck& speedup, const GoalCheck& large) {
  std::printf("\ngoal: ours >= %gx faster than CGAL on every molecule; %s under %g s\n",
              kGoalSpeedup, kGoalLargeMolecule, kGoalLargeSeconds);
  std::printf("  speed-up (model build, topology not included): %s -- %s\n", verdict(speedup),
              speedup.detail.c_str());
  std::printf("  %s under %g s: %s -- %s\n", kGoalLargeMolecule, kGoalLargeSeconds, verdict(large),
              large.detail.c_str());
}

// ---------------------------------------------------------------------------------------------
// JSON.

Json measurement_json(const Measurement& m, bool with_topology) {
  static const char* const names[] = {"ok", "failed", "skipped"};
  Json j{{"status", names[static_cast<int>(m.status)]}};
  if (!m.note.empty()) j["note"] = m.note;
  if (m.status != Measurement::Status::ok) return j;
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
  Json j{{"molecule", row.name}, {"path", row.path}, {"atoms", row.atoms}};
  if (!row.read_error.empty()) {
    j["read_error"] = row.read_error;
    return j;
  }
  j["ours"] = measurement_json(row.ours, true);
  j["cgal"] = measurement_json(row.cgal, false);
  const double r = ratio(row);
  j["cgal_over_ours"] = std::isnan(r) ? Json(nullptr) : Json(r);
  return j;
}

Json goal_json(const GoalCheck& goal) {
  return Json{{"checked", goal.checked}, {"met", goal.met}, {"detail", goal.detail}};
}

Json bench_json(const BenchOptions& options, const std::vector<Row>& rows,
                const GoalCheck& speedup, const GoalCheck& large) {
  Json table = Json::array();
  for (const Row& row : rows) table.push_back(row_json(row));
  return Json{{"program", kProgram},
              {"version", SKINMESH_VERSION},
              {"options",
               {{"directory", options.directory},
                {"probe", options.probe},
                {"shrink", options.shrink},
                {"repeat", options.repeat},
                {"skip_cgal", options.skip_cgal},
                {"cgal_max_atoms", options.cgal_max_atoms},
                {"cgal_timeout_seconds", options.cgal_timeout},
                {"memory_limit_mb", options.memory_limit_mb}}},
              {"rows", table},
              {"goals",
               {{"speedup_10x", goal_json(speedup)}, {"achbp_under_2s", goal_json(large)}}}};
}

// Writes to a temporary name and renames, so a reader never sees a half-written file.
void write_json_report(const BenchOptions& options, const std::vector<Row>& rows) {
  if (options.json_path.empty()) return;
  const Json json = bench_json(options, rows, check_speedup(rows), check_large_molecule(rows));
  const std::string temporary = options.json_path + ".tmp";
  {
    std::ofstream out(temporary);
    out << json.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  fs::rename(temporary, options.json_path);
}

// ---------------------------------------------------------------------------------------------

void add_bench_options(CLI::App& app, BenchOptions& options) {
  app.add_option("MOLECULE", options.molecules,
                 "Molecules to run: names looked up in --dir (e.g. 2lzt) or file paths")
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
                 "Stop a CGAL construction after this many seconds (0 = no limit)")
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
}

int run_bench(const BenchOptions& options) {
  std::vector<fs::path> paths;
  for (const std::string& given : options.molecules) {
    paths.push_back(resolve_molecule(given, options.directory));  // fail before hours of work
  }
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s: probe %g A, shrink %g, repeat %d (fastest kept); each construction in its "
              "own process, MB = its peak RSS\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.repeat);
  print_table_header();
  std::vector<Row> rows;
  for (const fs::path& path : paths) {
    rows.push_back(measure_molecule(path, options, progress));
    print_row(rows.back());
    // Rewritten after every row so a long run that is stopped still leaves its figures.
    write_json_report(options, rows);
  }
  print_goals(check_speedup(rows), check_large_molecule(rows));
  const bool all_read = std::all_of(rows.begin(), rows.end(), [](const Row& row) {
    return row.read_error.empty() && row.ours.status == Measurement::Status::ok;
  });
  return all_read ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "skinmesh_bench: time our SkinModel (and its topology) against CGAL::Skin_surface_3 on the "
      "same skin balls, radius sqrt(2)(r + probe), and check the speed goals.",
      kProgram);
  app.footer(
      "CGAL's Skin_surface_3 is slow: about 9 s for 2lzt (2,000 atoms) and 60 s for 5,500 atoms; "
      "achbp (16,000 atoms) may take several minutes. Leave it out with --skip-cgal or "
      "--cgal-max-atoms N. Exit code 1 when a molecule could not be read or our model failed.");
  BenchOptions options;
  add_bench_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run_bench(options);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": error: " << e.what() << '\n';
    return 2;
  }
}
