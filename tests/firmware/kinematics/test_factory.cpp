// Configuration checks and construction into caller-owned storage.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "kinematics/factory.hpp"
#include "kinematics_test_util.hpp"

namespace sonoservo::fw {
namespace {

using namespace kintest;

TEST(KinematicsFactory, BuildsEveryType) {
  KinematicsConfig cartesian;  // the defaults: kCartesian3, 3 joints
  const std::vector<std::pair<KinematicsConfig, std::size_t>> cases = {
      {cartesian, 3},        {phantom_config(), 3}, {arm5_config(), 5},
      {puma560_config(), 6}, {arm7_config(), 7},    {planar2_config(), 2}};
  KinematicsStorage storage;
  EXPECT_EQ(storage.get(), nullptr);
  for (const auto& [config, n] : cases) {
    KinematicsConfigError error = KinematicsConfigError::kUnknownType;
    Kinematics* k = make_kinematics(config, storage, {}, &error);
    ASSERT_NE(k, nullptr);
    EXPECT_EQ(error, KinematicsConfigError::kNone);
    EXPECT_EQ(k, storage.get());
    EXPECT_EQ(k->n_joints(), n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(k) % alignof(Kinematics), 0U);
    // It answers like the implementation built directly.
    Rng rng("KinematicsFactory.BuildsEveryType", n);
    const JointVector q = rng.joints(config);
    IkTarget t;
    t.position_mm = k->forward(q).position_mm;
    JointVector out;
    const IkResult r = k->inverse(t, rng.near(config, q, 0.05, 2.0), out);
    EXPECT_TRUE(solved(r.status)) << name(r.status);
    EXPECT_LT((k->forward(out).position_mm - t.position_mm).norm(), 1e-3);
  }
  const KinematicsStorage& cstorage = storage;
  EXPECT_EQ(cstorage.get(), storage.get());
}

TEST(KinematicsFactory, RejectsInvalidConfigurations) {
  using E = KinematicsConfigError;
  std::vector<std::pair<std::function<void(KinematicsConfig&)>, E>> cases;
  cases.emplace_back([](KinematicsConfig& c) { c.n_joints = 4; }, E::kJointCount);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = arm5_config();
        c.n_joints = 6;
      },
      E::kJointCount);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = puma560_config();
        c.n_joints = 0;
      },
      E::kJointCount);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = puma560_config();
        c.n_joints = kMaxJoints + 1;
      },
      E::kJointCount);
  cases.emplace_back([](KinematicsConfig& c) { set_range(c, 1, 5.0, -5.0); }, E::kJointRange);
  cases.emplace_back([](KinematicsConfig& c) { c.range[2].max = std::nan(""); }, E::kJointRange);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = phantom_config();
        c.l2_mm = 0.0;
      },
      E::kLinkLength);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = phantom_config();
        c.l1_mm = std::nan("");
      },
      E::kLinkLength);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = phantom_config();
        c.tool_mm = Eigen::Vector3d(0, 0, 10);
      },
      E::kToolOffset);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = phantom_config();
        c.base_offset_mm.x() = std::nan("");
      },
      E::kNonFinite);
  cases.emplace_back(
      [](KinematicsConfig& c) {
        c = puma560_config();
        c.dh[3].d_mm = std::numeric_limits<double>::infinity();
      },
      E::kNonFinite);
  cases.emplace_back([](KinematicsConfig& c) { c.tool_mm.y() = std::nan(""); }, E::kNonFinite);
  cases.emplace_back([](KinematicsConfig& c) { c.type = static_cast<KinematicsType>(42); },
                     E::kUnknownType);

  KinematicsStorage storage;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    KinematicsConfig c;
    cases[i].first(c);
    EXPECT_EQ(validate_kinematics_config(c), cases[i].second) << "case " << i;
    ASSERT_NE(make_kinematics(KinematicsConfig{}, storage), nullptr);
    KinematicsConfigError error = KinematicsConfigError::kNone;
    EXPECT_EQ(make_kinematics(c, storage, {}, &error), nullptr) << "case " << i;
    EXPECT_EQ(error, cases[i].second);
    EXPECT_EQ(storage.get(), nullptr) << "a refused configuration empties the storage";
  }
  // Unused entries past n_joints do not matter.
  KinematicsConfig c = planar2_config();
  c.dh[5].a_mm = std::nan("");
  set_range(c, 6, 1.0, -1.0);
  EXPECT_EQ(validate_kinematics_config(c), KinematicsConfigError::kNone);
}

}  // namespace
}  // namespace sonoservo::fw
