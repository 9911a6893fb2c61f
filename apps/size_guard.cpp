#include "size_guard.hpp"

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

}  // namespace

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
  const double samples = surface::estimate_samples(model, rub.gamma);
  // In blocks (the default for a surface this large) the mesher holds about 0.65 kB a sample.
  const bool blocks = !rub.retain_triangulation && rub.block_width >= 0 && samples >= surface::kBlockedFromSamples;
  const double bound = blocks ? kMaxSurfaceSamplesInBlocks : kMaxSurfaceSamples;
  if (samples > bound)
    throw CLI::ValidationError("--epsilon/--gamma",
                               "the surface would need about " + rounded(samples) + " samples (gamma " +
                                   rounded(rub.gamma) + "), more than the " + rounded(bound) +
                                   " that fit in memory (about " + (blocks ? "0.65" : "1.6") +
                                   " kB each); raise --epsilon/--gamma, or --force to try anyway");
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
