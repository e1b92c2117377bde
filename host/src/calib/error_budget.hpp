// Error budget of a chain of transforms T_0_n = T_0_1 T_1_2 ... T_(n-1)_n: the covariance of a
// point mapped through the chain, by first-order propagation and by Monte Carlo, with each
// link's share. It replaces report 001's "sum of the RMS values" (§3.9, 23.11 mm), which adds
// magnitudes as if all errors were parallel and ignores the lever arms of rotation errors.
// Eigen only; errors come back in the result, nothing throws.
//
// Link error model. A link's actual transform is
//   R' = exp([w]x) R,   t' = t + rho,       xi = (w [rad], rho [mm]) ~ N(0, covariance)
// i.e. a rotation error w about the link's child-frame origin, expressed in the parent frame's
// axes, followed by a translation error rho of that origin in the parent frame. The 6x6
// covariance is ordered (w, rho): [rad^2] block top-left, [mm^2] bottom-right. Links are
// independent of one another.
//
// First order (e.g. Smith & Cheeseman 1986; Barfoot, "State Estimation for Robotics" 2017,
// §7.3): with q_k the point in link k's child frame and A_k the rotation of T_0_(k-1),
//   d p_out = sum_k A_k [ -[R_k q_k]x , I ] xi_k,   Cov = sum_k J_k C_k J_k^T,
// so R_k q_k (the lever arm from the link's child origin to the point) scales its rotation error.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// One transform of the chain (T_parent_child) and the covariance of its error (see above).
struct ChainLink {
  std::string name;
  Iso3 nominal = Iso3::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// A link with isotropic errors: rot_rms_deg is the RMS of the rotation error's angle (each of
/// the three axes gets (rot_rms)^2 / 3), trans_rms_mm the RMS length of the origin's position
/// error (each axis gets (trans_rms)^2 / 3) — "RMS" as trackers quote it (0.23 mm RMS).
ChainLink isotropic_link(std::string name, const Iso3& nominal, double rot_rms_deg,
                         double trans_rms_mm);

/// The budget of one point mapped through the chain.
struct BudgetResult {
  bool ok = false;
  std::string error;
  Eigen::Vector3d point_out = Eigen::Vector3d::Zero();       ///< nominal image of point_in [mm]
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();  ///< of the output point [mm^2]
  double rms_mm = 0.0;  ///< sqrt(trace(covariance)): the RMS 3D error of the output point [mm]
  /// Per link, its share of the trace [mm^2]: first order, exact shares that sum to the total;
  /// Monte Carlo, the trace with only that link perturbed (sums to the total up to sampling
  /// noise and second-order terms).
  std::vector<double> contribution_mm2;
  std::vector<double> contribution_rms_mm;  ///< sqrt of each share [mm]
  /// What report 001 did: the sum over links of their RMS translation errors
  /// sqrt(trace(translation block)) [mm]. Not an error bound, shown for comparison.
  double naive_sum_rms_mm = 0.0;
  /// Monte Carlo only: mean output - nominal output [mm] (bias from the nonlinearity).
  Eigen::Vector3d mean_offset_mm = Eigen::Vector3d::Zero();
  std::size_t samples = 0;  ///< Monte Carlo samples per run (0 for first order)
};

/// First-order propagation of every link's covariance to the image of point_in [mm] (given in
/// the last link's child frame). Errors: empty chain, non-finite or non-rigid nominal,
/// non-finite, non-symmetric or non-PSD covariance, non-finite point.
BudgetResult propagate(std::span<const ChainLink> chain, const Eigen::Vector3d& point_in);

/// Monte Carlo: `samples` draws of all links' errors (covariance about the sample mean), then
/// `samples` draws per link with only that link perturbed for its contribution. std::mt19937_64
/// seeded with `seed`. At least 10 samples.
BudgetResult monte_carlo(std::span<const ChainLink> chain, const Eigen::Vector3d& point_in,
                         std::size_t samples, std::uint64_t seed);

}  // namespace sonoservo::host::calib
