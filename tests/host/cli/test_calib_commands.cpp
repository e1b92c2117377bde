// `sonoservo calib` end to end on synthetic files: each subcommand reads what a user would
// write, the result YAML reads back as a frame graph with the true transform, degenerate data
// exits 1 with the problem named, and --plus-xml merges into an existing PLUS config.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "calib/frame_graph.hpp"
#include "calib/frame_yaml.hpp"
#include "calib/plus_config.hpp"
#include "calib/rigid.hpp"
#include "cli/calib_cmd.hpp"

namespace sonoservo::host {
namespace {

namespace fs = std::filesystem;
using calib::Iso3;

constexpr std::uint64_t kSeed = 20261213;

Iso3 random_pose(std::mt19937_64& rng, double max_angle_rad, double max_mm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d w(u(rng), u(rng), u(rng));
  const Eigen::Vector3d t(u(rng), u(rng), u(rng));
  return calib::make_iso(calib::exp_so3(w.normalized() * max_angle_rad * std::abs(u(rng))),
                         t * max_mm);
}

std::string pose_row(double t_s, const Iso3& p) {
  std::ostringstream s;
  s.precision(17);
  s << t_s;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) s << "," << p(i, j);
  }
  return s.str();
}

class CalibCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
    dir_ = fs::temp_directory_path() / ("sonoservo-calib-cmd-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  static std::string slurp(const std::string& p) {
    std::ifstream in(p);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  /// Runs the subcommand with stderr captured into `err_text`.
  int run(CalibOptions o, const std::string& command) {
    o.command = command;
    o.quiet = true;
    // stderr into a file for the duration of the command, then back (dup2 on fd 2).
    std::fflush(stderr);
    const std::string err_file = path("stderr.txt");
    const int saved = ::dup(STDERR_FILENO);
    FILE* f = std::fopen(err_file.c_str(), "w");
    EXPECT_NE(f, nullptr);
    if (f != nullptr) ::dup2(::fileno(f), STDERR_FILENO);
    const int rc = run_calib(o);
    std::fflush(stderr);
    ::dup2(saved, STDERR_FILENO);
    ::close(saved);
    if (f != nullptr) std::fclose(f);
    err_text = slurp(err_file);
    return rc;
  }
  calib::FrameGraph read_result(const std::string& p) {
    calib::FrameGraph g;
    std::string err;
    EXPECT_TRUE(calib::from_yaml(slurp(p), p, g, err)) << err;
    return g;
  }
  fs::path dir_;
  std::string err_text;
};

TEST_F(CalibCommands, PivotFromCsvFindsTheTip) {
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> n(0.0, 0.23 / std::sqrt(3.0));
  const Eigen::Vector3d tip(2.0, -1.0, 150.0);
  const Eigen::Vector3d pivot(100.0, 50.0, -1200.0);
  std::string csv = "t_s,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n";
  for (int i = 0; i < 200; ++i) {
    Iso3 p = random_pose(rng, 0.6, 0.0);
    p.translation() = pivot - p.linear() * tip + Eigen::Vector3d(n(rng), n(rng), n(rng));
    csv += pose_row(0.01 * i, p) + "\n";
  }
  CalibOptions o;
  o.poses = write("pivot.csv", csv);
  o.out = path("pivot.yaml");
  ASSERT_EQ(run(o, "pivot"), 0) << err_text;
  const calib::FrameGraph g = read_result(o.out);
  const calib::FrameLookup l = g.lookup("Stylus", "StylusTip");
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_LT((l.to_from.translation() - tip).norm(), 0.3);
  EXPECT_NE(slurp(o.out).find("residual_rms:"), std::string::npos);
  // Static data: the stylus never rotates.
  std::string still;
  for (int i = 0; i < 20; ++i) still += pose_row(0.01 * i, Iso3::Identity()) + "\n";
  o.poses = write("still.csv", still);
  EXPECT_EQ(run(o, "pivot"), 1);
  EXPECT_NE(err_text.find("calib pivot: "), std::string::npos) << err_text;
  EXPECT_NE(err_text.find("rotat"), std::string::npos) << err_text;
}

