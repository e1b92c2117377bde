#include "sonoservo/protocol/frame.hpp"

#include <gtest/gtest.h>

#include <array>

#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

TEST(Frame, HeaderLayoutAndTagVerify) {
  const MacKey key(test::test_key());
  std::array<std::uint8_t, kMaxFrame> buf{};
  buf[kHeaderSize] = 0xAB;
  buf[kHeaderSize + 1] = 0xCD;
  Header h;
  h.type = 0x10;
  h.payload_len = 2;
  h.session_id = 0x11223344;
  h.seq = 0x55667788;
  const std::size_t n = seal_in_place(h, key, buf);
  ASSERT_EQ(n, kHeaderSize + 2 + kTagSize);
  const std::array<std::uint8_t, 14> expect{0x53, 0x56, 0x01, 0x10, 0x02, 0x00, 0x44,
                                            0x33, 0x22, 0x11, 0x88, 0x77, 0x66, 0x55};
  for (std::size_t i = 0; i < expect.size(); ++i) EXPECT_EQ(buf[i], expect[i]) << i;
  const std::span<const std::uint8_t> frame(buf.data(), n);
  Header back;
  EXPECT_EQ(check_datagram(frame, back), FrameError::kNone);
  EXPECT_EQ(back.seq, h.seq);
  EXPECT_EQ(back.session_id, h.session_id);
  EXPECT_TRUE(verify_frame(frame, key));
}

TEST(Frame, EveryFlippedBitBreaksTheTag) {
  const MacKey key(test::test_key());
  std::array<std::uint8_t, kMaxFrame> buf{};
  Header h;
  h.type = 0x03;
  h.payload_len = 8;
  h.session_id = 9;
  h.seq = 1;
  const std::size_t n = seal_in_place(h, key, buf);
  for (std::size_t byte = 0; byte < n; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto copy = buf;
      copy[byte] ^= static_cast<std::uint8_t>(1U << bit);
      EXPECT_FALSE(verify_frame(std::span(copy.data(), n), key)) << byte << ":" << bit;
    }
  }
}

TEST(Frame, OtherKeyDoesNotVerify) {
  Key other = test::test_key();
  other[31] ^= 1;
  std::array<std::uint8_t, kMaxFrame> buf{};
  Header h;
  const std::size_t n = seal_in_place(h, MacKey(test::test_key()), buf);
  EXPECT_FALSE(verify_frame(std::span(buf.data(), n), MacKey(other)));
}

TEST(Frame, DirectionalKeysDiffer) {
  const Key psk = test::test_key();
  EXPECT_NE(derive_handshake_key(psk, Direction::kHostToController),
            derive_handshake_key(psk, Direction::kControllerToHost));
  Nonce a{}, b{};
  b[0] = 1;
  EXPECT_NE(derive_session_key(psk, Direction::kHostToController, a, a, 1),
            derive_session_key(psk, Direction::kHostToController, a, b, 1));
  EXPECT_NE(derive_session_key(psk, Direction::kHostToController, a, a, 1),
            derive_session_key(psk, Direction::kHostToController, a, a, 2));
}

}  // namespace
}  // namespace sonoservo::protocol
