// The detection pipeline (detector.hpp, docs/detection.md).
#include "detect/detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <span>

#include "detect/candidates.hpp"
#include "detect/edge_solve.hpp"
#include "detect/ridges.hpp"
#include "detect/strip.hpp"
#include "detect/surface_fit.hpp"

namespace sonoservo::detect {

std::string_view to_string(DetectStatus s) {
  switch (s) {
    case DetectStatus::kOk:
      return "ok";
    case DetectStatus::kBadVolume:
      return "not a 3-D u8 volume with positive spacing";
    case DetectStatus::kNoInstrument:
      return "no line of bright voxels";
    case DetectStatus::kShaftTooShort:
      return "bright line too short for a shaft";
    case DetectStatus::kFrameFailed:
      return "frame A undefined";
    case DetectStatus::kNotAShaft:
      return "bright line is not a shaft (rough or sheet-like surface)";
    case DetectStatus::kMarkerNotFound:
      return "marker not found on the shaft";
    case DetectStatus::kRidgeCount:
      return "ridge count differs from the marker model";
    case DetectStatus::kMarkerRejected:
      return "ridges refused by eqs. 7-8";
  }
  return "unknown";
}

struct Detector::Work {
  CandidateScratch cand_scratch;
  Candidates cand;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> subset;     // RANSAC's sample
  std::vector<std::uint64_t> bitmap;       // one bit per voxel (drop_isolated)
  std::vector<std::uint32_t> first_depth;  // per beam: depth index of its first candidate
  std::vector<Column> cols;
  std::vector<float> scratch;
  double min_ridge_gap_mm = 0.0;  // of the marker model, computed once
};

Detector::Detector(DetectorOptions opt, ClockFn clock)
    : opt_(std::move(opt)), clock_(clock), work_(std::make_unique<Work>()) {
  work_->min_ridge_gap_mm = tracking::min_ridge_gap_mm(opt_.marker);
}
Detector::~Detector() = default;

void Detector::set_options(const DetectorOptions& opt) {
  opt_ = opt;
  work_->min_ridge_gap_mm = tracking::min_ridge_gap_mm(opt_.marker);
}

namespace {

constexpr std::uint32_t kNoEcho = 0xFFFFFFFFU;

double elapsed_us(ClockFn clock, std::uint64_t& mark) {
  if (clock == nullptr) return 0.0;
  const std::uint64_t now = clock();
  const double us = static_cast<double>(now - mark) * 1e-3;
  mark = now;
  return us;
}

bool usable(const volume::VolumeView& v) {
  const auto& g = v.geometry;
  if (v.element_type != volume::ElementType::kU8 || v.data == nullptr) return false;
  for (int a = 0; a < 3; ++a) {
    if (g.dims[static_cast<std::size_t>(a)] < 2) return false;
    if (!(g.spacing_mm[a] > 0.0) || !std::isfinite(g.spacing_mm[a])) return false;
  }
  return g.voxel_count() < (std::size_t{1} << 32);
}

}  // namespace

const Detection& Detector::detect(const volume::VolumeView& vol) {
  Detection& r = result_;
  r = Detection{};
  std::uint64_t mark = clock_ != nullptr ? clock_() : 0;
  const std::uint64_t start = mark;
  auto finish = [&](DetectStatus s) -> const Detection& {
    r.status = s;
    if (clock_ != nullptr) r.times.total_us = static_cast<double>(clock_() - start) * 1e-3;
    return r;
  };
  // A depth axis outside 0..2 would index past the voxel coordinates: refused like a volume
  // that cannot be used.
  if (!usable(vol) || opt_.depth_axis < 0 || opt_.depth_axis > 2) {
    return finish(DetectStatus::kBadVolume);
  }
  Work& w = *work_;
  const auto& g = vol.geometry;
  const Eigen::Vector3d sp = g.spacing_mm;
  const std::span<const std::uint8_t> voxels = vol.voxels<std::uint8_t>();
  const tracking::ImageBox box = tracking::ImageBox::from_grid(g.dims, sp, opt_.depth_axis);

  // 1. Candidates.
  find_candidates(voxels, opt_.max_candidates, opt_.min_threshold, w.cand_scratch, w.cand);
  r.candidate_count = w.cand.size();
  r.threshold = w.cand.threshold;
  // The paper's method takes every voxel above the threshold; the filters below are ours.
  const bool robust = opt_.shaft_method == ShaftMethod::kRobust;
  if (robust && opt_.min_candidate_neighbours > 0) {
    drop_isolated(g.dims, opt_.min_candidate_neighbours, w.bitmap, w.cand);
  }
  r.connected_count = w.cand.size();
  // First echo per beam: along each beam line only the candidates within `first_echo_band_mm`
  // of the shallowest one are kept. Below the surface of a metal part lie its reverberation
  // echoes (parallel lines a chord apart, the comet tail) that would otherwise outnumber the
  // surface at the top of the shaft and pull the line. Candidates come in index order, which
  // along any beam is increasing depth, so the first one met in a beam is its shallowest.
  const int da = opt_.depth_axis;
  const auto la = static_cast<std::size_t>((da + 1) % 3);
  const auto lb = static_cast<std::size_t>((da + 2) % 3);
  const auto ud = static_cast<std::size_t>(da);
  w.first_depth.assign(g.dims[la] * g.dims[lb], kNoEcho);
  const auto band = static_cast<std::uint32_t>(opt_.first_echo_band_mm / sp[da]);
  w.points.clear();
  const std::size_t nx = g.dims[0];
  const std::size_t nxy = g.dims[0] * g.dims[1];
  for (std::size_t k = 0; k < w.cand.size(); ++k) {
    const std::size_t idx = w.cand.index[k];
    std::array<std::size_t, 3> ijk{};
    ijk[2] = idx / nxy;
    const std::size_t rem = idx - ijk[2] * nxy;
    ijk[1] = rem / nx;
    ijk[0] = rem - ijk[1] * nx;
    std::uint32_t& first = w.first_depth[ijk[la] + g.dims[la] * ijk[lb]];
    const auto depth_index = static_cast<std::uint32_t>(ijk[ud]);
    if (first == kNoEcho) first = depth_index;
    if (robust && depth_index > first + band) continue;
    w.points.emplace_back(static_cast<double>(ijk[0]) * sp.x(),
                          static_cast<double>(ijk[1]) * sp.y(),
                          static_cast<double>(ijk[2]) * sp.z());
  }
  r.first_echo_count = w.points.size();
  r.times.candidates_us = elapsed_us(clock_, mark);

  // 2. Shaft line through the candidates (the surface facing the transducer).
  tracking::LineFit line;
  if (opt_.shaft_method == ShaftMethod::kPaperSvd) {
    line = tracking::fit_line(w.points);
    r.shaft_inliers = line.count;
  } else {
    tracking::RansacOptions ro;
    ro.inlier_distance_mm = opt_.ransac_inlier_mm;
    ro.min_inliers = opt_.min_shaft_inliers;
    ro.seed = opt_.seed;
    // Hypotheses are drawn and scored on an evenly strided subset (the cost of RANSAC grows
    // with points × hypotheses); the line is then refitted on every candidate near it.
    const std::size_t stride = (w.points.size() + opt_.ransac_points - 1) / opt_.ransac_points;
    w.subset.clear();
    for (std::size_t k = 0; k < w.points.size(); k += std::max<std::size_t>(1, stride)) {
      w.subset.push_back(w.points[k]);
    }
    ro.min_inliers = std::max<std::size_t>(
        2, opt_.min_shaft_inliers * w.subset.size() / std::max<std::size_t>(1, w.points.size()));
    const tracking::RansacLineFit rf = tracking::fit_line_ransac(w.subset, ro);
    line = rf.line;
    if (line.ok()) {
      line =
          tracking::fit_line_near(w.points, line.point_mm, line.direction, opt_.ransac_inlier_mm);
      if (line.ok() && line.count < opt_.min_shaft_inliers) {
        line.status = tracking::LineFitStatus::kTooFewPoints;
      }
    }
    r.shaft_inliers = line.count;
  }
  if (!line.ok()) return finish(DetectStatus::kNoInstrument);
  if (line.extent_max_mm - line.extent_min_mm < opt_.min_shaft_length_mm) {
    r.axis = line;
    return finish(DetectStatus::kShaftTooShort);
  }
  tracking::FrameOptions fo;
  fo.tip_direction_hint = opt_.tip_direction_hint;
  const Eigen::Vector3d depth = box.depth_direction();
  // The line of bright voxels is the top surface; the axis lies one shaft radius below it.
  SliceFrame sf = SliceFrame::on_axis(line.point_mm, line.direction, depth);
  Eigen::Vector3d axis_point = line.point_mm - opt_.shaft_radius_mm * sf.y;
  Eigen::Vector3d axis_dir = line.direction;
  tracking::InstrumentFrame fa = tracking::frame_a_from_line(axis_point, axis_dir, box, fo);
  if (!fa.ok()) {
    r.frame = fa;
    return finish(DetectStatus::kFrameFailed);
  }

  // 3. Slice, surface contour and (robust method) axis refinement.
  const SurfaceProfile profile{opt_.sleeve_radius_mm - opt_.shaft_radius_mm, opt_.marker.length_mm,
                               opt_.shaft_end_mm};
  const VolumeSampler sampler(reinterpret_cast<const std::uint8_t*>(vol.data), g.dims, sp);
  SurfaceFit fit;
  const int passes = opt_.shaft_method == ShaftMethod::kRobust ? opt_.refine_iterations + 1 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    sf = SliceFrame::on_axis(fa.origin_mm(), fa.z_axis(), depth);
    StripParams sp_strip;
    // The first pass only has to find the shaft surface and the marker window: half the rate.
    sp_strip.step_mm = pass == 0 && passes > 1 ? 2.0 * opt_.strip_step_mm : opt_.strip_step_mm;
    sp_strip.u_min_mm = 0.0;
    sp_strip.u_max_mm = fa.length_in_image_mm;
    const double top = opt_.sleeve_radius_mm + 0.5;
    sp_strip.v_min_mm =
        pass == 0 ? opt_.shaft_radius_mm - opt_.strip_half_height_mm : opt_.shaft_radius_mm - 2.0;
    sp_strip.v_max_mm = top + (pass == 0 ? opt_.strip_half_height_mm : 2.0);
    sp_strip.min_peak = 0.5F * static_cast<float>(std::max(r.threshold, opt_.min_threshold));
    sample_columns(sampler, sf, sp_strip, w.cols, w.scratch);
    // The first pass searches the whole shaft for the marker; later ones only near it.
    double s_lo = 0.0;
    double s_hi = fa.length_in_image_mm - opt_.marker.length_mm;
    if (pass > 0) {
      s_lo = std::max(s_lo, fit.s_mm - 3.0);
      s_hi = std::min(s_hi, fit.s_mm + 3.0);
    }
    fit = fit_surface(w.cols, profile, s_lo, s_hi, opt_.surface_clip_mm);
    if (!fit.ok) break;
    if (pass + 1 == passes) break;
    // New axis in the slice frame: height a + b·u − shaft radius, lateral c + e·u.
    const double lat_c = fit.lateral_ok ? fit.c_mm : 0.0;
    const double lat_e = fit.lateral_ok ? fit.e : 0.0;
    axis_point = sf.point(lat_c, fit.a_mm - opt_.shaft_radius_mm, 0.0);
    axis_dir = (sf.z + lat_e * sf.x + fit.b * sf.y).normalized();
    const tracking::InstrumentFrame next =
        tracking::frame_a_from_line(axis_point, axis_dir, box, fo);
    if (!next.ok()) break;
    fa = next;
  }
  if (opt_.shaft_method == ShaftMethod::kPaperSvd || !fit.ok) {
    r.axis = line;
    r.axis.point_mm = axis_point;
  } else {
    r.axis = line;
    r.axis.point_mm = fa.origin_mm();
    r.axis.direction = fa.z_axis();
  }
  r.frame = fa;
  r.surface_rms_mm = fit.rms_mm;
  r.marker_step_mm = fit.marker_step_mm;
  {
    std::size_t lat = 0;
    std::size_t sheet = 0;
    for (const Column& c : w.cols) {
      if (!c.surface || !c.lateral) continue;
      ++lat;
      sheet += c.edge_ratio > 0.5F ? 1U : 0U;
    }
    r.sheet_fraction = lat > 0 ? static_cast<double>(sheet) / static_cast<double>(lat) : 1.0;
  }
  r.times.shaft_us = elapsed_us(clock_, mark);
  if (!fit.ok) return finish(DetectStatus::kMarkerNotFound);
  if (fit.rms_mm > opt_.max_surface_rms_mm || r.sheet_fraction > opt_.max_sheet_fraction) {
    return finish(DetectStatus::kNotAShaft);
  }
  if (fit.marker_columns < 20 || fit.marker_step_mm < opt_.min_marker_step * profile.step_mm ||
      fit.marker_step_mm > opt_.max_marker_step * profile.step_mm) {
    return finish(DetectStatus::kMarkerNotFound);
  }

