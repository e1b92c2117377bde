// Client against a server built only from igtl::ServerSocket and the library's messages.
#include <gtest/gtest.h>

#include <cstring>

#include "igtl_test_support.hpp"

namespace si = sonoservo::igtl;
using igtl_test::of_type;

namespace {

bool send_transform(igtl::Socket& s, const char* device, float tx) {
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  tm->SetDeviceName(device);
  ::igtl::Matrix4x4 a;
  ::igtl::IdentityMatrix(a);
  a[0][3] = tx;
  tm->SetMatrix(a);
  tm->Pack();
  return igtl_test::library_send(s, *tm);
}

/// A library server on `port` (0: ephemeral); retried a bounded number of times for a port
/// just released.
igtl::ServerSocket::Pointer library_server(int port) {
  for (int i = 0; i < 50; ++i) {
    igtl::ServerSocket::Pointer ss = igtl::ServerSocket::New();
    if (ss->CreateServer(port) == 0) return ss;
    si::Client idle;
    std::vector<si::Message> none;
    idle.poll(none, 20);  // a bounded 20 ms pause
  }
  return nullptr;
}

}  // namespace

TEST(IgtlLibraryServer, ClientReceivesImageAndTransformThenReconnects) {
  igtl_test::ignore_sigpipe();
  igtl::ServerSocket::Pointer ss = library_server(0);
  ASSERT_TRUE(ss.IsNotNull());
  const int port = ss->GetServerPort();
  ASSERT_GT(port, 0);

  si::Client client(si::Limits{}, si::Reconnect{1000, 20, 100});
  std::string err;
  ASSERT_TRUE(client.connect("127.0.0.1", port, err)) << err;
  igtl::ClientSocket::Pointer conn = ss->WaitForConnection(2000);
  ASSERT_TRUE(conn.IsNotNull());

  // IMAGE 16×12×4 u8 as PLUS would send it (identity orientation, centre at the origin).
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  im->SetDeviceName("Image");
  im->SetDimensions(16, 12, 4);
  im->SetSpacing(0.2f, 0.2f, 0.6f);
  im->SetScalarTypeToUint8();
  im->AllocateScalars();
  auto* px = static_cast<std::uint8_t*>(im->GetScalarPointer());
  for (int i = 0; i < im->GetImageSize(); ++i) px[i] = static_cast<std::uint8_t>(255 - i % 251);
  ::igtl::Matrix4x4 id;
  ::igtl::IdentityMatrix(id);
  im->SetMatrix(id);
  im->Pack();
  ASSERT_TRUE(igtl_test::library_send(*conn, *im));
  ASSERT_TRUE(send_transform(*conn, "ProbeToTracker", 5.0f));

  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(client, got, [&] { return got.size() >= 2; }));
  auto images = of_type<si::ImageMsg>(got);
  auto transforms = of_type<si::TransformMsg>(got);
  ASSERT_EQ(images.size(), 1u);
  ASSERT_EQ(transforms.size(), 1u);
  EXPECT_EQ(images[0]->volume.geometry.dims, (std::array<std::size_t, 3>{16, 12, 4}));
  EXPECT_EQ(std::memcmp(images[0]->volume.voxels.data(), px, std::size_t{768}), 0);
  EXPECT_TRUE(images[0]->T_ref_image.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(transforms[0]->device, "ProbeToTracker");
  EXPECT_EQ(transforms[0]->T.translation().x(), 5.0);

  // The server goes away; the client notices, backs off and reconnects to its successor.
  igtl_test::close_with_reset(*conn);
  igtl_test::close_library_socket(*ss);
  conn = nullptr;
  ss = nullptr;
  got.clear();
  ASSERT_TRUE(igtl_test::poll_until(client, got, [&] { return !client.connected(); }));
  EXPECT_EQ(client.counters().disconnects, 1u);

  igtl::ServerSocket::Pointer ss2 = library_server(port);
  ASSERT_TRUE(ss2.IsNotNull()) << "could not listen on port " << port << " again";
  ASSERT_TRUE(igtl_test::poll_until(
      client, got, [&] { return client.connected(); }, 300));
  igtl::ClientSocket::Pointer conn2 = ss2->WaitForConnection(2000);
  ASSERT_TRUE(conn2.IsNotNull());
  ASSERT_TRUE(send_transform(*conn2, "ProbeToTracker", 7.0f));
  ASSERT_TRUE(igtl_test::poll_until(client, got, [&] { return !got.empty(); }));
  ASSERT_EQ(of_type<si::TransformMsg>(got).size(), 1u);
  EXPECT_EQ(of_type<si::TransformMsg>(got)[0]->T.translation().x(), 7.0);
  EXPECT_EQ(client.counters().connects, 2u);
  EXPECT_EQ(client.counters().transforms, 2u);

  // And what the client sends reaches the library server, CRC checked.
  ASSERT_TRUE(client.send_transform("ProbeToReference", igtl_test::test_pose(0.2, {1, 2, 3}), 0));
  conn2->SetReceiveTimeout(2000);
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  std::string type;
  EXPECT_NE(igtl_test::library_receive(*conn2, *tm, type) & ::igtl::MessageHeader::UNPACK_BODY, 0);
  EXPECT_STREQ(tm->GetDeviceName(), "ProbeToReference");
}

TEST(IgtlLibraryServer, ConnectToNothingFailsThenRetriesInPoll) {
  // Find a port nobody listens on: open and close a server of ours.
  int port = 0;
  {
    si::Server s;
    std::string e;
    ASSERT_TRUE(s.open("127.0.0.1", 0, e)) << e;
    port = s.port();
  }
  si::Client client(si::Limits{}, si::Reconnect{500, 10, 40});
  std::string err;
  EXPECT_FALSE(client.connect("127.0.0.1", port, err));
  EXPECT_NE(err.find("connect"), std::string::npos) << err;
  EXPECT_FALSE(client.send_transform("X", Eigen::Isometry3d::Identity(), 0));
  EXPECT_EQ(client.counters().send_dropped, 1u);

  si::Server late;
  ASSERT_TRUE(late.open("127.0.0.1", port, err)) << err;
  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(
      client, got, [&] { return client.connected(); }, 300));
  EXPECT_EQ(client.counters().connects, 1u);

  si::Client bad;
  EXPECT_FALSE(bad.connect("no-such-host.invalid", 18944, err));
  EXPECT_FALSE(bad.connected());
}
