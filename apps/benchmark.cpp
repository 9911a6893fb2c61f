// skinmesh_bench: times building our SkinModel (and its topology) next to CGAL::Skin_surface_3
// on the same balls, molecule by molecule, and prints a table plus the project's speed goals.
// With --mesh it times surface meshing instead: our RUB mesher next to CGAL's skin mesher
// (marching tetrahedra plus 1 and 2 subdivision steps) and next to a plain Delaunay
// triangulation of our own final samples, the floor for any Delaunay-based mesher. With --volume
// it meshes the volume around each molecule's RUB surface with every backend of the volume
// stage's table (TetGen, CGAL Mesh_3, gmsh HXT, ...) at the same quality targets and compares
// size, time, memory and tet quality.
//
// Each construction runs in a forked child process that reports its wall time and peak RSS
// through a pipe and exits: peak memory is per process, so this is the only way to get a
// separate peak for each construction in one run, and a CGAL crash (or a timeout) costs one
// table cell instead of the whole table.
#include <malloc.h>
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
#include <iterator>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_polyhedral_items_3.h>
#include <CGAL/Skin_surface_traits_3.h>
#include <CGAL/mesh_skin_surface_3.h>
#include <CGAL/subdivide_skin_surface_mesh_3.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"
#include "huge_pages.hpp"
#include "mesher_options.hpp"
#include "peak_memory.hpp"
#include "progress.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"
#include "skinmesh/volume/report_json.hpp"
#include "skinmesh/volume/volume.hpp"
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
  // --mesh: the surface-meshing table.
  bool mesh = false;
  skinmesh::surface::RubParameters rub;  // the mesher options (mesher_options.hpp)
  unsigned mesh_timeout = 0;  // seconds for our mesher; 0 = no limit
  // --volume: the volume-backend table.
  bool volume = false;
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

// One measured construction as the table sees it. Result is what its child sends back.
template <class Result>
struct BasicMeasurement {
  enum class Status { ok, failed, skipped } status = Status::skipped;
  std::string note;  // why it failed or was skipped
  // The child's last checkpoint when it failed after sending one: the stages it finished.
  bool partial = false;
  Result result;
};
using Measurement = BasicMeasurement<ChildResult>;

// Limits on one child. CGAL needs 0.3-0.7 MB per atom and the machine has no swap, so a
// large molecule could otherwise drive the whole machine into the OOM killer.
struct ChildLimits {
  unsigned seconds = 0;       // 0 = none
  std::size_t memory_mb = 0;  // address space; 0 = none
};

