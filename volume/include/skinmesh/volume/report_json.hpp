// The volume stage's report as JSON (for --report FILE.json), per mesh-conventions.md
// ("Reports"). A separate header, so that only the users that write JSON include
// nlohmann_json (and link it themselves); the text report is report.hpp.
#pragma once

#include <nlohmann/json.hpp>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

using Json = nlohmann::ordered_json;

// Every knob, as given.
Json parameters_json(const VolumeParameters& params);
// Domain, counts, quality statistics with histograms, per-region volumes, conformity, targets,
// backend settings and phase times, warnings.
Json result_json(const VolumeResult& result);

}  // namespace skinmesh::volume
