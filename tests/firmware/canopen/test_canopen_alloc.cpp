// The cycle of the CANopen master allocates nothing: begin_cycle, read, write and end_cycle
// with heartbeats, TPDOs, EMCY, malformed frames, a heartbeat fault with its message, bus-off
// with restarts, and homing. The scripted drives (which do allocate) run outside the counted
// region. Not built with sanitizers: they interpose the allocator themselves.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "canopen/canopen_bus.hpp"
#include "scripted_drive.hpp"

namespace sonoservo::canopen {
namespace {

using test::World;

TEST(CanopenAlloc, CounterSeesAllocations) {
  sonoservo::test::alloc_count_start();
  std::string s(100, 'x');  // positive control: the counter is linked and counting
  const long n = sonoservo::test::alloc_count_stop();
  EXPECT_GT(n, 0) << s.size();
}

TEST(CanopenAlloc, CycleAllocatesNothing) {
  fw::Board b = test::make_board(
      {fw::DriveMode::kPosition, fw::DriveMode::kVelocity, fw::DriveMode::kTorque});
  b.canopen.homing = fw::HomingKind::kDrive;
  World w(b);
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.transport.sent_log.clear();  // capacity stays reserved
  std::array<fw::JointCommand, 3> cmd{};
  long allocations = 0;
  auto counted_cycle = [&]() {
    sonoservo::test::alloc_count_start();
    w.bus.begin_cycle(w.now);
    w.bus.read(std::span<fw::JointFeedback>(w.feedback.data(), 3));
    w.bus.write(cmd);
    w.bus.end_cycle(w.now);
    (void)w.bus.fault_message();
    allocations += sonoservo::test::alloc_count_stop();
    w.advance(w.board.period_ns);
  };
  w.bus.enable();
  for (int k = 0; k < 2000; ++k) {
    cmd[0].position = 1e-4 * k;
    cmd[1].position = 1e-4 * k;
    cmd[1].velocity = 0.1;
    cmd[2].effort = 0.01 * (k % 50);
    if (k == 100) {
      can::CanFrame f;
      f.id = 0x081;
      f.len = 8;
      f.data = {0x10, 0x23, 0x03, 1, 2, 3, 4, 5};
      w.transport.to_master.push(f);
      f.id = 0x182;
      f.len = 3;
      w.transport.to_master.push(f);
    }
    if (k == 200) w.bus.enable();
    if (k == 300) w.drives[1]->heartbeat = false;
    if (k == 400) w.drives[1]->heartbeat = true;
    if (k == 500) w.transport.bus_state = can::BusState::kBusOff;
    if (k == 700) w.transport.restart_succeeds = true;
    if (k == 900) w.bus.enable();
    if (k == 1000) (void)w.bus.start_homing();
    if (k == 1500) w.bus.quick_stop();
    if (k == 1600) w.bus.disable();
    counted_cycle();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(w.transport.restarts, 0);
  EXPECT_EQ(w.bus.homing_state(), 2);
}

}  // namespace
}  // namespace sonoservo::canopen