// Every result type has a fixed-size message buffer for the failure text.
template <class Result>
void copy_message(Result& result, const std::string& text) {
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

// A child may send its result more than once: after each finished stage (a checkpoint, ok still
// 0) and at the end. The parent keeps the last complete copy, so a child stopped by its time
// limit in a late stage still reports the earlier ones.
using Checkpoint = std::function<void()>;
template <class Result>
using ChildWork = std::function<void(Result&, const Checkpoint&)>;

template <class Result>
bool write_result(int write_fd, const Result& result) {
  static_assert(std::is_trivially_copyable_v<Result>);
  const auto* bytes = reinterpret_cast<const char*>(&result);
  std::size_t done = 0;
  while (done < sizeof result) {
    const ssize_t n = write(write_fd, bytes + done, sizeof result - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// Child side: run the work, never let an exception escape, write the result and _exit (no
// atexit handlers or stdio flushes of buffers inherited from the parent).
template <class Result>
[[noreturn]] void run_child(int write_fd, const ChildWork<Result>& work, const ChildLimits& limits) {
  apply_limits(limits);
  Result result;
  result.baseline_mb = skinmesh::apps::peak_memory_mb();
  const Checkpoint checkpoint = [&] { write_result(write_fd, result); };
  try {
    work(result, checkpoint);
    result.ok = 1;
  } catch (const std::bad_alloc&) {
    copy_message(result, "out of memory");  // what() would only say "std::bad_alloc"
  } catch (const std::exception& e) {
    copy_message(result, e.what());
  } catch (...) {
    copy_message(result, "unknown exception");
  }
  _exit(write_result(write_fd, result) ? 0 : 1);
}

// Reads the child's results until it closes the pipe; keeps the last complete one. Returns
// whether there was one.
template <class Result>
bool read_results(int read_fd, Result& last) {
  Result incoming;
  auto* bytes = reinterpret_cast<char*>(&incoming);
  std::size_t got = 0;
  bool any = false;
  for (;;) {
    const ssize_t n = read(read_fd, bytes + got, sizeof incoming - got);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    got += static_cast<std::size_t>(n);
    if (got == sizeof incoming) {
      last = incoming;
      any = true;
      got = 0;
    }
  }
  return any;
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

template <class Result>
BasicMeasurement<Result> run_isolated(const ChildWork<Result>& work, const ChildLimits& limits) {
  using M = BasicMeasurement<Result>;
  M m;
  m.status = M::Status::failed;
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
  const bool any = read_results(fds[0], m.result);
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!any) {
    m.note = describe_exit(status, limits);
  } else if (m.result.ok) {
    m.status = M::Status::ok;
  } else {
    // An exception (its message) or a checkpoint followed by death (the exit status).
    m.note = m.result.message[0] != '\0' ? std::string(m.result.message) : describe_exit(status, limits);
    m.partial = true;
  }
  return m;
}

// The common start of every merge: a failed best is replaced by next; returns whether both
// runs succeeded, so that their figures are to be folded together.
template <class M>
bool both_succeeded(M& best, const M& next) {
  if (best.status != M::Status::ok) {
    best = next;
    return false;
  }
  return next.status == M::Status::ok;
}

// Keeps the fastest time of each phase over repetitions (the least disturbed run) and the
// largest peak memory.
void merge_repetition(Measurement& best, const Measurement& next) {
  if (!both_succeeded(best, next)) return;
  for (int phase = 0; phase < 2; ++phase) {
    best.result.seconds[phase] = std::min(best.result.seconds[phase], next.result.seconds[phase]);
    best.result.peak_mb[phase] = std::max(best.result.peak_mb[phase], next.result.peak_mb[phase]);
  }
}

// merge(best, next) folds one more repetition into best.
template <class Result, class Merge>
BasicMeasurement<Result> run_repeated(const ChildWork<Result>& work, int repeat, const ChildLimits& limits,
                                      Merge merge) {
  using M = BasicMeasurement<Result>;
  M best = run_isolated(work, limits);
  for (int i = 1; i < repeat && best.status == M::Status::ok; ++i) merge(best, run_isolated(work, limits));
  return best;
}

Measurement run_repeated(const std::function<void(ChildResult&)>& work, int repeat,
                         const ChildLimits& limits) {
  const ChildWork<ChildResult> with_checkpoint = [&](ChildResult& r, const Checkpoint&) { work(r); };
  return run_repeated(with_checkpoint, repeat, limits,
                      [](Measurement& best, const Measurement& next) { merge_repetition(best, next); });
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

// Fills the name, path and atom count of any table's row, or its read_error when the file cannot
// be read (returns false then).
template <class AnyRow>
bool read_row_molecule(const fs::path& path, AnyRow& row, skinmesh::io::Molecule& molecule) {
  row.name = molecule_name(path);
  row.path = path.string();
  try {
    molecule = skinmesh::io::read_molecule(row.path);
  } catch (const std::exception& e) {
    row.read_error = e.what();
    return false;
  }
  row.atoms = molecule.size();
  return true;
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
  skinmesh::io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return row;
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
void write_json_file(const std::string& path, const Json& json) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << json.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  fs::rename(temporary, path);
}

void write_json_report(const BenchOptions& options, const std::vector<Row>& rows) {
  if (options.json_path.empty()) return;
  const Json json = bench_json(options, rows, check_speedup(rows), check_large_molecule(rows));
  write_json_file(options.json_path, json);
}

// ---------------------------------------------------------------------------------------------
// --mesh: the surface-meshing table.
//
// Per molecule, three children: our pipeline (SkinModel, topology, RUB mesher; then the plain
// Delaunay triangulation of the final samples, timed after the mesher's peak memory is taken),
// and CGAL's skin mesher (Skin_surface_3, marching tetrahedra, then two subdivision steps,
// exactly what make_skin_surface_mesh_3 does, with a checkpoint after each step so a timeout in
// the second step still reports the first).

constexpr double kGoalMinAngle = 19.5;     // degrees, on every molecule
constexpr double kGoalFloorRatio = 4.0;    // our mesher's time / Delaunay floor, every molecule
constexpr const char* kGoalSmallMolecule = "1hpv";
constexpr double kGoalSmallSeconds = 3.0;  // whole pipeline: model + topology + mesh
constexpr double kGoalRateTriangles = 200000.0;
constexpr double kGoalRateSeconds = 5.0;   // a 200,000-triangle mesh in under 5 s
constexpr double kGoalMeshLargeSeconds = 30.0;  // achbp, whole pipeline
constexpr double kGoalMeshLargeMb = 4096.0;

using CgalPolyhedron = CGAL::Polyhedron_3<Kernel, CGAL::Skin_surface_polyhedral_items_3<CgalSkin>>;

// Minimum angle and the share of angles below 20 degrees, over all angles of all triangles.
struct Quality {
  std::size_t triangles = 0;
  double min_angle = 0.0;       // degrees
  double below_20_percent = 0.0;
};

class AngleTally {
 public:
  void add(const Vec3& p, const Vec3& q, const Vec3& r) {
    ++triangles_;
    for (const auto& [a, b, c] : {std::array<const Vec3*, 3>{&p, &q, &r}, std::array<const Vec3*, 3>{&q, &r, &p},
                                  std::array<const Vec3*, 3>{&r, &p, &q}}) {
      const Vec3 u = *b - *a, v = *c - *a;
      // atan2 of |u x v| and u.v stays accurate near 0 and 180 degrees, where acos does not.
      const double degrees = std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / M_PI;
      min_angle_ = std::min(min_angle_, degrees);
      if (degrees < 20.0) ++below_20_;
    }
  }
  Quality quality() const {
    Quality q;
    q.triangles = triangles_;
    q.min_angle = triangles_ ? min_angle_ : 0.0;
    q.below_20_percent = triangles_ ? 100.0 * static_cast<double>(below_20_) / (3.0 * triangles_) : 0.0;
    return q;
  }

 private:
  std::size_t triangles_ = 0, below_20_ = 0;
  double min_angle_ = 180.0;
};

struct RubChildResult {
  int ok = 0;
  double seconds_model = 0, seconds_topology = 0, seconds_mesh = 0;
  double seconds_mesh_delaunay = 0;  // part of seconds_mesh spent inserting samples
  double seconds_floor = 0;          // Delaunay_triangulation_3 of the final samples
  double peak_mb = 0;                // after meshing, before the floor
  double baseline_mb = 0;
  std::size_t vertices = 0, shells = 0;
  Quality quality;
  char message[400] = {};
};
static_assert(std::is_trivially_copyable_v<RubChildResult>);

struct CgalMeshChildResult {
  int ok = 0;
  int steps = -1;            // subdivision steps finished (-1: not even the coarse mesh)
  double seconds_build = 0;  // Skin_surface_3
  double seconds[3] = {};    // cumulative: build + marching tetrahedra (+ 1, + 2 subdivisions)
  Quality quality[3];
  double peak_mb = 0, baseline_mb = 0;
  char message[400] = {};
};
static_assert(std::is_trivially_copyable_v<CgalMeshChildResult>);

using RubMeasurement = BasicMeasurement<RubChildResult>;
using CgalMeshMeasurement = BasicMeasurement<CgalMeshChildResult>;

void mesh_ours(const Balls& balls, const skinmesh::surface::SkinParameters& skin_params,
               const skinmesh::surface::RubParameters& rub_params, RubChildResult& result) {
  Stopwatch clock;
  const skinmesh::surface::SkinModel model(balls.centres, balls.atom_radii, skin_params);
  result.seconds_model = clock.seconds();
  clock.restart();
  const skinmesh::surface::SkinTopology topology = skinmesh::surface::compute_topology(model);
  result.seconds_topology = clock.seconds();
  clock.restart();
  const skinmesh::surface::RubResult mesh = skinmesh::surface::rub_mesh(model, topology, rub_params);
  result.seconds_mesh = clock.seconds();
  result.peak_mb = skinmesh::apps::peak_memory_mb();
  result.seconds_mesh_delaunay = mesh.stats.seconds_delaunay;
  result.vertices = mesh.mesh.vertices.size();
  result.shells = topology.shells.size();
  AngleTally tally;
  for (const auto& t : mesh.mesh.triangles) {
    tally.add(mesh.mesh.vertices[t[0]], mesh.mesh.vertices[t[1]], mesh.mesh.vertices[t[2]]);
  }
  result.quality = tally.quality();

  // The floor: CGAL's own bulk insertion (spatial sort, then insertion) of the same points.
  std::vector<Kernel::Point_3> points;
  points.reserve(mesh.mesh.vertices.size());
  for (const Vec3& p : mesh.mesh.vertices) points.emplace_back(p.x(), p.y(), p.z());
  clock.restart();
  CGAL::Delaunay_triangulation_3<Kernel> delaunay;
  delaunay.insert(points.begin(), points.end());
  result.seconds_floor = clock.seconds();
  if (delaunay.number_of_vertices() != points.size()) throw std::runtime_error("duplicate samples");
}

Quality polyhedron_quality(const CgalPolyhedron& poly) {
  AngleTally tally;
  for (auto f = poly.facets_begin(); f != poly.facets_end(); ++f) {
    std::vector<Vec3> corners;
    auto h = f->facet_begin();
    do {
      const auto& p = h->vertex()->point();
      corners.emplace_back(p.x(), p.y(), p.z());
    } while (++h != f->facet_begin());
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) tally.add(corners[0], corners[k], corners[k + 1]);
  }
  return tally.quality();
}

void mesh_cgal(const std::vector<CgalWeightedPoint>& points, double shrink, CgalMeshChildResult& result,
               const Checkpoint& checkpoint) {
  if (points.empty()) throw std::invalid_argument("no balls");
  Stopwatch clock;  // runs through all steps; the quality passes are taken out again
  double untimed = 0.0;
  const CgalSkin skin(points.begin(), points.end(), shrink, /*grow_balls=*/false);
  result.seconds_build = clock.seconds();
  CgalPolyhedron poly;
  CGAL::mesh_skin_surface_3(skin, poly);
  for (int step = 0; step <= 2; ++step) {
    if (step > 0) CGAL::subdivide_skin_surface_mesh_3(skin, poly, 1);
    result.seconds[step] = clock.seconds() - untimed;
    const Stopwatch quality_clock;
    result.quality[step] = polyhedron_quality(poly);
    result.steps = step;
    result.peak_mb = skinmesh::apps::peak_memory_mb();
    checkpoint();
    untimed += quality_clock.seconds();
  }
}

struct MeshRow {
  std::string name;
  std::string path;
  std::size_t atoms = 0;
  std::string read_error;
  RubMeasurement ours;
  CgalMeshMeasurement cgal;
};

double pipeline_seconds(const RubChildResult& r) { return r.seconds_model + r.seconds_topology + r.seconds_mesh; }

double floor_ratio(const MeshRow& row) {
  if (row.ours.status != RubMeasurement::Status::ok) return std::numeric_limits<double>::quiet_NaN();
  return row.ours.result.seconds_mesh / std::max(row.ours.result.seconds_floor, 1e-9);
}

// Fastest run of each phase, as in the skin-model table; the figures of the mesh are the same
// in every run (the mesher is deterministic), the memory the largest.
void merge_rub(RubMeasurement& best, const RubMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  RubChildResult& b = best.result;
  const RubChildResult& n = next.result;
  b.seconds_model = std::min(b.seconds_model, n.seconds_model);
  b.seconds_topology = std::min(b.seconds_topology, n.seconds_topology);
  b.seconds_mesh = std::min(b.seconds_mesh, n.seconds_mesh);
  b.seconds_mesh_delaunay = std::min(b.seconds_mesh_delaunay, n.seconds_mesh_delaunay);
  b.seconds_floor = std::min(b.seconds_floor, n.seconds_floor);
  b.peak_mb = std::max(b.peak_mb, n.peak_mb);
}

void merge_cgal_mesh(CgalMeshMeasurement& best, const CgalMeshMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  best.result.seconds_build = std::min(best.result.seconds_build, next.result.seconds_build);
  for (int step = 0; step <= 2; ++step) {
    best.result.seconds[step] = std::min(best.result.seconds[step], next.result.seconds[step]);
  }
  best.result.peak_mb = std::max(best.result.peak_mb, next.result.peak_mb);
}

MeshRow measure_mesh_molecule(const fs::path& path, const BenchOptions& options, Progress& progress) {
  MeshRow row;
  skinmesh::io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return row;
  const Balls balls = balls_of(molecule);
  const skinmesh::surface::SkinParameters skin_params{options.probe, options.shrink};
  const skinmesh::surface::RubParameters& rub_params = options.rub;

  progress.begin(row.name + ": RUB mesher + Delaunay floor");
  const ChildWork<RubChildResult> ours = [&](RubChildResult& r, const Checkpoint&) {
    mesh_ours(balls, skin_params, rub_params, r);
  };
  row.ours = run_repeated(ours, options.repeat, ChildLimits{options.mesh_timeout, options.memory_limit_mb}, merge_rub);
  progress.end();

  if (options.skip_cgal) {
    row.cgal.note = "--skip-cgal";
  } else if (row.atoms > options.cgal_max_atoms) {
    row.cgal.note = std::to_string(row.atoms) + " atoms > --cgal-max-atoms";
  } else {
    const std::vector<CgalWeightedPoint> points = cgal_balls(balls, options.probe);
    progress.begin(row.name + ": CGAL skin mesh, 2 subdivisions");
    const ChildWork<CgalMeshChildResult> cgal = [&](CgalMeshChildResult& r, const Checkpoint& checkpoint) {
      mesh_cgal(points, options.shrink, r, checkpoint);
    };
    row.cgal = run_repeated(cgal, options.repeat, ChildLimits{options.cgal_timeout, options.memory_limit_mb},
                            merge_cgal_mesh);
    progress.end();
  }
  return row;
}

void print_mesh_header() {
  std::printf("%-14s %6s | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n", "",
              "", "RUB", "", "", "", "", "", "Delaunay", "", "CGAL 1sub", "", "", "", "CGAL 2sub", "", "", "", "");
  std::printf("%-14s %6s | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n",
              "molecule", "atoms", "mesh(s)", "total(s)", "tris", "min", "<20%", "MB", "floor(s)", "ratio",
              "total(s)", "tris", "min", "<20%", "total(s)", "tris", "min", "<20%", "notes");
}

std::string decimal(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string integer_text(std::size_t n) { return std::to_string(n); }

// CGAL's marching-tetrahedra triangles reach 1e-5 degrees; two decimals would print them as 0.
std::string angle_text(double degrees) {
  char text[32];
  std::snprintf(text, sizeof text, degrees >= 0.01 || degrees == 0.0 ? "%.2f" : "%.0e", degrees);
  return text;
}

void print_mesh_row(const MeshRow& row) {
  if (!row.read_error.empty()) {
    std::printf("%-14s cannot read: %s\n", row.name.c_str(), row.read_error.c_str());
    std::fflush(stdout);
    return;
  }
  std::string c[16];
  for (std::string& s : c) s = "-";
  std::string notes;
  if (row.ours.status == RubMeasurement::Status::ok) {
    const RubChildResult& r = row.ours.result;
    c[0] = decimal(r.seconds_mesh, 3);
    c[1] = decimal(pipeline_seconds(r), 3);
    c[2] = integer_text(r.quality.triangles);
    c[3] = angle_text(r.quality.min_angle);
    c[4] = decimal(r.quality.below_20_percent, 3);
    c[5] = decimal(r.peak_mb, 0);
    c[6] = decimal(r.seconds_floor, 3);
    c[7] = decimal(floor_ratio(row), 1);
    notes = integer_text(r.shells) + " shells, " + integer_text(r.vertices) + " vertices";
  } else if (row.ours.status == RubMeasurement::Status::failed) {
    c[0] = "FAIL";
    notes = "RUB: " + row.ours.note;
  }
  const CgalMeshChildResult& g = row.cgal.result;
  for (int step = 1; step <= 2; ++step) {
    const int k = 8 + 4 * (step - 1);
    if (row.cgal.status == CgalMeshMeasurement::Status::skipped) continue;
    if (g.steps < step) {
      c[k] = "FAIL";
      continue;
    }
    c[k] = decimal(g.seconds[step], 2);
    c[k + 1] = integer_text(g.quality[step].triangles);
    c[k + 2] = angle_text(g.quality[step].min_angle);
    c[k + 3] = decimal(g.quality[step].below_20_percent, 1);
  }
  if (row.cgal.status == CgalMeshMeasurement::Status::failed) {
    notes += (notes.empty() ? "" : "; ") + std::string("CGAL: ") + row.cgal.note;
  } else if (row.cgal.status == CgalMeshMeasurement::Status::skipped && !row.cgal.note.empty()) {
    notes += (notes.empty() ? "" : "; ") + std::string("CGAL skipped: ") + row.cgal.note;
  }
  std::printf("%-14s %6zu | %8s %8s %8s %6s %6s %7s | %8s %6s | %9s %8s %6s %6s | %9s %8s %6s %6s | %s\n",
              row.name.c_str(), row.atoms, c[0].c_str(), c[1].c_str(), c[2].c_str(), c[3].c_str(), c[4].c_str(),
              c[5].c_str(), c[6].c_str(), c[7].c_str(), c[8].c_str(), c[9].c_str(), c[10].c_str(), c[11].c_str(),
              c[12].c_str(), c[13].c_str(), c[14].c_str(), c[15].c_str(), notes.c_str());
  std::fflush(stdout);
}

// Goals of the meshing table. A goal over "every molecule" is met only when every molecule of
// the run was measured; a goal about one molecule is not checked when it is not in the run.
struct MeshGoals {
  GoalCheck min_angle, floor_ratio, small, rate, large;
};

MeshGoals check_mesh_goals(const std::vector<MeshRow>& rows) {
  MeshGoals goals;
  char text[200];
  {
    double worst = HUGE_VAL, worst_ratio = 0.0;
    std::string worst_name, worst_ratio_name, missing;
    std::size_t measured = 0;
    for (const MeshRow& row : rows) {
      if (row.ours.status != RubMeasurement::Status::ok) {
        missing += " " + row.name;
        continue;
      }
      ++measured;
      if (row.ours.result.quality.min_angle < worst) {
        worst = row.ours.result.quality.min_angle;
        worst_name = row.name;
      }
      if (floor_ratio(row) > worst_ratio) {
        worst_ratio = floor_ratio(row);
        worst_ratio_name = row.name;
      }
    }
    goals.min_angle.checked = goals.floor_ratio.checked = measured > 0;
    goals.min_angle.met = measured > 0 && missing.empty() && worst >= kGoalMinAngle;
    goals.floor_ratio.met = measured > 0 && missing.empty() && worst_ratio <= kGoalFloorRatio;
    std::snprintf(text, sizeof text, "smallest %.2f deg (%s) over %zu molecules", worst, worst_name.c_str(),
                  measured);
    goals.min_angle.detail = measured ? text : "no molecule meshed";
    std::snprintf(text, sizeof text, "largest mesh/floor %.2fx (%s) over %zu molecules", worst_ratio,
                  worst_ratio_name.c_str(), measured);
    goals.floor_ratio.detail = measured ? text : "no molecule meshed";
    if (!missing.empty()) {
      goals.min_angle.detail += "; not meshed:" + missing;
      goals.floor_ratio.detail += "; not meshed:" + missing;
    }
  }
  goals.small.detail = std::string(kGoalSmallMolecule) + " not in this run";
  goals.large.detail = std::string(kGoalLargeMolecule) + " not in this run";
  goals.rate.detail = "no mesh of >= 200,000 triangles in this run";
  std::string rate_detail;
  for (const MeshRow& row : rows) {
    if (row.name == kGoalSmallMolecule || row.name == kGoalLargeMolecule) {
      GoalCheck& goal = row.name == kGoalSmallMolecule ? goals.small : goals.large;
      goal.checked = true;
      if (row.ours.status != RubMeasurement::Status::ok) {
        goal.met = false;
        goal.detail = row.name + ": " + (row.ours.note.empty() ? "not meshed" : row.ours.note);
        continue;
      }
      const RubChildResult& r = row.ours.result;
      if (row.name == kGoalSmallMolecule) {
        goal.met = pipeline_seconds(r) < kGoalSmallSeconds;
        std::snprintf(text, sizeof text, "%s model + topology + mesh %.3f s (mesh alone %.3f s)", row.name.c_str(),
                      pipeline_seconds(r), r.seconds_mesh);
      } else {
        goal.met = pipeline_seconds(r) < kGoalMeshLargeSeconds && r.peak_mb <= kGoalMeshLargeMb;
        std::snprintf(text, sizeof text, "%s model + topology + mesh %.2f s, peak %.0f MB", row.name.c_str(),
                      pipeline_seconds(r), r.peak_mb);
      }
      goal.detail = text;
    }
    // Meshing rate, judged on every mesh at least as large as the goal's: the time scaled to
    // 200,000 triangles.
    if (row.ours.status == RubMeasurement::Status::ok && row.ours.result.quality.triangles >= kGoalRateTriangles) {
      const RubChildResult& r = row.ours.result;
      const double scaled = pipeline_seconds(r) * kGoalRateTriangles / static_cast<double>(r.quality.triangles);
      if (!goals.rate.checked) goals.rate.met = true;
      goals.rate.checked = true;
      goals.rate.met = goals.rate.met && scaled < kGoalRateSeconds;
      std::snprintf(text, sizeof text, "%s%s %.2f s per 200,000 triangles (%zu in %.2f s)",
                    rate_detail.empty() ? "" : "; ", row.name.c_str(), scaled, r.quality.triangles,
                    pipeline_seconds(r));
      rate_detail += text;
    }
  }
  if (goals.rate.checked) goals.rate.detail = rate_detail;
  return goals;
}

void print_mesh_goals(const MeshGoals& g) {
  std::printf("\ngoals (RUB mesher; 'total' = model + topology + mesh):\n");
  std::printf("  min angle >= %g deg on every molecule: %s -- %s\n", kGoalMinAngle, verdict(g.min_angle),
              g.min_angle.detail.c_str());
  std::printf("  mesh time within %gx of the Delaunay floor on every molecule: %s -- %s\n", kGoalFloorRatio,
              verdict(g.floor_ratio), g.floor_ratio.detail.c_str());
  std::printf("  %s total under %g s: %s -- %s\n", kGoalSmallMolecule, kGoalSmallSeconds, verdict(g.small),
              g.small.detail.c_str());
  std::printf("  a 200,000-triangle mesh under %g s: %s -- %s\n", kGoalRateSeconds, verdict(g.rate),
              g.rate.detail.c_str());
  std::printf("  %s total under %g s within %g MB: %s -- %s\n", kGoalLargeMolecule, kGoalMeshLargeSeconds,
              kGoalMeshLargeMb, verdict(g.large), g.large.detail.c_str());
}

Json quality_json(const Quality& q) {
  return Json{{"triangles", q.triangles}, {"min_angle_deg", q.min_angle}, {"angles_below_20_percent", q.below_20_percent}};
}

template <class Result>
Json status_json(const BasicMeasurement<Result>& m) {
  static const char* const names[] = {"ok", "failed", "skipped"};
  Json j{{"status", names[static_cast<int>(m.status)]}};
  if (!m.note.empty()) j["note"] = m.note;
  return j;
}

Json mesh_row_json(const MeshRow& row) {
  Json j{{"molecule", row.name}, {"path", row.path}, {"atoms", row.atoms}};
  if (!row.read_error.empty()) {
    j["read_error"] = row.read_error;
    return j;
  }
  Json ours = status_json(row.ours);
  if (row.ours.status == RubMeasurement::Status::ok) {
    const RubChildResult& r = row.ours.result;
    ours["seconds_model"] = r.seconds_model;
    ours["seconds_topology"] = r.seconds_topology;
    ours["seconds_mesh"] = r.seconds_mesh;
    ours["seconds_mesh_delaunay_insertion"] = r.seconds_mesh_delaunay;
    ours["seconds_total"] = pipeline_seconds(r);
    ours["peak_memory_mb"] = r.peak_mb;
    ours["baseline_memory_mb"] = r.baseline_mb;
    ours["vertices"] = r.vertices;
    ours["shells"] = r.shells;
    ours["quality"] = quality_json(r.quality);
    ours["delaunay_floor_seconds"] = r.seconds_floor;
    ours["mesh_over_floor"] = floor_ratio(row);
  }
  j["rub"] = ours;
  Json cgal = status_json(row.cgal);
  if (row.cgal.status != CgalMeshMeasurement::Status::skipped && row.cgal.result.steps >= 0) {
    const CgalMeshChildResult& g = row.cgal.result;
    cgal["seconds_skin_surface_3"] = g.seconds_build;
    cgal["peak_memory_mb"] = g.peak_mb;
    Json steps = Json::array();
    for (int step = 0; step <= g.steps; ++step) {
      Json s = quality_json(g.quality[step]);
      s["subdivisions"] = step;
      s["seconds_total"] = g.seconds[step];
      steps.push_back(s);
    }
    cgal["steps"] = steps;
  }
  j["cgal_skin_mesh"] = cgal;
  return j;
}

// The options of the tables that mesh the surface (--mesh, --volume), for their JSON.
Json meshing_options_json(const BenchOptions& options) {
  return Json{{"directory", options.directory},
              {"probe", options.probe},
              {"shrink", options.shrink},
              {"mesher", skinmesh::apps::mesher_options_json(options.rub)},
              {"repeat", options.repeat},
              {"skip_cgal", options.skip_cgal},
              {"cgal_max_atoms", options.cgal_max_atoms},
              {"cgal_timeout_seconds", options.cgal_timeout},
              {"memory_limit_mb", options.memory_limit_mb}};
}

void write_mesh_json_report(const BenchOptions& options, const std::vector<MeshRow>& rows) {
  if (options.json_path.empty()) return;
  Json table = Json::array();
  for (const MeshRow& row : rows) table.push_back(mesh_row_json(row));
  const MeshGoals g = check_mesh_goals(rows);
  Json bench_options = meshing_options_json(options);
  bench_options["mesh_timeout_seconds"] = options.mesh_timeout;
  const Json json{{"program", kProgram},
                  {"version", SKINMESH_VERSION},
                  {"mode", "mesh"},
                  {"options", bench_options},
                  {"rows", table},
                  {"goals",
                   {{"min_angle_19_5", goal_json(g.min_angle)},
                    {"within_4x_delaunay_floor", goal_json(g.floor_ratio)},
                    {"1hpv_under_3s", goal_json(g.small)},
                    {"200k_triangles_under_5s", goal_json(g.rate)},
                    {"achbp_under_30s_4GB", goal_json(g.large)}}}};
  write_json_file(options.json_path, json);
}

int run_mesh_bench(const BenchOptions& options) {
  std::vector<fs::path> paths;
  for (const std::string& given : options.molecules) paths.push_back(resolve_molecule(given, options.directory));
  skinmesh::surface::validate(options.rub);  // fail before any child runs
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s --mesh: probe %g A, shrink %g, epsilon %g, gamma %g, placement factor %g, scaffold %s, "
              "repeat %d (fastest kept); each "
              "construction in its own process, MB = its peak RSS\n"
              "RUB mesh = rub_mesh() alone, total = SkinModel + topology + rub_mesh(); Delaunay floor = "
              "CGAL Delaunay_triangulation_3 of our final samples (bulk insertion), ratio = mesh / floor;\n"
              "CGAL = Skin_surface_3 + mesh_skin_surface_3 + n subdivision steps (make_skin_surface_mesh_3), "
              "on the same balls; min = minimum angle (deg), <20%% = share of angles below 20 deg\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.rub.epsilon, options.rub.gamma,
              options.rub.placement_factor, options.rub.scaffold ? "on" : "off", options.repeat);
  print_mesh_header();
  std::vector<MeshRow> rows;
  for (const fs::path& path : paths) {
    rows.push_back(measure_mesh_molecule(path, options, progress));
    print_mesh_row(rows.back());
    write_mesh_json_report(options, rows);
  }
  print_mesh_goals(check_mesh_goals(rows));
  const bool all_meshed = std::all_of(rows.begin(), rows.end(), [](const MeshRow& row) {
    return row.read_error.empty() && row.ours.status == RubMeasurement::Status::ok;
  });
  return all_meshed ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// --volume: the volume-backend table.
//
// Per molecule, the RUB surface is meshed once, here in the parent (SkinModel, topology,
// rub_mesh; timed); then each backend meshes the domain around that surface in its own child,
// one after the other (never at the same time), with the same VolumeParameters: the defaults,
// only the backend differs. The volume stage runs each backend in a grandchild of its own
// (TetGen in one more); their peak memory is counted through RUSAGE_CHILDREN. The backends and
// their order are the stage's table (skinmesh::volume::backends()).

const std::vector<std::string> kDefaultVolumeMolecules = {"2lzt", "1a63", "actin-dimer"};

skinmesh::volume::Backend volume_backend(std::size_t k) { return skinmesh::volume::backends()[k].id; }
const char* volume_backend_name(std::size_t k) { return skinmesh::volume::backends()[k].name; }
std::size_t volume_backend_count() { return skinmesh::volume::backends().size(); }

// One TargetCheck, and one backend phase, in fixed-size form.
struct VolumeTarget {
  char name[24] = {};
  double target = 0, achieved = 0;  // achieved: the worst value in the mesh
  int met = 0;
  std::size_t violating_tets = 0, violating_at_surface = 0, violating_all_surface = 0;
};
struct VolumePhase {
  char name[64] = {};
  double seconds = 0;
};

struct VolumeChildResult {
  int ok = 0;
  double seconds_domain = 0, seconds_backend = 0, seconds_checks = 0;
  double seconds_total = 0;  // wall time of mesh_volume()
  double peak_mb = 0, baseline_mb = 0;
  std::size_t tets = 0, vertices = 0;
  double min_dihedral = 0, max_dihedral = 0, radius_edge_max = 0;  // degrees, degrees, ratio
  std::size_t below_5 = 0, below_10 = 0, below_15 = 0, above_165 = 0, nonpositive = 0;
  int surface_exact = 0;
  std::size_t surface_triangles = 0, triangles_missing = 0, triangles_wrong_sides = 0;
  std::size_t extra_interface_faces = 0, surface_points_moved = 0, surface_steiner_points = 0;
  int target_count = 0, phase_count = 0;
  VolumeTarget targets[4];
  VolumePhase phases[8];
  char settings[240] = {};  // the backend's settings, e.g. TetGen's switches
  char message[400] = {};
};
static_assert(std::is_trivially_copyable_v<VolumeChildResult>);
using VolumeMeasurement = BasicMeasurement<VolumeChildResult>;

struct VolumeRow {
  std::string name;
  std::string path;
  std::size_t atoms = 0;
  std::string read_error;     // the molecule could not be read
  std::string surface_error;  // or its surface could not be meshed
  double seconds_surface = 0;  // SkinModel + topology + rub_mesh, in the parent
  std::size_t surface_triangles = 0, surface_vertices = 0, shells = 0;
  std::vector<VolumeMeasurement> runs = std::vector<VolumeMeasurement>(volume_backend_count());  // per backend
};

// Peak RSS of this process or of its largest finished child (TetGen's), MB.
double peak_memory_with_children_mb() {
  rusage usage{};
  const double children =
      getrusage(RUSAGE_CHILDREN, &usage) == 0 ? static_cast<double>(usage.ru_maxrss) / 1024.0 : 0.0;
  return std::max(skinmesh::apps::peak_memory_mb(), children);
}

void mesh_volume_child(const skinmesh::surface::RubResult& surface,
                       const skinmesh::volume::VolumeParameters& params, VolumeChildResult& result) {
  Stopwatch clock;
  const skinmesh::volume::VolumeResult v = skinmesh::volume::mesh_volume(surface, params);
  result.seconds_total = clock.seconds();
  result.peak_mb = peak_memory_with_children_mb();
  result.seconds_domain = v.seconds_domain;
  result.seconds_backend = v.seconds_backend;
  result.seconds_checks = v.seconds_checks;
  const skinmesh::volume::QualityReport& q = v.quality;
  result.tets = q.tets;
  result.vertices = q.vertices;
  result.min_dihedral = q.min_dihedral.min;
  result.max_dihedral = q.max_dihedral.max;
  result.radius_edge_max = q.radius_edge.max;
  result.below_5 = q.dihedral_below_5;
  result.below_10 = q.dihedral_below_10;
  result.below_15 = q.dihedral_below_15;
  result.above_165 = q.dihedral_above_165;
  result.nonpositive = q.nonpositive_volumes;
  const skinmesh::volume::ConformityReport& c = v.conformity;
  result.surface_exact = c.surface_exact;
  result.surface_triangles = c.surface_triangles;
  result.triangles_missing = c.triangles_missing;
  result.triangles_wrong_sides = c.triangles_wrong_sides;
  result.extra_interface_faces = c.extra_interface_faces;
  result.surface_points_moved = c.surface_points_moved;
  result.surface_steiner_points = c.surface_steiner_points;
  for (const skinmesh::volume::TargetCheck& t : v.targets) {
    if (result.target_count == static_cast<int>(std::size(result.targets))) break;
    VolumeTarget& out = result.targets[result.target_count++];
    std::snprintf(out.name, sizeof out.name, "%s", t.name.c_str());
    out.target = t.target;
    out.achieved = t.achieved;
    out.met = t.met;
    out.violating_tets = t.violating_tets;
    out.violating_at_surface = t.violating_at_surface;
    out.violating_all_surface = t.violating_all_surface;
  }
  for (const auto& [name, seconds] : v.backend_phases) {
    if (result.phase_count == static_cast<int>(std::size(result.phases))) break;
    VolumePhase& out = result.phases[result.phase_count++];
    std::snprintf(out.name, sizeof out.name, "%s", name.c_str());
    out.seconds = seconds;
  }
  std::snprintf(result.settings, sizeof result.settings, "%s", v.backend_settings.c_str());
}

// Fastest run of each timing, the largest memory; the meshes are the same in every run.
void merge_volume(VolumeMeasurement& best, const VolumeMeasurement& next) {
  if (!both_succeeded(best, next)) return;
  VolumeChildResult& b = best.result;
  const VolumeChildResult& n = next.result;
  b.seconds_domain = std::min(b.seconds_domain, n.seconds_domain);
  b.seconds_backend = std::min(b.seconds_backend, n.seconds_backend);
  b.seconds_checks = std::min(b.seconds_checks, n.seconds_checks);
  b.seconds_total = std::min(b.seconds_total, n.seconds_total);
  b.peak_mb = std::max(b.peak_mb, n.peak_mb);
}

// Backend k over the first backend of the table (TetGen, the default) of one figure; NaN
// unless both runs finished.
template <class Figure>
double backend_ratio(const VolumeRow& row, std::size_t k, Figure figure) {
  const VolumeMeasurement &first = row.runs[0], &other = row.runs[k];
  if (first.status != VolumeMeasurement::Status::ok || other.status != VolumeMeasurement::Status::ok) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return static_cast<double>(figure(other.result)) / std::max(static_cast<double>(figure(first.result)), 1e-9);
}
double tets_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.tets; });
}
double backend_seconds_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.seconds_backend; });
}
double total_seconds_ratio(const VolumeRow& row, std::size_t k) {
  return backend_ratio(row, k, [](const VolumeChildResult& r) { return r.seconds_total; });
}


