// Bad input against the Server: each bad peer is counted and dropped or skipped as documented
// (docs/openigtlink.md), and a well-behaved library client is served throughout.
#include <gtest/gtest.h>
#include <igtlPointMessage.h>
#include <igtlStringMessage.h>
#include <igtl_header.h>
#include <igtl_util.h>

#include <cstring>
#include <random>

#include "igtl_test_support.hpp"

namespace si = sonoservo::igtl;

namespace {

/// A message framed with the library's own header struct, byte-order converter and CRC.
std::vector<unsigned char> raw_message(const char* type, const char* device,
                                       std::vector<unsigned char> body,
                                       std::uint64_t claimed_size = UINT64_MAX,
                                       std::uint16_t version = 1) {
  igtl_header h{};
  h.version = version;
  std::memcpy(h.name, type, strnlen(type, sizeof h.name));
  std::memcpy(h.device_name, device, strnlen(device, sizeof h.device_name));
  h.timestamp = 0;
  h.body_size = claimed_size == UINT64_MAX ? body.size() : claimed_size;
  h.crc = crc64(body.data(), body.size(), crc64(nullptr, 0, 0));
  igtl_header_convert_byte_order(&h);
  std::vector<unsigned char> out(sizeof h + body.size());
  std::memcpy(out.data(), &h, sizeof h);
  if (!body.empty()) std::memcpy(out.data() + sizeof h, body.data(), body.size());
  return out;
}

bool send_raw(igtl::Socket& s, const std::vector<unsigned char>& b) {
  return s.Send(b.data(), static_cast<int>(b.size())) == 1;
}

bool send_transform(igtl::Socket& s, float tx) {
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  tm->SetDeviceName("StylusToTracker");
  ::igtl::Matrix4x4 a;
  ::igtl::IdentityMatrix(a);
  a[0][3] = tx;
  tm->SetMatrix(a);
  tm->Pack();
  return igtl_test::library_send(s, *tm);
}

/// The good client sends a transform; the server must decode it. Returns its x translation.
double served(si::Server& server, igtl::Socket& good, float tx) {
  if (!send_transform(good, tx)) return -1;
  std::vector<si::Message> got;
  igtl_test::poll_until(server, got, [&] {
    for (const auto& m : got)
      if (std::holds_alternative<si::TransformMsg>(m)) return true;
    return false;
  });
  for (const auto& m : got)
    if (const auto* t = std::get_if<si::TransformMsg>(&m)) return t->T.translation().x();
  return -1;
}

std::vector<unsigned char> packed(::igtl::MessageBase& m) {
  const auto* p = static_cast<const unsigned char*>(m.GetPackPointer());
  return {p, p + m.GetPackSize()};
}

}  // namespace

class IgtlBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    igtl_test::ignore_sigpipe();
    si::Limits limits;
    limits.max_body_bytes = 1 << 20;
    limits.stall_timeout_ms = 150;
    server_ = std::make_unique<si::Server>(limits);
    std::string err;
    ASSERT_TRUE(server_->open("127.0.0.1", 0, err)) << err;
    good_ = igtl_test::library_client(server_->port());
    ASSERT_TRUE(good_.IsNotNull());
    ASSERT_EQ(served(*server_, *good_, 1.0f), 1.0);
  }
  /// A second client, connected and accepted.
  igtl::ClientSocket::Pointer bad_client() {
    igtl::ClientSocket::Pointer b = igtl_test::library_client(server_->port());
    const std::size_t want = server_->clients() + 1;
    std::vector<si::Message> got;
    igtl_test::poll_until(*server_, got, [&] { return server_->clients() == want; });
    return server_->clients() == want ? b : nullptr;
  }
  bool dropped_to(std::size_t n) {
    std::vector<si::Message> got;
    return igtl_test::poll_until(*server_, got, [&] { return server_->clients() == n; });
  }
  std::unique_ptr<si::Server> server_;
  igtl::ClientSocket::Pointer good_;
};

