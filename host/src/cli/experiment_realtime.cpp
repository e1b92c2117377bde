#include "cli/experiment_realtime.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <span>
#include <utility>

#include "cli/experiment_realtime_run.hpp"
#include "cli/track_follow_summary.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::host {

namespace {

using realtime::columns;
using realtime::Csv;
using realtime::dbl;
using realtime::i64;
using realtime::Joined;
using realtime::kTrackerMarginS;
using realtime::num;
using realtime::read_csv;
using realtime::Run;
using realtime::servo_run;

constexpr int kDepthAxis = 1;         // the scanner's depth axis (sim world's default)
constexpr double kPortErrorMm = 5.0;  // along x, as in the lock-step port experiment
constexpr double kPortMotionS = 20.0;

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string csv3(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "%.3f,%.3f,%.3f", v.x(), v.y(), v.z());
  return b;
}

// Consecutive samples with one target.
struct Segment {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  std::size_t first = 0;
  std::size_t last = 0;  // inclusive
  double t0_s = 0.0;
  double t1_s = 0.0;
};

std::vector<Segment> segments(const std::vector<world::Sample>& log) {
  std::vector<Segment> out;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (out.empty() || (log[i].target_image - out.back().target).norm() > 0.01) {
      out.push_back({log[i].target_image, i, i, log[i].t_s, log[i].t_s});
    } else {
      out.back().last = i;
      out.back().t1_s = log[i].t_s;
    }
  }
  return out;
}

std::string target_arg(const Eigen::Vector3d& paper) {
  return csv3(world::image_point_from_paper(paper, kDepthAxis));
}

void progress(const RealtimeOptions& opt, const std::string& what, double expected_s) {
  if (opt.quiet) return;
  std::printf("[real time] %s (about %.0f s)\n", what.c_str(), expected_s);
  std::fflush(stdout);
}

std::string rate_note(const std::string& what, const Joined& j) {
  return what + ": " + std::to_string(j.volumes) + " volumes rendered (" + f2(j.volumes_per_s) +
         "/s), " + std::to_string(j.samples.size()) + " analysed" +
         (j.unmatched > 0 ? ", " + std::to_string(j.unmatched) + " without a truth row" : "");
}

// The tracker's latency line, if it printed one.
std::string latency_line(const std::string& out) {
  const auto p = out.find("latency volume");
  if (p == std::string::npos) return {};
  const auto e = out.find('\n', p);
  return out.substr(p, e == std::string::npos ? std::string::npos : e - p);
}

double settle_of(const RealtimeOptions& o) {
  return o.quick ? std::min(o.settle_s, 5.0) : o.settle_s;
}
double hold_of(const RealtimeOptions& o) {
  return o.quick ? std::min(o.hold_s, 3.0) : o.hold_s;
}

}  // namespace

RealtimeReport realtime_table1(const RealtimeOptions& opt) {
  RealtimeReport out;
  world::ExperimentReport& r = out.report;
  std::vector<Eigen::Vector3d> locs = world::table1_locations();
  if (opt.quick) locs.resize(2);
  const double settle = settle_of(opt);
  const double hold = hold_of(opt);
  std::vector<std::string> live = {"--dwell", num(settle + hold)};
  for (const auto& p : locs) {
    live.emplace_back("--target");
    live.push_back(target_arg(p));
  }
  const double expected = static_cast<double>(locs.size()) * (settle + hold);
  progress(opt,
           "table1: sim world + track live through " + std::to_string(locs.size()) + " locations",
           expected + 10.0);
  Run run(opt, "table1");
  Joined j;
  std::string tracker_out;
  if (!run.open(r.error) || !servo_run(run, {}, live, expected, j, tracker_out, r.error))
    return out;
  const std::vector<Segment> segs = segments(j.samples);
  for (std::size_t i = 0; i < locs.size(); ++i) {
    world::HoldStats h;
    if (i < segs.size()) {
      h = world::hold_stats(j.samples, segs[i].t0_s + settle, segs[i].t1_s + 1e-9, kDepthAxis);
    }
    h.target_paper = locs[i];
    r.holds.push_back(h);
  }
  if (segs.size() != locs.size()) {
    out.notes.push_back("track live logged " + std::to_string(segs.size()) + " targets of " +
                        std::to_string(locs.size()));
  }
  r.log = j.samples;
  out.notes.push_back(rate_note("table1", j));
  const std::string lat = latency_line(tracker_out);
  if (!lat.empty()) out.notes.push_back("track live: " + lat);
  return out;
}

