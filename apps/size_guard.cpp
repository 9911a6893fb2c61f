#include "size_guard.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace skinmesh::apps {

namespace {

std::string rounded(double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  return text.str();
}

constexpr double kModelBytesPerBall = 9e3;
constexpr double kBytesPerSample = 1.6e3;
constexpr double kBlockBytesPerSample = 0.25e3;

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

// What a run may take: 90 % of the machine's memory; 0 when the machine does not say.
double usable_memory_bytes() { return 0.9 * physical_memory_bytes(); }

}  // namespace

double max_samples_in_one_triangulation(const surface::SkinModel& model) {
  const double usable = usable_memory_bytes();
  if (!(usable > 0)) return kMaxSurfaceSamples;  // unknown memory: the size bound alone, as check_run_size
  const double free_bytes = usable - kModelBytesPerBall * static_cast<double>(model.num_balls());
  return std::max(0.0, std::min(kMaxSurfaceSamples, free_bytes / kBytesPerSample));
}

double estimate_min_tets(const surface::SkinModel& model, const volume::VolumeParameters& params) {
  if (!(params.max_volume > 0) || model.num_balls() == 0) return 0;
  const auto box = model.bounding_box();
  const double molecule_radius = 0.5 * (box[1] - box[0]).maxCoeff();
  const double margin = params.margin > 0 ? params.margin : 20.0;
  const double outer = molecule_radius + margin;
  return 4.0 / 3.0 * M_PI * outer * outer * outer / params.max_volume;
}

void check_run_size(const surface::SkinModel& model, const surface::RubParameters& rub,
                    const volume::VolumeParameters* volume, bool force) {
  if (force) return;
  const double samples = surface::estimate_samples(model, rub);
  const bool blocks = surface::meshes_in_blocks(model, rub, samples);
  const double bound = blocks ? kMaxSurfaceSamplesInBlocks : kMaxSurfaceSamples;
  if (samples > bound)
    throw CLI::ValidationError("--epsilon/--gamma",
                               "the surface would need about " + rounded(samples) + " samples (gamma " +
                                   rounded(rub.gamma) + "), more than the " + rounded(bound) +
                                   " that fit in memory (about " +
                                   rounded((blocks ? kBlockBytesPerSample : kBytesPerSample) / 1e3) +
                                   " kB each); raise --epsilon/--gamma, or --force to try anyway");
  // The skin model itself (regular triangulation and mixed complex) and the topology hold about
  // 8.4 kB a ball (1f2n: 2,179 MB by the end of the topology, 271,860 balls; 3j6r 8,272 MB for
  // 1,032,840 before the facet normals were cut). In blocks the mesher added 134 B a sample
  // meshed on 3j6r on 2 threads, but the estimate fell short of the samples meshed there by two
  // fifths (47 million estimated, 78 million meshed): 0.25 kB an estimated sample is assumed.
  const double gb = (kModelBytesPerBall * static_cast<double>(model.num_balls()) +
                     (blocks ? kBlockBytesPerSample : kBytesPerSample) * samples) / 1e9;
  const double machine_gb = physical_memory_bytes() / 1e9;
  if (usable_memory_bytes() > 0 && gb > usable_memory_bytes() / 1e9)
    throw CLI::ValidationError("the molecule",
                               "its skin model and surface would need about " + rounded(gb) + " GB (" +
                                   rounded(static_cast<double>(model.num_balls())) + " balls, " + rounded(samples) +
                                   " samples), more than 90 % of this machine's " + rounded(machine_gb) +
                                   " GB; raise --epsilon/--gamma, or --force to try anyway");
  if (volume == nullptr) return;
  const double tets = estimate_min_tets(model, *volume);
  if (tets > kMaxTets)
    throw CLI::ValidationError("--max-volume",
                               "the volume mesh would need at least " + rounded(tets) + " tets (domain / " +
                                   rounded(volume->max_volume) + " A^3), more than the " + rounded(kMaxTets) +
                                   " that fit in memory (about 0.4 kB each); raise --max-volume, or --force "
                                   "to try anyway");
}

}  // namespace skinmesh::apps
