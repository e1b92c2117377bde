// CiA 402: statusword decoding, the controlword chosen from every state, the fault-reset edge.
#include "canopen/cia402.hpp"

#include <gtest/gtest.h>

namespace sonoservo::canopen {
namespace {

TEST(Cia402, StatuswordDecodesEveryState) {
  EXPECT_EQ(decode_statusword(0x0000), DriveState::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0040), DriveState::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0021), DriveState::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0023), DriveState::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0027), DriveState::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0007), DriveState::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x000F), DriveState::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0008), DriveState::kFault);
  // The other bits (voltage enabled 4, warning 7, remote 9, target reached 10, mode-specific
  // 12/13) do not change the state.
  EXPECT_EQ(decode_statusword(0x1637), DriveState::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0250), DriveState::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0231), DriveState::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0288), DriveState::kFault);
  EXPECT_EQ(decode_statusword(0x0028), DriveState::kFault);
  EXPECT_EQ(decode_statusword(0x0001), DriveState::kUnknown);
  EXPECT_EQ(drive_state_name(DriveState::kOperationEnabled), "operation enabled");
  EXPECT_EQ(drive_state_name(DriveState::kSwitchOnDisabled), "switch-on disabled");
}

TEST(Cia402, ControlwordTowardOperationEnabled) {
  constexpr auto kOn = DriveTarget::kOperationEnabled;
  EXPECT_EQ(controlword_toward(DriveState::kNotReadyToSwitchOn, kOn, 0), 0x00);
  EXPECT_EQ(controlword_toward(DriveState::kSwitchOnDisabled, kOn, 0), 0x06);
  EXPECT_EQ(controlword_toward(DriveState::kReadyToSwitchOn, kOn, 0x06), 0x07);
  EXPECT_EQ(controlword_toward(DriveState::kSwitchedOn, kOn, 0x07), 0x0F);
  EXPECT_EQ(controlword_toward(DriveState::kOperationEnabled, kOn, 0x0F), 0x0F);
  EXPECT_EQ(controlword_toward(DriveState::kQuickStopActive, kOn, 0x02), 0x00);
  EXPECT_EQ(controlword_toward(DriveState::kFaultReactionActive, kOn, 0), 0x00);
  EXPECT_EQ(controlword_toward(DriveState::kUnknown, kOn, 0), 0x00);
}

TEST(Cia402, FaultResetIsARisingEdge) {
  constexpr auto kOn = DriveTarget::kOperationEnabled;
  std::uint16_t cw = 0x80;  // bit 7 already high: must fall first
  cw = controlword_toward(DriveState::kFault, kOn, cw);
  EXPECT_EQ(cw, 0x00);
  cw = controlword_toward(DriveState::kFault, kOn, cw);
  EXPECT_EQ(cw, 0x80);
  cw = controlword_toward(DriveState::kFault, kOn, cw);
  EXPECT_EQ(cw, 0x00);  // still in fault: another edge
  EXPECT_EQ(controlword_toward(DriveState::kFault, kOn, 0x0F), 0x80);
  // Toward disabled a fault is left alone.
  EXPECT_EQ(controlword_toward(DriveState::kFault, DriveTarget::kDisabled, 0x00), 0x00);
}

TEST(Cia402, ControlwordTowardDisabledAndQuickStop) {
  for (const DriveState s :
       {DriveState::kNotReadyToSwitchOn, DriveState::kSwitchOnDisabled,
        DriveState::kReadyToSwitchOn, DriveState::kSwitchedOn, DriveState::kOperationEnabled,
        DriveState::kQuickStopActive, DriveState::kFaultReactionActive, DriveState::kFault}) {
    EXPECT_EQ(controlword_toward(s, DriveTarget::kDisabled, 0x0F), 0x00) << drive_state_name(s);
  }
  EXPECT_EQ(controlword_toward(DriveState::kOperationEnabled, DriveTarget::kQuickStop, 0x0F), 0x02);
  EXPECT_EQ(controlword_toward(DriveState::kQuickStopActive, DriveTarget::kQuickStop, 0x02), 0x02);
  EXPECT_EQ(controlword_toward(DriveState::kSwitchedOn, DriveTarget::kQuickStop, 0x07), 0x02);
  EXPECT_EQ(controlword_toward(DriveState::kSwitchOnDisabled, DriveTarget::kQuickStop, 0), 0x00);
  EXPECT_EQ(controlword_toward(DriveState::kFault, DriveTarget::kQuickStop, 0), 0x00);
}

TEST(Cia402, ModeNumbers) {
  EXPECT_EQ(static_cast<int>(OpMode::kHoming), 6);
  EXPECT_EQ(static_cast<int>(OpMode::kCyclicPosition), 8);
  EXPECT_EQ(static_cast<int>(OpMode::kCyclicVelocity), 9);
  EXPECT_EQ(static_cast<int>(OpMode::kCyclicTorque), 10);
  EXPECT_EQ(statusword::kTargetReached, 1U << 10);
  EXPECT_EQ(statusword::kHomingAttained, 1U << 12);
  EXPECT_EQ(statusword::kHomingError, 1U << 13);
  EXPECT_EQ(controlword::kHomingStart, 1U << 4);
}

}  // namespace
}  // namespace sonoservo::canopen
