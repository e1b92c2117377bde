// Homing through the drives' homing mode: success, homing error, timeout, and no homing.
#include <gtest/gtest.h>

#include "canopen/canopen_bus.hpp"
#include "scripted_drive.hpp"

namespace sonoservo::canopen {
namespace {

using test::World;
constexpr std::int64_t kMs = 1'000'000;

fw::Board homing_board() {
  fw::Board b = test::make_board({fw::DriveMode::kPosition, fw::DriveMode::kVelocity});
  b.canopen.homing = fw::HomingKind::kDrive;
  b.canopen.homing_method = 35;
  b.canopen.homing_timeout_ns = 100 * kMs;
  return b;
}

int run_homing(World& w, int max_cycles = 300) {
  for (int k = 0; k < max_cycles && w.bus.homing_state() == 1; ++k) w.cycle();
  return w.bus.homing_state();
}

TEST(CanopenHoming, NoneMeansTheControllerHomes) {
  World w(test::make_board({fw::DriveMode::kPosition}));
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  EXPECT_FALSE(w.bus.start_homing());
  EXPECT_EQ(w.bus.homing_state(), 0);
}

TEST(CanopenHoming, Success) {
  World w(homing_board());
  w.drives[0]->set(0x6064, 0, 5000, 4);
  w.drives[0]->home_counts = 0;
  w.drives[1]->home_counts = 100;
  w.drives[1]->homing_cycles = 8;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  EXPECT_EQ(w.drives[0]->get(0x6098, 0), 35U);
  ASSERT_GT(w.enable(), 0);
  EXPECT_EQ(w.bus.homing_state(), 0);
  ASSERT_TRUE(w.bus.start_homing());
  EXPECT_EQ(w.bus.homing_state(), 1);
  EXPECT_EQ(run_homing(w), 2) << w.bus.master().homing_message();
  EXPECT_EQ(w.bus.master().homing_message(), "homing done");
  // Bit 4 rose in homing mode and is cleared again; the cyclic mode is back.
  bool saw_start = false;
  for (const std::uint16_t cw : w.drives[0]->controlwords) saw_start |= (cw & 0x10) != 0;
  EXPECT_TRUE(saw_start);
  w.cycle();
  w.cycle();
  EXPECT_EQ(w.drives[0]->get(0x6060, 0), 8U);
  EXPECT_EQ(w.drives[1]->get(0x6060, 0), 9U);
  EXPECT_EQ(w.drives[0]->controlwords.back(), 0x0F);
  // The position drive holds the homed position (0), not the old target 5000.
  EXPECT_EQ(w.drives[0]->get(0x607A, 0), 0U);
  EXPECT_NEAR(w.feedback[0].position, 0.0, 1e-12);
  EXPECT_TRUE(w.bus.enabled());
}

TEST(CanopenHoming, CspBit12IsNotMistakenForHomingAttained) {
  World w(homing_board());
  w.drives[0]->homing = test::HomingScript::kNever;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  // In CSP the scripted drive reports bit 12 ("target position followed") and bit 10 clear.
  w.drives[0]->set(0x6041, 0, 0x1637, 2);
  ASSERT_TRUE(w.bus.start_homing());
  for (int k = 0; k < 20; ++k) w.cycle();
  EXPECT_EQ(w.bus.homing_state(), 1);
}

TEST(CanopenHoming, HomingError) {
  World w(homing_board());
  w.drives[1]->homing = test::HomingScript::kError;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  ASSERT_TRUE(w.bus.start_homing());
  EXPECT_EQ(run_homing(w), -1);
  const std::string msg(w.bus.master().homing_message());
  EXPECT_EQ(msg.substr(0, 60), "homing failed: joint 1 'y' (node 2) reports a homing error (");
  w.cycle();
  w.cycle();
  EXPECT_EQ(w.drives[1]->get(0x6060, 0), 9U);  // back to the cyclic mode
}

TEST(CanopenHoming, Timeout) {
  World w(homing_board());
  w.drives[0]->homing = test::HomingScript::kNever;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  const std::int64_t t0 = w.now;
  ASSERT_TRUE(w.bus.start_homing());
  EXPECT_EQ(run_homing(w), -1);
  EXPECT_GE(w.now - t0, 100 * kMs);
  EXPECT_LE(w.now - t0, 103 * kMs);
  EXPECT_EQ(w.bus.master().homing_message(), "homing timed out after 100 ms: joint 0 not homed");
}

TEST(CanopenHoming, NeedsEnabledDrives) {
  World w(homing_board());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_TRUE(w.bus.start_homing());
  EXPECT_EQ(w.bus.homing_state(), -1);
  EXPECT_EQ(w.bus.master().homing_message(), "homing needs every drive in operation enabled");
}

}  // namespace
}  // namespace sonoservo::canopen
