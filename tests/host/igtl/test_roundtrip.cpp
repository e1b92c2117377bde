// Server and Client of ours talking to each other, and the codec's refusals.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "igtl/codec.hpp"
#include "igtl_test_support.hpp"

namespace si = sonoservo::igtl;
namespace volume = sonoservo::volume;
using igtl_test::of_type;

namespace {

std::vector<si::Message> all_types(std::int64_t ts) {
  std::vector<si::Message> v;
  si::ImageMsg im;
  im.device = "Image";
  im.timestamp_ns = ts;
  im.volume = igtl_test::test_volume(24, 20, 10, {0.3, 0.3, 0.7});
  im.T_ref_image = igtl_test::test_pose(0.5, {-20, 10, 150});
  v.emplace_back(std::move(im));
  v.emplace_back(si::TransformMsg{"InstrumentToImage", ts, igtl_test::test_pose(1.2, {1, 2, 3})});
  v.emplace_back(
      si::PositionMsg{"ProbeToReference",
                      ts,
                      {4.5, -6.25, 8.0},
                      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()))});
  v.emplace_back(si::PointMsg{
      "Target", ts, {{"Tip", "Targets", {1, 2, 3}, 2.5}, {"Entry", "Targets", {-1, 0.5, 9}, 0}}});
  v.emplace_back(si::StatusMsg{"Tracker", ts, 1, 7, "", "tracking"});
  v.emplace_back(si::SensorMsg{"EptEnergy", ts, si::unit_millivolt(), 0, {7.68, -0.5, 1e-3}});
  return v;
}

void expect_same(const si::Message& want, const si::Message& got) {
  ASSERT_EQ(want.index(), got.index());
  if (const auto* a = std::get_if<si::ImageMsg>(&want)) {
    const auto& b = std::get<si::ImageMsg>(got);
    EXPECT_EQ(a->device, b.device);
    EXPECT_EQ(a->volume.geometry.dims, b.volume.geometry.dims);
    EXPECT_TRUE(a->volume.geometry.spacing_mm.isApprox(b.volume.geometry.spacing_mm, 1e-6));
    // The product is what OpenIGTLink carries; sent centred, the split survives too.
    const Eigen::Matrix4d ma = a->T_ref_image.matrix() * a->volume.geometry.T_space_index();
    const Eigen::Matrix4d mb = b.T_ref_image.matrix() * b.volume.geometry.T_space_index();
    EXPECT_LT((ma - mb).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_TRUE(a->T_ref_image.isApprox(b.T_ref_image, 1e-6));
    EXPECT_TRUE(a->volume.geometry.origin_mm.isApprox(b.volume.geometry.origin_mm, 1e-6));
    ASSERT_EQ(a->volume.voxels.size(), b.volume.voxels.size());
    EXPECT_EQ(std::memcmp(a->volume.voxels.data(), b.volume.voxels.data(), a->volume.voxels.size()),
              0);
  } else if (const auto* t = std::get_if<si::TransformMsg>(&want)) {
    const auto& u = std::get<si::TransformMsg>(got);
    EXPECT_EQ(t->device, u.device);
    EXPECT_LT((t->T.matrix() - u.T.matrix()).cwiseAbs().maxCoeff(), 1e-5);
  } else if (const auto* p = std::get_if<si::PositionMsg>(&want)) {
    const auto& q = std::get<si::PositionMsg>(got);
    EXPECT_EQ(p->device, q.device);
    EXPECT_TRUE(p->position_mm.isApprox(q.position_mm, 1e-6));
    EXPECT_NEAR(p->orientation.angularDistance(q.orientation), 0.0, 1e-6);
  } else if (const auto* pt = std::get_if<si::PointMsg>(&want)) {
    const auto& qt = std::get<si::PointMsg>(got);
    EXPECT_EQ(pt->device, qt.device);
    ASSERT_EQ(pt->points.size(), qt.points.size());
    for (std::size_t i = 0; i < pt->points.size(); ++i) {
      EXPECT_EQ(pt->points[i].name, qt.points[i].name);
      EXPECT_EQ(pt->points[i].group, qt.points[i].group);
      EXPECT_TRUE(pt->points[i].position_mm.isApprox(qt.points[i].position_mm, 1e-6));
      EXPECT_FLOAT_EQ(static_cast<float>(pt->points[i].radius_mm),
                      static_cast<float>(qt.points[i].radius_mm));
    }
  } else if (const auto* s = std::get_if<si::StatusMsg>(&want)) {
    const auto& r = std::get<si::StatusMsg>(got);
    EXPECT_EQ(s->device, r.device);
    EXPECT_EQ(s->code, r.code);
    EXPECT_EQ(s->subcode, r.subcode);
    EXPECT_EQ(s->error_name, r.error_name);
    EXPECT_EQ(s->status, r.status);
  } else if (const auto* se = std::get_if<si::SensorMsg>(&want)) {
    const auto& r = std::get<si::SensorMsg>(got);
    EXPECT_EQ(se->device, r.device);
    EXPECT_EQ(se->unit, r.unit);
    EXPECT_EQ(se->values, r.values);  // float64 on the wire: exact
  }
  std::visit(
      [&](const auto& w) {
        std::visit(
            [&](const auto& g) {
              EXPECT_NEAR(static_cast<double>(w.timestamp_ns), static_cast<double>(g.timestamp_ns),
                          100.0);
            },
            got);
      },
      want);
}

}  // namespace