RealtimeReport realtime_rotation(const RealtimeOptions& opt) {
  RealtimeReport out;
  world::ExperimentReport& r = out.report;
  const int steps = opt.quick ? 4 : 12;
  const double settle = settle_of(opt);
  const double hold = hold_of(opt);
  const Eigen::Vector3d where{48, 50, 85};
  double t_offset = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double theta_deg = 360.0 * k / steps;
    const std::string name = "rotation-" + num(theta_deg, 0);
    progress(opt, name + ": sim world --theta-deg " + num(theta_deg, 0) + " + track live",
             settle + hold + 10.0);
    Run run(opt, name);
    Joined j;
    std::string tracker_out;
    if (!run.open(r.error) ||
        !servo_run(run, {"--theta-deg", num(theta_deg, 1)},
                   {"--dwell", num(settle + hold), "--target", target_arg(where)}, settle + hold, j,
                   tracker_out, r.error)) {
      r.error = name + ": " + r.error;
      return out;
    }
    const double t_end = j.samples.back().t_s;
    world::HoldStats h = world::hold_stats(j.samples, settle, t_end + 1e-9, kDepthAxis);
    h.target_paper = where;
    h.theta_deg = theta_deg;
    r.holds.push_back(h);
    for (world::Sample s : j.samples) {
      s.t_s += t_offset;
      r.log.push_back(s);
    }
    t_offset += t_end + 1.0;
    out.notes.push_back(rate_note(name, j));
  }
  return out;
}

RealtimeReport realtime_velocity(const RealtimeOptions& opt) {
  RealtimeReport out;
  world::ExperimentReport& r = out.report;
  const std::vector<double> speeds =
      opt.quick ? std::vector<double>{5.0, 10.0} : std::vector<double>{1.0, 3.0, 5.0, 10.0};
  const double settle = settle_of(opt);
  const Eigen::Vector3d from_p{40, 50, 50};
  const Eigen::Vector3d to_p{40, 50, 90};
  const Eigen::Vector3d from_i = world::image_point_from_paper(from_p, kDepthAxis);
  const Eigen::Vector3d to_i = world::image_point_from_paper(to_p, kDepthAxis);
  const double length = (to_i - from_i).norm();
  for (double v : speeds) {
    const std::string name = "velocity-" + num(v, 0);
    const double traverse_s = 1.5 * length / v + settle;
    progress(opt, name + ": sim world + track live at " + num(v, 0) + " mm/s",
             settle + traverse_s + 10.0);
    Run run(opt, name);
    if (!run.open(r.error)) return out;
    // The approach at the board's speed, the traverse at v (targets file: x,y,z,dwell,speed).
    {
      std::ofstream f(run.path("targets.csv"));
      f << csv3(from_i) << "," << num(settle) << ",0\n"
        << csv3(to_i) << "," << num(traverse_s) << "," << num(v) << "\n";
      if (!f) {
        r.error = "cannot write " + run.path("targets.csv");
        return out;
      }
    }
    Joined j;
    std::string tracker_out;
    if (!servo_run(run, {}, {"--targets-file", run.path("targets.csv")}, settle + traverse_s, j,
                   tracker_out, r.error)) {
      r.error = name + ": " + r.error;
      return out;
    }
    const std::vector<Segment> segs = segments(j.samples);
    if (segs.size() < 2) {
      r.error = name;
      r.error.append(": track live logged ")
          .append(std::to_string(segs.size()))
          .append(" of 2 targets: ")
          .append(tracker_out);
      return out;
    }
    // As world::run_velocity, on the second target's samples.
    const Segment& sg = segs[1];
    world::Traverse tr = world::traverse_stats(
        std::span<const world::Sample>(j.samples).subspan(sg.first, sg.last + 1 - sg.first),
        sg.t0_s, from_i, to_i);
    tr.speed_mm_s = v;
    r.traverses.push_back(std::move(tr));
    out.notes.push_back(rate_note(name, j));
  }
  return out;
}

