#include "common.hpp"

#include <cstdio>
#include <exception>
#include <stdexcept>

#include "mesher_options.hpp"
#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/io/surface_mesh_io.hpp"

namespace skinmesh::bench {

namespace {

// Suffixes tried, in order, when a molecule is given by name rather than by path.
const std::vector<std::string> kMoleculeSuffixes = {
    ".pqr", ".pdb", ".cif", ".mmcif", ".xyzr", ".pqr.gz", ".pdb.gz", ".cif.gz", ".xyzr.gz"};

std::string molecule_name(const fs::path& path) {
  std::string name = path.filename().string();
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
  return fs::path(name).stem().string();
}

fs::path resolve_molecule(const std::string& given, const std::string& directory) {
  if (fs::is_regular_file(given)) return given;
  for (const std::string& suffix : kMoleculeSuffixes) {
    const fs::path candidate = fs::path(directory) / (given + suffix);
    if (fs::is_regular_file(candidate)) return candidate;
  }
  throw std::runtime_error("no molecule file for '" + given + "' (tried it as a path and as " +
                           given + ".pqr/.pdb/.cif/.xyzr[.gz] in " + directory + ")");
}

}  // namespace

std::vector<fs::path> resolve_molecules(const BenchOptions& options) {
  std::vector<fs::path> paths;
  for (const std::string& given : options.molecules) paths.push_back(resolve_molecule(given, options.directory));
  return paths;
}

bool read_row_molecule(const fs::path& path, RowMolecule& row, io::Molecule& molecule) {
  row.name = molecule_name(path);
  row.path = path.string();
  try {
    molecule = io::read_molecule(row.path);
  } catch (const std::exception& e) {
    row.read_error = e.what();
    return false;
  }
  row.atoms = molecule.size();
  return true;
}

std::string cgal_skip_reason(const BenchOptions& options, const RowMolecule& row) {
  if (options.skip_cgal) return "--skip-cgal";
  if (row.atoms > options.cgal_max_atoms) return std::to_string(row.atoms) + " atoms > --cgal-max-atoms";
  return "";
}

const char* verdict(const GoalCheck& goal) {
  if (!goal.checked) return "NOT CHECKED";
  return goal.met ? "MET" : "NOT MET";
}

std::string decimal(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string integer_text(std::size_t n) { return std::to_string(n); }

Json goal_json(const GoalCheck& goal) {
  return Json{{"checked", goal.checked}, {"met", goal.met}, {"detail", goal.detail}};
}

Json row_molecule_json(const RowMolecule& row) {
  Json j{{"molecule", row.name}, {"path", row.path}, {"atoms", row.atoms}};
  if (!row.read_error.empty()) j["read_error"] = row.read_error;
  return j;
}

Json meshing_options_json(const BenchOptions& options) {
  return Json{{"directory", options.directory},
              {"probe", options.probe},
              {"shrink", options.shrink},
              {"mesher", apps::mesher_options_json(options.rub)},
              {"repeat", options.repeat},
              {"skip_cgal", options.skip_cgal},
              {"cgal_max_atoms", options.cgal_max_atoms},
              {"cgal_timeout_seconds", options.cgal_timeout},
              {"memory_limit_mb", options.memory_limit_mb}};
}

Json report_json(const char* mode, Json options, Json rows) {
  Json report{{"program", kProgram}, {"version", SKINMESH_VERSION}};
  if (mode[0] != '\0') report["mode"] = mode;
  report["options"] = std::move(options);
  report["rows"] = std::move(rows);
  return report;
}

void write_json_report(const BenchOptions& options, const Json& report) {
  if (options.json_path.empty()) return;
  io::write_text_file(options.json_path, report.dump(2) + '\n');
}

}  // namespace skinmesh::bench
