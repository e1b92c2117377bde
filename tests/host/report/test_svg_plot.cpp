#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "report/svg_plot.hpp"

namespace sonoservo::report {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(SvgPlot, OnePolylinePerSeriesWithEveryFinitePoint) {
  Plot p{"Depth <z> & time", "t [s]", "z [mm]", {}, 640, 400};
  p.series.push_back({"a", {0, 1, 2, 3}, {0, 1, 4, 9}, false});
  p.series.push_back({"b", {0, 1, std::nan(""), 3}, {1, 1, 1, 1}, false});
  p.series.push_back({"c", {0, 2}, {5, 5}, true});
  const std::string svg = to_svg(p);
  EXPECT_EQ(svg.rfind("<svg", 0), 0U);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 2U);
  EXPECT_EQ(count(svg, "<circle"), 2U);
  // Series b loses its NaN point: 3 coordinate pairs.
  const auto b = svg.find("points=\"", svg.find("<polyline", svg.find("<polyline") + 1));
  const std::string pts = svg.substr(b + 8, svg.find('"', b + 8) - b - 8);
  EXPECT_EQ(count(pts, ","), 3U);
  // Text is escaped.
  EXPECT_NE(svg.find("Depth &lt;z&gt; &amp; time"), std::string::npos);
  EXPECT_EQ(svg.find("<z>"), std::string::npos);
}

TEST(SvgPlot, EmptyAndFlatPlotsStillHaveAxes) {
  const std::string empty = to_svg(Plot{"empty", "x", "y", {}, 320, 200});
  EXPECT_NE(empty.find("<rect"), std::string::npos);
  EXPECT_EQ(count(empty, "<polyline"), 0U);
  Plot flat{"flat", "x", "y", {{"f", {1, 1}, {2, 2}, false}}, 320, 200};
  const std::string svg = to_svg(flat);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

}  // namespace
}  // namespace sonoservo::report
