// Internal: the validation every reader applies (finite values, radius range, at least one
// atom, duplicate atoms merged), and the labels that name an atom in messages.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "skinmesh/io/molecule.hpp"
#include "skinmesh/io/read_molecule.hpp"

namespace skinmesh::io::detail {

// How a message names an atom: "atom CA GLY A 3", "atom 17" (XYZR, 1-based order), or
// "atom serial 1204 (CA GLY A 3)" (PDB/mmCIF, where the line is not known).
struct AtomLabel {
  std::string_view name;
  std::string_view residue_name;
  std::string_view chain;
  int residue_number = 0;
  long serial = 0;        // > 0: name the atom by its serial (PDB/mmCIF)
  std::size_t index = 0;  // > 0 and no name: name the atom by its order in the file (XYZR)
};
std::string describe(const AtomLabel& atom);

// Throws InputError(file, line, ...) for a non-finite coordinate or radius, a negative
// radius, or a radius above options.max_radius. Radius 0 is valid (PQR hydrogens).
void check_atom(const std::string& file, std::size_t line, const std::array<double, 3>& position,
                double radius, const ReadOptions& options, const AtomLabel& atom);

// Throws InputError(file, line, ...) for a non-finite partial charge.
void check_charge(const std::string& file, std::size_t line, double charge, const AtomLabel& atom);

// Throws InputError(file, 0, ...) when the file named a model it does not have.
void check_model_exists(const std::string& file, int requested, std::size_t models_in_file);

// Merges atoms whose centres are closer than tolerance to an earlier atom (the earlier one is
// kept, with the larger of the two radii). O(n) through a spatial hash. Returns the count.
std::size_t merge_duplicate_atoms(Molecule& molecule, double tolerance);

// The checks after reading: throws InputError when no atoms are left, then merges duplicates
// and records the warnings (waters dropped, altlocs skipped, duplicates merged).
// expected_records says what a user should look for, e.g. "ATOM/HETATM records".
void finish_molecule(Molecule& molecule, const ReadOptions& options, const std::string& expected_records);

}  // namespace skinmesh::io::detail
