// gs_usb wire structs at the byte level and the bit-timing calculator against hand-checked
// settings (48 MHz bxCAN candleLight limits, 80 MHz FDCAN-style limits).
#include "can/gs_usb_codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>

namespace sonoservo::can::gs_usb {
namespace {

/// candleLight (STM32F072 bxCAN) limits: tseg1 1..16, tseg2 1..8, sjw 4, brp 1..1024.
BtConst bxcan_48mhz() {
  BtConst c;
  c.fclk_can_hz = 48'000'000;
  c.tseg1_min = 1;
  c.tseg1_max = 16;
  c.tseg2_min = 1;
  c.tseg2_max = 8;
  c.sjw_max = 4;
  c.brp_min = 1;
  c.brp_max = 1024;
  c.brp_inc = 1;
  return c;
}

/// An 80 MHz FDCAN-style nominal bit timing: tseg1 2..256, tseg2 2..128, sjw 128, brp 1..512.
BtConst fdcan_80mhz() {
  BtConst c;
  c.fclk_can_hz = 80'000'000;
  c.tseg1_min = 2;
  c.tseg1_max = 256;
  c.tseg2_min = 2;
  c.tseg2_max = 128;
  c.sjw_max = 128;
  c.brp_min = 1;
  c.brp_max = 512;
  c.brp_inc = 1;
  return c;
}

TEST(GsUsbCodec, HostFrameByteImage) {
  HostFrame h;
  h.echo_id = 0x01020304;
  h.can_id = 0x80000000U | 0x12345678U;
  h.can_dlc = 3;
  h.channel = 1;
  h.flags = kFrameFlagOverflow;
  h.data = {0xAA, 0xBB, 0xCC, 0, 0, 0, 0, 0x77};
  std::array<std::uint8_t, 24> buf{};
  ASSERT_EQ(pack(h, buf), kHostFrameSize);
  const std::array<std::uint8_t, 20> expected = {0x04, 0x03, 0x02, 0x01, 0x78, 0x56, 0x34,
                                                 0x92, 0x03, 0x01, 0x01, 0x00, 0xAA, 0xBB,
                                                 0xCC, 0x00, 0x00, 0x00, 0x00, 0x77};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(buf[i], expected[i]) << i;
  const auto back = unpack(std::span<const std::uint8_t>(buf.data(), 20), false);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->echo_id, h.echo_id);
  EXPECT_EQ(back->can_id, h.can_id);
  EXPECT_EQ(back->data, h.data);
  EXPECT_FALSE(back->has_timestamp);

  h.has_timestamp = true;
  h.timestamp_us = 0xDEADBEEF;
  ASSERT_EQ(pack(h, buf), kHostFrameSizeTimestamp);
  EXPECT_EQ(buf[20], 0xEF);
  EXPECT_EQ(buf[23], 0xDE);
  const auto ts = unpack(buf, true);
  ASSERT_TRUE(ts.has_value());
  EXPECT_EQ(ts->timestamp_us, 0xDEADBEEFU);
  EXPECT_FALSE(unpack(std::span<const std::uint8_t>(buf.data(), 19), false).has_value());
  EXPECT_FALSE(unpack(std::span<const std::uint8_t>(buf.data(), 20), true).has_value());
  std::array<std::uint8_t, 19> small{};
  EXPECT_EQ(pack(h, small), 0U);
}

TEST(GsUsbCodec, CanFrameConversions) {
  CanFrame f;
  f.id = 0x1ABCDE;
  f.extended = true;
  f.len = 2;
  f.data = {1, 2, 0, 0, 0, 0, 0, 0};
  const HostFrame h = to_host_frame(f, 7, 0);
  EXPECT_EQ(h.can_id, kEffFlag | 0x1ABCDEU);
  EXPECT_EQ(h.echo_id, 7U);
  EXPECT_EQ(to_can_frame(h), f);

  CanFrame r;
  r.id = 0x123;
  r.rtr = true;
  r.len = 4;
  const HostFrame hr = to_host_frame(r, 0, 0);
  EXPECT_EQ(hr.can_id, kRtrFlag | 0x123U);
  EXPECT_EQ(hr.can_dlc, 4);
  EXPECT_EQ(to_can_frame(hr), r);

  HostFrame err;
  err.can_id = kErrFlag | 0x40;  // bus-off
  err.can_dlc = 8;
  const auto e = to_can_frame(err);
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(e->error);
  EXPECT_EQ(e->id, 0x40U);

  HostFrame bad;
  bad.can_dlc = 9;
  EXPECT_FALSE(to_can_frame(bad).has_value());
  bad.can_dlc = 1;
  bad.can_id = 0x800;  // standard id out of range
  EXPECT_FALSE(to_can_frame(bad).has_value());
}

TEST(GsUsbCodec, ControlPayloads) {
  EXPECT_EQ(static_cast<int>(Request::kHostFormat), 0);
  EXPECT_EQ(static_cast<int>(Request::kBitTiming), 1);
  EXPECT_EQ(static_cast<int>(Request::kMode), 2);
  EXPECT_EQ(static_cast<int>(Request::kBerr), 3);
  EXPECT_EQ(static_cast<int>(Request::kBtConst), 4);
  EXPECT_EQ(static_cast<int>(Request::kDeviceConfig), 5);
  EXPECT_EQ(static_cast<int>(Request::kTimestamp), 6);
  EXPECT_EQ(static_cast<int>(Request::kIdentify), 7);
  EXPECT_EQ(encode_host_format(), (std::array<std::uint8_t, 4>{0xEF, 0xBE, 0x00, 0x00}));
  EXPECT_EQ(encode_mode(kModeStart, kModeFlagHwTimestamp),
            (std::array<std::uint8_t, 8>{1, 0, 0, 0, 0x10, 0, 0, 0}));
  BitTiming t{6, 7, 2, 1, 3};
  EXPECT_EQ(encode_bit_timing(t), (std::array<std::uint8_t, 20>{6, 0, 0, 0, 7, 0, 0, 0, 2, 0,
                                                                0, 0, 1, 0, 0, 0, 3, 0, 0, 0}));
  const BtConst c = bxcan_48mhz();
  const auto image = encode_bt_const(c);
  EXPECT_EQ(image[4], 0x00);  // 48 000 000 = 0x02DC6C00, little endian
  EXPECT_EQ(image[5], 0x6C);
  EXPECT_EQ(image[6], 0xDC);
  EXPECT_EQ(image[7], 0x02);
  const auto back = decode_bt_const(image);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->fclk_can_hz, 48'000'000U);
  EXPECT_EQ(back->tseg1_max, 16U);
  EXPECT_EQ(back->brp_max, 1024U);
  EXPECT_FALSE(decode_bt_const(std::span<const std::uint8_t>(image.data(), 39)).has_value());
  const std::array<std::uint8_t, 12> config = {0, 0, 0, 1, 2, 0, 0, 0, 3, 0, 0, 0};
  const auto dc = decode_device_config(config);
  ASSERT_TRUE(dc.has_value());
  EXPECT_EQ(dc->icount, 1);
  EXPECT_EQ(dc->sw_version, 2U);
  EXPECT_EQ(dc->hw_version, 3U);
}

