// The surface mesher's whole result (surface mesh and retained triangulation) for the volume
// suites: meshed once per test program for each molecule and probe.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "skinmesh/io/read_molecule.hpp"
#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/surface/topology.hpp"

namespace skinmesh::test {

inline surface::RubResult mesh_atoms(const std::vector<surface::Vec3>& centres, const std::vector<double>& radii,
                                     double probe) {
  surface::SkinParameters skin_params;
  skin_params.probe = probe;
  const surface::SkinModel skin(centres, radii, skin_params);
  const auto topology = surface::compute_topology(skin);
  return surface::rub_mesh(skin, topology);
}

// A molecule of the shared data folder (SKINMESH_SHARED_DIR/data/molecules).
inline const surface::RubResult& rub_of(const std::string& file, double probe = 1.4) {
  static std::map<std::pair<std::string, double>, std::unique_ptr<surface::RubResult>> cache;
  auto& slot = cache[{file, probe}];
  if (!slot) {
    const auto molecule = io::read_molecule(std::string(SKINMESH_SHARED_DIR) + "/data/molecules/" + file);
    std::vector<surface::Vec3> centres;
    for (const auto& p : molecule.positions) centres.emplace_back(p[0], p[1], p[2]);
    slot = std::make_unique<surface::RubResult>(mesh_atoms(centres, molecule.radii, probe));
  }
  return *slot;
}

}  // namespace skinmesh::test
