#include "cli/sim_volume.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string_view>

#include "cli/cli_common.hpp"
#include "sim_us/us_generator.hpp"
#include "volume/volume_io.hpp"

namespace sonoservo::host {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool ends_with(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    const char a = s[s.size() - suffix.size() + i];
    const char lower = (a >= 'A' && a <= 'Z') ? static_cast<char>(a - 'A' + 'a') : a;
    if (lower != suffix[i]) return false;
  }
  return true;
}

bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

struct FramePose {
  Eigen::Vector3d tip_mm;
  double pitch_rad;
  double yaw_rad;
  double theta_rad;
};

void write_truth_row(std::ostream& os, bool yaml, std::size_t frame, double time_s,
                     const sim_us::GroundTruth& g) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  const Eigen::Matrix4d m = g.T_i_m.matrix();
  if (yaml) {
    os << "  - frame: " << frame << "\n    timestamp_s: " << num(time_s) << "\n    tip_mm: ["
       << num(g.tip_mm.x()) << ", " << num(g.tip_mm.y()) << ", " << num(g.tip_mm.z())
       << "]\n    axis: [" << num(g.axis.x()) << ", " << num(g.axis.y()) << ", " << num(g.axis.z())
       << "]\n    theta_rad: " << num(g.theta_rad) << "\n    t_mm: " << num(g.t_mm)
       << "\n    ridge_l_mm: [";
    for (Eigen::Index i = 0; i < g.ridge_l_mm.size(); ++i) {
      os << (i > 0 ? ", " : "") << num(g.ridge_l_mm(i));
    }
    os << "]\n    frame_a: " << tracking::to_string(g.frame_status)
       << "\n    tip_in_image: " << (g.tip_in_image ? "true" : "false")
       << "\n    marker_in_image: " << (g.marker_in_image ? "true" : "false") << "\n    T_i_m: [";
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) os << (r + c > 0 ? ", " : "") << num(m(r, c));
    }
    os << "]\n";
    return;
  }
  os << frame << ',' << num(time_s) << ',' << num(g.tip_mm.x()) << ',' << num(g.tip_mm.y()) << ','
     << num(g.tip_mm.z()) << ',' << num(g.axis.x()) << ',' << num(g.axis.y()) << ','
     << num(g.axis.z()) << ',' << num(g.theta_rad) << ',' << num(g.t_mm);
  for (Eigen::Index i = 0; i < g.ridge_l_mm.size(); ++i) os << ',' << num(g.ridge_l_mm(i));
  os << ',' << (g.ok() ? 1 : 0) << ',' << (g.tip_in_image ? 1 : 0) << ','
     << (g.marker_in_image ? 1 : 0);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) os << ',' << num(m(r, c));
  }
  os << '\n';
}

void write_truth_header(std::ostream& os, bool yaml, int ridges) {
  if (yaml) {
    os << "# sonoservo sim volume: true instrument pose per volume (docs/sim_ultrasound.md)\n"
          "# image frame I: mm along the voxel axes from the centre of voxel 0\nframes:\n";
    return;
  }
  os << "frame,timestamp_s,tip_x_mm,tip_y_mm,tip_z_mm,axis_x,axis_y,axis_z,theta_rad,t_mm";
  for (int i = 0; i < ridges; ++i) os << ",l" << i << "_mm";
  os << ",frame_a_ok,tip_in_image,marker_in_image";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) os << ",T_i_m_" << r << c;
  }
  os << '\n';
}

}  // namespace

bool is_sequence_path(const std::string& path) {
  return ends_with(path, ".igs.mha") || ends_with(path, ".igs.nrrd") ||
         ends_with(path, ".seq.mha") || ends_with(path, ".seq.nrrd");
}

