// ModbusBus against the simulated Modbus drives over real loopback TCP: start-up, enabling,
// following a ramp of targets, word orders, counters.
#include <gtest/gtest.h>

#include <sched.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "modbus/drive_register_map.hpp"
#include "modbus_rig.hpp"

namespace sonoservo::fw::modbus_test {
namespace {

constexpr double kTol = 0.15;  ///< [mm] position tolerance (see the ramp test)

TEST(ModbusBus, InitReadsTheDrivesAndReportsNoFault) {
  Rig rig;
  ASSERT_TRUE(rig.started);
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->counters().rounds > 5; }, 2000));
  EXPECT_EQ(rig.bus->fault_bits(), 0U) << rig.bus->fault_message();
  EXPECT_EQ(rig.bus->fault_joint(), 0xFF);
  EXPECT_TRUE(rig.bus->fault_message().empty());
  EXPECT_FALSE(rig.bus->enabled());
  // The plant starts at the board's home pose (0, 0, 100) mm.
  const double step = rig.board.joints[2].encoder_step();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(rig.fb[i].position, rig.board.home(static_cast<Eigen::Index>(i)), step) << i;
    EXPECT_TRUE(rig.fb[i].alive);
    EXPECT_FALSE(rig.fb[i].fault);
  }
  EXPECT_TRUE(rig.bus->drive_status(0).status & modbus::status_bits::kReady);
}

TEST(ModbusBus, EnablesHoldingPositionAndFollowsARamp) {
  Rig rig;
  ASSERT_TRUE(rig.started);
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.enable()) << rig.bus->fault_message();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(rig.sim->true_position(i), rig.board.home(static_cast<Eigen::Index>(i)), kTol);
  }
  // Ramp x by +10 mm and z by −5 mm over 500 cycles (20 mm/s and 10 mm/s), then hold.
  const double x0 = rig.fb[0].position;
  const double z0 = rig.fb[2].position;
  double max_lag_x = 0.0;
  for (int k = 1; k <= 500; ++k) {
    const double s = k / 500.0;
    rig.cmd[0].position = x0 + 10.0 * s;
    rig.cmd[0].velocity = 20.0;
    rig.cmd[2].position = z0 - 5.0 * s;
    rig.cmd[2].velocity = -10.0;
    rig.cycle();
    if (k > 50)
      max_lag_x = std::max(max_lag_x, std::fabs(rig.cmd[0].position - rig.fb[0].position));
  }
  rig.cmd[0].velocity = 0.0;
  rig.cmd[2].velocity = 0.0;
  rig.run(400);
  // Tolerance: the drive's emulated PD loop has no integrator, so Coulomb friction leaves a
  // static error of coulomb/kp (4 N / 63 N/mm ≈ 0.06 mm on z).
  EXPECT_EQ(rig.bus->fault_bits(), 0U) << rig.bus->fault_message();
  EXPECT_TRUE(rig.bus->enabled());
  EXPECT_NEAR(rig.sim->true_position(0), x0 + 10.0, kTol);
  EXPECT_NEAR(rig.sim->true_position(2), z0 - 5.0, kTol);
  EXPECT_NEAR(rig.fb[0].position, x0 + 10.0, kTol);
  EXPECT_NEAR(rig.fb[2].position, z0 - 5.0, kTol);
  EXPECT_NEAR(rig.sim->true_position(1), rig.board.home(1), kTol);
  // While ramping, the feedback trails the setpoint by a bounded lag (drive loop + I/O).
  EXPECT_LT(max_lag_x, 1.0);
  std::printf("ramp: max lag of x %.3f mm at 20 mm/s\n", max_lag_x);

  rig.bus->disable();
  EXPECT_FALSE(rig.bus->enabled());
  ASSERT_TRUE(rig.run_until(
      [&] { return (rig.bus->drive_status(0).status & modbus::status_bits::kEnabled) == 0; },
      2000));
}

TEST(ModbusBus, CommandsAreIgnoredWhileNotEnabled) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.cmd[0].position = 50.0;
  rig.run(100);
  EXPECT_NEAR(rig.sim->true_position(0), 0.0, 0.01);
}

TEST(ModbusBus, MismatchedWordOrderShowsAsImplausiblePositions) {
  // Not detectable on the wire (every 16-bit register is valid): the symptom is a position far
  // outside the joint range where the true one is small. z at 100 mm is 81920 counts =
  // 0x0001'4000; read with the other order it is 0x4000'0001 counts (~1.3e6 mm).
  RigOptions o;
  o.sim_order = WordOrder::kLowFirst;
  o.bus_order = WordOrder::kHighFirst;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  const JointConfig& z = rig.board.joints[2];
  EXPECT_GT(rig.fb[2].position, 1000.0 * z.range.max);
  EXPECT_EQ(rig.bus->drive_status(2).actual_position_counts, 0x40000001);
}

