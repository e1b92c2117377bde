// Error-frame classification and descriptions (the kernel-macro equality check is in
// test_can_io, which may include Linux headers).
#include "can/can_error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace sonoservo::can::err {
namespace {

CanFrame error_frame(std::uint32_t classes) {
  CanFrame f;
  f.error = true;
  f.id = classes;
  f.len = 8;
  return f;
}

std::string text(const CanFrame& f) {
  std::array<char, kMaxDescription> buf{};
  const std::size_t n = describe(f, buf);
  return std::string(buf.data(), n);
}

TEST(CanErrorClassify, BusOff) {
  CanFrame f = error_frame(kBusOff | kCnt);
  f.data[6] = 255;
  const ErrorInfo info = classify(f);
  ASSERT_TRUE(info.state.has_value());
  EXPECT_EQ(*info.state, BusState::kBusOff);
  EXPECT_TRUE(info.bus_off);
  EXPECT_EQ(info.tx_errors, 255);
  EXPECT_EQ(text(f), "bus-off; tx errors 255, rx errors 0");
}

TEST(CanErrorClassify, ControllerStates) {
  CanFrame f = error_frame(kCrtl);
  f.data[1] = kCrtlTxWarning;
  EXPECT_EQ(classify(f).state, BusState::kWarning);
  f.data[1] = kCrtlRxPassive;
  EXPECT_EQ(classify(f).state, BusState::kPassive);
  f.data[1] = kCrtlRxWarning | kCrtlTxPassive;
  EXPECT_EQ(classify(f).state, BusState::kPassive);
  f.data[1] = kCrtlActive;
  EXPECT_EQ(classify(f).state, BusState::kActive);
  f.data[1] = kCrtlRxOverflow;
  const ErrorInfo info = classify(f);
  EXPECT_FALSE(info.state.has_value());
  EXPECT_TRUE(info.rx_overflow);
  EXPECT_EQ(text(f), "rx overflow; tx errors 0, rx errors 0");
  EXPECT_EQ(classify(error_frame(kRestarted)).state, BusState::kActive);
}

TEST(CanErrorClassify, CountersGiveTheStateWhenNothingElseDoes) {
  CanFrame f = error_frame(kCnt);
  f.data[6] = 95;
  EXPECT_EQ(classify(f).state, BusState::kActive);
  f.data[7] = 96;
  EXPECT_EQ(classify(f).state, BusState::kWarning);
  f.data[6] = 128;
  EXPECT_EQ(classify(f).state, BusState::kPassive);
}

TEST(CanErrorClassify, ProtocolAndAckCarryNoState) {
  CanFrame f = error_frame(kProt | kAck | kBusError);
  const ErrorInfo info = classify(f);
  EXPECT_FALSE(info.state.has_value());
  EXPECT_EQ(info.classes, kProt | kAck | kBusError);
  EXPECT_EQ(text(f), "protocol violation, no ack, bus error; tx errors 0, rx errors 0");
  EXPECT_EQ(text(error_frame(0)), "error frame; tx errors 0, rx errors 0");
  EXPECT_EQ(text(error_frame(kTxTimeout | kLostArb | kTrx)),
            "tx timeout, lost arbitration, transceiver problem; tx errors 0, rx errors 0");
}

TEST(CanErrorClassify, NotAnErrorFrame) {
  CanFrame f;
  f.id = kBusOff;
  EXPECT_FALSE(classify(f).state.has_value());
  EXPECT_EQ(text(f), "not an error frame");
}

TEST(CanErrorClassify, DescriptionTruncatesSafely) {
  CanFrame f = error_frame(0x3FF);
  f.data[1] = 0x7F;
  std::array<char, 12> small{};
  const std::size_t n = describe(f, small);
  EXPECT_EQ(n, small.size() - 1);
  EXPECT_EQ(small.back(), '\0');
  std::array<char, kMaxDescription> full{};
  EXPECT_LT(describe(f, full), kMaxDescription);
  EXPECT_STREQ(state_name(BusState::kBusOff), "bus-off");
  EXPECT_STREQ(state_name(BusState::kClosed), "closed");
}

}  // namespace
}  // namespace sonoservo::can::err
