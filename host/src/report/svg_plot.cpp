#include "report/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sonoservo::report {

namespace {

constexpr std::array<const char*, 6> kColours = {"#1f77b4", "#d62728", "#2ca02c",
                                                 "#ff7f0e", "#9467bd", "#8c564b"};

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<') {
      out.append("&lt;");
    } else if (c == '>') {
      out.append("&gt;");
    } else if (c == '&') {
      out.append("&amp;");
    } else {
      out.push_back(c);
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 × 10^k) for about `count` ticks over span.
double tick_step(double span, int count) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

std::string point(double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f,%.1f ", a, b);
  return buf;
}

}  // namespace

std::string to_svg(const Plot& p) {
  double x0 = std::numeric_limits<double>::infinity();
  double x1 = -x0;
  double y0 = x0;
  double y1 = -x0;
  for (const Series& s : p.series) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!(x1 >= x0)) {
    x0 = 0.0;
    x1 = 1.0;
  }
  if (!(y1 >= y0)) {
    y0 = 0.0;
    y1 = 1.0;
  }
  if (x1 - x0 < 1e-9) x1 = x0 + 1.0;
  if (y1 - y0 < 1e-9) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  const double xs = tick_step(x1 - x0, 6);
  const double ys = tick_step(y1 - y0, 5);
  x0 = std::floor(x0 / xs) * xs;
  x1 = std::ceil(x1 / xs) * xs;
  y0 = std::floor(y0 / ys) * ys;
  y1 = std::ceil(y1 / ys) * ys;

  const double left = 70.0;
  const double right = 20.0;
  const double top = 40.0;
  const double bottom = 55.0;
  const double w = p.width_px - left - right;
  const double h = p.height_px - top - bottom;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * w; };
  auto py = [&](double y) { return top + (y1 - y) / (y1 - y0) * h; };

  std::string out;
  out.reserve(4096);
  out.append("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"")
      .append(std::to_string(p.width_px))
      .append("\" height=\"")
      .append(std::to_string(p.height_px))
      .append("\" font-family=\"sans-serif\" font-size=\"12\">\n");
  out.append("<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
  out.append("<text x=\"")
      .append(num(p.width_px / 2.0))
      .append("\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">")
      .append(escape(p.title))
      .append("</text>\n");
  // Grid and ticks.
  const auto nx = static_cast<int>(std::llround((x1 - x0) / xs));
  const auto ny = static_cast<int>(std::llround((y1 - y0) / ys));
  for (int i = 0; i <= nx; ++i) {
    const double x = x0 + i * xs;
    out.append("<line x1=\"" + num(px(x)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(px(x)) +
               "\" y2=\"" + num(top + h) + "\" stroke=\"#ddd\"/>\n");
    out.append("<text x=\"" + num(px(x)) + "\" y=\"" + num(top + h + 16) +
               "\" text-anchor=\"middle\">" + num(x) + "</text>\n");
  }
  for (int i = 0; i <= ny; ++i) {
    const double y = y0 + i * ys;
    out.append("<line x1=\"" + num(left) + "\" y1=\"" + num(py(y)) + "\" x2=\"" + num(left + w) +
               "\" y2=\"" + num(py(y)) + "\" stroke=\"#ddd\"/>\n");
    out.append("<text x=\"" + num(left - 6) + "\" y=\"" + num(py(y) + 4) +
               "\" text-anchor=\"end\">" + num(y) + "</text>\n");
  }
  out.append("<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(w) +
             "\" height=\"" + num(h) + "\" fill=\"none\" stroke=\"black\"/>\n");
  out.append("<text x=\"" + num(left + w / 2) + "\" y=\"" + num(p.height_px - 12.0) +
             "\" text-anchor=\"middle\">" + escape(p.x_label) + "</text>\n");
  out.append("<text transform=\"translate(16," + num(top + h / 2) +
             ") rotate(-90)\" text-anchor=\"middle\">" + escape(p.y_label) + "</text>\n");
  // Series and legend.
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    const Series& s = p.series[k];
    const char* colour = kColours[k % kColours.size()];
    if (s.markers) {
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        out.append("<circle cx=\"" + num(px(s.x[i])) + "\" cy=\"" + num(py(s.y[i])) +
                   "\" r=\"3\" fill=\"" + colour + "\"/>\n");
      }
    } else {
      out.append("<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"").append(colour);
      out.append("\" points=\"");
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        out.append(point(px(s.x[i]), py(s.y[i])));
      }
      out.append("\"/>\n");
    }
    const double ly = top + 14.0 + 16.0 * static_cast<double>(k);
    out.append("<rect x=\"" + num(left + w - 190) + "\" y=\"" + num(ly - 9) +
               "\" width=\"12\" height=\"4\" fill=\"" + colour + "\"/>\n");
    out.append("<text x=\"" + num(left + w - 172) + "\" y=\"" + num(ly) + "\">" + escape(s.label) +
               "</text>\n");
  }
  out.append("</svg>\n");
  return out;
}

}  // namespace sonoservo::report
