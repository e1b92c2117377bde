// B-mode image alignment, the following report's second alignment loop (seed 001 §3.2, §3.5):
// the two probes' B-mode images should show the same plane of the phantom, and where they do not,
// the difference is the robot probe's in-plane error. Here it corrects the tracker chain's bias
// continuously while the technician scans (EPT, world/ept_scan.hpp, needs the probe held still).
// The report's robot probe was a mock; this assumes a real second probe that images too.
//
// The model (all simulated):
//   - Each probe images the plane y = 0 of its frame (x lateral, z axial along the beam, y
//     elevation), within ±half_width_mm laterally and 0–depth_mm deep.
//   - The phantom holds a few line targets (nylon wires) along one direction near the probes'
//     elevation axis (tilted wire_tilt_deg towards lateral). A wire is seen as a dot where it
//     crosses an image plane, with a Gaussian position noise (lateral and axial σ).
//   - The freehand image's dots, mapped through the nominal T_FR (where the robot probe should be
//     relative to the freehand one, the phantom's design), predict where the robot image should
//     show them. Matched to the robot image's dots (nearest neighbour within a gate), a 2-D rigid
//     fit (rotation in the image plane, translation) gives the robot probe's in-plane error:
//     e = actual − desired, lateral (x) and axial (z), in the robot probe's frame. The in-plane
//     rotation is fitted and dropped, so that a probe tilted in its plane does not read as a
//     shift of its origin (the controller servos position only). The elevation error is not seen
//     (a wire along the elevation axis crosses the plane at the same point wherever the plane is
//     along it); EPT sees it.
//   - e includes the servo lag while the probe moves. The encoders give s = actual − reference,
//     so reference − desired = e − s: the bias of the follower's reference, which the aligner
//     integrates with a low gain (time constant time_constant_s), clamps to max_correction_mm,
//     and returns as a correction to add to every later goal. The reference is where the
//     follower's chain puts the robot probe at the image's time: its goal without the lead (the
//     goal leads the motion on purpose, by the filtered velocity × (latency + lead), to make up
//     the path's lag; taken against the led goal, the aligner would fight the lead), with the
//     corrections included. Against the led goal instead, the 20 s run of the test kept
//     0.36 mm of lateral bias (0.14 mm this way). The correction is kept in the goal frame
//     (T_GOAL's rotation: the robot probe's frame as the chain sees it).
//   - Matching: the predicted dots, moved by the servo error, are paired with the robot image's
//     nearest dot within gate_mm (mutual nearest only). With the wires 12 mm apart a 3 mm gate
//     cannot pair the wrong wire, but an in-plane bias larger than the gate finds no pairs and
//     is not corrected.
//
// The wire tilt makes an elevation offset between the two planes read as a lateral shift of
// tan(tilt) times it (0.05 mm per mm at 3°). Not modelled: speckle and the dots' extraction
// (a dot is a point with noise), the slice thickness, a speed-of-sound error (it scales depth),
// the robot probe's own image calibration (its image is taken to be its tool frame), and any
// delay between the images and the encoders (both sampled at the same instant).
//
// Lengths mm, angles rad unless named, times s. Pure logic.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <random>
#include <vector>

namespace sonoservo::world {

struct BmodeOptions {
  double image_rate_hz = 25.0;     ///< both probes' frame rate (images taken together)
  double half_width_mm = 19.0;     ///< field of view: ±this laterally (a 38 mm linear array)
  double depth_mm = 80.0;          ///< and 0–this deep
  double lateral_noise_mm = 0.15;  ///< σ of a dot's position, per image
  double axial_noise_mm = 0.1;
  double wire_tilt_deg = 3.0;      ///< wires' angle from the elevation axis, towards lateral
  double time_constant_s = 3.0;    ///< of the correction's integrator
  double max_correction_mm = 3.0;  ///< clamp on the correction's length
  double gate_mm = 3.0;            ///< a robot dot matches a predicted one nearer than this
  std::size_t min_pairs = 2;       ///< matched dots an image pair needs (the rotation needs two)
  double min_spread_mm = 5.0;      ///< the matched dots' RMS distance from their centroid, at least
  double max_rotation_deg = 5.0;   ///< a fit rotated more than this is refused
  double max_residual_mm = 1.0;    ///< a fit whose RMS residual is larger is refused
  double start_s = 1.0;            ///< the follower updates the aligner from this time on
};

/// A dot in an image: lateral x and axial z [mm] in the probe's frame. Dots are matched by
/// position (nearest neighbour), not by which wire they are.
using BmodeDot = Eigen::Vector2d;

/// A line target of the phantom, in the robot base frame.
struct BmodeWire {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  ///< unit
};

/// The simulated phantom's wires, laid out in the freehand probe's image plane at its start
/// pose T_B_F0: nine wires 12 mm apart laterally (±48 mm), 30–70 mm deep (inside both images
/// when the probes are 100 mm apart), along the probe's elevation axis tilted by wire_tilt_deg.
std::vector<BmodeWire> bmode_phantom_wires(const Eigen::Isometry3d& T_B_F0,
                                           const BmodeOptions& opt);

/// The dots the probe at T_B_P (its true pose) images: where each wire crosses its y = 0 plane,
/// inside the field of view, with the options' noise.
std::vector<BmodeDot> simulate_bmode_dots(const std::vector<BmodeWire>& wires,
                                          const Eigen::Isometry3d& T_B_P, const BmodeOptions& opt,
                                          std::mt19937_64& rng);

/// The freehand image's dots mapped into the robot probe's image through T_F_R (robot probe
/// relative to the freehand probe, nominal): where the robot image should show them.
std::vector<BmodeDot> predict_robot_dots(const std::vector<BmodeDot>& freehand,
                                         const Eigen::Isometry3d& T_F_R);

/// The servo error's reference, shared by the lock-step and the real-time follower: the
/// follower's last goal without its lead (corrections included), its filtered velocity, its time
/// and the goal frame; `servo_error` brings it forward to an image's time.
struct BmodeReference {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mm_s = Eigen::Vector3d::Zero();
  double t_s = 0.0;
  Eigen::Matrix3d R_goal = Eigen::Matrix3d::Identity();  ///< the goal frame in the base frame
  bool valid = false;

