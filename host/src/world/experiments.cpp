#include "world/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "world/world_geometry.hpp"

namespace sonoservo::world {

namespace {

constexpr double kSettleBandMm = 1.0;

bool start(LockstepWorld& w, const fw::Board& board, const WorldOptions& o, std::string& error) {
  return w.init(board, o, error);
}

Eigen::Vector3d sd_of(const std::vector<Eigen::Vector3d>& v) {
  if (v.size() < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  Eigen::Vector3d ss = Eigen::Vector3d::Zero();
  for (const auto& x : v) ss += (x - mean).cwiseAbs2();
  return (ss / static_cast<double>(v.size() - 1)).cwiseSqrt();
}

// Runs to `target` and keeps the hold window's statistics.
HoldStats hold_at(LockstepWorld& w, const Eigen::Vector3d& paper, const ExperimentOptions& opt) {
  const int d = opt.world.depth_axis;
  w.set_target(image_point_from_paper(paper, d));
  w.run_for(opt.settle_s);
  const double t0 = w.time_s();
  w.run_for(opt.hold_s);
  HoldStats h = hold_stats(w.samples(), t0, w.time_s() + 1e-9, d);
  h.target_paper = paper;
  return h;
}

}  // namespace

std::vector<Eigen::Vector3d> table1_locations() {
  return {{28, 50, 100}, {48, 30, 100}, {48, 50, 100}, {48, 70, 100}, {48, 50, 50}};
}

HoldStats hold_stats(const std::vector<Sample>& log, double t0_s, double t1_s, int depth_axis) {
  HoldStats h;
  std::vector<Eigen::Vector3d> truth;
  std::vector<Eigen::Vector3d> tracked;
  Eigen::Vector3d err_sum = Eigen::Vector3d::Zero();
  double abs_sum = 0.0;
  for (const Sample& s : log) {
    if (s.t_s < t0_s || s.t_s >= t1_s) continue;
    const Eigen::Vector3d tp = paper_from_image_point(s.true_tip_image, depth_axis);
    truth.push_back(tp);
    const Eigen::Vector3d e = tp - paper_from_image_point(s.target_image, depth_axis);
    err_sum += e;
    abs_sum += e.norm();
    if (s.tracked) tracked.push_back(paper_from_image_point(s.tracked_tip_image, depth_axis));
  }
  h.samples = truth.size();
  h.tracked = tracked.size();
  if (truth.empty()) return h;
  const auto n = static_cast<double>(truth.size());
  h.mean_error_paper = err_sum / n;
  h.mean_error_mm = h.mean_error_paper.norm();
  h.mean_abs_error_mm = abs_sum / n;
  h.sd_paper = sd_of(truth);
  h.sd_magnitude_mm = h.sd_paper.norm();
  h.sd_tracked_paper = sd_of(tracked);
  h.sd_tracked_magnitude_mm = h.sd_tracked_paper.norm();
  return h;
}

ExperimentReport run_table1(const fw::Board& board, const ExperimentOptions& opt) {
  ExperimentReport r;
  LockstepWorld w;
  if (!start(w, board, opt.world, r.error)) return r;
  for (const Eigen::Vector3d& p : table1_locations()) r.holds.push_back(hold_at(w, p, opt));
  r.log = w.samples();
  return r;
}

ExperimentReport run_rotation(const fw::Board& board, const ExperimentOptions& opt) {
  ExperimentReport r;
  LockstepWorld w;
  if (!start(w, board, opt.world, r.error)) return r;
  const Eigen::Vector3d where{48, 50, 85};
  w.set_target(image_point_from_paper(where, opt.world.depth_axis));
  w.run_for(opt.settle_s);
  const int steps = std::max(1, opt.rotation_steps);
  for (int k = 0; k < steps; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / steps;
    w.set_theta(theta);
    HoldStats h = hold_at(w, where, opt);
    h.theta_deg = theta * 180.0 / std::numbers::pi;
    r.holds.push_back(h);
  }
  r.log = w.samples();
  return r;
}

ExperimentReport run_velocity(const fw::Board& board, const ExperimentOptions& opt) {
  ExperimentReport r;
  const int d = opt.world.depth_axis;
  const Eigen::Vector3d from_p{40, 50, 50};
  const Eigen::Vector3d to_p{40, 50, 90};
  const Eigen::Vector3d from_i = image_point_from_paper(from_p, d);
  const Eigen::Vector3d to_i = image_point_from_paper(to_p, d);
  const double length = (to_i - from_i).norm();
  std::vector<std::pair<double, double>> runs;  // speed, waypoint spacing
  for (double v : opt.speeds_mm_s) {
    runs.emplace_back(v, 0.0);
    if (opt.waypoints_mm > 0.0) runs.emplace_back(v, opt.waypoints_mm);
  }
  for (const auto& [v, spacing] : runs) {
    LockstepWorld w;
    WorldOptions wo = opt.world;
    wo.servo.waypoint_spacing_mm = spacing;
    if (!start(w, board, wo, r.error)) return r;
    w.set_target(from_i);
    w.run_for(opt.settle_s);
    w.set_speed(v);
    const double t_start = w.time_s();
    const std::size_t first = w.samples().size();
    w.set_target(to_i);
    // The tool point moves at v; the tip a little slower through the port's lever.
    w.run_for(1.5 * length / v + opt.settle_s);
    const auto& log = w.samples();
    Traverse tr =
        traverse_stats(std::span<const Sample>(log).subspan(first), t_start, from_i, to_i);
    tr.speed_mm_s = v;
    tr.waypoint_spacing_mm = spacing;
    r.traverses.push_back(std::move(tr));
  }
  return r;
}

Traverse traverse_stats(std::span<const Sample> log, double t_start_s,
                        const Eigen::Vector3d& from_i, const Eigen::Vector3d& to_i) {
  Traverse tr;
  if (log.empty()) return tr;
  const Eigen::Vector3d u = (to_i - from_i).normalized();
  const double length = (to_i - from_i).norm();
  double last_out = t_start_s;
  bool rose = false;
  for (const Sample& s : log) {
    const Eigen::Vector3d e = s.true_tip_image - to_i;
    tr.overshoot_mm = std::max(tr.overshoot_mm, e.dot(u));
    const Eigen::Vector3d rel = s.true_tip_image - from_i;
    tr.max_lateral_mm = std::max(tr.max_lateral_mm, (rel - rel.dot(u) * u).norm());
    if (e.norm() > kSettleBandMm) last_out = s.t_s;
    if (!rose && rel.dot(u) >= 0.9 * length) {
      rose = true;
      tr.rise_s = s.t_s - t_start_s;
    }
  }
  tr.settling_s = last_out - t_start_s;
  // Dynamic overshoot: past where the tip came to rest (the mean of the last second).
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  int n_rest = 0;
  for (const Sample& s : log) {
    if (s.t_s >= log.back().t_s - 1.0) {
      rest += s.true_tip_image;
      ++n_rest;
    }
  }
  if (n_rest > 0) {
    rest /= n_rest;
    const double rest_u = (rest - to_i).dot(u);
    tr.overshoot_past_rest_mm = std::max(0.0, tr.overshoot_mm - std::max(0.0, rest_u));
  }
  tr.final_error_mm = log.back().true_error_mm;
  tr.log.assign(log.begin(), log.end());
  return tr;
}

ExperimentReport run_port(const fw::Board& board, const ExperimentOptions& opt) {
  ExperimentReport r;
  struct Variant {
    const char* name;
    Mapping mapping;
    bool online;
  };
  const Variant variants[] = {{"paper: absolute mapping (eq. 2)", Mapping::kAbsolute, false},
                              {"closed loop on the image error", Mapping::kClosedLoop, false},
                              {"closed loop + online port estimate", Mapping::kClosedLoop, true}};
  const auto locations = table1_locations();
  for (const Variant& v : variants) {
    WorldOptions wo = opt.world;
    wo.port_error_mm = Eigen::Vector3d(opt.port_error_mm, 0.0, 0.0);
    wo.servo.mapping = v.mapping;
    wo.online_port = v.online;
    LockstepWorld w;
    if (!start(w, board, wo, r.error)) return r;
    PortRun pr;
    pr.name = v.name;
    pr.port_error_start_mm = (w.controller_port() - w.true_port()).norm();
    // Motion through the Table 1 locations: the shaft sweeps about the port.
    const double per = opt.port_motion_s / static_cast<double>(locations.size());
    for (const auto& p : locations) {
      w.set_target(image_point_from_paper(p, wo.depth_axis));
      w.run_for(per);
    }
    const HoldStats h = hold_at(w, {48, 50, 85}, opt);
    pr.final_error_mm = h.mean_abs_error_mm;
    pr.port_error_end_mm = (w.controller_port() - w.true_port()).norm();
    Eigen::Vector3d est;
    if (w.port_estimate(est)) pr.port_estimate_error_mm = (est - w.true_port()).norm();
    pr.model_tip_error_mm = w.samples().empty() ? 0.0 : w.samples().back().model_tip_error_mm;
    pr.log = w.samples();
    r.port_runs.push_back(std::move(pr));
  }
  return r;
}

}  // namespace sonoservo::world
