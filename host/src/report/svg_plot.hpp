// Line plots as standalone SVG files for the experiment and demo reports (trajectories as in
// the servoing paper's Fig. 7 and 9, error against rotation as in Fig. 8, error over time).
// Written here rather than through a plotting library: Debian has no C++ plotting library that
// writes SVG without a GUI toolkit, and a report needs only axes, ticks, lines and a legend.
// Pure: builds a string.
#pragma once

#include <string>
#include <vector>

namespace sonoservo::report {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  bool markers = false;  ///< draw points instead of a line
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  int width_px = 640;
  int height_px = 400;
};

/// The plot as an SVG document. Non-finite points are skipped; an empty plot still has axes.
std::string to_svg(const Plot& plot);

}  // namespace sonoservo::report
