// Server against a peer built only from the OpenIGTLink library's own classes.
#include <gtest/gtest.h>
#include <igtlPointMessage.h>
#include <igtlPositionMessage.h>
#include <igtlSensorMessage.h>
#include <igtlStatusMessage.h>
#include <igtlTimeStamp.h>
#include <igtl_unit.h>
#include <igtl_util.h>

#include <cstring>

#include "igtl/codec.hpp"
#include "igtl_test_support.hpp"

namespace si = sonoservo::igtl;
namespace volume = sonoservo::volume;
using igtl_test::of_type;

namespace {

constexpr unsigned kSec = 1'700'000'000;
constexpr unsigned kNsec = 123'456'789;

void stamp(igtl::MessageBase& m) {
  igtl::TimeStamp::Pointer ts = igtl::TimeStamp::New();
  ts->SetTime(kSec, kNsec);
  m.SetTimeStamp(ts);
}

/// What the header carries for kSec/kNsec (the 32-bit fraction rounds the nanoseconds).
std::int64_t expected_ns() {
  return std::int64_t{kSec} * 1'000'000'000 + igtl_frac_to_nanosec(igtl_nanosec_to_frac(kNsec));
}

}  // namespace

TEST(IgtlLibraryPeer, ServerDecodesEveryTypeExactly) {
  igtl_test::ignore_sigpipe();
  si::Server server;
  std::string err;
  ASSERT_TRUE(server.open("127.0.0.1", 0, err)) << err;
  igtl::ClientSocket::Pointer peer = igtl_test::library_client(server.port());
  ASSERT_TRUE(peer.IsNotNull());

  // TRANSFORM
  const Eigen::Isometry3d T = igtl_test::test_pose(0.7, {12.5, -3.25, 80.0});
  ::igtl::Matrix4x4 a;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a[r][c] = static_cast<float>(T.matrix()(r, c));
  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  tm->SetDeviceName("StylusToTracker");
  tm->SetMatrix(a);
  stamp(*tm);
  tm->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *tm));

  // POSITION
  ::igtl::PositionMessage::Pointer pm = ::igtl::PositionMessage::New();
  pm->SetDeviceName("ProbeToTracker");
  pm->SetPosition(1.5f, -2.25f, 3.0f);
  const Eigen::Quaternionf q(Eigen::AngleAxisf(0.4f, Eigen::Vector3f(0, 0.6f, 0.8f)));
  pm->SetQuaternion(q.x(), q.y(), q.z(), q.w());
  stamp(*pm);
  pm->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *pm));

  // POINT
  ::igtl::PointMessage::Pointer ptm = ::igtl::PointMessage::New();
  ptm->SetDeviceName("Target");
  for (int i = 0; i < 3; ++i) {
    ::igtl::PointElement::Pointer e = ::igtl::PointElement::New();
    e->SetName(("F-" + std::to_string(i)).c_str());
    e->SetGroupName("Fiducial");
    e->SetPosition(10.0f * static_cast<float>(i), 2.5f, -7.75f);
    e->SetRadius(1.5f + static_cast<float>(i));
    ptm->AddPointElement(e);
  }
  stamp(*ptm);
  ptm->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *ptm));

  // STATUS
  ::igtl::StatusMessage::Pointer sm = ::igtl::StatusMessage::New();
  sm->SetDeviceName("Tracker");
  sm->SetCode(::igtl::StatusMessage::STATUS_NOT_READY);
  sm->SetSubCode(-42);
  sm->SetErrorName("NoMarker");
  sm->SetStatusString("marker out of view");
  stamp(*sm);
  sm->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *sm));

  // IMAGE: 20×16×8 u8, anisotropic spacing, rotated, centre at (10, -5, 30).
  const int dims[3] = {20, 16, 8};
  float spacing[3] = {0.3f, 0.4f, 0.5f};
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(-0.9f, Eigen::Vector3f(1, -1, 2).normalized()).toRotationMatrix();
  float t[3], s[3], n[3];
  for (int r = 0; r < 3; ++r) {
    t[r] = R(r, 0);
    s[r] = R(r, 1);
    n[r] = R(r, 2);
  }
  float centre[3] = {10.0f, -5.0f, 30.0f};
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  im->SetDeviceName("Image");
  im->SetDimensions(dims[0], dims[1], dims[2]);
  im->SetSpacing(spacing);
  im->SetScalarTypeToUint8();
  im->SetNormals(t, s, n);
  im->SetOrigin(centre);
  im->AllocateScalars();
  auto* px = static_cast<std::uint8_t*>(im->GetScalarPointer());
  for (int i = 0; i < im->GetImageSize(); ++i) px[i] = static_cast<std::uint8_t>(i * 13 + 1);
  stamp(*im);
  im->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *im));

  // SENSOR: a hydrophone's two readings in millivolts.
  ::igtl::SensorMessage::Pointer sn = ::igtl::SensorMessage::New();
  sn->SetDeviceName("Hydrophone");
  sn->SetLength(2);
  ::igtl::Unit::Pointer mv = ::igtl::Unit::New();
  mv->SetPrefix(IGTL_UNIT_PREFIX_MILLI);
  mv->Append(IGTL_UNIT_SI_DERIVED_VOLT, 1);
  sn->SetUnit(mv);
  sn->SetValue(0, 7.68);
  sn->SetValue(1, -4.5);
  stamp(*sn);
  sn->Pack();
  ASSERT_TRUE(igtl_test::library_send(*peer, *sn));

  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return got.size() >= 6; }));
  EXPECT_EQ(server.clients(), 1u);

  auto transforms = of_type<si::TransformMsg>(got);
  ASSERT_EQ(transforms.size(), 1u);
  EXPECT_EQ(transforms[0]->device, "StylusToTracker");
  EXPECT_EQ(transforms[0]->timestamp_ns, expected_ns());
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(transforms[0]->T.matrix()(r, c), static_cast<double>(a[r][c])) << r << c;

  auto positions = of_type<si::PositionMsg>(got);
  ASSERT_EQ(positions.size(), 1u);
  EXPECT_EQ(positions[0]->device, "ProbeToTracker");
  EXPECT_EQ(positions[0]->position_mm, Eigen::Vector3d(1.5, -2.25, 3.0));
  EXPECT_NEAR(positions[0]->orientation.angularDistance(q.cast<double>()), 0.0, 1e-6);

  auto points = of_type<si::PointMsg>(got);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0]->device, "Target");
  ASSERT_EQ(points[0]->points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& p = points[0]->points[i];
    EXPECT_EQ(p.name, "F-" + std::to_string(i));
    EXPECT_EQ(p.group, "Fiducial");
    EXPECT_EQ(p.position_mm, Eigen::Vector3d(10.0 * static_cast<double>(i), 2.5, -7.75));
    EXPECT_EQ(p.radius_mm, 1.5 + static_cast<double>(i));
  }

  auto statuses = of_type<si::StatusMsg>(got);
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0]->device, "Tracker");
  EXPECT_EQ(statuses[0]->code, ::igtl::StatusMessage::STATUS_NOT_READY);
  EXPECT_EQ(statuses[0]->subcode, -42);
  EXPECT_EQ(statuses[0]->error_name, "NoMarker");
  EXPECT_EQ(statuses[0]->status, "marker out of view");

  auto images = of_type<si::ImageMsg>(got);
  ASSERT_EQ(images.size(), 1u);
  const si::ImageMsg& img = *images[0];
  EXPECT_EQ(img.device, "Image");
  EXPECT_EQ(img.timestamp_ns, expected_ns());
  const auto& g = img.volume.geometry;
  EXPECT_EQ(g.dims, (std::array<std::size_t, 3>{20, 16, 8}));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g.spacing_mm[c], spacing[c], 1e-6);
  ASSERT_EQ(img.volume.voxels.size(), 20u * 16u * 8u);
  EXPECT_EQ(std::memcmp(img.volume.voxels.data(), px, img.volume.voxels.size()), 0);
  EXPECT_TRUE(img.T_ref_image.linear().isApprox(R.cast<double>(), 1e-6));
  EXPECT_TRUE(img.T_ref_image.translation().isApprox(Eigen::Vector3d(10, -5, 30), 1e-9));
  // Voxel (0,0,0) and the centre voxel land where OpenIGTLink says (the image centre).
  const Eigen::Matrix4d M = img.T_ref_image.matrix() * g.T_space_index();
  const Eigen::Vector3d S(spacing[0], spacing[1], spacing[2]);
  const Eigen::Vector3d corner = Eigen::Vector3d(10, -5, 30) -
                                 R.cast<double>() * S.cwiseProduct(Eigen::Vector3d(19, 15, 7)) / 2;
  EXPECT_TRUE((M * Eigen::Vector4d(0, 0, 0, 1)).head<3>().isApprox(corner, 1e-5));
  EXPECT_TRUE((M * Eigen::Vector4d(9.5, 7.5, 3.5, 1))
                  .head<3>()
                  .isApprox(Eigen::Vector3d(10, -5, 30), 1e-5));

  auto sensors = of_type<si::SensorMsg>(got);
  ASSERT_EQ(sensors.size(), 1u);
  EXPECT_EQ(sensors[0]->device, "Hydrophone");
  EXPECT_EQ(sensors[0]->timestamp_ns, expected_ns());
  EXPECT_EQ(sensors[0]->unit, si::unit_millivolt());
  EXPECT_EQ(sensors[0]->values, (std::vector<double>{7.68, -4.5}));

  const si::Counters& c = server.counters();
  EXPECT_EQ(c.transforms, 1u);
  EXPECT_EQ(c.positions, 1u);
  EXPECT_EQ(c.points, 1u);
  EXPECT_EQ(c.statuses, 1u);
  EXPECT_EQ(c.images, 1u);
  EXPECT_EQ(c.sensors, 1u);
  EXPECT_EQ(c.malformed + c.unknown + c.unsupported, 0u);
  EXPECT_EQ(c.connects, 1u);
}

