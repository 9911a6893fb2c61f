// Report of the volume stage as short text, per mesh-conventions.md ("Reports"); the same
// figures as JSON are report_json.hpp.
#pragma once

#include <ostream>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

// A few lines per topic: domain, mesh counts, quality, regions, surface, targets, time.
void print_result(std::ostream& out, const VolumeResult& result);

}  // namespace skinmesh::volume
