// Port (fulcrum) estimation (docs/calibration.md): the instrument shaft pivots through a fixed
// entry point (trocar, skin incision); given tracked shaft lines in one frame, the port is the
// point nearest to all of them in the least-squares sense. The servoing paper (seed 000, eq. 3
// and its conclusion) blames its residual tip error on a poor port estimate; PortEstimator is
// the online form the tracker can update every frame. Lengths in mm. Pure: Eigen only.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace sonoservo::host::calib {

/// A line through point_mm along direction (normalised on use; must be non-zero).
struct Line3 {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

struct PortResult {
  bool ok = false;
  std::string error;  ///< Why ok is false, as a sentence; empty when ok.
  Eigen::Vector3d port_mm = Eigen::Vector3d::Zero();
  /// Covariance of port_mm [mm²]: s² (Σ w_i P_i)⁻¹, P_i = I - d_i d_iᵀ, with s² the residual
  /// variance per perpendicular axis, Σ w_i dist_i² / (2 n_eff - 3), n_eff = (Σw)² / Σw²
  /// (= the number of lines when the weights are equal); zero when 2 n_eff - 3 <= 0.
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();
  double rms_distance_mm = 0.0;  ///< Weighted RMS distance of the lines from port_mm.
  /// Largest distance [mm]; NaN from PortEstimator::estimate (the lines are not kept).
  double max_distance_mm = 0.0;
  /// Distance of each line from port_mm [mm], input order; empty from PortEstimator.
  std::vector<double> distances_mm;
};

/// Least-squares nearest point to all lines: Σ P_i p = Σ P_i a_i with P_i = I - d_i d_iᵀ.
/// Fails with a message on fewer than 2 lines, a zero or non-finite line, or lines that are
/// all (nearly) parallel (less than about 1 deg of pivoting: the port is then not determined
/// along the shaft).
PortResult estimate_port(std::span<const Line3> lines);

/// Online port estimate: keeps only the normal matrix Σ w P, the right-hand side Σ w P a, the
/// scalar Σ w aᵀ P a (for the residual) and the weight sums, so add() is O(1) with no heap
/// allocation. forget() scales everything down for exponential forgetting.
class PortEstimator {
 public:
  /// Adds a line with a relative weight (> 0). A line with a zero or non-finite direction or
  /// point, or a weight that is not finite and > 0, is skipped and counted in rejected().
  void add(const Line3& line, double weight = 1.0);
  /// Multiplies the weight of everything added so far by factor in [0, 1] (e.g. 0.99 per frame
  /// for a memory of about 100 frames); values outside [0, 1] are clamped, NaN is ignored.
  void forget(double factor);
  /// The port from the lines so far (same checks and covariance as estimate_port).
  PortResult estimate() const;
  /// Back to no lines.
  void reset();

  std::size_t count() const { return count_; }        ///< Lines added since the last reset.
  std::size_t rejected() const { return rejected_; }  ///< Lines skipped by add().
  double total_weight() const { return sum_w_; }      ///< Σ w after forgetting.

 private:
  Eigen::Matrix3d normal_ = Eigen::Matrix3d::Zero();  // Σ w P
  Eigen::Vector3d rhs_ = Eigen::Vector3d::Zero();     // Σ w P a
  double sum_apa_ = 0.0;                              // Σ w aᵀ P a
  double sum_w_ = 0.0;
  double sum_w2_ = 0.0;
  std::size_t count_ = 0;
  std::size_t rejected_ = 0;
};

}  // namespace sonoservo::host::calib