TEST_F(IgtlBadInput, UnknownTypesAreSkippedAndTheConnectionGoesOn) {
  ::igtl::StringMessage::Pointer sm = ::igtl::StringMessage::New();
  sm->SetDeviceName("Text");
  sm->SetString("hello Slicer");
  sm->Pack();
  ASSERT_TRUE(send_raw(*good_, packed(*sm)));
  ASSERT_TRUE(send_raw(*good_, raw_message("MADE_UP", "X", std::vector<unsigned char>(300, 7))));
  ASSERT_TRUE(send_raw(*good_, raw_message("GET_STATUS", "X", {})));
  EXPECT_EQ(served(*server_, *good_, 2.0f), 2.0);
  EXPECT_EQ(server_->counters().unknown, 3u);
  EXPECT_EQ(server_->counters().malformed, 0u);
  EXPECT_EQ(server_->clients(), 1u);
}

TEST_F(IgtlBadInput, CrcMismatchIsCountedAndTheConnectionGoesOn) {
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  tm->SetDeviceName("StylusToTracker");
  tm->Pack();
  std::vector<unsigned char> b = packed(*tm);
  b[IGTL_HEADER_SIZE + 5] ^= 0x40;  // one body bit
  ASSERT_TRUE(send_raw(*good_, b));
  EXPECT_EQ(served(*server_, *good_, 3.0f), 3.0);
  EXPECT_EQ(server_->counters().malformed, 1u);
  EXPECT_EQ(server_->counters().transforms, 2u);  // SetUp's and this one; not the corrupt one
  EXPECT_EQ(server_->clients(), 1u);
}

TEST_F(IgtlBadInput, WellFramedBadBodiesAreSkipped) {
  // A TRANSFORM of the wrong size, a POSITION without quaternion, a POINT with a name that has
  // no terminator, an int16 IMAGE, a header version 2 message, bad SENSORs: skipped, connection
  // kept.
  ASSERT_TRUE(send_raw(*good_, raw_message("TRANSFORM", "T", std::vector<unsigned char>(40, 0))));
  ASSERT_TRUE(send_raw(*good_, raw_message("POSITION", "P", std::vector<unsigned char>(12, 0))));
  ASSERT_TRUE(
      send_raw(*good_, raw_message("POINT", "Target", std::vector<unsigned char>(136, 'A'))));
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  im->SetDeviceName("Image");
  im->SetDimensions(4, 4, 4);
  im->SetSpacing(1.0f, 1.0f, 1.0f);
  im->SetScalarTypeToInt16();
  im->AllocateScalars();
  std::memset(im->GetScalarPointer(), 0, static_cast<std::size_t>(im->GetImageSize()));
  im->Pack();
  ASSERT_TRUE(send_raw(*good_, packed(*im)));
  ASSERT_TRUE(send_raw(
      *good_, raw_message("TRANSFORM", "T", std::vector<unsigned char>(60, 0), UINT64_MAX, 2)));
  // SENSOR whose length byte claims more readings than the body holds (the library would read
  // past it), one of a size no length fits, and one holding a NaN.
  std::vector<unsigned char> sensor(10 + 8, 0);
  sensor[0] = 200;
  ASSERT_TRUE(send_raw(*good_, raw_message("SENSOR", "S", sensor)));
  ASSERT_TRUE(send_raw(*good_, raw_message("SENSOR", "S", std::vector<unsigned char>(13, 0))));
  sensor[0] = 1;
  for (std::size_t i = 10; i < 18; ++i) sensor[i] = 0xff;  // a NaN in any byte order
  ASSERT_TRUE(send_raw(*good_, raw_message("SENSOR", "S", sensor)));
  EXPECT_EQ(served(*server_, *good_, 4.0f), 4.0);
  const si::Counters& c = server_->counters();
  EXPECT_EQ(c.malformed, 5u);  // TRANSFORM size, POINT terminator, 3 SENSORs
  EXPECT_EQ(c.sensors, 0u);
  EXPECT_EQ(c.unsupported, 3u);  // short POSITION, int16 IMAGE, header version 2
  EXPECT_EQ(c.images, 0u);
  EXPECT_EQ(server_->clients(), 1u);
}

