// The start-up SDO sequence, exactly, for position, velocity and torque joints.
#include "canopen/pdo_config.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "scripted_drive.hpp"

namespace sonoservo::canopen {
namespace {

std::vector<SdoWrite> writes_of(const DriveConfigPlan& p) {
  return {p.writes.begin(), p.writes.begin() + static_cast<long>(p.count)};
}

/// The expected sequence for node `n` with the RPDO target entry `target`.
std::vector<SdoWrite> expected(std::uint32_t n, std::uint32_t target, std::uint8_t mode) {
  return {
      {0x1017, 0, 5, 2, false},
      {0x1400, 1, 0x8000'0200U + n, 4, false},
      {0x1400, 2, 1, 1, false},
      {0x1600, 0, 0, 1, false},
      {0x1600, 1, 0x6040'0010, 4, false},
      {0x1600, 2, target, 4, false},
      {0x1600, 3, 0x6060'0008, 4, false},
      {0x1600, 0, 3, 1, false},
      {0x1400, 1, 0x200U + n, 4, false},
      {0x1800, 1, 0x8000'0180U + n, 4, false},
      {0x1800, 2, 1, 1, false},
      {0x1A00, 0, 0, 1, false},
      {0x1A00, 1, 0x6041'0010, 4, false},
      {0x1A00, 2, 0x6064'0020, 4, false},
      {0x1A00, 3, 0x6061'0008, 4, false},
      {0x1A00, 0, 3, 1, false},
      {0x1800, 1, 0x180U + n, 4, false},
      {0x1801, 1, 0x8000'0280U + n, 4, false},
      {0x1801, 2, 1, 1, false},
      {0x1A01, 0, 0, 1, false},
      {0x1A01, 1, 0x606C'0020, 4, false},
      {0x1A01, 2, 0x6077'0010, 4, false},
      {0x1A01, 0, 2, 1, false},
      {0x1801, 1, 0x280U + n, 4, false},
      {0x1401, 1, 0x8000'0300U + n, 4, true},
      {0x1402, 1, 0x8000'0400U + n, 4, true},
      {0x1403, 1, 0x8000'0500U + n, 4, true},
      {0x1802, 1, 0x8000'0380U + n, 4, true},
      {0x1803, 1, 0x8000'0480U + n, 4, true},
      {0x1006, 0, 1000, 4, true},
      {0x6060, 0, mode, 1, false},
      {0x60C2, 1, 1, 1, false},
      {0x60C2, 2, 0xFD, 1, false},
  };
}

TEST(PdoConfig, PositionVelocityTorqueSequences) {
  const fw::Board b = test::make_board(
      {fw::DriveMode::kPosition, fw::DriveMode::kVelocity, fw::DriveMode::kTorque});
  EXPECT_EQ(writes_of(build_drive_config(b, 0)), expected(1, 0x607A'0020, 8));
  EXPECT_EQ(writes_of(build_drive_config(b, 1)), expected(2, 0x60FF'0020, 9));
  EXPECT_EQ(writes_of(build_drive_config(b, 2)), expected(3, 0x6071'0010, 10));
  EXPECT_EQ(rpdo1_length(fw::DriveMode::kPosition), 7);
  EXPECT_EQ(rpdo1_length(fw::DriveMode::kVelocity), 7);
  EXPECT_EQ(rpdo1_length(fw::DriveMode::kTorque), 5);
}

TEST(PdoConfig, HomingMethodWhenTheDriveHomes) {
  fw::Board b = test::make_board({fw::DriveMode::kPosition});
  b.canopen.homing = fw::HomingKind::kDrive;
  b.canopen.homing_method = 17;
  // The home offset 607Ch is the home pose in counts: after homing the drive reads it.
  b.home[0] = -25.0 * b.joints[0].encoder_step();
  const auto w = writes_of(build_drive_config(b, 0));
  auto e = expected(1, 0x607A'0020, 8);
  e.push_back({0x6098, 0, 17, 1, false});
  e.push_back({0x607C, 0, static_cast<std::uint32_t>(-25), 4, false});
  EXPECT_EQ(w, e);
  b.canopen.homing_method = -1;  // negative methods are manufacturer-specific
  const auto w2 = writes_of(build_drive_config(b, 0));
  EXPECT_EQ(w2[w2.size() - 2].value, 0xFFU);
}

TEST(PdoConfig, InterpolationPeriod) {
  std::uint8_t m = 0;
  std::int8_t e = 0;
  ASSERT_TRUE(interpolation_period(1'000'000, m, e));
  EXPECT_EQ(m, 1);
  EXPECT_EQ(e, -3);
  ASSERT_TRUE(interpolation_period(500'000, m, e));
  EXPECT_EQ(m, 5);
  EXPECT_EQ(e, -4);
  ASSERT_TRUE(interpolation_period(2'500'000, m, e));
  EXPECT_EQ(m, 25);
  EXPECT_EQ(e, -4);
  ASSERT_TRUE(interpolation_period(250'000, m, e));
  EXPECT_EQ(m, 25);
  EXPECT_EQ(e, -5);
  EXPECT_FALSE(interpolation_period(0, m, e));
}

TEST(PdoConfig, HeartbeatIsClampedToU16) {
  fw::Board b = test::make_board({fw::DriveMode::kPosition});
  b.canopen.heartbeat_producer_ns = 100'000'000'000;
  EXPECT_EQ(build_drive_config(b, 0).writes[0].value, 0xFFFFU);
}

}  // namespace
}  // namespace sonoservo::canopen
