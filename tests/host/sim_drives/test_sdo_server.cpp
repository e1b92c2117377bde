// SDO server of the simulated drive: expedited and segmented transfers both ways, the toggle
// bit, and every abort path; PDO mapping checks on 1600h…/1A00h….
#include <gtest/gtest.h>

#include <string>

#include "drive_rig.hpp"

namespace sonoservo::host::sim_drives::test {
namespace {

using Req = std::array<std::uint8_t, 8>;

TEST(SdoServer, ExpeditedReadsOfDeviceTypeAndRatedTorque) {
  Rig rig;
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x1000, 0, v), 0U);
  EXPECT_EQ(v, 0x0002'0192U);
  ASSERT_EQ(rig.read(2, 0x6076, 0, v), 0U);
  // sim3: 250 N at a 5 mm lead → 250 · 5e-3 / 2π N·m ≈ 199 mN·m.
  EXPECT_EQ(v, 199U);
  ASSERT_EQ(rig.read(3, 0x1018, 4, v), 0U);
  EXPECT_EQ(v, 3U);  // serial number = node id
}

TEST(SdoServer, ExpeditedWriteReadsBack) {
  Rig rig;
  EXPECT_EQ(rig.write(1, 0x1017, 0, 10, 2), 0U);
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x1017, 0, v), 0U);
  EXPECT_EQ(v, 10U);
  // Without the size indicated the object's own size is used.
  const auto r = rig.sdo(1, Req{0x22, 0x7A, 0x60, 0, 0x78, 0x56, 0x34, 0x12});
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)[0], 0x60);
  ASSERT_EQ(rig.read(1, 0x607A, 0, v), 0U);
  EXPECT_EQ(v, 0x1234'5678U);
}

