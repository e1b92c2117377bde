#include "world/sim_scanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "kinematics/factory.hpp"
#include "sim_us/scene.hpp"
#include "sim_us/us_generator.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {

struct SimScanner::Impl {
  ScannerOptions opt;
  fw::Board board;
  fw::KinematicsStorage kin_storage;
  const fw::Kinematics* kin = nullptr;
  Eigen::Vector3d port = Eigen::Vector3d::Zero();  // true
  Eigen::Isometry3d T_r_i = Eigen::Isometry3d::Identity();
  sim_us::ImagingParams imaging;
  sim_us::Scene scene;
  sim_us::Workspace ws;
  volume::Volume roi;
  double theta = 0.0;
};

Roi roi_around(const Eigen::Vector3d& centre_mm, const sim_us::ImagingParams& full,
               int roi_voxels) {
  Roi r;
  r.params = full;
  for (int k = 0; k < 3; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const auto n = static_cast<double>(full.dims[ku]);
    const double side = roi_voxels > 0 ? std::min(n, static_cast<double>(roi_voxels)) : n;
    const double f =
        std::clamp(std::round(centre_mm[k] / full.spacing_mm[k] - side / 2.0), 0.0, n - side);
    r.first[ku] = static_cast<std::size_t>(f);
    r.params.dims[ku] = static_cast<std::size_t>(side);
    r.offset_mm[k] = f * full.spacing_mm[k];
  }
  return r;
}

SimScanner::SimScanner() : impl_(std::make_unique<Impl>()) {}
SimScanner::~SimScanner() = default;

bool SimScanner::init(const fw::Board& board, const ScannerOptions& opt, std::string& error) {
  Impl& s = *impl_;
  s.opt = opt;
  s.board = board;
  if (!board.port.enabled) {
    error = "the board has no port: the simulated scanner images an instrument through a port";
    return false;
  }
  s.kin = fw::make_kinematics(board.kinematics, s.kin_storage);
  if (s.kin == nullptr) {
    error = "the board's kinematics could not be built";
    return false;
  }
  s.port = board.port.position_mm - opt.port_error_mm;
  s.imaging.depth_axis = opt.depth_axis;
  s.imaging.subrays = opt.subrays;
  s.imaging.scale_noise(opt.noise);
  if (std::string_view p = s.imaging.problem(); !p.empty()) {
    error = "imaging: " + std::string(p);
    return false;
  }
  const InstrumentState home = instrument_from_wrist(s.kin->forward(board.home).position_mm, s.port,
                                                     board.port.instrument_length_mm);
  if (!home.ok) {
    error = "the instrument at home passes through the wrist";
    return false;
  }
  s.T_r_i = place_image(home, image_point_from_paper(opt.home_image_paper_mm, opt.depth_axis),
                        opt.pitch_deg * std::numbers::pi / 180.0, opt.depth_axis);
  s.theta = opt.theta_rad;
  return true;
}

void SimScanner::set_theta(double theta_rad) {
  impl_->theta = theta_rad;
}
const Eigen::Isometry3d& SimScanner::T_r_i() const {
  return impl_->T_r_i;
}
Eigen::Vector3d SimScanner::true_port() const {
  return impl_->port;
}

ScanTruth SimScanner::scan(const fw::JointVector& q, std::uint64_t seed, volume::Volume& out) {
  Impl& s = *impl_;
  ScanTruth t;
  const InstrumentState inst = instrument_from_wrist(s.kin->forward(q).position_mm, s.port,
                                                     s.board.port.instrument_length_mm);
  const tracking::ImageBox box = s.imaging.box();
  // The full image, dark.
  volume::VolumeGeometry g = s.imaging.geometry();
  if (!(out.geometry == g) || out.element_type != volume::ElementType::kU8 ||
      out.voxels.size() != g.voxel_count()) {
    out.reset(g, volume::ElementType::kU8);
  }
  std::memset(out.voxels.data(), 0, out.voxels.size());
  if (!inst.ok) return t;
  const Eigen::Isometry3d T_i_r = s.T_r_i.inverse();
  t.tip_image_mm = T_i_r * inst.tip_mm;
  t.axis_image = T_i_r.linear() * inst.axis;
  const Eigen::Isometry3d T_i_m =
      sim_us::pose_from_tip(t.tip_image_mm, t.axis_image, s.theta, box, s.scene.instrument).T_i_m;
  // The ROI: whole voxels around the true marker centre, inside the image.
  const Roi roi = roi_around(T_i_m * Eigen::Vector3d(0.0, 0.0, 12.5), s.imaging, s.opt.roi_voxels);
  const sim_us::ImagingParams& params = roi.params;
  const std::array<std::size_t, 3>& first = roi.first;
  const Eigen::Vector3d& offset = roi.offset_mm;
  s.scene.T_i_m = T_i_m;
  s.scene.T_i_m.translation() -= offset;
  const sim_us::GenerateResult r = sim_us::generate(s.scene, params, seed, s.roi, s.ws);
  if (!r.ok()) return t;
  // Paste the ROI into the full image (x fastest, as volume::Volume stores voxels).
  const std::size_t nx = s.imaging.dims[0];
  const std::size_t ny = s.imaging.dims[1];
  for (std::size_t k = 0; k < params.dims[2]; ++k) {
    for (std::size_t j = 0; j < params.dims[1]; ++j) {
      const std::size_t src = (k * params.dims[1] + j) * params.dims[0];
      const std::size_t dst = ((k + first[2]) * ny + (j + first[1])) * nx + first[0];
      std::memcpy(out.voxels.data() + dst, s.roi.voxels.data() + src, params.dims[0]);
    }
  }
  t.ok = true;
  t.marker_in_image = r.truth.marker_in_image;
  return t;
}

}  // namespace sonoservo::world