// Reads the molecule and meshes its surface in this process; false (with the row's error
// set) when either fails.
bool mesh_row_surface(const fs::path& path, const BenchOptions& options, Progress& progress, VolumeRow& row,
                      skinmesh::surface::RubResult& surface) {
  skinmesh::io::Molecule molecule;
  if (!read_row_molecule(path, row, molecule)) return false;
  const Balls balls = balls_of(molecule);
  progress.begin(row.name + ": surface (SkinModel, topology, RUB mesher)");
  try {
    const Stopwatch clock;
    const skinmesh::surface::SkinModel model(balls.centres, balls.atom_radii,
                                             skinmesh::surface::SkinParameters{options.probe, options.shrink});
    const skinmesh::surface::SkinTopology topology = skinmesh::surface::compute_topology(model);
    surface = skinmesh::surface::rub_mesh(model, topology, options.rub);
    row.seconds_surface = clock.seconds();
  } catch (const std::exception& e) {
    row.surface_error = e.what();
  }
  progress.end();
  // The model is gone: give its pages back, so the children do not start with them counted
  // in their resident set. The retained triangulation stays, for the backends that use it.
  malloc_trim(0);
  row.surface_triangles = surface.mesh.triangles.size();
  row.surface_vertices = surface.mesh.vertices.size();
  row.shells = surface.mesh.shells.size();
  return row.surface_error.empty();
}

