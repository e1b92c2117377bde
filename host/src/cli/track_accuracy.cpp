#include "cli/track_accuracy.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "cli/accuracy_plan.hpp"
#include "cli/accuracy_report.hpp"
#include "cli/cli_common.hpp"
#include "cli/track_options.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"
#include "sim_us/us_generator.hpp"

namespace sonoservo::host {

namespace {

constexpr int kDepthAxis = 2;  // the paper's image z is depth
constexpr std::uint64_t kSeedStride = 1000003;
constexpr std::size_t kTargetTrials = 1000;

double ms_between(std::uint64_t a, std::uint64_t b) {
  return 1e-6 * static_cast<double>(b - a);
}

// Everything the workers of one noise level share; each writes only its segments' records.
struct Job {
  const Plan* plan = nullptr;
  const sim_us::ImagingParams* params = nullptr;
  detect::DetectorOptions detector;
  std::uint64_t seed = 1;
  double frame_rate_hz = 25.0;
  std::vector<VolumeRecord>* records = nullptr;
  std::atomic<std::size_t> next_segment{0};
  std::mutex error_mutex;
  std::string error;  // first failure
};

void run_segment(Job& job, const SegmentPlan& seg, detect::Detector& det,
                 detect::PoseFilter& filter, sim_us::Scene& scene, volume::Volume& vol,
                 sim_us::Workspace& ws) {
  const tracking::ImageBox box = job.params->box();
  filter.reset();  // a new placement
  for (std::size_t k = 0; k < seg.frames; ++k) {
    const std::size_t v = seg.first_volume + k;
    VolumeRecord& r = (*job.records)[v];
    r.segment = seg.index;
    r.frame = k;
    r.seed = job.seed * kSeedStride + v;
    r.time_s = static_cast<double>(k) / job.frame_rate_hz;

    const FramePose fp = frame_pose(seg, k, kDepthAxis);
    scene.T_i_m =
        sim_us::pose_from_tip(fp.tip_mm, fp.axis, fp.theta_rad, box, scene.instrument).T_i_m;
    const std::uint64_t t0 = steady_ns();
    const sim_us::GenerateResult g = sim_us::generate(scene, *job.params, r.seed, vol, ws);
    const std::uint64_t t1 = steady_ns();
    if (!g.ok() || !g.truth.ok()) {
      std::lock_guard<std::mutex> lock(job.error_mutex);
      if (job.error.empty()) {
        job.error = "volume " + std::to_string(v) + ": " +
                    (g.ok() ? std::string(tracking::to_string(g.truth.frame_status))
                            : std::string(g.message));
      }
      return;
    }
    const detect::Detection& d = det.detect(vol);
    const std::uint64_t t2 = steady_ns();
    const detect::FilteredPose f = filter.update(d, r.time_s);

    const sim_us::GroundTruth& t = g.truth;
    r.true_tip_mm = t.tip_mm;
    r.true_theta_rad = t.theta_rad;
    r.true_t_mm = t.t_mm;
    r.true_depth_mm = t.tip_mm(kDepthAxis);
    r.status = d.status;
    r.raw_ok = d.ok();
    if (r.raw_ok) {
      r.raw = pose_error(d.pose.tip_mm, d.pose.axis, d.marker.theta_rad, d.marker.t_mm, t.tip_mm,
                         t.axis, t.theta_rad, t.t_mm);
    }
    r.confidence = d.pose.confidence;
    r.filt_valid = f.valid;
    r.event = f.event;
    if (f.valid) {
      r.filt = pose_error(f.pose.tip_mm, f.pose.axis, f.theta_rad, f.t_mm, t.tip_mm, t.axis,
                          t.theta_rad, t.t_mm);
    }
    r.times = d.times;
    r.generate_ms = ms_between(t0, t1);
    r.detect_ms = ms_between(t1, t2);
  }
}

void run_worker(Job& job) {
  detect::Detector det(job.detector, &steady_ns);
  detect::PoseFilter filter({}, job.detector.geometry);
  sim_us::Scene scene;
  volume::Volume vol;
  sim_us::Workspace ws;
  const std::vector<SegmentPlan>& segments = job.plan->segments;
  for (;;) {
    const std::size_t s = job.next_segment.fetch_add(1);
    if (s >= segments.size()) return;
    {
      std::lock_guard<std::mutex> lock(job.error_mutex);
      if (!job.error.empty()) return;
    }
    run_segment(job, segments[s], det, filter, scene, vol, ws);
  }
}

}  // namespace

bool parse_noise_levels(const std::string& text, std::vector<double>& out) {
  out.clear();
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    if (item.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !(v >= 0.0 && v <= 10.0)) return false;
    out.push_back(v);
    start = comma + 1;
  }
  return !out.empty();
}