TEST_F(CalibCommands, RegisterFlagsAnOutlierAndWritesPlusXml) {
  std::mt19937_64 rng(kSeed + 1);
  const Iso3 truth = random_pose(rng, 1.0, 100.0);
  std::string moving;
  std::string fixed;
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    Eigen::Vector3d q = truth * p;
    if (i == 5) q.x() += 10.0;  // a mislabelled fiducial
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.9f\n", p.x(), p.y(), p.z());
    moving += buf;
    std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.9f\n", q.x(), q.y(), q.z());
    fixed += buf;
  }
  // An existing PLUS config with a device section and another transform: both are kept.
  const std::string xml = write(
      "config.xml",
      "<PlusConfiguration version=\"2.1\">\n  <DataCollection StartupDelaySec=\"1.0\" />\n"
      "  <CoordinateDefinitions>\n"
      "    <Transform From=\"StylusTip\" To=\"Stylus\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 150 0 0 0 "
      "1\" />\n  </CoordinateDefinitions>\n</PlusConfiguration>\n");
  CalibOptions o;
  o.moving = write("moving.csv", moving);
  o.fixed = write("fixed.csv", fixed);
  o.outlier_mm = 2.0;
  o.out = path("reg.yaml");
  o.plus_xml = xml;
  ASSERT_EQ(run(o, "register"), 0) << err_text;
  const calib::FrameLookup l = read_result(o.out).lookup("Reference", "Image");
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_TRUE(l.to_from.isApprox(truth, 1e-6));
  EXPECT_NE(slurp(o.out).find("outlier_6"), std::string::npos) << slurp(o.out);
  const std::string merged = slurp(xml);
  EXPECT_NE(merged.find("DataCollection"), std::string::npos) << merged;
  calib::FrameGraph g;
  std::string err;
  ASSERT_TRUE(calib::from_plus_xml(merged, xml, g, err)) << err;
  EXPECT_NE(g.find("StylusTip", "Stylus"), nullptr);
  ASSERT_NE(g.find("Image", "Reference"), nullptr);
  // Collinear fiducials.
  o.moving = write("line.csv", "0,0,0\n1,1,1\n2,2,2\n3,3,3\n");
  o.fixed = o.moving;
  o.plus_xml.clear();
  EXPECT_EQ(run(o, "register"), 1);
  EXPECT_NE(err_text.find("collinear"), std::string::npos) << err_text;
  // Different point counts.
  o.fixed = write("short.csv", "0,0,0\n1,0,0\n");
  EXPECT_EQ(run(o, "register"), 1);
  EXPECT_NE(err_text.find("same points"), std::string::npos) << err_text;
}

TEST_F(CalibCommands, HandEyeFromTimestampedFiles) {
  std::mt19937_64 rng(kSeed + 2);
  const Iso3 x = random_pose(rng, 0.5, 80.0);        // T_gripper_camera
  const Iso3 target = random_pose(rng, 0.3, 500.0);  // T_base_target, fixed
  std::string robot;
  std::string tracker;
  for (int i = 0; i < 15; ++i) {
    const Iso3 bg = random_pose(rng, 0.5, 300.0);
    const Iso3 ct = x.inverse() * bg.inverse() * target;
    robot += pose_row(1.0 + i, bg) + "\n";
    tracker += pose_row(1.0 + i + 0.002, ct) + "\n";  // 2 ms later: paired
  }
  CalibOptions o;
  o.robot = write("robot.csv", robot);
  o.tracker = write("tracker.csv", tracker);
  o.out = path("he.yaml");
  for (const char* method : {"tsai", "park", "daniilidis", "refined"}) {
    o.method = method;
    ASSERT_EQ(run(o, "hand-eye"), 0) << method << ": " << err_text;
    const calib::FrameLookup l = read_result(o.out).lookup("Gripper", "Camera");
    ASSERT_TRUE(l.ok) << l.error;
    EXPECT_TRUE(l.to_from.isApprox(x, 1e-5)) << method;
    // The repeatability of §3.6.3: noise-free data predicts one target pose from every pose.
    const std::string yaml = slurp(o.out);
    const std::size_t at = yaml.find("target_spread_rms_mm: ");
    ASSERT_NE(at, std::string::npos) << yaml;
    EXPECT_LT(std::stod(yaml.substr(at + 22)), 1e-3) << method;
  }
  o.method = "nonsense";
  EXPECT_EQ(run(o, "hand-eye"), 2);
  o.method = "refined";
  o.max_dt_s = 0.001;  // 2 ms apart is now too far
  EXPECT_EQ(run(o, "hand-eye"), 1);
  EXPECT_NE(err_text.find("mismatched timestamps"), std::string::npos) << err_text;
}

