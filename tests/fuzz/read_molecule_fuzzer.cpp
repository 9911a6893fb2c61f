// libFuzzer target for one molecule reader, chosen at compile time by SKINMESH_FUZZ_FILE_NAME
// (e.g. "input.pqr", "input.pqr.gz"): the input bytes are written to a file of that name and
// read with read_molecule(), which picks the reader from the name as it does for users.
//
// The reader's contract (read_molecule.hpp, molecule.hpp) is checked on every input: either a
// non-empty Molecule whose arrays agree in length and whose values are sane, or an InputError
// whose message starts with the file name and a line the input has. Anything else aborts, which
// libFuzzer reports as a finding with the input that caused it.
//
// The readers take paths and read through zlib's gzopen (plain and gzipped alike); a file in
// tmpfs per run tests exactly that path, at a few microseconds per run.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"

#ifndef SKINMESH_FUZZ_FILE_NAME
#error "SKINMESH_FUZZ_FILE_NAME must name the input file, e.g. \"input.pqr\""
#endif

namespace io = skinmesh::io;
namespace fs = std::filesystem;

namespace {

// Prints what broke the contract and aborts, so that libFuzzer keeps the input.
[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "contract broken: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Folder for the input file: tmpfs when there is one (no disk writes per run), one per process
// so that parallel fuzzing jobs do not share it; removed at exit.
const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path made = base / ("skinmesh-fuzz-" + std::to_string(getpid()));
    fs::create_directories(made);
    std::atexit([] { std::error_code ignored; fs::remove_all(dir, ignored); });
    return made;
  }();
  return dir;
}

void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (out == nullptr || std::fwrite(data, 1, size, out) != size || std::fclose(out) != 0)
    fail("cannot write the input to " + path);
}

// Lines in the input as a line reader counts them: a last line without '\n' counts too.
std::size_t line_count(const std::uint8_t* data, std::size_t size) {
  std::size_t lines = static_cast<std::size_t>(std::count(data, data + size, '\n'));
  return (size > 0 && data[size - 1] != '\n') ? lines + 1 : lines;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The Molecule half of the contract: atoms, one entry per atom in each array, finite
// coordinates and charges, radii in [0, max_radius], no two centres within the duplicate
// tolerance (checked pairwise for the small molecules fuzzing makes).
void check_molecule(const io::Molecule& m, const std::string& path, const io::ReadOptions& options) {
  const std::size_t n = m.size();
  if (n == 0) fail("an empty molecule was returned");
  if (m.radii.size() != n || m.atom_names.size() != n || m.elements.size() != n || m.residue_names.size() != n ||
      m.residue_numbers.size() != n || m.chains.size() != n || !(m.charges.empty() || m.charges.size() == n))
    fail("the arrays of the molecule differ in length");
  if (m.source != path) fail("source '" + m.source + "' is not the path read");
  if (m.format != "pqr" && m.format != "pdb" && m.format != "mmcif" && m.format != "xyzr")
    fail("unknown format '" + m.format + "'");
  for (std::size_t i = 0; i < n; ++i) {
    for (double c : m.positions[i])
      if (!std::isfinite(c)) fail("atom " + std::to_string(i) + " has a coordinate that is not finite");
    if (!(m.radii[i] >= 0 && m.radii[i] <= options.max_radius))
      fail("atom " + std::to_string(i) + " has radius " + std::to_string(m.radii[i]));
    if (!m.charges.empty() && !std::isfinite(m.charges[i]))
      fail("atom " + std::to_string(i) + " has a charge that is not finite");
  }
  if (n > 2000) return;
  const double tolerance2 = options.duplicate_tolerance * options.duplicate_tolerance;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (m.positions[i][k] - m.positions[j][k]) * (m.positions[i][k] - m.positions[j][k]);
      if (d2 < tolerance2) fail("atoms " + std::to_string(i) + " and " + std::to_string(j) + " were not merged");
    }
}

// The InputError half: it names the file, and a line the input has (0: no line applies).
// For gzipped input the lines are those of the decompressed text, which is not known here.
void check_error(const io::InputError& error, const std::string& path, const std::uint8_t* data, std::size_t size) {
  const std::string what = error.what();
  if (error.file() != path) fail("InputError names '" + error.file() + "', not the file read: " + what);
  const std::string prefix = error.line() == 0 ? path + ": " : path + ":" + std::to_string(error.line()) + ": ";
  if (what.compare(0, prefix.size(), prefix) != 0 || what.size() == prefix.size())
    fail("InputError message does not start with '" + prefix + "' and a text: " + what);
  // A read error may name the line after the last one read, hence the + 1.
  if (!ends_with(path, ".gz") && error.line() > line_count(data, size) + 1)
    fail("InputError names line " + std::to_string(error.line()) + " of an input of " +
         std::to_string(line_count(data, size)) + " lines: " + what);
}

// Reads the input file with options and checks the outcome against the contract.
void read_and_check(const std::string& path, const io::ReadOptions& options, const std::uint8_t* data,
                    std::size_t size) {
  try {
    check_molecule(io::read_molecule(path, options), path, options);
  } catch (const io::InputError& error) {
    check_error(error, path, data, size);
  } catch (const std::bad_alloc&) {
    fail("std::bad_alloc on an input of " + std::to_string(size) + " bytes");
  } catch (const std::exception& error) {
    fail(std::string("an exception other than InputError: ") + error.what());
  } catch (...) {
    fail("an exception that is not a std::exception");
  }
}

}  // namespace

// Any UBSan report is a finding, also when the target is run by hand without UBSAN_OPTIONS
// (scripts/fuzz.sh adds the suppressions of third-party headers, tests/fuzz/ubsan.supp).
extern "C" const char* __ubsan_default_options() { return "halt_on_error=1:print_stacktrace=1"; }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = (scratch_dir() / SKINMESH_FUZZ_FILE_NAME).string();
  write_input(path, data, size);
  read_and_check(path, io::ReadOptions{}, data, size);
  // The paths the defaults skip: waters kept, the second model, a coarse duplicate merge.
  io::ReadOptions other;
  other.keep_water = true;
  other.model = 2;
  other.duplicate_tolerance = 1.5;
  read_and_check(path, other, data, size);
  return 0;
}
