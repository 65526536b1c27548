// Small 2-D charts drawn with OpenCV: axes with "nice" ticks (1, 2, 5 x 10^k), axis labels with
// units, a title, line and scatter series and a legend; several panels tiled into one PNG.
// Used for the offline-stage figures (CMA-ES progress, the Objective Space).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/viz/map_canvas.h"  // Rgb

namespace gtos {

enum class SeriesStyle { kLine, kScatter, kLineAndMarkers };

struct PlotSeries {
  std::string label;        // legend text; empty: not in the legend
  std::vector<double> x, y;  // same length; non-finite points are skipped
  Rgb color{0, 0, 0};
  SeriesStyle style = SeriesStyle::kLine;
  int marker_px = 3;    // marker radius
  int thickness = 2;    // line thickness
  bool hollow = false;  // scatter markers as rings (to show a subset over a larger set)
};

// One set of axes. Ranges default to the data's extent plus 5 % padding.
class Plot {
 public:
  Plot(std::string title, std::string x_label, std::string y_label);

  void Add(PlotSeries series);
  void Line(const std::string& label, std::vector<double> x, std::vector<double> y, Rgb color);
  void Scatter(const std::string& label, std::vector<double> x, std::vector<double> y, Rgb color,
               int marker_px = 3, bool hollow = false);
  void SetXRange(double lo, double hi);
  void SetYRange(double lo, double hi);

  const std::string& title() const { return title_; }
  const std::string& x_label() const { return x_label_; }
  const std::string& y_label() const { return y_label_; }
  const std::vector<PlotSeries>& series() const { return series_; }
  // The ranges used for drawing (explicit or from the data; a degenerate range is widened).
  void Ranges(double* x_lo, double* x_hi, double* y_lo, double* y_hi) const;

 private:
  std::string title_, x_label_, y_label_;
  std::vector<PlotSeries> series_;
  bool x_fixed_ = false, y_fixed_ = false;
  double x_lo_ = 0, x_hi_ = 1, y_lo_ = 0, y_hi_ = 1;
};

// Tick positions for [lo, hi]: multiples of a step of 1, 2 or 5 x 10^k, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// Tiles the panels row by row (`columns` per row), each panel_w x panel_h pixels, white
// background, and writes a PNG (temporary file + rename). Throws gtos::Error naming the file.
void SavePlots(const std::filesystem::path& path, const std::vector<Plot>& panels, int columns = 1,
               int panel_w = 800, int panel_h = 560);

}  // namespace gtos