struct Expected {
  std::uint32_t bitrate;
  BitTiming timing;
};

void check(const BtConst& c, const Expected& e) {
  std::string err;
  const auto t = calc_bit_timing(c, e.bitrate, err);
  ASSERT_TRUE(t.has_value()) << e.bitrate << ": " << err;
  EXPECT_EQ(*t, e.timing) << e.bitrate << " bit/s: got prop " << t->prop_seg << " ph1 "
                          << t->phase_seg1 << " ph2 " << t->phase_seg2 << " sjw " << t->sjw
                          << " brp " << t->brp;
  // The setting gives the exact bit rate.
  EXPECT_EQ(c.fclk_can_hz, e.bitrate * t->brp * quanta_per_bit(*t));
}

// Hand-checked: 48 MHz / (brp · quanta). tseg1 ≤ 16 rules out 24 quanta at 87.5 % (tseg1 20),
// so 16 quanta (tseg1 13 = 6 + 7, tseg2 2, sample point 14/16 = 87.5 %) with brp 3/6/12/24.
TEST(GsUsbBitTiming, CandleLight48MHz) {
  const BtConst c = bxcan_48mhz();
  check(c, {1'000'000, {6, 7, 2, 2, 3}});
  check(c, {500'000, {6, 7, 2, 2, 6}});
  check(c, {250'000, {6, 7, 2, 2, 12}});
  check(c, {125'000, {6, 7, 2, 2, 24}});
}

// Hand-checked: 80 MHz. 1 Mbit/s: 20 quanta (brp 4) gives 85 % or 90 %, 16 quanta (brp 5)
// gives 87.5 % exactly: tseg1 13, tseg2 2. Likewise brp 10/20/40.
TEST(GsUsbBitTiming, Fdcan80MHz) {
  const BtConst c = fdcan_80mhz();
  check(c, {1'000'000, {6, 7, 2, 2, 5}});
  check(c, {500'000, {6, 7, 2, 2, 10}});
  check(c, {250'000, {6, 7, 2, 2, 20}});
  check(c, {125'000, {6, 7, 2, 2, 40}});
}

// 48 MHz with wide limits: 24 quanta at brp 2 reach 87.5 % (tseg1 20 = 10 + 10, tseg2 3), and
// more quanta win over 16.
TEST(GsUsbBitTiming, PrefersMoreQuantaAtEqualSamplePoint) {
  BtConst c = fdcan_80mhz();
  c.fclk_can_hz = 48'000'000;
  check(c, {1'000'000, {10, 10, 3, 3, 2}});
}

TEST(GsUsbBitTiming, TiesGoBelowTheTarget) {
  // 40 MHz, brp fixed at 2 → 20 quanta at 1 Mbit/s: 85 % and 90 % are equally far; 85 % wins.
  BtConst c = fdcan_80mhz();
  c.fclk_can_hz = 40'000'000;
  c.brp_min = 2;
  c.brp_max = 2;
  std::string err;
  const auto t = calc_bit_timing(c, 1'000'000, err);
  ASSERT_TRUE(t.has_value()) << err;
  EXPECT_EQ(sample_point_permille(*t), 850U);
  EXPECT_EQ(quanta_per_bit(*t), 20U);
}

TEST(GsUsbBitTiming, NoExactSettingIsAnError) {
  std::string err;
  EXPECT_FALSE(calc_bit_timing(bxcan_48mhz(), 833'333, err).has_value());
  EXPECT_NE(err.find("no exact setting for 833333 bit/s at a 48000000 Hz CAN clock"),
            std::string::npos)
      << err;
  BtConst narrow = bxcan_48mhz();
  narrow.brp_max = 2;  // 1 Mbit/s needs brp 3 with these tseg limits
  EXPECT_FALSE(calc_bit_timing(narrow, 1'000'000, err).has_value());
  EXPECT_FALSE(calc_bit_timing(bxcan_48mhz(), 0, err).has_value());
  EXPECT_FALSE(calc_bit_timing(BtConst{}, 500'000, err).has_value());
}

}  // namespace
}  // namespace sonoservo::can::gs_usb
