// ModbusBus faults against the simulated Modbus drives: a silent unit (timeout), exception
// answers, a dropped connection (fault, automatic reconnection, recovery), delayed answers, and
// a drive that trips (kDriveFault, reset through enable()).
#include <gtest/gtest.h>

#include <string>

#include "modbus/drive_register_map.hpp"
#include "modbus_rig.hpp"

namespace sonoservo::fw::modbus_test {
namespace {

using host::ModbusSimFault;
using protocol::FaultCode;

bool contains(std::string_view s, std::string_view part) {
  return s.find(part) != std::string_view::npos;
}

TEST(ModbusBusFaults, SilentUnitTimesOutWithAClearMessageAndRecovers) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.enable());
  rig.sim->inject(ModbusSimFault::kSilent, 1);
  const std::int64_t t0 = mono_ns();
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kBusError); }, 2000));
  const std::int64_t dt = mono_ns() - t0;
  // Within the response timeout plus a round (generous bound for a loaded machine).
  EXPECT_LT(dt, 20'000'000 + 400'000'000);
  const std::string msg(rig.bus->fault_message());
  // Whichever request of the round was in flight when the unit fell silent times out: the
  // write of the command block or the read of the status block.
  EXPECT_TRUE(contains(msg, "modbus " + rig.device +
                                " unit 2: write of registers 0..6 timed out after 20 ms") ||
              contains(msg, "modbus " + rig.device +
                                " unit 2: read of registers 16..22 timed out after 20 ms"))
      << msg;
  EXPECT_EQ(rig.bus->fault_joint(), 1);
  EXPECT_GE(rig.bus->counters().timeouts, 1U);
  // The feedback of joint 1 goes stale: heartbeat lost, alive = false, not enabled.
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kDriveHeartbeat); }, 2000));
  EXPECT_FALSE(rig.fb[1].alive);
  EXPECT_FALSE(rig.bus->enabled());

  rig.sim->inject(ModbusSimFault::kNone, 0);
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->fault_bits() == 0U; }, 3000))
      << rig.bus->fault_message();
  EXPECT_TRUE(rig.fb[1].alive);
  EXPECT_TRUE(rig.bus->enabled());
}

TEST(ModbusBusFaults, ExceptionAnswersBecomeBusErrorsWithTheirText) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.sim->inject(ModbusSimFault::kException, 2, 2);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kBusError); }, 2000));
  std::string msg(rig.bus->fault_message());
  EXPECT_TRUE(contains(msg, "unit 3: write of registers 0..6: exception 2 (illegal data address)"))
      << msg;
  EXPECT_EQ(rig.bus->fault_joint(), 2);
  EXPECT_GE(rig.bus->counters().exceptions, 1U);

  rig.sim->inject(ModbusSimFault::kException, 2, 6);
  ASSERT_TRUE(rig.run_until(
      [&] { return contains(rig.bus->fault_message(), "exception 6 (server device busy)"); }, 2000))
      << rig.bus->fault_message();

  rig.sim->inject(ModbusSimFault::kNone, 0);
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->fault_bits() == 0U; }, 2000))
      << rig.bus->fault_message();
}

TEST(ModbusBusFaults, DisconnectFaultsThenReconnectsByItself) {
  RigOptions o;
  o.reconnect_ns = 100'000'000;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.enable());
  rig.sim->inject(ModbusSimFault::kDisconnect, 0);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kBusError); }, 2000));
  const std::string msg(rig.bus->fault_message());
  EXPECT_TRUE(contains(msg, "connection lost")) << msg;
  EXPECT_TRUE(contains(msg, "reconnecting every 100 ms")) << msg;
  EXPECT_GE(rig.bus->counters().disconnects, 1U);
  // Recovers without help: reconnected, every joint answering, faults gone.
  const std::int64_t t0 = mono_ns();
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->fault_bits() == 0U; }, 3000))
      << rig.bus->fault_message();
  EXPECT_LT(mono_ns() - t0, 100'000'000 + 1'000'000'000);
  const auto c = rig.bus->counters();
  EXPECT_GE(c.reconnects, 1U);
  EXPECT_GE(c.reconnect_attempts, c.reconnects);
  // The drives kept their enable through the reconnection (the worker rewrites it each round).
  EXPECT_TRUE(rig.bus->enabled());
  const std::uint64_t r = c.rounds;
  rig.run(50);
  EXPECT_GT(rig.bus->counters().rounds, r);
}

