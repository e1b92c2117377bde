// Construction of a robot's kinematics from its board configuration, into storage the caller
// owns: no heap allocation, anywhere.
//
// Choice: the caller keeps a KinematicsStorage (a std::variant of every implementation, so its
// size is the largest one's and its alignment theirs; no placement new to get wrong) and codes
// against the Kinematics interface through the pointer make_kinematics returns:
//
//   KinematicsStorage storage;                       // e.g. a member of the controller
//   Kinematics* kin = make_kinematics(cfg, storage); // start-up; nullptr: bad configuration
//   kin->inverse(target, q_now, q_goal);             // control loop
#pragma once

#include <cstdint>
#include <variant>

#include "kinematics/arm5.hpp"
#include "kinematics/cartesian3.hpp"
#include "kinematics/dls.hpp"
#include "kinematics/kinematics.hpp"
#include "kinematics/phantom_premium.hpp"
#include "kinematics/serial_dh.hpp"

namespace sonoservo::fw {

enum class KinematicsConfigError : std::uint8_t {
  kNone,
  kJointCount,  ///< n_joints wrong for the type (3, 3, 5, or 1 … kMaxJoints for kSerialDh)
  kJointRange,  ///< a used range with min > max, or NaN
  kLinkLength,  ///< PHANToM l1 or l2 not positive and finite
  kNonFinite,   ///< a DH parameter, the tool point or the base offset not finite
  kToolOffset,  ///< a tool offset on the PHANToM (its tool point is the wrist: gimbal is passive)
  kUnknownType,
};

/// Checks what the implementations rely on; kNone when `config` can be constructed.
KinematicsConfigError validate_kinematics_config(const KinematicsConfig& config);

/// Fixed storage for any one implementation. Not copyable or movable (make_kinematics hands out
/// a pointer into it); it must outlive every use of that pointer.
class KinematicsStorage {
 public:
  KinematicsStorage() = default;
  KinematicsStorage(const KinematicsStorage&) = delete;
  KinematicsStorage& operator=(const KinematicsStorage&) = delete;
  KinematicsStorage(KinematicsStorage&&) = delete;
  KinematicsStorage& operator=(KinematicsStorage&&) = delete;
  ~KinematicsStorage() = default;

  /// The implementation held, or nullptr.
  [[nodiscard]] Kinematics* get();
  [[nodiscard]] const Kinematics* get() const;

 private:
  friend Kinematics* make_kinematics(const KinematicsConfig&, KinematicsStorage&,
                                     const NumericIkOptions&, KinematicsConfigError*);
  std::variant<std::monostate, Cartesian3Kinematics, PhantomPremium15Kinematics, Arm5Kinematics,
               SerialDhKinematics>
      impl_;
};

/// Validates `config` and constructs its implementation in `storage` (destroying what was there
/// before: earlier pointers into it dangle). Returns nullptr, with `storage` emptied, when the
/// configuration is invalid; `error` (optional) receives the validation result. `options` tunes
/// the numeric solvers (kArm5, kSerialDh).
Kinematics* make_kinematics(const KinematicsConfig& config, KinematicsStorage& storage,
                            const NumericIkOptions& options = {},
                            KinematicsConfigError* error = nullptr);

}  // namespace sonoservo::fw