TEST_F(IgtlBadInput, HugeBodyIsRefusedBeforeAllocationAndTheClientDropped) {
  igtl::ClientSocket::Pointer bad = bad_client();
  ASSERT_TRUE(bad.IsNotNull());
  // Claims 2 GiB (and, separately, 2^63) but sends 16 bytes.
  ASSERT_TRUE(send_raw(*bad, raw_message("IMAGE", "Image", std::vector<unsigned char>(16, 1),
                                         std::uint64_t{1} << 31)));
  ASSERT_TRUE(dropped_to(1));
  EXPECT_NE(server_->last_error().find("over the limit"), std::string::npos)
      << server_->last_error();
  igtl::ClientSocket::Pointer bad2 = bad_client();
  ASSERT_TRUE(bad2.IsNotNull());
  ASSERT_TRUE(send_raw(*bad2, raw_message("TRANSFORM", "T", {}, std::uint64_t{1} << 63)));
  ASSERT_TRUE(dropped_to(1));
  EXPECT_EQ(server_->counters().malformed, 2u);
  EXPECT_EQ(served(*server_, *good_, 5.0f), 5.0);
}

TEST_F(IgtlBadInput, RandomGarbageDropsOnlyThatClient) {
  const unsigned seed = 20240611;
  std::printf("garbage seed %u\n", seed);
  std::mt19937 rng(seed);
  for (int round = 0; round < 5; ++round) {
    igtl::ClientSocket::Pointer bad = bad_client();
    ASSERT_TRUE(bad.IsNotNull());
    std::vector<unsigned char> junk(4096);
    for (auto& b : junk) b = static_cast<unsigned char>(rng());
    send_raw(*bad, junk);  // may fail once the server has dropped us
    ASSERT_TRUE(dropped_to(1)) << "round " << round;
    igtl_test::close_library_socket(*bad);
    EXPECT_EQ(served(*server_, *good_, static_cast<float>(10 + round)), 10.0 + round);
  }
  EXPECT_EQ(server_->counters().malformed, 5u);
}

TEST_F(IgtlBadInput, PeerDisconnectingMidMessageIsDropped) {
  igtl::ClientSocket::Pointer bad = bad_client();
  ASSERT_TRUE(bad.IsNotNull());
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  tm->SetDeviceName("StylusToTracker");
  tm->Pack();
  std::vector<unsigned char> b = packed(*tm);
  b.resize(IGTL_HEADER_SIZE + 20);  // header and part of the body
  ASSERT_TRUE(send_raw(*bad, b));
  igtl_test::close_library_socket(*bad);
  ASSERT_TRUE(dropped_to(1));
  EXPECT_NE(server_->last_error().find("mid-message"), std::string::npos) << server_->last_error();
  EXPECT_EQ(served(*server_, *good_, 6.0f), 6.0);
  EXPECT_EQ(server_->counters().transforms, 2u);
}

TEST_F(IgtlBadInput, PeerStallingMidMessageIsDroppedWhileOthersAreServed) {
  igtl::ClientSocket::Pointer bad = bad_client();
  ASSERT_TRUE(bad.IsNotNull());
  std::vector<unsigned char> half(30, 0);  // half a header, then silence
  ASSERT_TRUE(send_raw(*bad, half));
  // The good client is served while the stalled one waits to be dropped (150 ms limit).
  float tx = 20.0f;
  for (int i = 0; i < 100 && server_->clients() == 2; ++i) {
    ASSERT_EQ(served(*server_, *good_, tx), tx);
    tx += 1.0f;
    std::vector<si::Message> got;
    server_->poll(got, 10);
  }
  EXPECT_EQ(server_->clients(), 1u);
  EXPECT_EQ(server_->counters().stalled, 1u);
  EXPECT_EQ(served(*server_, *good_, 99.0f), 99.0);
}

TEST_F(IgtlBadInput, ImageOverTheLimitDropsTheClient) {
  igtl::ClientSocket::Pointer bad = bad_client();
  ASSERT_TRUE(bad.IsNotNull());
  // A real 2 MiB image against the 1 MiB limit: refused from its header.
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  im->SetDeviceName("Image");
  im->SetDimensions(128, 128, 128);
  im->SetScalarTypeToUint8();
  im->AllocateScalars();
  im->Pack();
  const std::vector<unsigned char> b = packed(*im);
  std::vector<unsigned char> head(b.begin(), b.begin() + 4096);
  ASSERT_TRUE(send_raw(*bad, head));
  ASSERT_TRUE(dropped_to(1));
  EXPECT_EQ(server_->counters().malformed, 1u);
  EXPECT_EQ(served(*server_, *good_, 7.0f), 7.0);
}