void measure_volume_backend(const skinmesh::surface::RubResult& surface, std::size_t k,
                            const BenchOptions& options, Progress& progress, VolumeRow& row) {
  const skinmesh::volume::Backend backend = volume_backend(k);
  const bool cgal = backend == skinmesh::volume::Backend::cgal;
  VolumeMeasurement& m = row.runs[k];
  if (cgal && options.skip_cgal) {
    m.note = "--skip-cgal";
    return;
  }
  if (cgal && row.atoms > options.cgal_max_atoms) {
    m.note = std::to_string(row.atoms) + " atoms > --cgal-max-atoms";
    return;
  }
  skinmesh::volume::VolumeParameters params;
  params.backend = backend;
  progress.begin(row.name + ": volume, " + skinmesh::volume::to_string(backend));
  const ChildWork<VolumeChildResult> work = [&](VolumeChildResult& r, const Checkpoint&) {
    mesh_volume_child(surface, params, r);
  };
  // The time limit only for CGAL (--cgal-timeout); the backend's own process dies with the
  // child stopped by it (isolated_call.cpp).
  const ChildLimits limits{cgal ? options.cgal_timeout : 0U, options.memory_limit_mb};
  m = run_repeated(work, options.repeat, limits, merge_volume);
  progress.end();
}

