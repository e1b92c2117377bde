#include "cli/track_file.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string_view>

#include "cli/cli_common.hpp"
#include "cli/track_options.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"
#include "volume/volume_io.hpp"

namespace sonoservo::host {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kFallbackRateHz = 25.0;  // frames without a Timestamp

std::string_view event_name(detect::FilterEvent e) {
  switch (e) {
    case detect::FilterEvent::kAccepted:
      return "accepted";
    case detect::FilterEvent::kGated:
      return "gated";
    case detect::FilterEvent::kCoasted:
      return "coasted";
    case detect::FilterEvent::kInitialised:
      return "initialised";
    case detect::FilterEvent::kLost:
      return "lost";
  }
  return "unknown";
}

// One CSV row, built field by field.
class Row {
 public:
  void text(std::string_view s) {
    sep();
    if (s.find_first_of(",\"\n") == std::string_view::npos) {
      line_.append(s);
      return;
    }
    line_.push_back('"');
    for (char c : s) {
      if (c == '"') line_.push_back('"');
      line_.push_back(c);
    }
    line_.push_back('"');
  }
  /// `v` with `decimals` digits after the point.
  void num(double v, int decimals) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    text(buf);
  }
  /// `v` with `digits` significant digits.
  void sig(double v, int digits) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    text(buf);
  }
  void integer(long long v) { text(std::to_string(v)); }
  void empty(int n = 1) {
    for (int i = 0; i < n; ++i) text("");
  }
  void vec(const Eigen::Vector3d& v, int decimals) {
    for (int i = 0; i < 3; ++i) num(v(i), decimals);
  }
  const std::string& line() {
    line_.push_back('\n');
    return line_;
  }

 private:
  void sep() {
    if (!first_) line_.push_back(',');
    first_ = false;
  }
  std::string line_;
  bool first_ = true;
};

const char* const kHeader =
    "frame,timestamp_s,status,raw_ok,confidence,tip_x_mm,tip_y_mm,tip_z_mm,axis_x,axis_y,axis_z,"
    "theta_deg,t_mm,ridges,residual_mm,filt_valid,filt_event,filt_tip_x_mm,filt_tip_y_mm,"
    "filt_tip_z_mm,filt_theta_deg,filt_t_mm,T_source,T_i_m_00,T_i_m_01,T_i_m_02,T_i_m_03,"
    "T_i_m_10,T_i_m_11,T_i_m_12,T_i_m_13,T_i_m_20,T_i_m_21,T_i_m_22,T_i_m_23,candidates_us,"
    "shaft_us,marker_us,total_us\n";

std::string format_row(std::size_t frame, double time_s, const detect::Detection& d,
                       const detect::FilteredPose* f) {
  Row r;
  r.integer(static_cast<long long>(frame));
  r.num(time_s, 6);
  r.text(detect::to_string(d.status));
  r.integer(d.ok() ? 1 : 0);
  r.num(d.pose.confidence, 4);
  if (d.ok()) {
    r.vec(d.pose.tip_mm, 4);
    r.vec(d.pose.axis, 6);
    r.num(d.marker.theta_rad * kRadToDeg, 3);
    r.num(d.marker.t_mm, 4);
  } else {
    r.empty(8);
  }
  r.integer(d.ridges_found);
  if (d.ok()) {
    r.num(d.marker.residual_mm, 4);
  } else {
    r.empty();
  }
  const bool filt_valid = f != nullptr && f->valid;
  if (f != nullptr) {
    r.integer(f->valid ? 1 : 0);
    r.text(event_name(f->event));
  } else {
    r.empty(2);
  }
  if (filt_valid) {
    r.vec(f->pose.tip_mm, 4);
    r.num(f->theta_rad * kRadToDeg, 3);
    r.num(f->t_mm, 4);
  } else {
    r.empty(5);
  }
  const Eigen::Isometry3d* T = filt_valid ? &f->pose.T_i_m : (d.ok() ? &d.pose.T_i_m : nullptr);
  r.text(filt_valid ? "filtered" : (d.ok() ? "raw" : "none"));
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      if (T != nullptr) {
        r.sig(T->matrix()(row, col), 7);
      } else {
        r.empty();
      }
    }
  }
  r.num(d.times.candidates_us, 1);
  r.num(d.times.shaft_us, 1);
  r.num(d.times.marker_us, 1);
  r.num(d.times.total_us, 1);
  return r.line();
}

}  // namespace