TEST(ModbusBusFaults, NoDriveAnsweringStartsANewConnection) {
  RigOptions o;
  o.reconnect_ns = 50'000'000;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  for (std::size_t j = 0; j < 3; ++j) rig.sim->inject(ModbusSimFault::kSilent, j);
  // Three rounds of three timeouts (~180 ms), then a reconnection.
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->counters().disconnects >= 1; }, 3000));
  EXPECT_TRUE(rig.has(FaultCode::kBusError));
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->counters().reconnects >= 1; }, 3000));
  rig.sim->inject(ModbusSimFault::kNone, 0);
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->fault_bits() == 0U; }, 3000))
      << rig.bus->fault_message();
}

TEST(ModbusBusFaults, ServerGoneKeepsRetryingWithAMessage) {
  RigOptions o;
  o.reconnect_ns = 50'000'000;
  Rig rig(o);
  ASSERT_TRUE(rig.init());
  rig.sim->stop();
  ASSERT_TRUE(
      rig.run_until([&] { return contains(rig.bus->fault_message(), "connect failed"); }, 3000))
      << rig.bus->fault_message();
  EXPECT_TRUE(rig.has(FaultCode::kBusError));
  EXPECT_TRUE(contains(rig.bus->fault_message(), "reconnecting every 50 ms"))
      << rig.bus->fault_message();
  rig.run(200);
  EXPECT_GE(rig.bus->counters().reconnect_attempts, 2U);
}

TEST(ModbusBusFaults, DelayBelowTheTimeoutOnlySlowsTheRounds) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.sim->inject(ModbusSimFault::kDelay, 0, 2);  // 2 ms per answer, 6 answers per round
  rig.run(300);
  EXPECT_FALSE(rig.has(FaultCode::kBusError)) << rig.bus->fault_message();
  EXPECT_FALSE(rig.has(FaultCode::kDriveHeartbeat)) << rig.bus->fault_message();
  EXPECT_GE(rig.bus->counters().round_max_ns, 6 * 2'000'000);
}

TEST(ModbusBusFaults, DelayBeyondTheTimeoutIsATimeout) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  rig.sim->inject(ModbusSimFault::kDelay, 0, 40);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kBusError); }, 2000));
  EXPECT_TRUE(contains(rig.bus->fault_message(), "timed out after 20 ms"))
      << rig.bus->fault_message();
  rig.sim->inject(ModbusSimFault::kNone, 0);
  // Late answers may still be in flight: they are flushed and the bus recovers.
  ASSERT_TRUE(rig.run_until([&] { return rig.bus->fault_bits() == 0U; }, 3000))
      << rig.bus->fault_message();
}

TEST(ModbusBusFaults, DriveFaultIsReportedAndResetByEnable) {
  Rig rig;
  ASSERT_TRUE(rig.init());
  ASSERT_TRUE(rig.enable());
  rig.sim->inject(ModbusSimFault::kDriveFault, 0, 0x2310);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kDriveFault); }, 2000));
  EXPECT_FALSE(rig.has(FaultCode::kBusError));
  EXPECT_EQ(rig.bus->fault_joint(), 0);
  EXPECT_TRUE(rig.fb[0].fault);
  EXPECT_FALSE(rig.bus->enabled());
  EXPECT_TRUE(contains(rig.bus->fault_message(), "joint 0 (unit 1): drive fault, code 0x2310"))
      << rig.bus->fault_message();
  EXPECT_EQ(rig.bus->drive_status(0).fault_code, 0x2310);

  // enable() repeated every cycle while faulted resets the drive (edges, not a held bit).
  rig.sim->inject(ModbusSimFault::kDriveFault, 0, 0x2310);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kDriveFault); }, 2000));
  ASSERT_TRUE(rig.run_until(
      [&] {
        rig.bus->enable();
        return rig.bus->enabled();
      },
      2000))
      << rig.bus->fault_message();
  EXPECT_FALSE(rig.has(FaultCode::kDriveFault));

  // The controller's way back: disable, enable (the bus sends a fault reset edge).
  rig.sim->inject(ModbusSimFault::kDriveFault, 0, 0x2310);
  ASSERT_TRUE(rig.run_until([&] { return rig.has(FaultCode::kDriveFault); }, 2000));
  rig.bus->disable();
  rig.run(10);
  ASSERT_TRUE(rig.enable()) << rig.bus->fault_message();
  EXPECT_EQ(rig.bus->fault_bits(), 0U) << rig.bus->fault_message();
  EXPECT_FALSE(rig.fb[0].fault);
}

}  // namespace
}  // namespace sonoservo::fw::modbus_test