void print_volume_header() {
  std::printf("%-12s %6s %8s %7s | %-7s %9s %8s %10s %8s %6s | %6s %6s %6s %6s %6s %6s %6s | %5s | %s\n",
              "molecule", "atoms", "surf(s)", "tris", "backend", "tets", "verts", "backend(s)", "total(s)", "MB", "min",
              "max", "RE", "<5", "<10", "<15", ">165", "exact", "missed targets / notes");
}

// "radius_edge > 1.5: 162 tets (worst 2.205, 150 at the surface)" per missed target.
std::string missed_targets(const VolumeChildResult& r) {
  std::string text;
  for (int i = 0; i < r.target_count; ++i) {
    const VolumeTarget& t = r.targets[i];
    if (t.met) continue;
    const bool lower_bound = std::strcmp(t.name, "min_dihedral") == 0;
    char line[200];
    std::snprintf(line, sizeof line, "%s%s %s %g: %zu tets (worst %.4g, %zu at the surface)", text.empty() ? "" : "; ",
                  t.name, lower_bound ? "<" : ">", t.target, t.violating_tets, t.achieved, t.violating_at_surface);
    text += line;
  }
  return text.empty() ? "none" : text;
}

void print_volume_run(const VolumeRow& row, std::size_t k) {
  const VolumeMeasurement& m = row.runs[k];
  std::string c[14];
  for (std::string& s : c) s = "-";
  std::string notes;
  if (m.status == VolumeMeasurement::Status::ok) {
    const VolumeChildResult& r = m.result;
    c[0] = integer_text(r.tets);
    c[1] = integer_text(r.vertices);
    c[2] = decimal(r.seconds_backend, 2);
    c[3] = decimal(r.seconds_total, 2);
    c[4] = decimal(r.peak_mb, 0);
    c[5] = decimal(r.min_dihedral, 2);
    c[6] = decimal(r.max_dihedral, 2);
    c[7] = decimal(r.radius_edge_max, 3);
    c[8] = integer_text(r.below_5);
    c[9] = integer_text(r.below_10);
    c[10] = integer_text(r.below_15);
    c[11] = integer_text(r.above_165);
    c[12] = r.surface_exact ? "yes" : "NO";
    notes = missed_targets(r);
    if (!r.surface_exact) {
      notes += "; surface: " + integer_text(r.triangles_missing) + " missing, " +
               integer_text(r.triangles_wrong_sides) + " wrong sides, " + integer_text(r.surface_steiner_points) +
               " Steiner points";
    }
    if (r.nonpositive > 0) notes += "; " + integer_text(r.nonpositive) + " tets of volume <= 0";
  } else if (m.status == VolumeMeasurement::Status::failed) {
    c[0] = "FAIL";
    notes = m.note;
  } else {
    notes = "skipped: " + m.note;
  }
  std::printf("%-12s %6zu %8.2f %7zu | %-7s %9s %8s %10s %8s %6s | %6s %6s %6s %6s %6s %6s %6s | %5s | %s\n",
              row.name.c_str(), row.atoms, row.seconds_surface, row.surface_triangles,
              volume_backend_name(k), c[0].c_str(), c[1].c_str(), c[2].c_str(),
              c[3].c_str(), c[4].c_str(), c[5].c_str(), c[6].c_str(), c[7].c_str(), c[8].c_str(), c[9].c_str(),
              c[10].c_str(), c[11].c_str(), c[12].c_str(), notes.c_str());
  std::fflush(stdout);
}

