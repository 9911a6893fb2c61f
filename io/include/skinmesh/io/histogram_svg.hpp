// A histogram picture as SVG: one outlined step curve per series over the same bins, each
// normalized to fractions of its own total so meshes of different sizes compare, on a
// logarithmic scale so the rare bad elements in the tails stay visible.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace skinmesh::io {

struct HistogramSeries {
  std::string label;               // legend text
  std::string colour;              // any SVG colour, e.g. "#1f77b4"
  std::vector<std::size_t> counts; // one per bin; all series have the same number of bins
};

// Bins cover [lo, hi] evenly. Written atomically (write_atomically); throws
// std::invalid_argument for no series or series of different lengths, OutputError when the
// file cannot be written.
void write_histogram_svg(const std::string& path, const std::string& title, const std::string& x_label,
                         double lo, double hi, const std::vector<HistogramSeries>& series);

}  // namespace skinmesh::io
