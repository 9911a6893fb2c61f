// Reports of the volume stage: the same figures as JSON (for --report FILE.json) and as
// short text, per mesh-conventions.md ("Reports").
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "skinmesh/volume/volume.hpp"

namespace skinmesh::volume {

using Json = nlohmann::ordered_json;

// Every knob, as given.
Json parameters_json(const VolumeParameters& params);
// Domain, counts, quality statistics with histograms, per-region volumes, conformity, targets,
// backend settings and phase times, warnings.
Json result_json(const VolumeResult& result);

// A few lines per topic: domain, mesh counts, quality, regions, surface, targets, time.
void print_result(std::ostream& out, const VolumeResult& result);

}  // namespace skinmesh::volume
