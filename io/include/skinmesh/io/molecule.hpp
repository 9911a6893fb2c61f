// Molecule: the atoms read from a PQR, PDB, mmCIF or XYZR file, as plain parallel arrays.
// Readers fill it; the skin model takes only positions and radii from it.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace skinmesh::io {

// Error in an input file. what() reads "FILE:LINE: message" (line 0 when no line applies).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, const std::string& message);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }

 private:
  std::string file_;
  std::size_t line_;
};

struct Molecule {
  std::vector<std::array<double, 3>> positions;  // Angstrom, as in the file
  std::vector<double> radii;                     // van der Waals radius, Angstrom (>= 0)
  std::vector<double> charges;                   // elementary charges; empty when the format has none
  std::vector<std::string> atom_names;           // e.g. "CA"; empty strings when unknown (XYZR)
  std::vector<std::string> elements;             // e.g. "C"; empty strings when unknown
  std::vector<std::string> residue_names;        // e.g. "GLY"
  std::vector<int> residue_numbers;
  std::vector<std::string> chains;

  std::string source;      // path it was read from
  std::string format;      // "pqr", "pdb", "mmcif", "xyzr"
  std::vector<std::string> warnings;  // e.g. merged duplicates, dropped waters
  std::size_t waters_dropped = 0;
  std::size_t duplicates_merged = 0;
  std::size_t altlocs_skipped = 0;
  std::size_t radii_defaulted = 0;  // PDB/mmCIF atoms of elements without a Bondi radius (given 1.8 A)

  std::size_t size() const { return positions.size(); }
};

}  // namespace skinmesh::io
