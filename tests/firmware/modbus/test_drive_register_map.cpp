// The Modbus drive register map: block layout, both word orders, 32-bit round trips of
// negative values, unit conversion, exception texts, endpoint parsing, round statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "bus/fixed_text.hpp"
#include "modbus/drive_register_map.hpp"
#include "modbus/modbus_endpoint.hpp"
#include "modbus/round_stats.hpp"

namespace sonoservo::fw::modbus {
namespace {

TEST(DriveRegisterMap, BlocksAreContiguousAndDisjoint) {
  EXPECT_EQ(kCommandStart, 0);
  EXPECT_EQ(kCommandCount, 7);
  EXPECT_EQ(reg::kTargetTorque, kCommandStart + kCommandCount - 1);
  EXPECT_EQ(kStatusStart, 16);
  EXPECT_EQ(reg::kActualTorque, kStatusStart + kStatusCount - 1);
  EXPECT_GT(kStatusStart, kCommandStart + kCommandCount);
  EXPECT_EQ(kRegisterCount, 23);
}

TEST(DriveRegisterMap, WordOrdersPlaceTheHalvesAsDocumented) {
  std::uint16_t r[2] = {};
  encode_i32(0x12345678, WordOrder::kHighFirst, r);
  EXPECT_EQ(r[0], 0x1234);
  EXPECT_EQ(r[1], 0x5678);
  encode_i32(0x12345678, WordOrder::kLowFirst, r);
  EXPECT_EQ(r[0], 0x5678);
  EXPECT_EQ(r[1], 0x1234);
  // -2 = 0xFFFF'FFFE.
  encode_i32(-2, WordOrder::kHighFirst, r);
  EXPECT_EQ(r[0], 0xFFFF);
  EXPECT_EQ(r[1], 0xFFFE);
}

TEST(DriveRegisterMap, Int32RoundTripsIncludingNegativesAndExtremes) {
  const std::int32_t values[] = {0,
                                 1,
                                 -1,
                                 -2,
                                 65535,
                                 65536,
                                 -65536,
                                 -65537,
                                 123456,
                                 -123456,
                                 0x7FFF,
                                 -0x8000,
                                 std::numeric_limits<std::int32_t>::max(),
                                 std::numeric_limits<std::int32_t>::min()};
  for (const WordOrder order : {WordOrder::kHighFirst, WordOrder::kLowFirst}) {
    for (const std::int32_t v : values) {
      std::uint16_t r[2] = {};
      encode_i32(v, order, r);
      EXPECT_EQ(decode_i32(r, order), v) << v;
    }
  }
}

TEST(DriveRegisterMap, MismatchedWordOrderGivesWrongValues) {
  std::uint16_t r[2] = {};
  encode_i32(-5, WordOrder::kHighFirst, r);
  EXPECT_NE(decode_i32(r, WordOrder::kLowFirst), -5);
  // Small positive values land ×65536 too large: the symptom a wrong word order shows.
  encode_i32(100, WordOrder::kHighFirst, r);
  EXPECT_EQ(decode_i32(r, WordOrder::kLowFirst), 100 * 65536);
}

TEST(DriveRegisterMap, CommandAndStatusBlocksRoundTrip) {
  for (const WordOrder order : {WordOrder::kHighFirst, WordOrder::kLowFirst}) {
    DriveCommand c;
    c.control = control_bits::kEnable | control_bits::kFaultReset;
    c.mode = ModeCode::kVelocity;
    c.target_position_counts = -987654;
    c.target_velocity_counts_s = -4096;
    c.target_torque_permille = -1234;
    const CommandRegisters cr = encode_command(c, order);
    EXPECT_EQ(cr[reg::kControl], 0x3);
    EXPECT_EQ(cr[reg::kMode], 2);
    EXPECT_EQ(cr[reg::kTargetTorque], static_cast<std::uint16_t>(-1234));
    EXPECT_EQ(decode_command(cr, order), c);

    DriveStatus s;
    s.status = status_bits::kReady | status_bits::kEnabled | status_bits::kMoving;
    s.fault_code = 0x2310;
    s.actual_position_counts = -1;
    s.actual_velocity_counts_s = 70000;
    s.actual_torque_permille = -32767;
    const StatusRegisters sr = encode_status(s, order);
    EXPECT_EQ(sr[reg::kStatus - kStatusStart], 0x23);
    EXPECT_EQ(sr[reg::kFaultCode - kStatusStart], 0x2310);
    EXPECT_EQ(decode_status(sr, order), s);
  }
}

TEST(DriveRegisterMap, ModeCodes) {
  EXPECT_EQ(mode_code(DriveMode::kPosition), ModeCode::kPosition);
  EXPECT_EQ(mode_code(DriveMode::kVelocity), ModeCode::kVelocity);
  EXPECT_EQ(mode_code(DriveMode::kTorque), ModeCode::kTorque);
  EXPECT_EQ(static_cast<int>(ModeCode::kTorque), 3);
}

TEST(DriveRegisterMap, CountConversionFollowsGearAndEncoder) {
  JointConfig j;
  j.encoder_counts_per_rev = 4096;
  j.gear_ratio = 2.0 * 3.141592653589793 / 5.0;  // 5 mm lead: 4096 counts per 5 mm
  EXPECT_NEAR(counts_per_ju(j), 4096.0 / 5.0, 1e-9);
  EXPECT_EQ(ju_to_counts(j, 5.0), 4096);
  EXPECT_EQ(ju_to_counts(j, -5.0), -4096);
  EXPECT_NEAR(counts_to_ju(j, 4096.0), 5.0, 1e-12);
  EXPECT_NEAR(counts_to_ju(j, ju_to_counts(j, 1.2345)), 1.2345, 0.5 / counts_per_ju(j));
  EXPECT_NEAR(counts_to_ju(j, 1.0), j.encoder_step(), 1e-15);
  EXPECT_EQ(ju_to_counts(j, 1e12), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(ju_to_counts(j, -1e12), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(ju_to_counts(j, std::nan("")), 0);

  j.effort_max = 200.0;
  EXPECT_EQ(effort_to_permille(j, 100.0), 500);
  EXPECT_EQ(effort_to_permille(j, -200.0), -1000);
  EXPECT_EQ(effort_to_permille(j, 1e9), 32767);
  EXPECT_NEAR(permille_to_effort(j, -250), -50.0, 1e-12);
}

TEST(DriveRegisterMap, ExceptionMessages) {
  EXPECT_EQ(exception_message(1), "illegal function");
  EXPECT_EQ(exception_message(2), "illegal data address");
  EXPECT_EQ(exception_message(3), "illegal data value");
  EXPECT_EQ(exception_message(4), "server device failure");
  EXPECT_EQ(exception_message(5), "acknowledge");
  EXPECT_EQ(exception_message(6), "server device busy");
  EXPECT_EQ(exception_message(10), "gateway path unavailable");
  EXPECT_EQ(exception_message(11), "gateway target device failed to respond");
  EXPECT_EQ(exception_message(9), "unknown exception");
  EXPECT_EQ(exception_message(0), "unknown exception");
}

TEST(ModbusEndpoint, ParsesHostAndPort) {
  TcpEndpoint ep;
  ASSERT_TRUE(parse_tcp_endpoint("127.0.0.1:1502", ep));
  EXPECT_EQ(ep.host, "127.0.0.1");
  EXPECT_EQ(ep.port, 1502);
  ASSERT_TRUE(parse_tcp_endpoint("[::1]:0", ep));
  EXPECT_EQ(ep.host, "::1");
  EXPECT_EQ(ep.port, 0);
  EXPECT_FALSE(parse_tcp_endpoint("127.0.0.1", ep));
  EXPECT_FALSE(parse_tcp_endpoint(":502", ep));
  EXPECT_FALSE(parse_tcp_endpoint("h:70000", ep));
  EXPECT_FALSE(parse_tcp_endpoint("h:5x", ep));
  EXPECT_FALSE(parse_tcp_endpoint("h:", ep));
}

TEST(FixedText, AppendsAndCuts) {
  FixedText<12> t;
  t.add("unit ").dec(-42).add(" ").hex(0x2310, 4);
  EXPECT_EQ(t.view(), "unit -42 0x2");
  t.clear();
  EXPECT_TRUE(t.empty());
}

TEST(RoundStats, MedianAndMax) {
  RoundStats s;
  EXPECT_EQ(s.median_ns(), 0);
  for (int k = 1; k <= 101; ++k) s.add(k * 1000);
  EXPECT_EQ(s.count(), 101U);
  EXPECT_EQ(s.median_ns(), 51'000);
  EXPECT_EQ(s.max_ns(), 101'000);
  // The window keeps the last kWindow rounds.
  for (std::size_t k = 0; k < RoundStats::kWindow; ++k) s.add(7);
  EXPECT_EQ(s.median_ns(), 7);
  EXPECT_EQ(s.max_ns(), 101'000);
}

}  // namespace
}  // namespace sonoservo::fw::modbus
