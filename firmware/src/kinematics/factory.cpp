#include "kinematics/factory.hpp"

#include <cmath>
#include <cstddef>
#include <type_traits>
#include <variant>

#include "kinematics/joint_limits.hpp"

namespace sonoservo::fw {

namespace {

bool ranges_ok(const KinematicsConfig& c, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const JointRange& r = c.range[i];
    if (std::isnan(r.min) || std::isnan(r.max) || r.min > r.max) return false;
  }
  return true;
}

bool links_finite(const KinematicsConfig& c, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const DhLink& l = c.dh[i];
    if (!std::isfinite(l.a_mm) || !std::isfinite(l.alpha_rad) || !std::isfinite(l.d_mm) ||
        !std::isfinite(l.theta_rad)) {
      return false;
    }
  }
  return true;
}

std::size_t joints_for(KinematicsType type) {
  switch (type) {
    case KinematicsType::kCartesian3:
      return Cartesian3Kinematics::kJoints;
    case KinematicsType::kPhantomPremium15:
      return PhantomPremium15Kinematics::kJoints;
    case KinematicsType::kArm5:
      return Arm5Kinematics::kJoints;
    case KinematicsType::kSerialDh:
      return 0;  // any of 1 … kMaxJoints
  }
  return 0;
}

}  // namespace

KinematicsConfigError validate_kinematics_config(const KinematicsConfig& c) {
  switch (c.type) {
    case KinematicsType::kCartesian3:
    case KinematicsType::kPhantomPremium15:
    case KinematicsType::kArm5:
      if (c.n_joints != joints_for(c.type)) return KinematicsConfigError::kJointCount;
      break;
    case KinematicsType::kSerialDh:
      if (c.n_joints < 1 || c.n_joints > kMaxJoints) return KinematicsConfigError::kJointCount;
      break;
    default:
      return KinematicsConfigError::kUnknownType;
  }
  if (!ranges_ok(c, c.n_joints)) return KinematicsConfigError::kJointRange;
  if (!kin::finite(c.tool_mm)) return KinematicsConfigError::kNonFinite;
  if (c.type == KinematicsType::kPhantomPremium15) {
    if (!(std::isfinite(c.l1_mm) && c.l1_mm > 0.0 && std::isfinite(c.l2_mm) && c.l2_mm > 0.0)) {
      return KinematicsConfigError::kLinkLength;
    }
    if (!kin::finite(c.base_offset_mm)) return KinematicsConfigError::kNonFinite;
    if (c.tool_mm != Eigen::Vector3d::Zero()) return KinematicsConfigError::kToolOffset;
  }
  if ((c.type == KinematicsType::kArm5 || c.type == KinematicsType::kSerialDh) &&
      !links_finite(c, c.n_joints)) {
    return KinematicsConfigError::kNonFinite;
  }
  return KinematicsConfigError::kNone;
}

namespace {

template <typename Base, typename Variant>
Base* held(Variant& v) {
  return std::visit(
      [](auto& impl) -> Base* {
        if constexpr (std::is_same_v<std::decay_t<decltype(impl)>, std::monostate>) {
          return nullptr;
        } else {
          return &impl;
        }
      },
      v);
}

}  // namespace

Kinematics* KinematicsStorage::get() {
  return held<Kinematics>(impl_);
}

const Kinematics* KinematicsStorage::get() const {
  return held<const Kinematics>(impl_);
}

Kinematics* make_kinematics(const KinematicsConfig& config, KinematicsStorage& storage,
                            const NumericIkOptions& options, KinematicsConfigError* error) {
  const KinematicsConfigError e = validate_kinematics_config(config);
  if (error != nullptr) *error = e;
  storage.impl_.emplace<std::monostate>();
  if (e != KinematicsConfigError::kNone) return nullptr;
  switch (config.type) {
    case KinematicsType::kCartesian3:
      return &storage.impl_.emplace<Cartesian3Kinematics>(config);
    case KinematicsType::kPhantomPremium15:
      return &storage.impl_.emplace<PhantomPremium15Kinematics>(config);
    case KinematicsType::kArm5:
      return &storage.impl_.emplace<Arm5Kinematics>(config, options);
    case KinematicsType::kSerialDh:
      return &storage.impl_.emplace<SerialDhKinematics>(config, options);
  }
  return nullptr;
}

}  // namespace sonoservo::fw