TEST(IgtlRoundTrip, ServerAndClientExchangeEveryType) {
  si::Server server;
  std::string err;
  ASSERT_TRUE(server.open("127.0.0.1", 0, err)) << err;
  si::Client client;
  ASSERT_TRUE(client.connect("127.0.0.1", server.port(), err)) << err;
  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return server.clients() == 1; }));

  const std::vector<si::Message> msgs = all_types(1'718'000'000'250'000'000);
  for (const auto& m : msgs) ASSERT_TRUE(client.send(m)) << client.last_error();
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return got.size() >= msgs.size(); }));
  ASSERT_EQ(got.size(), msgs.size());
  for (std::size_t i = 0; i < msgs.size(); ++i) expect_same(msgs[i], got[i]);

  got.clear();
  for (const auto& m : msgs) ASSERT_EQ(server.send(m), 1) << server.last_error();
  ASSERT_TRUE(igtl_test::poll_until(client, got, [&] { return got.size() >= msgs.size(); }));
  ASSERT_EQ(got.size(), msgs.size());
  for (std::size_t i = 0; i < msgs.size(); ++i) expect_same(msgs[i], got[i]);

  EXPECT_EQ(server.counters().sent, 6u);
  EXPECT_EQ(client.counters().sent, 6u);
  for (const si::Counters* c : {&server.counters(), &client.counters()}) {
    EXPECT_EQ(c->images, 1u);
    EXPECT_EQ(c->transforms, 1u);
    EXPECT_EQ(c->positions, 1u);
    EXPECT_EQ(c->points, 1u);
    EXPECT_EQ(c->statuses, 1u);
    EXPECT_EQ(c->sensors, 1u);
    EXPECT_EQ(c->malformed + c->unknown + c->unsupported + c->stalled, 0u);
  }
}

TEST(IgtlRoundTrip, ServerServesSeveralClientsAndCountsDisconnects) {
  si::Server server;
  std::string err;
  ASSERT_TRUE(server.open("127.0.0.1", 0, err)) << err;
  std::vector<std::unique_ptr<si::Client>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<si::Client>());
    ASSERT_TRUE(clients.back()->connect("127.0.0.1", server.port(), err)) << err;
  }
  std::vector<si::Message> got;
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return server.clients() == 3; }));
  EXPECT_EQ(server.send_transform("ProbeToReference", igtl_test::test_pose(0.1, {0, 0, 1}), 5), 3);
  for (auto& c : clients) {
    std::vector<si::Message> in;
    ASSERT_TRUE(igtl_test::poll_until(*c, in, [&] { return !in.empty(); }));
    EXPECT_EQ(of_type<si::TransformMsg>(in).size(), 1u);
  }
  clients[1]->disconnect();
  ASSERT_TRUE(igtl_test::poll_until(server, got, [&] { return server.clients() == 2; }));
  EXPECT_EQ(server.counters().connects, 3u);
  EXPECT_EQ(server.counters().disconnects, 1u);
  EXPECT_EQ(server.send_transform("ProbeToReference", Eigen::Isometry3d::Identity(), 6), 2);
}

/// Packs with the codec and unpacks the bytes again, without sockets.
si::Outcome codec_round_trip(const si::Packed& p, si::Message& out, std::string& why) {
  const auto b = p.bytes();
  si::HeaderInfo info;
  const std::span<const std::byte, si::kHeaderBytes> head(b.data(), si::kHeaderBytes);
  si::Outcome o = si::parse_header(head, si::kDefaultMaxBodyBytes, info, why);
  if (o != si::Outcome::kDecoded) return o;
  si::Incoming in;
  o = in.begin(head, info, why);
  if (o != si::Outcome::kDecoded) return o;
  if (!in.body().empty())
    std::memcpy(in.body().data(), b.data() + si::kHeaderBytes, in.body().size());
  return in.finish(out, why);
}

