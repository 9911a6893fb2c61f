// Test helper: a minimal PQR reader that does not depend on skinmesh::io, so the skin-model and
// topology tests check the geometry against files read independently of the readers under test.
#pragma once

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinmesh/surface/skin_model.hpp"

namespace skinmesh_test {

struct Atoms {
  std::vector<skinmesh::surface::Vec3> centers;
  std::vector<double> radii;
};

inline bool is_water(const std::string& residue) {
  static const std::set<std::string> w = {"HOH", "WAT", "H2O", "DOD", "TIP", "TIP3", "SOL", "SPC"};
  return w.count(residue) > 0;
}

// ATOM/HETATM lines, whitespace separated, the last five fields x y z charge radius; waters are
// dropped, as skinmesh::io does by default.
inline Atoms read_pqr(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Atoms atoms;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ATOM", 0) != 0 && line.rfind("HETATM", 0) != 0) continue;
    std::istringstream ss(line);
    std::vector<std::string> tok;
    std::string t;
    while (ss >> t) tok.push_back(t);
    if (tok.size() < 6) throw std::runtime_error("bad PQR line in " + path + ": " + line);
    if (is_water(tok[3])) continue;
    const std::size_t n = tok.size();
    atoms.centers.emplace_back(std::stod(tok[n - 5]), std::stod(tok[n - 4]), std::stod(tok[n - 3]));
    atoms.radii.push_back(std::stod(tok[n - 1]));
  }
  if (atoms.centers.empty()) throw std::runtime_error("no atoms in " + path);
  return atoms;
}

}  // namespace skinmesh_test