int run_sim_volume(const SimVolumeOptions& opt) {
  // Options.
  if (opt.output.empty()) return option_error("--output", "required");
  if (!(ends_with(opt.output, ".mha") || ends_with(opt.output, ".mhd") ||
        ends_with(opt.output, ".nrrd") || ends_with(opt.output, ".nhdr"))) {
    return option_error("--output",
                        "'" + opt.output + "': extension must be .mha, .mhd, .nrrd or .nhdr");
  }
  const bool sequence = opt.frames > 1 || is_sequence_path(opt.output);
  if (opt.frames < 1 || opt.frames > 100000)
    return option_error("--frames", "must be in [1, 100000]");
  if (opt.dims.size() != 3) return option_error("--dims", "expected 3 values (x,y,z)");
  if (!(opt.spacing_mm.size() == 1 || opt.spacing_mm.size() == 3) || !all_finite(opt.spacing_mm)) {
    return option_error("--spacing", "expected 1 or 3 finite values [mm]");
  }
  if (opt.depth_axis < 0 || opt.depth_axis > 2)
    return option_error("--depth-axis", "must be 0, 1 or 2");
  if (!opt.tip_mm.empty() && (opt.tip_mm.size() != 3 || !all_finite(opt.tip_mm))) {
    return option_error("--tip", "expected 3 finite values [mm]");
  }
  if (opt.step_mm.size() != 3 || !all_finite(opt.step_mm)) {
    return option_error("--step", "expected 3 finite values [mm]");
  }
  const std::pair<const char*, double> finite_opts[] = {
      {"--pitch-deg", opt.pitch_deg},       {"--yaw-deg", opt.yaw_deg},
      {"--theta-deg", opt.theta_deg},       {"--rotate-deg", opt.rotate_deg},
      {"--yaw-step-deg", opt.yaw_step_deg}, {"--pitch-step-deg", opt.pitch_step_deg}};
  for (const auto& [name, v] : finite_opts) {
    if (!std::isfinite(v)) return option_error(name, "must be finite");
  }
  if (!(opt.noise >= 0.0 && opt.noise <= 10.0))
    return option_error("--noise", "must be in [0, 10]");
  if (!(opt.attenuation_db_per_cm >= 0.0 && opt.attenuation_db_per_cm <= 20.0)) {
    return option_error("--attenuation", "must be in [0, 20] dB/cm");
  }
  if (!(opt.frame_rate_hz > 0.0 && std::isfinite(opt.frame_rate_hz))) {
    return option_error("--rate", "must be positive");
  }

  sim_us::ImagingParams params;
  for (std::size_t a = 0; a < 3; ++a) params.dims[a] = opt.dims[a];
  params.spacing_mm =
      opt.spacing_mm.size() == 1
          ? Eigen::Vector3d::Constant(opt.spacing_mm[0])
          : Eigen::Vector3d(opt.spacing_mm[0], opt.spacing_mm[1], opt.spacing_mm[2]);
  params.depth_axis = opt.depth_axis;
  params.attenuation_db_per_cm = opt.attenuation_db_per_cm;
  params.scale_noise(opt.noise);
  if (std::string_view p = params.problem(); !p.empty()) {
    const std::string option = p.starts_with("dims")      ? "--dims"
                               : p.starts_with("spacing") ? "--spacing"
                                                          : "--noise";
    return option_error(option, std::string(p));
  }
  const tracking::ImageBox box = params.box();
  sim_us::Scene scene;

  // The first frame's pose.
  const int d = opt.depth_axis;
  FramePose pose{};
  if (opt.tip_mm.empty()) {
    pose.tip_mm = 0.5 * (box.min_mm + box.max_mm);
    pose.tip_mm(d) = box.min_mm(d) + 0.55 * (box.max_mm(d) - box.min_mm(d));
    pose.tip_mm((d + 1) % 3) += 25.0;  // leave room for the marker behind the tip
  } else {
    pose.tip_mm = Eigen::Vector3d(opt.tip_mm[0], opt.tip_mm[1], opt.tip_mm[2]);
  }
  pose.pitch_rad = opt.pitch_deg * kDeg;
  pose.yaw_rad = opt.yaw_deg * kDeg;
  pose.theta_rad = opt.theta_deg * kDeg;
  const Eigen::Vector3d step(opt.step_mm[0], opt.step_mm[1], opt.step_mm[2]);

  std::ofstream truth;
  const bool yaml = ends_with(opt.truth_path, ".yaml") || ends_with(opt.truth_path, ".yml");
  if (!opt.truth_path.empty()) {
    truth.open(opt.truth_path, std::ios::binary | std::ios::trunc);
    if (!truth) return option_error("--truth", "cannot create '" + opt.truth_path + "'");
    write_truth_header(truth, yaml, scene.instrument.marker.ridge_count);
  }

  volume::Volume vol;
  volume::Sequence seq;
  sim_us::Workspace ws;
  if (sequence) seq.reset(params.geometry(), volume::ElementType::kU8, opt.frames);
  double gen_s = 0.0;
  for (std::size_t f = 0; f < opt.frames; ++f) {
    const double k = static_cast<double>(f);
    const Eigen::Vector3d tip = pose.tip_mm + k * step;
    const Eigen::Vector3d axis =
        sim_us::axis_from_angles(pose.pitch_rad + k * opt.pitch_step_deg * kDeg,
                                 pose.yaw_rad + k * opt.yaw_step_deg * kDeg, d);
    const double theta = pose.theta_rad + k * opt.rotate_deg * kDeg;
    const sim_us::PoseResult pr = sim_us::pose_from_tip(tip, axis, theta, box, scene.instrument);
    if (pr.frame_status == tracking::FrameStatus::kAlongBeam) {
      return option_error("--pitch-deg", "frame " + std::to_string(f) +
                                             ": axis along the beam, frame A (and θ) undefined");
    }
    if (pr.frame_status != tracking::FrameStatus::kOk) {
      return option_error("--tip", "frame " + std::to_string(f) + ": the instrument axis " +
                                       std::string(tracking::to_string(pr.frame_status)));
    }
    scene.T_i_m = pr.T_i_m;
    const auto t0 = std::chrono::steady_clock::now();
    const sim_us::GenerateResult r = sim_us::generate(scene, params, opt.seed + f, vol, ws);
    gen_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!r.ok()) return option_error("sim volume", std::string(r.message));
    if (!opt.quiet && (!r.truth.tip_in_image || !r.truth.marker_in_image)) {
      std::fprintf(stderr, "warning: frame %zu: %s outside the image\n", f,
                   r.truth.tip_in_image ? "marker partly" : "tip");
    }
    const double time_s = k / opt.frame_rate_hz;
    if (sequence) {
      std::memcpy(seq.voxels.data() + f * seq.frame_bytes(), vol.voxels.data(), seq.frame_bytes());
      volume::FrameInfo& fi = seq.frames[f];
      volume::NamedTransform tr;
      tr.from = "Marker";
      tr.to = "Image";
      tr.matrix = r.truth.T_i_m.matrix();
      tr.status = volume::TransformStatus::kOk;
      tr.status_text = "OK";
      fi.transforms.push_back(tr);
      fi.timestamp_s = time_s;
      fi.fields.push_back({"ImageStatus", "OK", false});
    }
    if (truth) write_truth_row(truth, yaml, f, time_s, r.truth);
  }
  if (!opt.truth_path.empty()) {
    truth.flush();
    if (!truth) return option_error("--truth", "write to '" + opt.truth_path + "' failed");
  }

  volume::WriteOptions wo;
  wo.compress = opt.compress;
  volume::IoResult w;
  if (sequence) {
    seq.header_fields = vol.header_fields;
    w = volume::write_sequence(opt.output, seq, wo);
  } else {
    w = volume::write_volume(opt.output, vol, wo);
  }
  if (!w) {
    std::fprintf(stderr, "error: --output: %s\n", w.message.c_str());
    return 1;
  }
  if (!opt.quiet) {
    std::printf("wrote %s: %zu frame(s) of %zux%zux%zu, %.1f ms per volume\n", opt.output.c_str(),
                opt.frames, params.dims[0], params.dims[1], params.dims[2],
                1e3 * gen_s / static_cast<double>(opt.frames));
  }
  return 0;
}

}  // namespace sonoservo::host