TEST_F(CalibCommands, UsPointerWithSixtyPointsIsUnderOneMillimetre) {
  std::mt19937_64 rng(kSeed + 3);
  std::normal_distribution<double> n(0.0, 0.23 / std::sqrt(3.0));
  std::normal_distribution<double> px(0.0, 0.5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Iso3 marker_image = random_pose(rng, 0.4, 60.0);
  const double sx = 0.12;
  const double sy = 0.1;
  std::string csv;
  for (int i = 0; i < 60; ++i) {
    const Iso3 ref_marker = random_pose(rng, 0.5, 200.0);
    const Eigen::Vector2d pix(200.0 * u(rng), 250.0 + 200.0 * u(rng));
    const Eigen::Vector3d tip =
        ref_marker * (marker_image * Eigen::Vector3d(sx * pix.x(), sy * pix.y(), 0.0));
    const Eigen::Vector3d noisy_tip = tip + Eigen::Vector3d(n(rng), n(rng), n(rng));
    Iso3 noisy_marker = ref_marker;
    noisy_marker.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng));
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.6f,%.6f", pix.x() + px(rng), pix.y() + px(rng),
                  noisy_tip.x(), noisy_tip.y(), noisy_tip.z());
    std::string row = buf;
    const std::string pose = pose_row(0.0, noisy_marker);
    row += pose.substr(pose.find(','));
    csv += row + "\n";
  }
  // Held-out evaluation (report 001 §3.5.3): one fixed target P seen from 8 probe poses that
  // keep it in the image plane (rotations about the image normal, in-plane shifts).
  const Iso3 rm0 = random_pose(rng, 0.5, 200.0);
  const Eigen::Vector3d q(5.0, 30.0, 0.0);  // P in the image [mm]
  const Eigen::Vector3d target = rm0 * (marker_image * q);
  std::string eval;
  for (int k = 0; k < 8; ++k) {
    const Iso3 g = calib::make_iso(calib::exp_so3(Eigen::Vector3d(0, 0, 0.05 * (k - 4))),
                                   Eigen::Vector3d(2.0 * (k - 4), 1.5 * (k % 3), 0.0));
    const Iso3 rmk = rm0 * marker_image * g * marker_image.inverse();
    const Eigen::Vector3d qk = g.inverse() * q;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6f,%.6f", qk.x() / sx + px(rng), qk.y() / sy + px(rng));
    const std::string pose = pose_row(0.0, rmk);
    eval += std::string(buf) + pose.substr(pose.find(',')) + "\n";
  }
  CalibOptions o;
  o.data = write("us.csv", csv);
  o.out = path("us.yaml");
  o.plus_xml = path("us.xml");
  o.evaluate = write("eval.csv", eval);
  o.truth = {target.x(), target.y(), target.z()};
  ASSERT_EQ(run(o, "us-pointer"), 0) << err_text;
  const std::string yaml = slurp(o.out);
  for (const char* key : {"precision_rms_mm: ", "accuracy_mm: "}) {
    const std::size_t k = yaml.find(key);
    ASSERT_NE(k, std::string::npos) << key << yaml;
    const double v = std::stod(yaml.substr(k + std::strlen(key)));
    std::printf("us-pointer evaluation: %s%.3f\n", key, v);
    EXPECT_LT(v, 1.0) << key;
  }
  const std::size_t at = yaml.find("reprojection_rms: ");
  ASSERT_NE(at, std::string::npos) << yaml;
  const double rms = std::stod(yaml.substr(at + 18));
  std::printf("us-pointer, 60 points: reprojection RMS %.3f mm\n", rms);
  EXPECT_LT(rms, 1.0);
  const calib::FrameLookup l = read_result(o.out).lookup("Probe", "Image");
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_LT((l.to_from.translation() - marker_image.translation()).norm(), 2.0);
  // PLUS gets ImageToProbe with the pixel size in the matrix.
  calib::FrameGraph g;
  std::vector<calib::ScaledTransform> scaled;
  std::string err;
  ASSERT_TRUE(calib::from_plus_xml(slurp(o.plus_xml), o.plus_xml, g, err, &scaled)) << err;
  ASSERT_EQ(scaled.size(), 1U);
  EXPECT_NEAR(scaled[0].scale.x(), sx, 0.003);
  EXPECT_NEAR(scaled[0].scale.y(), sy, 0.003);
  o.data = write("few.csv", csv.substr(0, csv.find('\n') + 1));
  EXPECT_EQ(run(o, "us-pointer"), 1);
  EXPECT_NE(err_text.find("calib us-pointer: "), std::string::npos) << err_text;
}