int run_track_file(const TrackFileOptions& opt) {
  // Options.
  if (opt.input.empty()) return option_error("INPUT", "required");
  detect::DetectorOptions dopt;
  if (opt.depth_axis < 0 || opt.depth_axis > 2)
    return option_error("--depth-axis", "must be 0, 1 or 2");
  dopt.depth_axis = opt.depth_axis;
  if (!parse_shaft_method(opt.method, dopt.shaft_method)) {
    return option_error("--method", "'" + opt.method + "': must be robust or paper");
  }
  if (!opt.tip_hint.empty()) {
    if (opt.tip_hint.size() != 3) return option_error("--tip-hint", "expected 3 values x,y,z");
    const Eigen::Vector3d h(opt.tip_hint[0], opt.tip_hint[1], opt.tip_hint[2]);
    if (!h.allFinite() || !(h.norm() > 1e-9)) {
      return option_error("--tip-hint", "expected a finite, non-zero direction");
    }
    dopt.tip_direction_hint = h.normalized();
  }

  // Input: the reader's message names the file and the line or field.
  volume::Sequence seq;
  if (volume::IoResult r = volume::read_sequence(opt.input, seq); !r) {
    std::fprintf(stderr, "error: %s\n", r.message.c_str());
    return 1;
  }

  std::FILE* out = stdout;
  if (!opt.output.empty()) {
    out = std::fopen(opt.output.c_str(), "wb");
    if (out == nullptr) return option_error("--output", "cannot create '" + opt.output + "'");
  }

  detect::Detector det(dopt, &steady_ns);
  detect::PoseFilter filter({}, dopt.geometry);
  std::vector<double> total_us;
  total_us.reserve(seq.frame_count());
  std::size_t ok_count = 0;
  std::size_t valid_count = 0;
  bool write_ok = std::fputs(kHeader, out) >= 0;
  for (std::size_t f = 0; f < seq.frame_count() && write_ok; ++f) {
    const double time_s =
        seq.frames[f].timestamp_s.value_or(static_cast<double>(f) / kFallbackRateHz);
    const detect::Detection& d = det.detect(seq.frame(f));
    detect::FilteredPose fp;
    if (!opt.no_filter) fp = filter.update(d, time_s);
    const std::string row = format_row(f, time_s, d, opt.no_filter ? nullptr : &fp);
    write_ok = std::fputs(row.c_str(), out) >= 0;
    ok_count += d.ok() ? 1U : 0U;
    valid_count += (!opt.no_filter && fp.valid) ? 1U : 0U;
    total_us.push_back(d.times.total_us);
  }
  write_ok = std::fflush(out) == 0 && write_ok;
  if (out != stdout) write_ok = std::fclose(out) == 0 && write_ok;
  if (!write_ok) {
    std::fprintf(stderr, "error: --output: write to '%s' failed\n",
                 opt.output.empty() ? "stdout" : opt.output.c_str());
    return 1;
  }

  if (!opt.quiet) {
    double median_ms = 0.0;
    if (!total_us.empty()) {
      const auto mid = total_us.begin() + static_cast<std::ptrdiff_t>(total_us.size() / 2);
      std::nth_element(total_us.begin(), mid, total_us.end());
      median_ms = 1e-3 * *mid;
    }
    std::fprintf(stderr,
                 "track file %s: %zu volume(s), %zu ok, %zu valid filtered%s, median detect "
                 "%.2f ms\n",
                 opt.input.c_str(), seq.frame_count(), ok_count, valid_count,
                 opt.no_filter ? " (--no-filter)" : "", median_ms);
  }
  return 0;
}

}  // namespace sonoservo::host
