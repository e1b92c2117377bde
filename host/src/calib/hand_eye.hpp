// Hand-eye calibration AX = XB (docs/calibration.md; seed 001 §3.6).
//
// Inputs are paired absolute poses, as OpenCV's calibrateHandEye takes them:
//   base_gripper[i]  = T_base_gripper  (robot: the tool / end effector in the robot base frame)
//   camera_target[i] = T_camera_target (tracker: a fixed marker seen by the tracker)
// Eye-in-hand (seed 001 §3.6: the MicronTracker rides on the Robodoc end effector and looks at a
// marker fixed in the world): the unknown is X = T_gripper_camera, and the target is fixed in the
// base: T_base_target = base_gripper[i] X camera_target[i] for every i.
// For two poses i, j the relative motions A = T_base_gripper[i]^-1 T_base_gripper[j] and
// B = T_camera_target[i] T_camera_target[j]^-1 satisfy A X = X B (seed 001 writes the same
// with i and j swapped).
// Eye-to-hand (tracker fixed in the room, marker on the gripper): hand_eye_eye_to_hand().
// Convention: T_b_a maps points in frame a into frame b; mm and rad unless a name says _deg.
// Pure: Eigen only; errors come back in the result, nothing throws.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// How X is solved.
/// kTsaiLenz:  Tsai & Lenz 1989 (rotation from modified Rodrigues vectors, then translation).
/// kParkMartin: Park & Martin 1994 (rotation from the log maps by orthogonal Procrustes).
/// kDaniilidis: Daniilidis 1999 (rotation and translation at once from dual quaternions).
/// kRefined:   the closed-form result with the lowest motion residual, then Levenberg–Marquardt
///             jointly over X and the fixed target pose Y = T_base_target on the per-pose
///             residual Y^-1 A_i X B_i (all poses, weighted by the option sigmas). This is the
///             maximum-likelihood estimate for Gaussian tracker noise, and it does not count
///             a pose many times over as the relative motions do.
enum class HandEyeMethod { kTsaiLenz, kParkMartin, kDaniilidis, kRefined };

/// Which relative motions the closed-form methods use.
/// kAllPairs (default): every pair i < j (N(N-1)/2 motions; better conditioned, averages more).
/// kConsecutive: i, i+1 only (N-1 motions; the textbook choice).
enum class MotionPairs { kAllPairs, kConsecutive };

/// Tuning for hand_eye().
struct HandEyeOptions {
  MotionPairs pairs = MotionPairs::kAllPairs;
  double min_motion_deg = 2.0;         ///< motions rotating less than this are not used [deg]
  double min_axis_spread_deg = 5.0;    ///< below this the motion axes count as parallel [deg]
  double rotation_sigma_deg = 0.15;    ///< tracker rotation noise (3D RMS) for kRefined [deg]
  double translation_sigma_mm = 0.23;  ///< tracker position noise (3D RMS) for kRefined [mm]
  int max_iterations = 50;             ///< Levenberg–Marquardt iterations (bounded)
};

/// The result of hand_eye(). On ok == false only `error` (and what was computed before the
/// failure, e.g. axis_spread_deg) is meaningful.
struct HandEyeResult {
  bool ok = false;
  std::string error;
  Iso3 x = Iso3::Identity();  ///< T_gripper_camera (eye-to-hand: T_base_tracker)
  HandEyeMethod method = HandEyeMethod::kRefined;
  double rotation_residual_deg = 0.0;    ///< RMS over motions of angle(A X, X B) [deg]
  double translation_residual_mm = 0.0;  ///< RMS over motions of |t(A X) - t(X B)| [mm]
  std::size_t motions = 0;               ///< relative motions used
  double axis_spread_deg = 0.0;          ///< spread of the motion rotation axes (0..90) [deg]
};

/// Eye-in-hand AX = XB: X = T_gripper_camera from T_base_gripper[i] and T_camera_target[i].
/// Needs >= 3 pose pairs whose relative motions rotate about at least two different axes.
HandEyeResult hand_eye(std::span<const Iso3> base_gripper, std::span<const Iso3> camera_target,
                       HandEyeMethod method = HandEyeMethod::kRefined,
                       const HandEyeOptions& options = {});

/// Eye-to-hand: tracker fixed in the base frame, marker on the gripper. From T_base_gripper[i]
/// and T_tracker_marker[i] it returns x = T_base_tracker (the gripper poses are inverted and
/// passed to hand_eye(), as OpenCV documents for calibrateHandEye).
HandEyeResult hand_eye_eye_to_hand(std::span<const Iso3> base_gripper,
                                   std::span<const Iso3> tracker_marker,
                                   HandEyeMethod method = HandEyeMethod::kRefined,
                                   const HandEyeOptions& options = {});

/// "tsai-lenz", "park-martin", "daniilidis", "refined".
const char* hand_eye_method_name(HandEyeMethod method);

/// Repeatability without ground truth (seed 001 §3.6.3): the fixed target's pose predicted in the
/// base frame from each pose, T_base_target[i] = base_gripper[i] X camera_target[i], and how
/// much those predictions scatter. Accuracy needs a reference: compare mean_base_target with an
/// independent measurement of the target (e.g. a tracked pointer).
struct HandEyeSpread {
  bool ok = false;
  std::string error;
  Iso3 mean_base_target = Iso3::Identity();  ///< mean predicted T_base_target
  double position_mean_mm = 0.0;  ///< mean distance of the predicted positions from their mean
  double position_rms_mm = 0.0;   ///< RMS of those distances [mm]
  double position_max_mm = 0.0;   ///< largest of those distances [mm]
  Eigen::Vector3d position_std_mm = Eigen::Vector3d::Zero();  ///< per base axis std [mm]
  double rotation_rms_deg = 0.0;  ///< RMS angle of the predicted rotations from their mean
  double rotation_max_deg = 0.0;  ///< largest such angle [deg]
};

/// The spread of the predicted target pose for a calibration x (from hand_eye()). For an
/// eye-to-hand x, pass the inverted gripper poses: it then reports T_gripper_marker's spread.
HandEyeSpread hand_eye_spread(const Iso3& x, std::span<const Iso3> base_gripper,
                              std::span<const Iso3> camera_target);

}  // namespace sonoservo::host::calib
