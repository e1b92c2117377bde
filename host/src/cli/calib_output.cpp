#include "cli/calib_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "calib/frame_graph.hpp"
#include "calib/frame_yaml.hpp"
#include "calib/plus_config.hpp"
#include "cli/calib_cmd.hpp"
#include "cli/calib_io.hpp"

namespace sonoservo::host {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

bool read_text(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

}  // namespace

void CalibOutput::transform(const std::string& from, const std::string& to,
                            const Eigen::Isometry3d& to_from, double error_mm) {
  transforms_.push_back(Xf{from, to, to_from, error_mm});
}

void CalibOutput::scaled_transform(const std::string& from, const std::string& to,
                                   const Eigen::Isometry3d& to_from, const Eigen::Vector3d& scale,
                                   double error_mm) {
  scaled_.push_back(Scaled{from, to, to_from, scale, error_mm});
}

void CalibOutput::value(const std::string& name, double v, const std::string& unit) {
  entries_.push_back(Entry{name, num(v), unit});
}

void CalibOutput::vector(const std::string& name, const Eigen::Vector3d& v,
                         const std::string& unit) {
  std::string text = "[";
  text.append(num(v.x())).append(", ").append(num(v.y())).append(", ").append(num(v.z()));
  text.append("]");
  entries_.push_back(Entry{name, text, unit});
}

void CalibOutput::text(const std::string& name, const std::string& v) {
  std::string quoted = "\"";
  quoted.append(v).append("\"");
  entries_.push_back(Entry{name, quoted, ""});
}

void CalibOutput::stats(const std::string& name, std::span<const double> r,
                        const std::string& unit) {
  if (r.empty()) return;
  double sum = 0.0;
  double sq = 0.0;
  double mx = 0.0;
  for (const double v : r) {
    sum += std::abs(v);
    sq += v * v;
    mx = std::max(mx, std::abs(v));
  }
  const auto n = static_cast<double>(r.size());
  value(name + "_mean", sum / n, unit);
  value(name + "_rms", std::sqrt(sq / n), unit);
  value(name + "_max", mx, unit);
}

int CalibOutput::finish(const CalibOptions& opt) const {
  if (!opt.quiet) {
    std::printf("calib %s\n", command_.c_str());
    for (const Xf& x : transforms_) {
      std::printf("  %sTo%s (T_%s_%s):\n", x.from.c_str(), x.to.c_str(), x.to.c_str(),
                  x.from.c_str());
      for (int i = 0; i < 4; ++i) {
        std::printf("    %12.6f %12.6f %12.6f %12.4f\n", x.to_from(i, 0), x.to_from(i, 1),
                    x.to_from(i, 2), x.to_from(i, 3));
      }
    }
    for (const Entry& e : entries_) {
      std::printf("  %s: %s%s%s\n", e.name.c_str(), e.value.c_str(), e.unit.empty() ? "" : " ",
                  e.unit.c_str());
    }
  }
  calib::FrameGraph graph;
  for (const Xf& x : transforms_) {
    calib::Transform t;
    t.from = x.from;
    t.to = x.to;
    t.to_from = x.to_from;
    t.error_mm = x.error_mm;
    std::string err;
    if (!graph.set(t, err)) return calib_fail(command_, err);
  }
  if (!opt.out.empty()) {
    std::string yaml = "# sonoservo calib ";
    yaml.append(command_).append("\n").append(calib::to_yaml(graph));
    yaml.append("report:\n  command: ").append(command_).append("\n");
    for (const Entry& e : entries_)
      yaml.append("  ").append(e.name).append(": ").append(e.value).append("\n");
    std::string err;
    if (!calib_io::write_atomic(opt.out, yaml, err)) return calib_fail(command_, err);
    if (!opt.quiet) std::printf("  wrote %s\n", opt.out.c_str());
  }
  if (!opt.plus_xml.empty()) {
    if (transforms_.empty() && scaled_.empty())
      return calib_fail(command_, "--plus-xml: no transform to write");
    std::vector<calib::ScaledTransform> scaled;
    for (const Scaled& s : scaled_) {
      calib::ScaledTransform st;
      st.from = s.from;
      st.to = s.to;
      st.rigid = s.to_from;
      st.scale = s.scale;
      st.matrix = s.to_from.matrix();
      st.matrix.topLeftCorner<3, 3>() = s.to_from.linear() * s.scale.asDiagonal();
      st.error_mm = s.error_mm;
      scaled.push_back(st);
    }
    // A scaled transform replaces the rigid one of the same frames in the PLUS form.
    calib::FrameGraph rigid = graph;
    for (const Scaled& s : scaled_) rigid.remove(s.from, s.to);
    std::string existing;
    const bool have = read_text(opt.plus_xml, existing);
    std::string xml;
    if (have) {
      const calib::PlusMerge m = calib::merge_plus_xml(existing, opt.plus_xml, rigid, scaled);
      if (!m.ok) return calib_fail(command_, m.error);
      xml = m.xml;
    } else {
      xml = calib::to_plus_xml(rigid, scaled);
    }
    std::string err;
    if (!calib_io::write_atomic(opt.plus_xml, xml, err)) return calib_fail(command_, err);
    if (!opt.quiet) {
      std::printf("  %s %s\n", have ? "merged into" : "wrote", opt.plus_xml.c_str());
    }
  }
  return 0;
}

int calib_fail(const std::string& command, const std::string& problem) {
  std::fprintf(stderr, "calib %s: %s\n", command.c_str(), problem.c_str());
  return 1;
}

}  // namespace sonoservo::host
