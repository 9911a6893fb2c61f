// `skinmesh compare`: the same surface and targets through every backend of the volume
// stage's table (or the ones asked for), one after the other, never in parallel, so that
// their times are comparable.
#pragma once

#include <string>
#include <vector>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/volume/volume.hpp"

namespace skinmesh::apps {

struct BackendRun {
  volume::Backend backend = volume::Backend::tetgen;
  bool ok = false;
  std::string error;            // when !ok
  volume::VolumeResult result;  // when ok
  double seconds = 0.0;         // wall time of mesh_volume
};

// Each backend runs through mesh_volume (crash-prone ones in a child process), so one that
// fails or crashes leaves its error in its run and the others still run. which: the backends
// in this order; empty = the whole table.
std::vector<BackendRun> compare_backends(const surface::RubResult& rub, const volume::VolumeParameters& params,
                                         const std::vector<volume::Backend>& which = {});

}  // namespace skinmesh::apps