RealtimeReport realtime_port(const RealtimeOptions& opt) {
  RealtimeReport out;
  world::ExperimentReport& r = out.report;
  struct Variant {
    const char* name;
    const char* tag;
    bool absolute;
    bool online;
  };
  const Variant variants[] = {{"paper: absolute mapping (eq. 2)", "absolute", true, false},
                              {"closed loop on the image error", "closed", false, false},
                              {"closed loop + online port estimate", "online", false, true}};
  const double settle = settle_of(opt);
  const double hold = hold_of(opt);
  const double motion_s = opt.quick ? 10.0 : kPortMotionS;
  const auto locations = world::table1_locations();
  const double per = motion_s / static_cast<double>(locations.size());
  const Eigen::Vector3d error_vec(kPortErrorMm, 0.0, 0.0);
  for (const Variant& v : variants) {
    const std::string name = std::string("port-") + v.tag;
    const double expected = motion_s + settle + hold;
    progress(opt, name + ": sim world --port-error 5,0,0 + track live", expected + 10.0);
    Run run(opt, name);
    if (!run.open(r.error)) return out;
    {
      std::ofstream f(run.path("targets.csv"));
      for (const auto& p : locations) f << target_arg(p) << "," << num(per) << "\n";
      f << target_arg({48, 50, 85}) << "," << num(settle + hold) << "\n";
      if (!f) {
        r.error = "cannot write " + run.path("targets.csv");
        return out;
      }
    }
    std::vector<std::string> live = {"--targets-file", run.path("targets.csv")};
    if (v.absolute) live.emplace_back("--absolute");
    if (v.online) {
      live.insert(live.end(),
                  {"--online-port", "--board", opt.board, "--port-log", run.path("port.csv")});
    }
    Joined j;
    std::string tracker_out;
    if (!servo_run(run, {"--port-error", csv3(error_vec)}, live, expected, j, tracker_out,
                   r.error)) {
      r.error = name + ": " + r.error;
      return out;
    }
    const std::vector<Segment> segs = segments(j.samples);
    world::PortRun pr;
    pr.name = v.name;
    pr.port_error_start_mm = error_vec.norm();
    pr.port_error_end_mm = pr.port_error_start_mm;
    if (!segs.empty()) {
      const Segment& last = segs.back();
      pr.final_error_mm =
          world::hold_stats(j.samples, last.t0_s + settle, last.t1_s + 1e-9, kDepthAxis)
              .mean_abs_error_mm;
    }
    // The controller's port: the board's (true + error) until a SET_PORT it accepted.
    std::vector<std::pair<std::int64_t, Eigen::Vector3d>> sent;
    if (v.online) {
      Csv pc;
      std::vector<std::size_t> c;
      std::string e;
      if (read_csv(run.path("port.csv"), pc, e) &&
          columns(pc, {"wall_ns", "port_x", "port_y", "port_z", "accepted"}, c, "port.csv", e)) {
        for (const auto& row : pc.rows) {
          if (row[c[4]] != "1") continue;
          sent.emplace_back(i64(row[c[0]]),
                            Eigen::Vector3d(dbl(row[c[1]]), dbl(row[c[2]]), dbl(row[c[3]])));
        }
      } else {
        out.notes.push_back(name);
        out.notes.back().append(": ").append(e);
      }
    }
    std::size_t k = 0;
    Eigen::Vector3d ctl_port = j.true_port + error_vec;
    for (std::size_t i = 0; i < j.samples.size(); ++i) {
      while (k < sent.size() && sent[k].first <= j.stamp_ns[i]) ctl_port = sent[k++].second;
      j.samples[i].port_error_mm = (ctl_port - j.true_port).norm();
    }
    if (!sent.empty()) {
      pr.port_error_end_mm = (sent.back().second - j.true_port).norm();
      pr.port_estimate_error_mm = pr.port_error_end_mm;
      // After the motion (the "within 1 mm after 20 s of motion").
      if (segs.size() >= 2) {
        const std::int64_t motion_end = j.t0_ns + static_cast<std::int64_t>(segs.back().t0_s * 1e9);
        std::optional<Eigen::Vector3d> at;
        for (const auto& [ns, p] : sent) {
          if (ns <= motion_end) at = p;
        }
        out.notes.push_back(
            name + ": the controller's port " +
            (at ? f2((*at - j.true_port).norm()) + " mm off" : std::string("not yet updated")) +
            " when the " + num(motion_s, 0) + " s of motion ended (" + std::to_string(sent.size()) +
            " SET_PORT accepted)");
      }
    } else if (v.online) {
      out.notes.push_back(name + ": no SET_PORT was accepted");
    }
    pr.model_tip_error_mm = j.samples.back().model_tip_error_mm;
    pr.log = j.samples;
    r.port_runs.push_back(std::move(pr));
    out.notes.push_back(rate_note(name, j));
  }
  return out;
}