TEST(IgtlLibraryPeer, LibraryPeerUnpacksServerSendsWithCrc) {
  igtl_test::ignore_sigpipe();
  si::Server server;
  std::string err;
  ASSERT_TRUE(server.open("127.0.0.1", 0, err)) << err;
  igtl::ClientSocket::Pointer peer = igtl_test::library_client(server.port());
  ASSERT_TRUE(peer.IsNotNull());
  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return server.clients() == 1; }));

  const Eigen::Isometry3d T = igtl_test::test_pose(-1.1, {-4.0, 55.5, 0.125});
  const std::int64_t ts = 1'650'000'000'500'000'000;
  ASSERT_EQ(server.send_transform("InstrumentToImage", T, ts), 1) << server.last_error();

  ::igtl::TransformMessage::Pointer tm = ::igtl::TransformMessage::New();
  std::string type;
  const int flags = igtl_test::library_receive(*peer, *tm, type);
  ASSERT_EQ(type, "TRANSFORM");
  ASSERT_NE(flags & ::igtl::MessageHeader::UNPACK_BODY, 0) << "CRC check failed";
  EXPECT_STREQ(tm->GetDeviceName(), "InstrumentToImage");
  ::igtl::Matrix4x4 a;
  tm->GetMatrix(a);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(a[r][c], static_cast<float>(T.matrix()(r, c)));
  unsigned sec = 0, frac = 0;
  tm->GetTimeStamp(&sec, &frac);
  EXPECT_EQ(sec, 1'650'000'000u);
  EXPECT_NEAR(igtl_frac_to_nanosec(frac), 500'000'000.0, 100.0);  // the library's fraction rounding

  // IMAGE: the library sees our volume with its centre where we put it.
  const volume::Volume v = igtl_test::test_volume(12, 10, 6, {0.5, 0.25, 1.0});
  const Eigen::Isometry3d Tri = igtl_test::test_pose(0.3, {100, 200, 300});
  ASSERT_EQ(server.send_image("Image", v, Tri, ts), 1) << server.last_error();
  ::igtl::ImageMessage::Pointer im = ::igtl::ImageMessage::New();
  ASSERT_NE(igtl_test::library_receive(*peer, *im, type) & ::igtl::MessageHeader::UNPACK_BODY, 0);
  int d[3];
  im->GetDimensions(d);
  EXPECT_EQ(d[0], 12);
  EXPECT_EQ(d[1], 10);
  EXPECT_EQ(d[2], 6);
  EXPECT_EQ(im->GetScalarType(), ::igtl::ImageMessage::TYPE_UINT8);
  float sp[3], o[3];
  im->GetSpacing(sp);
  im->GetOrigin(o);
  EXPECT_NEAR(sp[0], 0.5, 1e-6);
  EXPECT_NEAR(sp[1], 0.25, 1e-6);
  EXPECT_NEAR(sp[2], 1.0, 1e-6);
  EXPECT_NEAR(o[0], 100, 1e-4);  // the volume is centred, so the image centre is Tri's origin
  EXPECT_NEAR(o[1], 200, 1e-4);
  EXPECT_NEAR(o[2], 300, 1e-4);
  EXPECT_EQ(std::memcmp(im->GetScalarPointer(), v.voxels.data(), v.voxels.size()), 0);
  EXPECT_EQ(server.counters().sent, 2u);
}