TEST_F(CalibCommands, EptOnTheReportsTable2PeaksNearZero) {
  const std::string csv =
      "z_mm,peak_mv\n-4.0,5.11\n-3.5,5.89\n-3.0,6.16\n-2.5,6.46\n-2.0,6.69\n-1.5,6.99\n-1.0,7.11\n"
      "-0.5,7.61\n0.0,7.68\n0.5,5.53\n1.0,5.70\n1.5,5.73\n2.0,5.03\n2.5,4.92\n3.0,4.30\n"
      "3.5,4.09\n4.0,3.81\n";
  CalibOptions o;
  o.profile = write("ept.csv", csv);
  o.out = path("ept.yaml");
  ASSERT_EQ(run(o, "ept"), 0) << err_text;
  const std::string yaml = slurp(o.out);
  const std::size_t at = yaml.find("peak_position_mm: ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(yaml.substr(at + 18)), 0.0, 0.5);
  o.fit = "cubic";
  EXPECT_EQ(run(o, "ept"), 2);
  o.fit = "gaussian";
  o.profile = write("edge.csv", "0,1\n1,2\n2,3\n");
  EXPECT_EQ(run(o, "ept"), 1);
  EXPECT_NE(err_text.find("edge"), std::string::npos) << err_text;
}

TEST_F(CalibCommands, PortFromShaftLines) {
  std::mt19937_64 rng(kSeed + 4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d port(10.0, -20.0, 40.0);
  std::string csv;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 1.0).normalized();
    const Eigen::Vector3d p = port + 30.0 * u(rng) * d;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", p.x(), p.y(), p.z(), d.x(),
                  d.y(), d.z());
    csv += buf;
  }
  CalibOptions o;
  o.lines = write("lines.csv", csv);
  o.out = path("port.yaml");
  ASSERT_EQ(run(o, "port"), 0) << err_text;
  EXPECT_NE(slurp(o.out).find("port_mm: [10"), std::string::npos) << slurp(o.out);
  o.lines = write("par.csv", "0,0,0,0,0,1\n1,0,0,0,0,1\n2,0,0,0,0,1\n");
  EXPECT_EQ(run(o, "port"), 1);
  EXPECT_NE(err_text.find("parallel"), std::string::npos) << err_text;
  o.lines = write("zero.csv", "0,0,0,0,0,0\n1,0,0,0,0,1\n");
  EXPECT_EQ(run(o, "port"), 1);
  EXPECT_NE(err_text.find("zero.csv:1: the direction is zero"), std::string::npos) << err_text;
}