int run_track_accuracy(const TrackAccuracyOptions& opt) {
  // Options.
  std::vector<double> noise_levels;
  if (!parse_noise_levels(opt.noise, noise_levels)) {
    return option_error("--noise",
                        "'" + opt.noise + "': expected a comma list of numbers in [0, 10]");
  }
  detect::DetectorOptions dopt;
  dopt.depth_axis = kDepthAxis;
  if (!parse_shaft_method(opt.method, dopt.shaft_method)) {
    return option_error("--method", "'" + opt.method + "': must be robust or paper");
  }
  if (opt.trials < 1 || opt.trials > 1000000)
    return option_error("--trials", "must be in [1, 1000000]");
  if (opt.frames_per_segment < 1 || opt.frames_per_segment > 100000) {
    return option_error("--frames-per-segment", "must be in [1, 100000]");
  }
  if (opt.jobs < 1 || opt.jobs > 256) return option_error("--jobs", "must be in [1, 256]");
  if (!(std::isfinite(opt.theta_rate_deg_s) && std::abs(opt.theta_rate_deg_s) <= 3600.0)) {
    return option_error("--theta-rate", "must be in [-3600, 3600] deg/s");
  }
  if (!(opt.frame_rate_hz > 0.0 && opt.frame_rate_hz <= 1000.0)) {
    return option_error("--rate", "must be in (0, 1000] Hz");
  }

  sim_us::ImagingParams base;
  base.depth_axis = kDepthAxis;
  sim_us::Scene scene;
  dopt.geometry.tip_offset_mm = scene.instrument.tip_offset_mm;
  PlanOptions popt;
  popt.trials = opt.trials;
  popt.frames_per_segment = opt.frames_per_segment;
  popt.seed = opt.seed;
  popt.frame_rate_hz = opt.frame_rate_hz;
  popt.theta_rate_deg_s = opt.theta_rate_deg_s;
  const Plan plan = plan_segments(popt, base, scene.instrument);
  if (!plan.ok()) return option_error("plan", plan.problem);

  std::FILE* csv = nullptr;
  if (!opt.csv_path.empty()) {
    csv = std::fopen(opt.csv_path.c_str(), "wb");
    if (csv == nullptr) return option_error("--csv", "cannot create '" + opt.csv_path + "'");
    write_csv_header(csv);
  }
  const unsigned jobs =
      static_cast<unsigned>(std::min<std::size_t>(opt.jobs, plan.segments.size()));
  if (!opt.quiet) {
    std::printf(
        "sonoservo track accuracy: method %s, seed %llu, %zu volumes per noise level in %zu "
        "segments of <= %zu at %.3g Hz over %zu locations (depth along z), theta rate %.3g "
        "deg/s, %u job(s)\n",
        opt.method.c_str(), static_cast<unsigned long long>(opt.seed), opt.trials,
        plan.segments.size(), opt.frames_per_segment, opt.frame_rate_hz, plan.locations.size(),
        opt.theta_rate_deg_s, jobs);
  }

  bool have_nominal = false;
  RowSummary nominal_all;
  int rc = 0;
  for (double noise : noise_levels) {
    sim_us::ImagingParams params = base;
    params.scale_noise(noise);
    std::vector<VolumeRecord> records(opt.trials);
    Job job;
    job.plan = &plan;
    job.params = &params;
    job.detector = dopt;
    job.seed = opt.seed;
    job.frame_rate_hz = opt.frame_rate_hz;
    job.records = &records;
    const std::uint64_t t0 = steady_ns();
    std::vector<std::thread> workers;
    for (unsigned w = 1; w < jobs; ++w) workers.emplace_back([&job] { run_worker(job); });
    run_worker(job);
    for (std::thread& t : workers) t.join();
    if (!job.error.empty()) {
      std::fprintf(stderr, "error: noise %.3g: %s\n", noise, job.error.c_str());
      rc = 1;
      break;
    }
    const std::vector<RowSummary> rows = table_rows(records, plan);
    if (!opt.quiet) {
      print_table(noise, rows, records);
      std::printf("noise %.3g done in %.1f s\n", noise, 1e-3 * ms_between(t0, steady_ns()));
    }
    if (std::abs(noise - 1.0) < 1e-9) {
      have_nominal = true;
      nominal_all = rows.front();
    }
    if (csv != nullptr) write_csv_rows(csv, noise, records, plan);
  }
  if (csv != nullptr) {
    const bool write_ok = std::ferror(csv) == 0;
    if (std::fclose(csv) != 0 || !write_ok) {
      std::fprintf(stderr, "error: --csv: write to '%s' failed\n", opt.csv_path.c_str());
      return 1;
    }
  }
  if (rc != 0) return rc;
  const bool pass = check_targets(have_nominal ? &nominal_all : nullptr, kTargetTrials);
  std::fflush(stdout);
  return (!pass && opt.require_targets) ? 3 : 0;
}

}  // namespace sonoservo::host
