// Validation shared by every reader: finite coordinates, radius range, at least one atom,
// and the merging of duplicate atoms.
#include "molecule_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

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

using AtomIndex = std::uint32_t;  // half the memory of size_t; 4e9 atoms is far beyond use
constexpr AtomIndex kNone = static_cast<AtomIndex>(-1);

// Integer cell coordinates of the spatial hash.
struct Cell {
  std::int64_t x, y, z;
  bool operator==(const Cell& other) const { return x == other.x && y == other.y && z == other.z; }
};

// Cell index along one axis; clamped so that absurd coordinates cannot overflow the cast.
std::int64_t cell_index(double coordinate, double cell_size) {
  double q = std::floor(coordinate / cell_size);
  return static_cast<std::int64_t>(std::clamp(q, -1e15, 1e15));
}

Cell cell_of(const std::array<double, 3>& p, double cell_size) {
  return Cell{cell_index(p[0], cell_size), cell_index(p[1], cell_size), cell_index(p[2], cell_size)};
}

// Open-addressing hash table from a cell to the last kept atom put in it. A slot holds only
// the atom index; its cell is recomputed from the atom's position. Small and flat (8 MB for
// 10^6 atoms) because memory traffic, not arithmetic, is what costs at that size.
class CellTable {
 public:
  CellTable(const std::vector<std::array<double, 3>>& positions, double cell_size)
      : positions_(positions), cell_size_(cell_size) {
    std::size_t size = 16;
    while (size < 2 * positions.size()) size *= 2;  // at most half full: short probe sequences
    slots_.assign(size, kNone);
  }
  // The atom stored for cell, kNone when there is none.
  AtomIndex find(const Cell& cell) const { return slots_[slot_of(cell)]; }
  // Stores atom for its cell; returns the atom it replaces (kNone when the cell was empty).
  AtomIndex replace(AtomIndex atom) {
    AtomIndex& slot = slots_[slot_of(cell_of(positions_[atom], cell_size_))];
    AtomIndex previous = slot;
    slot = atom;
    return previous;
  }

 private:
  std::size_t slot_of(const Cell& cell) const {
    // Large odd multipliers spread neighbouring cells over the table.
    std::uint64_t h = static_cast<std::uint64_t>(cell.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(cell.y) * 0xC2B2AE3D27D4EB4FULL + (h >> 29);
    h ^= static_cast<std::uint64_t>(cell.z) * 0x165667B19E3779F9ULL + (h >> 32);
    h ^= h >> 31;
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = static_cast<std::size_t>(h) & mask;
    while (slots_[i] != kNone && !(cell_of(positions_[slots_[i]], cell_size_) == cell)) i = (i + 1) & mask;
    return i;
  }
  const std::vector<std::array<double, 3>>& positions_;
  double cell_size_;
  std::vector<AtomIndex> slots_;
};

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
  if (n >= kNone) throw InputError(m.source, 0, "too many atoms (" + std::to_string(n) + ") to check for duplicates");
  // Cells much larger than the tolerance: a tolerance ball then almost always lies in a
  // single cell, so each atom costs about one hash lookup. Atoms are ~1 A apart, so a cell
  // of 2 A holds only a few of them.
  const double cell_size = std::max(2.0, 2 * tolerance);
  const double tolerance2 = tolerance * tolerance;
  CellTable last_in_cell(m.positions, cell_size);
  std::vector<AtomIndex> next_in_cell(n, kNone);  // singly linked lists of kept atoms
  std::vector<char> keep(n, 1);
  std::size_t merged = 0;
  std::string example;

  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = m.positions[i];
    std::int64_t lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = cell_index(p[k] - tolerance, cell_size);
      hi[k] = cell_index(p[k] + tolerance, cell_size);
    }
    AtomIndex twin = kNone;
    for (std::int64_t x = lo[0]; x <= hi[0] && twin == kNone; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1] && twin == kNone; ++y)
        for (std::int64_t z = lo[2]; z <= hi[2] && twin == kNone; ++z) {
          for (AtomIndex j = last_in_cell.find(Cell{x, y, z}); j != kNone; j = next_in_cell[j]) {
            const auto& q = m.positions[j];
            double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            if (dx * dx + dy * dy + dz * dz < tolerance2) {
              twin = j;
              break;
            }
          }
        }
    if (twin != kNone) {
      // The larger radius keeps the union of the two balls when the centres coincide.
      m.radii[twin] = std::max(m.radii[twin], m.radii[i]);
      keep[i] = 0;
      if (merged == 0) example = describe(label_of(m, i)) + " into " + describe(label_of(m, twin));
      ++merged;
      continue;
    }
    next_in_cell[i] = last_in_cell.replace(static_cast<AtomIndex>(i));  // order within a cell does not matter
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