std::string ratio_text(double value, int digits) { return std::isnan(value) ? "-" : decimal(value, digits); }

void print_volume_ratios(const VolumeRow& row) {
  for (std::size_t k = 1; k < volume_backend_count(); ++k) {
    std::printf("%-12s %s/%s: tets %s, backend time %s, total time %s\n", row.name.c_str(), volume_backend_name(k),
                volume_backend_name(0), ratio_text(tets_ratio(row, k), 2).c_str(),
                ratio_text(backend_seconds_ratio(row, k), 1).c_str(),
                ratio_text(total_seconds_ratio(row, k), 1).c_str());
  }
  std::fflush(stdout);
}

// What the volume stage promises, checked over the run: the molecular surface kept exactly,
// and the quality targets (reported when missed, never hidden). There is no speed goal.
struct VolumeChecks {
  GoalCheck exact, targets;
};

VolumeChecks check_volume(const std::vector<VolumeRow>& rows) {
  VolumeChecks checks;
  std::size_t runs = 0, exact = 0, met = 0;
  std::string not_exact, missed, missing;
  for (const VolumeRow& row : rows) {
    for (std::size_t k = 0; k < volume_backend_count(); ++k) {
      const std::string name = row.name + "/" + volume_backend_name(k);
      const VolumeMeasurement& m = row.runs[k];
      if (m.status != VolumeMeasurement::Status::ok) {
        missing += " " + name;
        continue;
      }
      ++runs;
      const bool all_met = std::all_of(m.result.targets, m.result.targets + m.result.target_count,
                                       [](const VolumeTarget& t) { return t.met != 0; });
      if (m.result.surface_exact) {
        ++exact;
      } else {
        not_exact += " " + name;
      }
      if (all_met) {
        ++met;
      } else {
        missed += " " + name;
      }
    }
  }
  checks.exact.checked = checks.targets.checked = runs > 0;
  checks.exact.met = runs > 0 && missing.empty() && exact == runs;
  checks.targets.met = runs > 0 && missing.empty() && met == runs;
  checks.exact.detail = std::to_string(exact) + " of " + std::to_string(runs) + " meshes exact";
  if (!not_exact.empty()) checks.exact.detail += "; not exact:" + not_exact;
  checks.targets.detail = std::to_string(met) + " of " + std::to_string(runs) + " meshes meet every target";
  if (!missed.empty()) checks.targets.detail += "; missed by:" + missed;
  if (!missing.empty()) {
    checks.exact.detail += "; not meshed:" + missing;
    checks.targets.detail += "; not meshed:" + missing;
  }
  return checks;
}

