// Readers for molecule files. read_molecule() picks the format from the name
// (.pqr, .pdb/.ent, .cif/.mmcif, .xyzr, each optionally .gz) unless ReadOptions::format says.
// Every reader throws InputError naming the file and line on bad input; it never returns an
// empty molecule.
#pragma once

#include <string>

#include "skinmesh/io/molecule.hpp"

namespace skinmesh::io {

struct ReadOptions {
  std::string format;           // "" = from the file name; else pqr, pdb, mmcif, xyzr
  bool keep_water = false;      // PDB/mmCIF/PQR: waters (HOH, WAT, ...) are dropped unless set
  int model = 1;                // PDB/mmCIF: 1-based model number for multi-model files
                                // (the n-th model in the file; PQR MODEL records too)
  double max_radius = 10.0;     // radii above this (Angstrom) are rejected as absurd
  double duplicate_tolerance = 1e-6;  // atoms whose centres are closer than this are merged
                                      // (the first is kept, with the larger radius); <= 0: off
};

Molecule read_molecule(const std::string& path, const ReadOptions& options = {});

// The individual readers, for callers that know the format.
Molecule read_pqr(const std::string& path, const ReadOptions& options = {});
Molecule read_xyzr(const std::string& path, const ReadOptions& options = {});
Molecule read_pdb_or_mmcif(const std::string& path, const ReadOptions& options = {});

// Bondi (1964) van der Waals radius of an element symbol (case-insensitive); see the table's
// source in bondi_radii.cpp. Returns the fallback for elements the table does not list.
double bondi_radius(const std::string& element, double fallback = 1.8);

}  // namespace skinmesh::io