RealtimeFollowing realtime_following(const RealtimeOptions& opt,
                                     const world::FollowingOptions& variant) {
  RealtimeFollowing out;
  world::FollowingOptions& fo = out.options;
  fo.seed = opt.seed;
  fo.us_calibration_mm = variant.us_calibration_mm;
  fo.ept = variant.ept;
  fo.bmode = variant.bmode;
  const bool held = variant.ept || variant.bmode ||
                    variant.us_calibration_mm != world::FollowingOptions{}.us_calibration_mm;
  const double follow_s = opt.quick ? 15.0 : 40.0;
  // Occlusion or hold in sim world's time (the tracker starts after its ports and homes the
  // arm). The hold lasts the still second, the scan and a margin.
  const double hold_for = 14.0;
  fo.ept_at_s = held ? (opt.quick ? 4.0 : 10.0) : -1.0;
  fo.occlude_from_s = held ? -1.0 : (opt.quick ? 10.0 : 25.0);
  fo.occlude_to_s = held ? -1.0 : fo.occlude_from_s + 2.0;
  fo.duration_s = held ? std::max(follow_s, fo.ept_at_s + hold_for + 8.0) : follow_s;
  const double run_s = fo.duration_s;
  std::string label = "following";
  if (held)
    label += fo.ept && fo.bmode ? " (hold, B-mode, EPT)"
             : fo.ept           ? " (hold, EPT)"
             : fo.bmode         ? " (hold, B-mode)"
                                : " (hold)";
  progress(opt, label + ": sim world --scene following + track follow", run_s + 15.0);
  std::string run_name = held ? "following_hold" : "following";
  if (fo.bmode) run_name += "_bmode";
  if (fo.ept) run_name += "_ept";
  Run run(opt, run_name);
  if (!run.open(out.error)) return out;
  std::vector<std::string> world_extra = {
      "--scene",       "following",           "--duration",     num(run_s + kTrackerMarginS, 0),
      "--probe-speed", num(fo.speed_mm_s, 1), "--us-cal-error", num(fo.us_calibration_mm, 2)};
  if (fo.bmode) world_extra.emplace_back("--bmode");
  if (held) {
    world_extra.insert(world_extra.end(), {"--hold", num(fo.ept_at_s, 1) + "," + num(hold_for, 1)});
  } else {
    world_extra.insert(world_extra.end(),
                       {"--occlude", num(fo.occlude_from_s, 1) + "," + num(fo.occlude_to_s, 1)});
  }
  if (!run.start_world(world_extra, false, out.error)) return out;
  int status = 0;
  std::vector<std::string> tracker_extra = {"--duration", num(run_s, 1), "--summary",
                                            run.path("follow_summary.yaml")};
  if (fo.ept) tracker_extra.emplace_back("--ept");
  if (fo.bmode) tracker_extra.emplace_back("--bmode");
  if (!run.run_tracker("follow", tracker_extra, run_s + kTrackerMarginS, status, out.error)) {
    return out;
  }
  Csv t;
  std::vector<std::size_t> c;
  if (!read_csv(run.path("truth.csv"), t, out.error) ||
      !columns(t,
               {"wall_ns", "t_s", "visible", "desired_x", "desired_y", "desired_z", "actual_x",
                "actual_y", "actual_z", "error_mm"},
               c, "the following truth log", out.error)) {
    return out;
  }
  world::FollowingResult& res = out.result;
  const std::int64_t end_ns = run.tracker_end_ns() - 500'000'000;  // before its stop
  double t_follow = -1.0;  // the first row within 5 mm after the tracker started: following
  double last_hidden = -1e9;
  double sq = 0.0;
  double sum = 0.0;
  std::size_t n = 0;
  bool occl_marked = false;
  Eigen::Vector3d occl_start = Eigen::Vector3d::Zero();
  res.log.reserve(t.rows.size());
  for (const auto& row : t.rows) {
    const std::int64_t ns = i64(row[c[0]]);
    const double ts = dbl(row[c[1]]);
    const bool visible = row[c[2]] == "1";
    const Eigen::Vector3d des{dbl(row[c[3]]), dbl(row[c[4]]), dbl(row[c[5]])};
    const Eigen::Vector3d act{dbl(row[c[6]]), dbl(row[c[7]]), dbl(row[c[8]])};
    const double e = dbl(row[c[9]]);
    res.log.push_back({ts, des, act, visible});
    if (ns < run.tracker_start_ns() || ns > end_ns) continue;
    if (t_follow < 0.0 && visible && e < 5.0) t_follow = ts;
    if (t_follow < 0.0) continue;
    ++res.frames;
    res.visible_frames += visible ? 1U : 0U;
    if (!visible) last_hidden = ts;
    if (ts >= fo.occlude_from_s + 0.5 && ts < fo.occlude_to_s) {
      if (!occl_marked) {
        occl_start = act;
        occl_marked = true;
      }
      res.moved_while_occluded_mm =
          std::max(res.moved_while_occluded_mm, (act - occl_start).norm());
    }
    // Statistics after 3 s of following, while the marker is seen and 1 s after it returns;
    // not during the hold (an EPT scan moves the robot across the beam) nor 1 s after.
    if (ts < t_follow + fo.settle_s || !visible || ts < last_hidden + 1.0) continue;
    if (held && ts >= fo.ept_at_s && ts < fo.ept_at_s + hold_for + 1.0) continue;
    sq += e * e;
    sum += e;
    ++n;
    res.max_mm = std::max(res.max_mm, e);
  }
  if (t_follow < 0.0 || n == 0) {
    out.error = "following: the robot never came within 5 mm of the goal (track follow exit " +
                std::to_string(status) + ": " + run.tracker_out() + ")";
    return out;
  }
  res.rms_mm = std::sqrt(sq / static_cast<double>(n));
  res.mean_mm = sum / static_cast<double>(n);
  out.notes.push_back("following: frames are the truth log's rows (sim world's rate); " +
                      std::to_string(n) + " counted from t = " + f2(t_follow + fo.settle_s) +
                      " s (sim world's clock), track follow exit " + std::to_string(status));
  if (!held && !occl_marked) {
    out.notes.push_back("following: the occlusion window was not reached");
  }
  if (!fo.ept && !fo.bmode) return out;
  FollowSummary fs;
  std::string serr;
  if (!read_follow_summary(run.path("follow_summary.yaml"), fs, serr)) {
    out.notes.push_back("following: no summary from track follow (" + serr + ")");
    if (fo.ept) res.ept_error = "no summary from track follow";
    return out;
  }
  if (fo.ept) {
    res.ept_ok = fs.ept_done();
    res.ept_scans = fs.ept_scans;
    if (res.ept_ok) {
      res.ept_correction_mm = fs.ept_correction_mm;
    } else {
      res.ept_error = fs.ept_phase + " (" + std::to_string(fs.ept_scans) + " scan(s) started, " +
                      std::to_string(fs.ept_abandoned) + " abandoned)";
    }
    res.ept_duration_s = hold_for;
  }
  if (fo.bmode) {
    res.bmode_images = static_cast<std::size_t>(fs.bmode_pairs);
    res.bmode_used = fs.bmode_used;
    res.bmode_correction_mm = fs.bmode_correction_mm;
    res.bmode_dots_per_pair = fs.bmode_dots_per_pair;
  }
  return out;
}

}  // namespace sonoservo::host
