// Validation shared by every reader: finite coordinates, radius range, at least one atom,
// and the merging of duplicate atoms.
#include "molecule_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "skinmesh/grid/hash_grid.hpp"
#include "text_input.hpp"

namespace skinmesh::io::detail {

std::string describe(const AtomLabel& atom) {
  std::string residue;
  if (!atom.name.empty()) {
    residue = std::string(atom.name);
    if (!atom.residue_name.empty()) residue += " " + std::string(atom.residue_name);
    if (!atom.chain.empty()) residue += " " + std::string(atom.chain);
    residue += " " + std::to_string(atom.residue_number);
  }
  if (atom.serial > 0) {
    std::string text = "atom serial " + std::to_string(atom.serial);
    return residue.empty() ? text : text + " (" + residue + ")";
  }
  if (!residue.empty()) return "atom " + residue;
  return "atom " + std::to_string(atom.index);
}

void check_atom(const std::string& file, std::size_t line, const std::array<double, 3>& position,
                double radius, const ReadOptions& options, const AtomLabel& atom) {
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(position[k]))
      throw InputError(file, line, std::string(kAxis[k]) + " coordinate " + format_number(position[k]) +
                                       " is not a finite number for " + describe(atom));
  if (!std::isfinite(radius))
    throw InputError(file, line, "radius " + format_number(radius) + " is not a finite number for " + describe(atom));
  if (radius < 0)
    throw InputError(file, line, "negative radius " + format_number(radius) + " for " + describe(atom));
  if (radius > options.max_radius)
    throw InputError(file, line, "radius " + format_number(radius) + " for " + describe(atom) +
                                     " is larger than the maximum " + format_number(options.max_radius) +
                                     " A accepted for an atom; are the columns in the expected order?");
}

void check_charge(const std::string& file, std::size_t line, double charge, const AtomLabel& atom) {
  if (!std::isfinite(charge))
    throw InputError(file, line, "charge " + format_number(charge) + " is not a finite number for " + describe(atom));
}

void check_model_exists(const std::string& file, int requested, std::size_t models_in_file) {
  if (requested < 1)
    throw InputError(file, 0, "model " + std::to_string(requested) + " requested; models are numbered from 1");
  if (static_cast<std::size_t>(requested) > models_in_file)
    throw InputError(file, 0, "model " + std::to_string(requested) + " requested, but the file has " +
                                  std::to_string(models_in_file) + (models_in_file == 1 ? " model" : " models"));
}

namespace {

// Keeps the elements whose keep flag is set, in order.
template <typename T>
void keep_only(std::vector<T>& values, const std::vector<char>& keep) {
  if (values.empty()) return;  // e.g. charges of a format without charges
  std::size_t out = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (keep[i]) {
      if (out != i) values[out] = std::move(values[i]);
      ++out;
    }
  values.resize(out);
}

AtomLabel label_of(const Molecule& m, std::size_t i) {
  AtomLabel label;
  label.name = m.atom_names[i];
  label.residue_name = m.residue_names[i];
  label.chain = m.chains[i];
  label.residue_number = m.residue_numbers[i];
  label.index = i + 1;
  return label;
}

}  // namespace

std::size_t merge_duplicate_atoms(Molecule& m, double tolerance) {
  const std::size_t n = m.size();
  if (!(tolerance > 0) || n < 2) return 0;
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError(m.source, 0, "too many atoms (" + std::to_string(n) + ") to check for duplicates");
  // Cells much larger than the tolerance: a tolerance ball then almost always lies in a
  // single cell, so each atom costs about one hash lookup. Atoms are ~1 A apart, so a cell
  // of 4 A holds a few dozen of them, mostly consecutive in the file and so in the grid's
  // lists. 2 A cells (eight times as many) made reading 3j6r's million atoms about 40 %
  // slower, the cell table's memory traffic being what costs at that size.
  const double cell_size = std::max(4.0, 2 * tolerance);
  const double tolerance2 = tolerance * tolerance;
  grid::HashGrid kept(cell_size);  // the atoms kept so far
  kept.reserve(n);
  std::vector<char> keep(n, 1);
  std::size_t merged = 0;
  std::string example;

  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = m.positions[i];
    int twin = -1;
    kept.visit(p, tolerance, [&](int j) {
      const auto& q = m.positions[static_cast<std::size_t>(j)];
      const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      if (dx * dx + dy * dy + dz * dz >= tolerance2) return false;
      twin = j;
      return true;
    });
    if (twin >= 0) {
      // The larger radius keeps the union of the two balls when the centres coincide.
      m.radii[twin] = std::max(m.radii[twin], m.radii[i]);
      keep[i] = 0;
      if (merged == 0) example = describe(label_of(m, i)) + " into " + describe(label_of(m, twin));
      ++merged;
      continue;
    }
    kept.insert(static_cast<int>(i), p);
  }
  if (merged == 0) return 0;

  keep_only(m.positions, keep);
  keep_only(m.radii, keep);
  keep_only(m.charges, keep);
  keep_only(m.atom_names, keep);
  keep_only(m.elements, keep);
  keep_only(m.residue_names, keep);
  keep_only(m.residue_numbers, keep);
  keep_only(m.chains, keep);
  m.warnings.push_back("merged " + std::to_string(merged) + " duplicate atom" + (merged == 1 ? "" : "s") +
                       " (centre closer than " + format_number(tolerance) +
                       " A to an earlier atom, which is kept with the larger radius), e.g. " + example);
  return merged;
}

void finish_molecule(Molecule& m, const ReadOptions& options, const std::string& expected_records) {
  if (m.size() == 0) {
    if (m.waters_dropped > 0)
      throw InputError(m.source, 0, "no atoms left: all " + std::to_string(m.waters_dropped) +
                                        " atoms are waters (--keep-water keeps them)");
    throw InputError(m.source, 0, "no atoms found (expected " + expected_records + ")");
  }
  if (m.waters_dropped > 0)
    m.warnings.push_back("dropped " + std::to_string(m.waters_dropped) + " water atom" +
                         (m.waters_dropped == 1 ? "" : "s") + " (--keep-water keeps them)");
  if (m.altlocs_skipped > 0)
    m.warnings.push_back("skipped " + std::to_string(m.altlocs_skipped) +
                         " atoms of alternative locations (kept the first altloc of each residue)");
  m.duplicates_merged = merge_duplicate_atoms(m, options.duplicate_tolerance);
}

}  // namespace skinmesh::io::detail
