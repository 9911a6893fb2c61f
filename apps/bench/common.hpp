// What the three tables of skinmesh_bench share: its options, the molecules it runs, one
// measured construction run in a child process (volume's run_isolated), goal verdicts, and
// the pieces of its text and JSON output.
#pragma once

#include <cstddef>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "peak_memory.hpp"
#include "skinmesh/io/molecule.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/volume/isolated_call.hpp"

#ifndef SKINMESH_VERSION
#error "SKINMESH_VERSION must be defined by the build (apps/CMakeLists.txt)"
#endif

namespace skinmesh::bench {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;  // keys in the order written: program and version first

inline constexpr const char* kProgram = "skinmesh_bench";

struct BenchOptions {
  std::vector<std::string> molecules;
  std::string directory;  // where molecule names are looked up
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
  surface::RubParameters rub;  // the mesher options (mesher_options.hpp)
  unsigned mesh_timeout = 0;  // seconds for our mesher; 0 = no limit
  // --volume: the volume-backend table.
  bool volume = false;
  // --scaling: skinmesh surface at each of these thread counts.
  bool scaling = false;
  std::vector<int> threads_list = {1, 2};
};

// The tables; each returns the exit code (1 when a molecule could not be read or our side
// failed).
int run_model_bench(const BenchOptions& options);
int run_mesh_bench(const BenchOptions& options);
int run_volume_bench(const BenchOptions& options);
int run_scaling_bench(const BenchOptions& options);

// ---------------------------------------------------------------------------------------------
// One construction, measured in a child process.

// One measured construction as a table sees it. Result is the plain figures its child sends
// back (trivially copyable, with a baseline_mb: the peak RSS on entry, the parent's pages
// counted at fork).
template <class Result>
struct Measurement {
  static_assert(std::is_trivially_copyable_v<Result>);
  enum class Status { ok, failed, skipped } status = Status::skipped;
  std::string note;  // why it failed or was skipped
  // The figures; after a failure, those of the last checkpoint the child sent (if any).
  Result result;
};

// The work of a child: fills its result; may call checkpoint() after each finished stage, so
// that a child stopped in a later stage still reports the earlier ones.
using Checkpoint = std::function<void()>;
template <class Result>
using ChildWork = std::function<void(Result&, const Checkpoint&)>;

template <class Result>
std::string result_bytes(const Result& result) {
  return std::string(reinterpret_cast<const char*>(&result), sizeof result);
}

template <class Result>
Result result_from_bytes(const std::string& bytes) {
  Result result;
  if (bytes.size() == sizeof result) std::memcpy(&result, bytes.data(), sizeof result);
  return result;
}

// Runs the work once in a child process with these limits: a construction's peak memory is
// then its own, and a crash or timeout costs one table cell.
template <class Result>
Measurement<Result> measure_in_child(const ChildWork<Result>& work, const volume::IsolationLimits& limits) {
  using M = Measurement<Result>;
  M m;
  m.status = M::Status::failed;
  volume::IsolatedOutcome outcome;
  try {
    outcome = volume::run_isolated(
        [&](const volume::SendPartial& send_partial) {
          Result result;
          result.baseline_mb = apps::peak_memory_mb();
          work(result, [&] { send_partial(result_bytes(result)); });
          return result_bytes(result);
        },
        limits);
  } catch (const std::exception& e) {
    m.note = e.what();
    return m;
  }
  if (outcome.finished) {
    m.status = M::Status::ok;
    m.result = result_from_bytes<Result>(outcome.payload);
    return m;
  }
  if (outcome.has_partial) m.result = result_from_bytes<Result>(outcome.partial);
  m.note = outcome.error.empty() ? volume::describe_failure(outcome) : outcome.error;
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

// Runs the work `repeat` times (stopping at the first failure); merge(best, next) folds one
// more repetition into best.
template <class Result, class Merge>
Measurement<Result> measure_repeated(const ChildWork<Result>& work, int repeat,
                                     const volume::IsolationLimits& limits, Merge merge) {
  using M = Measurement<Result>;
  M best = measure_in_child(work, limits);
  for (int i = 1; i < repeat && best.status == M::Status::ok; ++i) merge(best, measure_in_child(work, limits));
  return best;
}

// ---------------------------------------------------------------------------------------------
// Molecules.

// The molecules of the options, each a file path when such a file exists, else a name looked
// up in options.directory. Throws std::runtime_error naming one that is neither, so a run
// fails before hours of work.
std::vector<fs::path> resolve_molecules(const BenchOptions& options);

// What every table's row says about its molecule.
struct RowMolecule {
  std::string name;
  std::string path;
  std::size_t atoms = 0;
  std::string read_error;  // non-empty when the file could not be read
};

// Fills row's name, path and atom count and reads the molecule; false (with read_error set)
// when the file cannot be read.
bool read_row_molecule(const fs::path& path, RowMolecule& row, io::Molecule& molecule);

// Why CGAL is not run on this row ("--skip-cgal", "N atoms > --cgal-max-atoms"), or "" when
// it is.
std::string cgal_skip_reason(const BenchOptions& options, const RowMolecule& row);

// ---------------------------------------------------------------------------------------------
// Goals and checks.

struct GoalCheck {
  bool checked = false;
  bool met = false;
  std::string detail;
};

// "MET", "NOT MET" or "NOT CHECKED".
const char* verdict(const GoalCheck& goal);

// ---------------------------------------------------------------------------------------------
// Output.

std::string decimal(double value, int digits);
std::string integer_text(std::size_t n);

Json goal_json(const GoalCheck& goal);

// {"status": "ok" | "failed" | "skipped", "note": ... when there is one}.
template <class Result>
Json status_json(const Measurement<Result>& m) {
  static const char* const names[] = {"ok", "failed", "skipped"};
  Json j{{"status", names[static_cast<int>(m.status)]}};
  if (!m.note.empty()) j["note"] = m.note;
  return j;
}

// The molecule part of a row's JSON: molecule, path, atoms (and read_error when there is one).
Json row_molecule_json(const RowMolecule& row);

// The options of the tables that mesh the surface (--mesh, --volume), for their JSON.
Json meshing_options_json(const BenchOptions& options);

// {"program", "version", "mode" (unless empty), "options", "rows", then the rest}.
Json report_json(const char* mode, Json options, Json rows);

// Writes the report when --json was given, atomically: a long run that is stopped leaves the
// figures of its last finished row, never half a file.
void write_json_report(const BenchOptions& options, const Json& report);

}  // namespace skinmesh::bench