  /// From the goal sent at `t_s` [s], led by `velocity_mm_s` × `lead_s`; `R_goal`: T_GOAL's
  /// rotation.
  void set(const Eigen::Vector3d& goal_mm, const Eigen::Vector3d& velocity, double lead_s,
           double time_s, const Eigen::Matrix3d& goal_frame) {
    velocity_mm_s = velocity;
    position_mm = goal_mm - velocity * lead_s;
    t_s = time_s;
    R_goal = goal_frame;
    valid = true;
  }
  /// actual − reference at `time_s`, in the probe's frame (R_B_P: the probe's rotation in the
  /// base frame): BmodeAligner::update's servo error.
  [[nodiscard]] Eigen::Vector3d servo_error(const Eigen::Vector3d& actual_mm,
                                            const Eigen::Matrix3d& R_B_P, double time_s) const {
    return R_B_P.transpose() * (actual_mm - position_mm - velocity_mm_s * (time_s - t_s));
  }
  /// The probe's frame in the goal frame: BmodeAligner::update's R_goal_probe.
  [[nodiscard]] Eigen::Matrix3d goal_probe(const Eigen::Matrix3d& R_B_P) const {
    return R_goal.transpose() * R_B_P;
  }
};

/// The estimator: matched image pairs in, the goal correction out. Usable by a real follower:
/// it needs only the two images' dots, the servo error from the encoders and the time step.
class BmodeAligner {
 public:
  explicit BmodeAligner(const BmodeOptions& opt) : opt_(opt) {}

  struct Update {
    bool used = false;      ///< the image pair updated the correction
    std::size_t pairs = 0;  ///< dots matched
    Eigen::Vector2d probe_error_mm = Eigen::Vector2d::Zero();  ///< e = actual − desired (x, z)
    Eigen::Vector2d bias_mm = Eigen::Vector2d::Zero();  ///< e − s = goal − desired (x, z)
    double rotation_rad = 0.0;  ///< fitted in-plane rotation (about the elevation axis)
  };

  /// One image pair. `robot`: the robot image's dots; `predicted`: the freehand image's dots
  /// through T_FR (predict_robot_dots); `servo_error_mm`: actual (the encoders) − the follower's
  /// reference at the image's time, in the robot probe's frame (x, y, z; y is not used); `dt_s`:
  /// since the previous pair;
  /// `R_goal_probe`: the robot probe's frame in the goal frame (the correction is kept there).
  /// Non-finite dots are dropped; a non-finite servo error or dt, or dt ≤ 0, changes nothing.
  Update update(const std::vector<BmodeDot>& robot, const std::vector<BmodeDot>& predicted,
                const Eigen::Vector3d& servo_error_mm, double dt_s,
                const Eigen::Matrix3d& R_goal_probe = Eigen::Matrix3d::Identity());

  /// Add to every goal, in the goal frame [mm].
  [[nodiscard]] const Eigen::Vector3d& correction() const { return c_; }
  /// Image pairs that updated the correction.
  [[nodiscard]] std::size_t used() const { return used_; }
  void reset() {
    c_.setZero();
    used_ = 0;
  }

 private:
  BmodeOptions opt_;
  Eigen::Vector3d c_ = Eigen::Vector3d::Zero();
  std::size_t used_ = 0;
};

}  // namespace sonoservo::world