TEST(IgtlCodec, ImageWithShearedAxesKeepsItsGeometry) {
  // Non-orthogonal axes cannot be a pose: they stay in the geometry and the product survives.
  volume::Volume v = igtl_test::test_volume(6, 5, 4, {1.0, 2.0, 0.5});
  v.geometry.direction << 1, 0.3, 0, 0, 0.95, 0, 0, 0, 1;
  v.geometry.direction.col(1).normalize();
  v.geometry.origin_mm = {5, 6, 7};
  si::Packed p;
  std::string why;
  ASSERT_TRUE(si::encode_image("Image", v, Eigen::Isometry3d::Identity(), 0, p, why)) << why;
  si::Message m;
  ASSERT_EQ(codec_round_trip(p, m, why), si::Outcome::kDecoded) << why;
  const auto& im = std::get<si::ImageMsg>(m);
  const Eigen::Matrix4d want = v.geometry.T_space_index();
  const Eigen::Matrix4d got = im.T_ref_image.matrix() * im.volume.geometry.T_space_index();
  EXPECT_LT((want - got).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_TRUE(im.T_ref_image.linear().isIdentity());
}

TEST(IgtlCodec, EmptyPointListRoundTrips) {
  si::Packed p;
  std::string why;
  ASSERT_TRUE(si::encode(si::PointMsg{"Target", 0, {}}, p, why)) << why;
  si::Message m;
  ASSERT_EQ(codec_round_trip(p, m, why), si::Outcome::kDecoded) << why;
  EXPECT_EQ(std::get<si::PointMsg>(m).device, "Target");
  EXPECT_TRUE(std::get<si::PointMsg>(m).points.empty());
}

TEST(IgtlCodec, RefusesWhatIgtlCannotCarry) {
  si::Packed p;
  std::string why;
  EXPECT_FALSE(si::encode(si::TransformMsg{"", 0, {}}, p, why));
  EXPECT_FALSE(si::encode(si::TransformMsg{"ThisNameIsLongerThan20", 0, {}}, p, why));
  EXPECT_NE(why.find("device name"), std::string::npos) << why;
  EXPECT_FALSE(si::encode(si::TransformMsg{"T", -1, {}}, p, why));
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(si::encode(si::TransformMsg{"T", 0, nan}, p, why));
  EXPECT_FALSE(si::encode(si::StatusMsg{"S", 0, 70000, 0, "", ""}, p, why));
  EXPECT_FALSE(si::encode(si::StatusMsg{"S", 0, 1, 0, "AnErrorNameOf20Chars", ""}, p, why));
  EXPECT_FALSE(si::encode(
      si::PointMsg{"P", 0, {{std::string(64, 'n'), "", Eigen::Vector3d::Zero(), 0}}}, p, why));
  EXPECT_FALSE(si::encode(si::SensorMsg{"S", 0, 0, 0, std::vector<double>(256, 1.0)}, p, why));
  EXPECT_FALSE(si::encode(
      si::SensorMsg{"S", 0, 0, 0, {1.0, std::numeric_limits<double>::infinity()}}, p, why));
  volume::Volume v16;
  volume::VolumeGeometry g;
  g.dims = {4, 4, 4};
  v16.reset(g, volume::ElementType::kU16);
  EXPECT_FALSE(si::encode_image("Image", v16, Eigen::Isometry3d::Identity(), 0, p, why));
  EXPECT_NE(why.find("uint8"), std::string::npos) << why;
  volume::Volume big;
  g.dims = {70000, 1, 1};
  big.reset(g, volume::ElementType::kU8);
  EXPECT_FALSE(si::encode_image("Image", big, Eigen::Isometry3d::Identity(), 0, p, why));
  EXPECT_TRUE(p.empty());
}

TEST(IgtlCodec, TimestampsRoundTripWithinTheFractionRounding) {
  const unsigned seed = 77;
  std::printf("timestamp seed %u\n", seed);
  std::mt19937_64 rng(seed);
  std::int64_t worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto ns =
        static_cast<std::int64_t>(rng() % (std::uint64_t{4'000'000'000} * 1'000'000'000));
    si::Packed p;
    std::string why;
    ASSERT_TRUE(si::encode(si::TransformMsg{"T", ns, Eigen::Isometry3d::Identity()}, p, why));
    si::Message m;
    ASSERT_EQ(codec_round_trip(p, m, why), si::Outcome::kDecoded) << why;
    worst = std::max(worst, std::abs(std::get<si::TransformMsg>(m).timestamp_ns - ns));
  }
  std::printf("worst timestamp error %lld ns\n", static_cast<long long>(worst));
  EXPECT_LT(worst, 100);
}