  // 4. Ridges and eqs. 7–8. Columns are along z_A from the frame's origin, so u = l.
  RidgeOptions ro;
  ro.smooth_sigma_mm = opt_.contour_smooth_mm;
  ro.min_height_mm = opt_.ridge_min_height;
  ro.signal = opt_.ridge_signal;
  ro.echo_weight = opt_.ridge_echo_weight;
  ro.min_gap_mm = 0.6 * w.min_ridge_gap_mm;
  const RidgeSearch rs = find_ridges(w.cols, fit, profile, ro, w.scratch);
  r.ridges_found = rs.found;
  r.times.marker_us = elapsed_us(clock_, mark);
  const int n_ridges = opt_.marker.ridge_count;
  const double window_t = fit.s_mm + opt_.window_t_offset_mm;
  r.window_t_mm = window_t;
  bool count_ok = rs.found >= n_ridges;
  if (count_ok) {
    const auto weakest = rs.height_mm[static_cast<std::size_t>(n_ridges - 1)];
    const double extra =
        rs.found > n_ridges ? rs.height_mm[static_cast<std::size_t>(n_ridges)] : 0.0;
    r.ridge_contrast = weakest > 0.0 ? std::clamp(1.0 - extra / weakest, 0.0, 1.0) : 0.0;
    count_ok = extra <= opt_.ridge_max_extra_ratio * weakest;
  }
  bool solved = false;
  if (rs.found >= n_ridges) {
    // Eqs. 7–8 on every choice of n_ridges of the strongest maxima (usually just one choice);
    // a choice counts only if the marker window agrees with its t. The best one is taken when
    // no other choice gives a different θ about as well: a speckle bump may stand in for a
    // ridge only if it changes nothing.
    const int m = std::min(rs.found, opt_.max_ridge_choices);
    tracking::MarkerPose best;
    tracking::MarkerPose second;
    tracking::RidgeVector best_l;
    bool have_best = false;
    bool have_second = false;
    tracking::RidgeVector l(n_ridges);
    std::array<int, tracking::kMaxRidges> pick{};
    for (int i = 0; i < n_ridges; ++i) pick[static_cast<std::size_t>(i)] = i;
    for (;;) {
      for (int i = 0; i < n_ridges; ++i) {
        l[i] = rs.u_mm[static_cast<std::size_t>(pick[static_cast<std::size_t>(i)])];
      }
      // Model order: ridge 0 is the farthest from the marker origin (largest l).
      std::sort(l.begin(), l.end(), std::greater<>());
      const tracking::MarkerPose mp = tracking::solve_marker_pose(
          opt_.marker, std::span<const double>(l.data(), static_cast<std::size_t>(l.size())),
          opt_.marker_pose);
      if (mp.ok() && std::abs(mp.t_mm - window_t) <= opt_.max_window_offset_mm) {
        if (!have_best || mp.residual_mm < best.residual_mm) {
          if (have_best) {
            second = best;
            have_second = true;
          }
          best = mp;
          best_l = l;
          have_best = true;
        } else if (!have_second || mp.residual_mm < second.residual_mm) {
          second = mp;
          have_second = true;
        }
      }
      // Next combination of n_ridges out of m (lexicographic).
      int i = n_ridges - 1;
      while (i >= 0 && pick[static_cast<std::size_t>(i)] == m - n_ridges + i) --i;
      if (i < 0) break;
      ++pick[static_cast<std::size_t>(i)];
      for (int j = i + 1; j < n_ridges; ++j) {
        pick[static_cast<std::size_t>(j)] = pick[static_cast<std::size_t>(j - 1)] + 1;
      }
    }
    const bool rival = have_second &&
                       std::abs(tracking::angle_difference_rad(second.theta_rad, best.theta_rad)) >
                           opt_.max_choice_spread_rad &&
                       second.residual_mm <
                           opt_.choice_margin * best.residual_mm + opt_.marker_pose.noise_floor_mm;
    if (have_best && !rival) {
      r.marker = best;
      r.ridge_l_mm = best_l;
      r.pose = tracking::compose_instrument_pose(fa, r.marker, opt_.geometry);
      r.pose.confidence *= have_second ? r.ridge_contrast : 1.0;
      solved = true;
    }
  }
  if (!solved && opt_.edge_fallback && rs.found >= 2 && n_ridges == 3) {
    const std::size_t n_used = std::min<std::size_t>(4, static_cast<std::size_t>(rs.found));
    const EdgeSolve es = solve_with_window(
        opt_.marker, std::span<const double>(rs.u_mm.data(), n_used), window_t, opt_.edge_solve);
    if (es.ok) {
      tracking::MarkerPose mp;
      mp.status = tracking::MarkerPoseStatus::kOk;
      mp.theta_rad = es.theta_rad;
      mp.t_mm = es.t_mm;
      mp.residual_mm = es.residual * opt_.edge_solve.sigma_l_mm;
      mp.ambiguity = es.ambiguity;
      mp.confidence =
          (1.0 - es.ambiguity) * std::max(0.0, 1.0 - es.residual / opt_.edge_solve.max_residual);
      r.marker = mp;
      r.ridge_l_mm = tracking::ridge_positions(opt_.marker, es.theta_rad, es.t_mm);
      r.edge_solved = true;
      r.pose = tracking::compose_instrument_pose(fa, r.marker, opt_.geometry);
      solved = true;
    }
  }
  r.times.marker_us += elapsed_us(clock_, mark);
  if (!solved) return finish(count_ok ? DetectStatus::kMarkerRejected : DetectStatus::kRidgeCount);
  return finish(DetectStatus::kOk);
}

}  // namespace sonoservo::detect