TEST(ModbusBus, LowFirstWordOrderOnBothSidesWorks) {
  RigOptions o;
  o.sim_order = WordOrder::kLowFirst;
  o.bus_order = WordOrder::kLowFirst;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.enable());
  const double z0 = rig.fb[2].position;
  EXPECT_NEAR(z0, 100.0, 0.01);
  for (int k = 1; k <= 300; ++k) {
    rig.cmd[2].position = z0 - 3.0 * k / 300.0;
    rig.cycle();
  }
  rig.run(300);
  EXPECT_NEAR(rig.sim->true_position(2), z0 - 3.0, kTol);
  EXPECT_EQ(rig.bus->fault_bits(), 0U) << rig.bus->fault_message();
}

TEST(ModbusBus, RateDividerSpacesTheRounds) {
  RigOptions o;
  o.rate_divider = 5;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  const std::uint64_t r0 = rig.bus->counters().rounds;
  const std::int64_t t0 = mono_ns();
  rig.run(200);
  const std::uint64_t rounds = rig.bus->counters().rounds - r0;
  const double elapsed_ms = static_cast<double>(mono_ns() - t0) * 1e-6;
  // At most one round every 5 ms (+1 for the round in progress at the start).
  EXPECT_LE(static_cast<double>(rounds), elapsed_ms / 5.0 + 2.0);
  EXPECT_GE(rounds, 5U);
  EXPECT_EQ(rig.bus->fault_bits(), 0U) << rig.bus->fault_message();
}

TEST(ModbusBus, CountersAndFeedbackAge) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.run(300);
  const auto c = rig.bus->counters();
  EXPECT_GT(c.rounds, 50U);
  EXPECT_GT(c.round_p50_ns, 0);
  EXPECT_GE(c.round_max_ns, c.round_p50_ns);
  EXPECT_EQ(c.timeouts, 0U);
  EXPECT_EQ(c.exceptions, 0U);
  EXPECT_EQ(c.disconnects, 0U);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_LT(rig.bus->feedback_age_ns(i), 50'000'000);
  std::printf("rounds %llu, round p50 %.1f us, max %.1f us\n",
              static_cast<unsigned long long>(c.rounds), static_cast<double>(c.round_p50_ns) * 1e-3,
              static_cast<double>(c.round_max_ns) * 1e-3);
}

// SCHED_FIFO threads of this process and their priorities, from /proc/self/task.
std::vector<int> fifo_priorities() {
  std::vector<int> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
    const auto tid = static_cast<pid_t>(std::stol(e.path().filename().string()));
    sched_param sp{};
    if (sched_getscheduler(tid) == SCHED_FIFO && sched_getparam(tid, &sp) == 0) {
      out.push_back(sp.sched_priority);
    }
  }
  return out;
}

TEST(ModbusBus, WorkerRunsAtTheIoPriorityOrSaysWhyNot) {
  if (!fifo_priorities().empty()) GTEST_SKIP() << "the test process is already real-time";
  RigOptions o;
  o.io_priority = 3;
  {
    Rig rig(o);
    ASSERT_TRUE(rig.init());
    const std::vector<int> fifo = fifo_priorities();
    if (rig.bus->warning().empty()) {
      ASSERT_EQ(fifo.size(), 1U);  // the worker, and nothing else
      EXPECT_EQ(fifo[0], 3);
    } else {  // not permitted here (no CAP_SYS_NICE): said, and the bus still works
      std::printf("%s\n", rig.bus->warning().c_str());
      EXPECT_NE(rig.bus->warning().find("SCHED_FIFO priority 3"), std::string::npos);
      EXPECT_TRUE(fifo.empty());
    }
    EXPECT_TRUE(rig.run_until([&] { return rig.bus->counters().rounds > 5; }, 2000));
  }
  Rig plain;  // no priority: SCHED_OTHER
  ASSERT_TRUE(plain.init());
  EXPECT_TRUE(plain.bus->warning().empty());
  EXPECT_TRUE(fifo_priorities().empty());
}

TEST(ModbusBus, InitFailsWithTheCauseWhenNothingListens) {
  Rig rig;
  rig.sim->stop();
  std::string err;
  EXPECT_FALSE(rig.bus->init(err));
  EXPECT_NE(err.find("modbus " + rig.device + ": connect failed"), std::string::npos) << err;
}

TEST(ModbusBus, InitNamesTheUnitThatDoesNotAnswer) {
  Rig rig;
  rig.sim->inject(host::ModbusSimFault::kSilent, 1);
  std::string err;
  EXPECT_FALSE(rig.bus->init(err));
  EXPECT_NE(err.find("unit 2: read of registers 16..22 timed out after 20 ms"), std::string::npos)
      << err;
}

TEST(ModbusBus, InitReportsAUnitTheServerDoesNotHave) {
  RigOptions o;
  Rig rig(o);
  Board b = rig.board;
  b.joints[2].bus_node_id = 9;
  ModbusBus bus(b);
  std::string err;
  EXPECT_FALSE(bus.init(err));
  EXPECT_NE(err.find("unit 9: read of registers 16..22: exception 11 (gateway target device "
                     "failed to respond)"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace sonoservo::fw::modbus_test