void print_volume_checks(const VolumeChecks& checks, const std::vector<VolumeRow>& rows) {
  std::printf("\nchecks (volume stage; there is no speed goal for it):\n");
  std::printf("  molecular surface kept exactly by every backend on every molecule: %s -- %s\n",
              verdict(checks.exact), checks.exact.detail.c_str());
  std::printf("  quality targets met by every backend on every molecule: %s -- %s\n", verdict(checks.targets),
              checks.targets.detail.c_str());
  // The settings each backend used, from its first finished run (the same on every molecule).
  for (std::size_t k = 0; k < volume_backend_count(); ++k) {
    for (const VolumeRow& row : rows) {
      if (row.runs[k].status != VolumeMeasurement::Status::ok) continue;
      std::printf("%s settings: %s\n", volume_backend_name(k), row.runs[k].result.settings);
      break;
    }
  }
}

Json volume_run_json(const VolumeMeasurement& m) {
  Json j = status_json(m);
  if (m.status != VolumeMeasurement::Status::ok) return j;
  const VolumeChildResult& r = m.result;
  j["settings"] = r.settings;
  j["seconds_domain"] = r.seconds_domain;
  j["seconds_backend"] = r.seconds_backend;
  j["seconds_checks"] = r.seconds_checks;
  j["seconds_total"] = r.seconds_total;
  Json phases = Json::object();
  for (int i = 0; i < r.phase_count; ++i) phases[r.phases[i].name] = r.phases[i].seconds;
  j["backend_phases"] = phases;
  j["peak_memory_mb"] = r.peak_mb;
  j["baseline_memory_mb"] = r.baseline_mb;
  j["tets"] = r.tets;
  j["vertices"] = r.vertices;
  j["quality"] = Json{{"min_dihedral_deg", r.min_dihedral},
                      {"max_dihedral_deg", r.max_dihedral},
                      {"radius_edge_max", r.radius_edge_max},
                      {"tets_dihedral_below_5", r.below_5},
                      {"tets_dihedral_below_10", r.below_10},
                      {"tets_dihedral_below_15", r.below_15},
                      {"tets_dihedral_above_165", r.above_165},
                      {"nonpositive_volumes", r.nonpositive}};
  j["conformity"] = Json{{"surface_exact", r.surface_exact != 0},
                         {"surface_triangles", r.surface_triangles},
                         {"triangles_missing", r.triangles_missing},
                         {"triangles_wrong_sides", r.triangles_wrong_sides},
                         {"extra_interface_faces", r.extra_interface_faces},
                         {"surface_points_moved", r.surface_points_moved},
                         {"surface_steiner_points", r.surface_steiner_points}};
  Json targets = Json::array();
  for (int i = 0; i < r.target_count; ++i) {
    const VolumeTarget& t = r.targets[i];
    targets.push_back(Json{{"name", t.name},
                           {"target", t.target},
                           {"achieved", t.achieved},
                           {"met", t.met != 0},
                           {"violating_tets", t.violating_tets},
                           {"violating_at_surface", t.violating_at_surface},
                           {"violating_all_vertices_on_surface", t.violating_all_surface}});
  }
  j["targets"] = targets;
  return j;
}

