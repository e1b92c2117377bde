#include "cli/accuracy_report.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <numbers>

#include "tracking/marker_pose.hpp"

namespace sonoservo::host {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double median_of(const std::vector<VolumeRecord>& records,
                 const std::function<double(const VolumeRecord&)>& get) {
  std::vector<double> v;
  v.reserve(records.size());
  for (const VolumeRecord& r : records) v.push_back(get(r));
  return percentile(std::move(v), 50.0);
}

RowSummary summarize_row(std::string name, const std::vector<VolumeRecord>& records,
                         const std::function<bool(const VolumeRecord&)>& in_row) {
  std::vector<PoseError> raw, filt;
  std::size_t total = 0;
  for (const VolumeRecord& r : records) {
    if (!in_row(r)) continue;
    ++total;
    if (r.raw_ok) raw.push_back(r.raw);
    if (r.filt_valid) filt.push_back(r.filt);
  }
  return {std::move(name), summarize(raw, total), summarize(filt, total)};
}

void print_summary(const char* row, const char* kind, const ErrorSummary& s) {
  char reported[32];
  std::snprintf(reported, sizeof reported, "%zu/%zu", s.reported, s.total);
  if (s.reported == 0) {  // nothing to measure: dashes, not zeros
    std::printf("%-22s %-4s %11s %6.1f%%  %6s %6s  %6s %6s  %7s %7s  %5s %6s\n", row, kind,
                reported, 100.0 * s.report_rate(), "-", "-", "-", "-", "-", "-", "-", "-");
    return;
  }
  std::printf("%-22s %-4s %11s %6.1f%%  %6.3f %6.3f  %6.3f %6.3f  %7.3f %7.3f  %5zu %5.1f%%\n", row,
              kind, reported, 100.0 * s.report_rate(), s.axis_p50_deg, s.axis_p95_deg, s.tip_rms_mm,
              s.tip_p95_mm, s.theta_rms_deg, s.t_rms_mm, s.gross, 100.0 * s.gross_rate());
}

}  // namespace

PoseError pose_error(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis, double theta_rad,
                     double t_mm, const Eigen::Vector3d& true_tip_mm,
                     const Eigen::Vector3d& true_axis, double true_theta_rad, double true_t_mm) {
  PoseError e;
  const double n = axis.norm() * true_axis.norm();
  const double c = n > 0.0 ? axis.dot(true_axis) / n : -1.0;
  e.axis_deg = std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg;
  e.tip_mm = (tip_mm - true_tip_mm).norm();
  e.theta_deg = tracking::angle_difference_rad(theta_rad, true_theta_rad) * kRadToDeg;
  e.t_mm = t_mm - true_t_mm;
  return e;
}

void write_csv_header(std::FILE* f) {
  std::fprintf(f,
               "noise,segment,location,frame,volume_seed,time_s,true_tip_x_mm,true_tip_y_mm,"
               "true_tip_z_mm,true_theta_deg,true_t_mm,status,raw_ok,raw_axis_err_deg,"
               "raw_tip_err_mm,raw_theta_err_deg,raw_t_err_mm,confidence,filt_valid,"
               "filt_event,filt_axis_err_deg,filt_tip_err_mm,filt_theta_err_deg,filt_t_err_mm,"
               "candidates_us,shaft_us,marker_us,total_us,detect_ms,generate_ms\n");
}

void write_csv_rows(std::FILE* f, double noise, const std::vector<VolumeRecord>& records,
                    const Plan& plan) {
  static const char* const kEvents[] = {"accepted", "gated", "coasted", "initialised", "lost"};
  for (const VolumeRecord& r : records) {
    const SegmentPlan& s = plan.segments[r.segment];
    std::string csv_name = plan.locations[s.location].name;  // "(28;50;100)": no commas
    std::replace(csv_name.begin(), csv_name.end(), ',', ';');
    std::fprintf(f, "%.6g,%zu,%s,%zu,%llu,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%d,", noise, r.segment,
                 csv_name.c_str(), r.frame, static_cast<unsigned long long>(r.seed), r.time_s,
                 r.true_tip_mm.x(), r.true_tip_mm.y(), r.true_tip_mm.z(),
                 r.true_theta_rad * kRadToDeg, r.true_t_mm,
                 std::string(detect::to_string(r.status)).c_str(), r.raw_ok ? 1 : 0);
    if (r.raw_ok) {
      std::fprintf(f, "%.5f,%.5f,%.5f,%.5f,", r.raw.axis_deg, r.raw.tip_mm, r.raw.theta_deg,
                   r.raw.t_mm);
    } else {
      std::fprintf(f, ",,,,");
    }
    const auto ev = static_cast<std::size_t>(r.event);
    std::fprintf(f, "%.4f,%d,%s,", r.confidence, r.filt_valid ? 1 : 0,
                 ev < std::size(kEvents) ? kEvents[ev] : "?");
    if (r.filt_valid) {
      std::fprintf(f, "%.5f,%.5f,%.5f,%.5f,", r.filt.axis_deg, r.filt.tip_mm, r.filt.theta_deg,
                   r.filt.t_mm);
    } else {
      std::fprintf(f, ",,,,");
    }
    std::fprintf(f, "%.2f,%.2f,%.2f,%.2f,%.4f,%.3f\n", r.times.candidates_us, r.times.shaft_us,
                 r.times.marker_us, r.times.total_us, r.detect_ms, r.generate_ms);
  }
}

