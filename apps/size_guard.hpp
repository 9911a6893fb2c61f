// Refuses, before the work starts, a run whose size cannot finish on a workstation
// (--max-volume 0.001 on a protein, --epsilon 0.001 on one atom), unless --force: such a run
// would otherwise fill the memory for hours and die without a result. The estimates:
//   surface samples ~ sum over atoms of exposed patch-sphere area / (gamma rho)^2, rho the
//     patch radius (measured at the defaults: one atom 558 estimated / 437 samples meshed,
//     2lzt 32,987 / 30,075, the 1oel assembly 1.44 million / about 1.9 million);
//   tets >= domain volume / max_volume, the domain at least the sphere of radius (molecule
//     radius + margin, 20 A when the margin is 0); only when --max-volume is given (the
//     grading's sizing field alone makes meshes of the surface's size).
// Bounds: kMaxSurfaceSamples and kMaxTets, about 16 GB each at the measured 1.6 kB a sample
// (mesher in one triangulation) and 0.4 kB a tet (either backend); in blocks the mesher holds
// about 0.25 kB an estimated sample (3j6r), kMaxSurfaceSamplesInBlocks.
#pragma once

#include <cstddef>

#include "skinmesh/surface/rub_mesher.hpp"
#include "skinmesh/surface/skin_model.hpp"
#include "skinmesh/volume/volume.hpp"

namespace skinmesh::apps {

constexpr double kMaxSurfaceSamples = 1e7;
constexpr double kMaxSurfaceSamplesInBlocks = 8e7;  // meshing in blocks (RubParameters::block_width)
constexpr double kMaxTets = 4e7;

// 0 when max_volume is 0 (no bound to estimate from).
double estimate_min_tets(const surface::SkinModel& model, const volume::VolumeParameters& params);

// The most estimated samples the mesher may take in one triangulation beside this model
// (kMaxSurfaceSamples, or fewer where the machine's memory is smaller): the bound on meshing
// again in one triangulation after blocks fail (RubParameters::max_fallback_samples).
double max_samples_in_one_triangulation(const surface::SkinModel& model);

// Throws CLI::ValidationError (exit 105) naming the estimate, the bound and --force when an
// estimate is above its bound and force is false. volume may be null (surface only).
void check_run_size(const surface::SkinModel& model, const surface::RubParameters& rub,
                    const volume::VolumeParameters* volume, bool force);

}  // namespace skinmesh::apps
