// SVG histogram writer (see histogram_svg.hpp): plain SVG 1.1, no script, no external fonts.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>

#include "skinmesh/io/histogram_svg.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace {

constexpr double kWidth = 760, kHeight = 420;
constexpr double kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;
// Lowest fraction drawn: bins below it (and empty ones) sit on the axis.
constexpr int kLowestDecade = -7;

void write_svg(std::ostream& out, const std::string& title, const std::string& x_label, double lo,
               double hi, const std::vector<HistogramSeries>& series) {
  const std::size_t bins = series.front().counts.size();
  const double plot_w = kWidth - kLeft - kRight, plot_h = kHeight - kTop - kBottom;
  auto x_of = [&](double v) { return kLeft + plot_w * (v - lo) / (hi - lo); };
  auto y_of = [&](double fraction) {
    const double decade = fraction > 0.0 ? std::max(std::log10(fraction), double(kLowestDecade)) : kLowestDecade;
    return kTop + plot_h * (decade / kLowestDecade);  // 10^0 at the top, 10^-7 at the axis
  };
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
      << "\" viewBox=\"0 0 " << kWidth << ' ' << kHeight << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << kWidth / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << detail::xml_escaped(title)
      << "</text>\n";
  // Axes, decade grid lines and ticks.
  for (int decade = 0; decade >= kLowestDecade; --decade) {
    const double y = y_of(std::pow(10.0, decade));
    out << "<line x1=\"" << kLeft << "\" y1=\"" << y << "\" x2=\"" << kWidth - kRight << "\" y2=\"" << y
        << "\" stroke=\"#dddddd\"/>\n<text x=\"" << kLeft - 6 << "\" y=\"" << y + 4
        << "\" text-anchor=\"end\">1e" << decade << "</text>\n";
  }
  const int ticks = 9;
  for (int i = 0; i <= ticks; ++i) {
    const double v = lo + (hi - lo) * i / ticks;
    const double x = x_of(v);
    out << "<line x1=\"" << x << "\" y1=\"" << kHeight - kBottom << "\" x2=\"" << x << "\" y2=\""
        << kHeight - kBottom + 5 << "\" stroke=\"black\"/>\n<text x=\"" << x << "\" y=\""
        << kHeight - kBottom + 18 << "\" text-anchor=\"middle\">" << std::lround(v) << "</text>\n";
  }
  out << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << plot_w << "\" height=\"" << plot_h
      << "\" fill=\"none\" stroke=\"black\"/>\n"
      << "<text x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kHeight - 18 << "\" text-anchor=\"middle\">"
      << detail::xml_escaped(x_label) << "</text>\n"
      << "<text transform=\"translate(18," << kTop + plot_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">fraction of angles (log scale)</text>\n";
  // One step outline per series.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const HistogramSeries& h = series[s];
    double total = 0.0;
    for (std::size_t c : h.counts) total += static_cast<double>(c);
    out << "<polyline fill=\"none\" stroke=\"" << detail::xml_escaped(h.colour) << "\" stroke-width=\"1.5\" points=\"";
    for (std::size_t b = 0; b < bins; ++b) {
      const double fraction = total > 0.0 ? static_cast<double>(h.counts[b]) / total : 0.0;
      const double y = y_of(fraction);
      out << x_of(lo + (hi - lo) * b / bins) << ',' << y << ' ' << x_of(lo + (hi - lo) * (b + 1) / bins) << ','
          << y << ' ';
    }
    out << "\"/>\n";
    const double ly = kTop + 16 + 18 * static_cast<double>(s);
    out << "<line x1=\"" << kWidth - kRight - 200 << "\" y1=\"" << ly - 4 << "\" x2=\"" << kWidth - kRight - 175
        << "\" y2=\"" << ly - 4 << "\" stroke=\"" << detail::xml_escaped(h.colour) << "\" stroke-width=\"3\"/>\n<text x=\""
        << kWidth - kRight - 168 << "\" y=\"" << ly << "\">" << detail::xml_escaped(h.label) << "</text>\n";
  }
  out << "</svg>\n";
}

}  // namespace

void write_histogram_svg(const std::string& path, const std::string& title, const std::string& x_label,
                         double lo, double hi, const std::vector<HistogramSeries>& series) {
  if (series.empty()) throw std::invalid_argument("histogram: no series");
  for (const HistogramSeries& s : series) {
    if (s.counts.size() != series.front().counts.size() || s.counts.empty()) {
      throw std::invalid_argument("histogram: series " + s.label + " has a different number of bins");
    }
  }
  if (!(hi > lo)) throw std::invalid_argument("histogram: empty range");
  detail::write_stream_atomically(path, [&](std::ostream& out) { write_svg(out, title, x_label, lo, hi, series); });
}

}  // namespace skinmesh::io