TEST_F(CalibCommands, MockProbeAndMarker) {
  CalibOptions o;
  o.points = write("divots.csv", "10,10,0\n40,10,0\n10,30,0\n");
  o.out = path("mock.yaml");
  ASSERT_EQ(run(o, "mock-probe"), 0) << err_text;
  const calib::FrameLookup l = read_result(o.out).lookup("Reference", "MockProbe");
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_NEAR((l.to_from * Eigen::Vector3d(30, 0, 0) - Eigen::Vector3d(40, 10, 0)).norm(), 0.0,
              1e-9);
  o.points = write("line3.csv", "0,0,0\n1,0,0\n2,0,0\n");
  EXPECT_EQ(run(o, "mock-probe"), 1);

  std::mt19937_64 rng(kSeed + 5);
  const Iso3 w_m = random_pose(rng, 0.4, 50.0);   // T_wrist_marker
  const Iso3 r_i = random_pose(rng, 0.4, 300.0);  // T_robot_image
  std::string wrist;
  std::string image;
  for (int i = 0; i < 12; ++i) {
    const Iso3 r_w = random_pose(rng, 0.6, 150.0);
    wrist += pose_row(i, r_w) + "\n";
    image += pose_row(i, r_i.inverse() * r_w * w_m) + "\n";
  }
  CalibOptions m;
  m.robot = write("wrist.csv", wrist);
  m.tracker = write("marker.csv", image);
  m.out = path("marker.yaml");
  ASSERT_EQ(run(m, "marker"), 0) << err_text;
  const calib::FrameGraph g = read_result(m.out);
  const calib::FrameLookup a = g.lookup("Wrist", "Marker");
  const calib::FrameLookup b = g.lookup("Robot", "Image");
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_TRUE(a.to_from.isApprox(w_m, 1e-5));
  EXPECT_TRUE(b.to_from.isApprox(r_i, 1e-5));
}

TEST_F(CalibCommands, ChainErrorBudget) {
  const std::string yaml =
      "point_mm: [0, 0, 80]\nlinks:\n"
      "  - {name: base_effector, matrix: [1,0,0,300, 0,1,0,0, 0,0,1,200, 0,0,0,1], "
      "rotation_rms_deg: 0.05, translation_rms_mm: 0.3}\n"
      "  - {name: effector_tracker, matrix: [0,-1,0,0, 1,0,0,50, 0,0,1,0, 0,0,0,1], "
      "rotation_rms_deg: 0.5, translation_rms_mm: 3.0}\n"
      "  - {name: tracker_marker, rotation_rms_deg: 0.1, translation_rms_mm: 0.23}\n";
  CalibOptions o;
  o.chain = write("chain.yaml", yaml);
  o.out = path("budget.yaml");
  o.samples = 4000;
  ASSERT_EQ(run(o, "chain-error"), 0) << err_text;
  const std::string out = slurp(o.out);
  const auto number_after = [&](const std::string& key) {
    const std::size_t at = out.find(key + ": ");
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? 0.0 : std::stod(out.substr(at + key.size() + 2));
  };
  const double lin = number_after("rms_first_order_mm");
  const double mc = number_after("rms_monte_carlo_mm");
  const double naive = number_after("naive_sum_of_rms_mm");
  EXPECT_NEAR(mc / lin, 1.0, 0.06);
  EXPECT_GT(naive, lin);
  EXPECT_GT(number_after("share_effector_tracker_mm"), number_after("share_base_effector_mm"));
  o.chain = write("bad.yaml", "links:\n  - {name: a, matrix: [1, 2, 3]}\n");
  EXPECT_EQ(run(o, "chain-error"), 1);
  EXPECT_NE(err_text.find("bad.yaml:2:"), std::string::npos) << err_text;
  EXPECT_NE(err_text.find("expected 12 or 16 numbers"), std::string::npos) << err_text;
}

}  // namespace
}  // namespace sonoservo::host