std::vector<RowSummary> table_rows(const std::vector<VolumeRecord>& records, const Plan& plan) {
  std::vector<RowSummary> rows;
  rows.push_back(summarize_row("all", records, [](const VolumeRecord&) { return true; }));
  for (std::size_t l = 0; l < plan.locations.size(); ++l) {
    if (!plan.locations[l].paper) continue;
    rows.push_back(summarize_row(
        "tip " + plan.locations[l].name, records,
        [&plan, l](const VolumeRecord& r) { return plan.segments[r.segment].location == l; }));
  }
  rows.push_back(summarize_row("depth < 60 mm", records,
                               [](const VolumeRecord& r) { return r.true_depth_mm < 60.0; }));
  rows.push_back(summarize_row("depth 60-100 mm", records, [](const VolumeRecord& r) {
    return r.true_depth_mm >= 60.0 && r.true_depth_mm <= 100.0;
  }));
  rows.push_back(summarize_row("depth > 100 mm", records,
                               [](const VolumeRecord& r) { return r.true_depth_mm > 100.0; }));
  for (int q = 0; q < 4; ++q) {
    char name[32];
    std::snprintf(name, sizeof name, "theta %d-%d deg", 90 * q, 90 * (q + 1));
    rows.push_back(summarize_row(name, records, [q](const VolumeRecord& r) {
      const int quadrant = std::min(3, static_cast<int>(r.true_theta_rad * kRadToDeg / 90.0));
      return quadrant == q;
    }));
  }
  return rows;
}

void print_table(double noise, const std::vector<RowSummary>& rows,
                 const std::vector<VolumeRecord>& records) {
  std::printf("\nnoise %.3g: raw = every detection with status ok, filt = valid filter output\n",
              noise);
  std::printf("%-22s %-4s %11s %7s  %13s  %13s  %7s %7s  %12s\n", "", "", "reported", "rate",
              "axis [deg]", "tip [mm]", "theta", "t", "gross");
  std::printf("%-22s %-4s %11s %7s  %6s %6s  %6s %6s  %7s %7s  %5s %6s\n", "row", "pose", "n/total",
              "", "p50", "p95", "RMS", "p95", "RMS deg", "RMS mm", "n", "rate");
  for (const RowSummary& r : rows) {
    print_summary(r.name.c_str(), "raw", r.raw);
    print_summary("", "filt", r.filt);
  }
  const double detect_ms = median_of(records, [](const VolumeRecord& r) { return r.detect_ms; });
  const double gen_ms = median_of(records, [](const VolumeRecord& r) { return r.generate_ms; });
  std::printf(
      "median per volume: detect %.3f ms (stages: candidates %.3f, shaft %.3f, marker %.3f, "
      "total %.3f ms), generate %.1f ms\n",
      detect_ms,
      1e-3 * median_of(records, [](const VolumeRecord& r) { return r.times.candidates_us; }),
      1e-3 * median_of(records, [](const VolumeRecord& r) { return r.times.shaft_us; }),
      1e-3 * median_of(records, [](const VolumeRecord& r) { return r.times.marker_us; }),
      1e-3 * median_of(records, [](const VolumeRecord& r) { return r.times.total_us; }), gen_ms);
}

bool check_targets(const RowSummary* all, std::size_t min_trials) {
  if (all == nullptr) {
    std::printf("targets: noise 1.0 not among --noise: not checked (FAIL)\n");
    return false;
  }
  const ErrorSummary& s = all->filt;
  const bool any = s.reported > 0;
  bool pass = true;
  auto line = [&pass](const char* what, bool ok, const std::string& measured) {
    // Pad by display columns (the labels hold multi-byte UTF-8 characters).
    int width = 0;
    for (const char* c = what; *c != '\0'; ++c) width += (*c & 0xC0) != 0x80 ? 1 : 0;
    std::printf("target %s%*s %-28s %s\n", what, std::max(0, 18 - width), "", measured.c_str(),
                ok ? "PASS" : "FAIL");
    pass = pass && ok;
  };
  char buf[96];
  std::printf("\ntargets (filtered poses, noise 1.0; %zu of %zu volumes reported):\n", s.reported,
              s.total);
  std::snprintf(buf, sizeof buf, "%.3f deg", s.axis_p95_deg);
  line("axis p95 ≤ 0.5°", any && s.axis_p95_deg <= 0.5, any ? buf : "nothing reported");
  std::snprintf(buf, sizeof buf, "%.3f mm", s.tip_rms_mm);
  line("tip RMS ≤ 0.5 mm", any && s.tip_rms_mm <= 0.5, any ? buf : "nothing reported");
  std::snprintf(buf, sizeof buf, "%.3f deg", s.theta_rms_deg);
  line("θ RMS ≤ 3°", any && s.theta_rms_deg <= 3.0, any ? buf : "nothing reported");
  std::snprintf(buf, sizeof buf, "%zu gross of %zu", s.gross, s.reported);
  line("no gross error", any && s.gross == 0, any ? buf : "nothing reported");
  std::snprintf(buf, sizeof buf, "%zu volumes", s.total);
  line("≥1000 trials", s.total >= min_trials, buf);
  return pass;
}

}  // namespace sonoservo::host