Json nullable(double value) { return std::isnan(value) ? Json(nullptr) : Json(value); }

Json volume_row_json(const VolumeRow& row) {
  Json j{{"molecule", row.name}, {"path", row.path}, {"atoms", row.atoms}};
  if (!row.read_error.empty()) {
    j["read_error"] = row.read_error;
    return j;
  }
  j["surface"] = Json{{"seconds", row.seconds_surface},
                      {"triangles", row.surface_triangles},
                      {"vertices", row.surface_vertices},
                      {"shells", row.shells}};
  if (!row.surface_error.empty()) {
    j["surface"]["error"] = row.surface_error;
    return j;
  }
  for (std::size_t k = 0; k < volume_backend_count(); ++k) {
    j[volume_backend_name(k)] = volume_run_json(row.runs[k]);
  }
  for (std::size_t k = 1; k < volume_backend_count(); ++k) {
    j[std::string(volume_backend_name(k)) + "_over_" + volume_backend_name(0)] =
        Json{{"tets", nullable(tets_ratio(row, k))},
             {"seconds_backend", nullable(backend_seconds_ratio(row, k))},
             {"seconds_total", nullable(total_seconds_ratio(row, k))}};
  }
  return j;
}

void write_volume_json_report(const BenchOptions& options, const std::vector<VolumeRow>& rows) {
  if (options.json_path.empty()) return;
  Json table = Json::array();
  for (const VolumeRow& row : rows) table.push_back(volume_row_json(row));
  Json volume_params = skinmesh::volume::parameters_json(skinmesh::volume::VolumeParameters{});
  volume_params.erase("backend");  // every backend, one after the other
  const VolumeChecks checks = check_volume(rows);
  Json bench_options = meshing_options_json(options);
  bench_options["volume_parameters"] = volume_params;
  const Json json{{"program", kProgram},
                  {"version", SKINMESH_VERSION},
                  {"mode", "volume"},
                  {"options", bench_options},
                  {"rows", table},
                  {"checks", {{"surface_exact", goal_json(checks.exact)}, {"targets_met", goal_json(checks.targets)}}}};
  write_json_file(options.json_path, json);
}

int run_volume_bench(const BenchOptions& options) {
  std::vector<fs::path> paths;
  for (const std::string& given : options.molecules) paths.push_back(resolve_molecule(given, options.directory));
  skinmesh::surface::validate(options.rub);  // fail before any work
  const skinmesh::volume::VolumeParameters defaults;
  Progress progress(kProgram, options.quiet);
  std::printf("%s %s --volume: probe %g A, shrink %g, epsilon %g, gamma %g, placement factor %g, scaffold %s, "
              "repeat %d (fastest kept); the surface "
              "is meshed once in this process (surf = SkinModel + topology + rub_mesh), then each backend in its own "
              "process, one after the other\n"
              "same targets for every backend (VolumeParameters defaults): radius-edge %g, min dihedral %g deg, "
              "grading %g, cavities %s, outer boundary %s\n"
              "backend = the backend's own step, total = mesh_volume() (domain + backend + checks); MB = peak RSS of "
              "the backend's processes (the volume stage runs each backend in a child), the parent's pages at fork included;\n"
              "min/max = smallest/largest dihedral angle (deg), RE = largest radius-edge ratio, <5 <10 <15 >165 = "
              "tets with a dihedral angle below/above that (deg); exact = molecular surface kept exactly\n\n",
              kProgram, SKINMESH_VERSION, options.probe, options.shrink, options.rub.epsilon, options.rub.gamma,
              options.rub.placement_factor, options.rub.scaffold ? "on" : "off", options.repeat, defaults.radius_edge, defaults.min_dihedral, defaults.grading,
              skinmesh::volume::to_string(defaults.cavities), skinmesh::volume::to_string(defaults.outer_shape));
  print_volume_header();
  std::vector<VolumeRow> rows;
  for (const fs::path& path : paths) {
    rows.emplace_back();
    VolumeRow& row = rows.back();
    skinmesh::surface::RubResult surface;
    if (!mesh_row_surface(path, options, progress, row, surface)) {
      std::printf("%-12s %s: %s\n", row.name.c_str(), row.read_error.empty() ? "surface failed" : "cannot read",
                  row.read_error.empty() ? row.surface_error.c_str() : row.read_error.c_str());
      std::fflush(stdout);
      write_volume_json_report(options, rows);
      continue;
    }
    for (std::size_t k = 0; k < volume_backend_count(); ++k) {
      measure_volume_backend(surface, k, options, progress, row);
      print_volume_run(row, k);
      write_volume_json_report(options, rows);  // a stopped run still leaves its figures
    }
    print_volume_ratios(row);
  }
  print_volume_checks(check_volume(rows), rows);
  const bool all_meshed = std::all_of(rows.begin(), rows.end(), [](const VolumeRow& row) {
    return row.read_error.empty() && row.surface_error.empty() &&
           std::none_of(std::begin(row.runs), std::end(row.runs), [](const VolumeMeasurement& m) {
             return m.status == VolumeMeasurement::Status::failed;
           });
  });
  return all_meshed ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------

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
  mesh->excludes(volume);
  skinmesh::apps::add_mesher_options(app, options.rub);  // --mesh, --volume
  app.add_option("--mesh-timeout", options.mesh_timeout,
                 "--mesh: stop our mesher after this many seconds (0 = no limit)")
      ->capture_default_str();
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
  BenchOptions options;
  add_bench_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (options.volume && app.get_option("MOLECULE")->count() == 0) options.molecules = kDefaultVolumeMolecules;
  try {
    if (options.volume) return run_volume_bench(options);
    return options.mesh ? run_mesh_bench(options) : run_bench(options);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": error: " << e.what() << '\n';
    return 2;
  }
}