TEST(SdoServer, SegmentedUploadOfDeviceName) {
  Rig rig;
  auto r = rig.sdo(1, Req{0x40, 0x08, 0x10, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  ASSERT_EQ((*r)[0], 0x41);  // segmented, size indicated
  const std::size_t size = (*r)[4];
  std::string text;
  std::uint8_t toggle = 0;
  for (int seg = 0; seg < 10; ++seg) {
    r = rig.sdo(1, Req{static_cast<std::uint8_t>(0x60 | (toggle << 4)), 0, 0, 0, 0, 0, 0, 0});
    ASSERT_TRUE(r);
    EXPECT_EQ(((*r)[0] >> 4) & 1, toggle);
    const std::size_t n = 7 - (((*r)[0] >> 1) & 7);
    for (std::size_t i = 0; i < n; ++i) text += static_cast<char>((*r)[1 + i]);
    toggle ^= 1;
    if (((*r)[0] & 1) != 0) break;
  }
  EXPECT_EQ(text, "sonoservo sim CiA 402 drive");
  EXPECT_EQ(text.size(), size);
}

TEST(SdoServer, SegmentedDownloadInTwoSegments) {
  Rig rig;
  auto r = rig.sdo(2, Req{0x21, 0x7A, 0x60, 0, 4, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)[0], 0x60);
  r = rig.sdo(2, Req{static_cast<std::uint8_t>(0x00 | (5 << 1)), 0x11, 0x22, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)[0], 0x20);  // toggle 0
  r = rig.sdo(2, Req{static_cast<std::uint8_t>(0x10 | (5 << 1) | 1), 0x33, 0x44, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)[0], 0x30);  // toggle 1
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(2, 0x607A, 0, v), 0U);
  EXPECT_EQ(v, 0x4433'2211U);
}

TEST(SdoServer, ToggleErrorsAbort) {
  Rig rig;
  ASSERT_TRUE(rig.sdo(1, Req{0x21, 0x7A, 0x60, 0, 4, 0, 0, 0}));
  ASSERT_TRUE(rig.sdo(1, Req{static_cast<std::uint8_t>(5 << 1), 1, 2, 0, 0, 0, 0, 0}));
  auto r = rig.sdo(1, Req{static_cast<std::uint8_t>((5 << 1) | 1), 3, 4, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kToggle);
  // Upload: the first segment request must have toggle 0.
  ASSERT_TRUE(rig.sdo(1, Req{0x40, 0x08, 0x10, 0, 0, 0, 0, 0}));
  r = rig.sdo(1, Req{0x70, 0, 0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kToggle);
}

TEST(SdoServer, EveryAbortPath) {
  Rig rig;
  std::uint32_t v = 0;
  EXPECT_EQ(rig.read(1, 0x2000, 0, v), abort_code::kNoObject);
  EXPECT_EQ(rig.read(1, 0x1018, 9, v), abort_code::kNoSubIndex);
  EXPECT_EQ(rig.read(1, 0x1800, 4, v), abort_code::kNoSubIndex);
  EXPECT_EQ(rig.write(1, 0x2000, 0, 1, 4), abort_code::kNoObject);
  EXPECT_EQ(rig.write(1, 0x1000, 0, 1, 4), abort_code::kReadOnly);
  EXPECT_EQ(rig.write(1, 0x6041, 0, 1, 2), abort_code::kReadOnly);
  EXPECT_EQ(rig.write(1, 0x1017, 0, 10, 4), abort_code::kLength);      // u16 written as 4 bytes
  EXPECT_EQ(rig.write(1, 0x6060, 0, 10, 1), abort_code::kValueRange);  // cst on a position plant
  // Segmented download whose indicated size is not the object's.
  auto r = rig.sdo(1, Req{0x21, 0x17, 0x10, 0, 4, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kLength);
  // Unknown and unsupported command specifiers (block transfers), segments without a transfer.
  r = rig.sdo(1, Req{0xE0, 0, 0x10, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kBadCommand);
  r = rig.sdo(1, Req{0xC6, 0x7A, 0x60, 0, 4, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kBadCommand);
  r = rig.sdo(1, Req{0x00, 1, 2, 3, 4, 5, 6, 7});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kBadCommand);
  r = rig.sdo(1, Req{0x60, 0, 0, 0, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ(Rig::abort_of(*r), abort_code::kBadCommand);
  // An abort from the client is not answered.
  EXPECT_FALSE(rig.sdo(1, Req{0x80, 0, 0x10, 0, 0, 0, 0, 0x08}));
  // Abort frames carry index and sub-index.
  r = rig.sdo(1, Req{0x40, 0x18, 0x10, 9, 0, 0, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)[1], 0x18);
  EXPECT_EQ((*r)[2], 0x10);
  EXPECT_EQ((*r)[3], 9);
  EXPECT_GE(rig.net->drive(0).sdo_counters().aborts_sent, 10U);
}

TEST(SdoServer, PdoMappingChecks) {
  Rig rig;
  // TPDO1 enabled: its mapping is locked.
  EXPECT_EQ(rig.write(1, 0x1A00, 0, 0, 1), abort_code::kDeviceState);
  EXPECT_EQ(rig.write(1, 0x1800, 1, 0x185, 4), abort_code::kValueRange);  // id of a live PDO
  ASSERT_EQ(rig.write(1, 0x1800, 1, 0x8000'0181U, 4), 0U);
  // Entries change only while the count is 0.
  EXPECT_EQ(rig.write(1, 0x1A00, 1, map_entry(0x6064, 0, 32), 4), abort_code::kDeviceState);
  ASSERT_EQ(rig.write(1, 0x1A00, 0, 0, 1), 0U);
  EXPECT_EQ(rig.write(1, 0x1A00, 1, map_entry(0x1008, 0, 32), 4), abort_code::kNotMappable);
  EXPECT_EQ(rig.write(1, 0x1A00, 1, map_entry(0x2000, 0, 32), 4), abort_code::kNotMappable);
  EXPECT_EQ(rig.write(1, 0x1A00, 1, map_entry(0x6064, 0, 16), 4), abort_code::kNotMappable);
  for (std::uint8_t s = 1; s <= 3; ++s) {
    ASSERT_EQ(rig.write(1, 0x1A00, s, map_entry(0x6064, 0, 32), 4), 0U);
  }
  EXPECT_EQ(rig.write(1, 0x1A00, 0, 3, 1), abort_code::kPdoLength);  // 96 bits
  EXPECT_EQ(rig.write(1, 0x1A00, 0, 9, 1), abort_code::kValueRange);
  EXPECT_EQ(rig.write(1, 0x1A00, 0, 2, 1), 0U);
  // RPDOs map only writable objects.
  ASSERT_EQ(rig.write(1, 0x1400, 1, 0x8000'0201U, 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 0, 0, 1), 0U);
  EXPECT_EQ(rig.write(1, 0x1600, 1, map_entry(0x6041, 0, 16), 4), abort_code::kNotMappable);
  EXPECT_EQ(rig.write(1, 0x1600, 1, map_entry(0x6040, 0, 16), 4), 0U);
  // Transmission types outside 0…240, 252…255.
  EXPECT_EQ(rig.write(1, 0x1800, 2, 250, 1), abort_code::kValueRange);
  EXPECT_EQ(rig.write(1, 0x1400, 2, 252, 1), abort_code::kValueRange);
  EXPECT_EQ(rig.write(1, 0x1800, 2, 1, 1), 0U);
}

}  // namespace
}  // namespace sonoservo::host::sim_drives::test
