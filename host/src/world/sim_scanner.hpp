// The simulated 3D ultrasound scanner of `sonoservo sim world` (docs/experiments.md): images
// the instrument that a port robot holds, at the robot's true joint positions, as a fixed
// full-size image (what a scanner delivers). Tissue and the instrument are rendered in a
// region of interest around the true marker (the simulator's cost is per voxel); the rest of
// the image is dark. Pure logic: allocation at init() only.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "board/board.hpp"
#include "sim_us/us_generator.hpp"
#include "volume/volume.hpp"

namespace sonoservo::world {

struct ScannerOptions {
  int depth_axis = 1;
  Eigen::Vector3d home_image_paper_mm{48.0, 50.0, 85.0};  ///< where the home tip shows
  double pitch_deg = 30.0;
  double theta_rad = 1.2;  ///< instrument roll (passive gimbal)
  double noise = 1.0;
  int subrays = 1;
  int roi_voxels = 88;  ///< 0: render the whole image
  /// The true port is the board's port minus this (the board then carries this error).
  Eigen::Vector3d port_error_mm = Eigen::Vector3d::Zero();
};

/// A cube of whole voxels, `roi_voxels` per side (clamped to the image), around `centre_mm`
/// and inside the image: the sub-volume to render, where its voxel 0 lies in the full image.
struct Roi {
  sim_us::ImagingParams params;                         ///< the full params with the ROI's dims
  std::array<std::size_t, 3> first{};                   ///< first voxel index per axis
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  ///< first · spacing
};
/// roi_voxels ≤ 0: the whole image.
Roi roi_around(const Eigen::Vector3d& centre_mm, const sim_us::ImagingParams& full, int roi_voxels);

struct ScanTruth {
  bool ok = false;
  Eigen::Vector3d tip_image_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_image = Eigen::Vector3d::UnitZ();
  bool marker_in_image = false;
};

class SimScanner {
 public:
  SimScanner();
  ~SimScanner();
  SimScanner(const SimScanner&) = delete;
  SimScanner& operator=(const SimScanner&) = delete;

  /// Places the image from the instrument at the board's home pose. False with a sentence.
  bool init(const fw::Board& board, const ScannerOptions& opt, std::string& error);
  /// Renders the volume for joint positions `q` [board joint units] into `out` (full image,
  /// identity geometry: voxel index · spacing = image frame I). `seed` draws the speckle.
  ScanTruth scan(const fw::JointVector& q, std::uint64_t seed, volume::Volume& out);
  void set_theta(double theta_rad);

  /// Image frame in the robot frame (the truth a registration measures).
  [[nodiscard]] const Eigen::Isometry3d& T_r_i() const;
  [[nodiscard]] Eigen::Vector3d true_port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonoservo::world
