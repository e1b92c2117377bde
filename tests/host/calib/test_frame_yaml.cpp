// The frame graph's YAML form: exact round trips, the quaternion form, and errors that name
// file:line:column and the problem.
#include "calib/frame_yaml.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace {

using sonoservo::host::calib::test::random_iso;
using sonoservo::host::calib::test::seeded;

using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::FrameGraph;
using sonoservo::host::calib::from_yaml;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::to_yaml;
using sonoservo::host::calib::Transform;

// Parses text and returns the error ("" on success).
std::string parse_error(const std::string& text) {
  FrameGraph g;
  std::string error;
  if (from_yaml(text, "calib.yaml", g, error)) return "";
  return error;
}

TEST(FrameYaml, RandomGraphsRoundTripExactly) {
  std::mt19937_64 rng = seeded(0x7A31'0001);
  std::uniform_real_distribution<double> err(0.0, 3.0);
  const char* names[] = {"Tracker", "Reference", "Probe", "Image", "Stylus", "StylusTip"};
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    FrameGraph g;
    std::string error;
    for (std::size_t i = 1; i < 6; ++i) {
      Transform t;
      t.from = names[i];
      t.to = names[rng() % i];
      t.to_from = random_iso(rng, 500.0);
      if (i % 2 == 0) t.error_mm = err(rng);
      if (i == 3) t.date = "2026-12-13T22:00:00Z";
      if (i == 4) t.timestamp_ns = static_cast<std::int64_t>(rng() >> 2) - (std::int64_t{1} << 60);
      t.valid = i != 5;
      ASSERT_TRUE(g.set(t, error)) << error;
    }
    ASSERT_TRUE(g.add_frame("Isolated", error));
    const std::string text = to_yaml(g);
    FrameGraph back;
    ASSERT_TRUE(from_yaml(text, "rt.yaml", back, error)) << error << "\n" << text;
    ASSERT_EQ(back.frames(), g.frames());
    ASSERT_EQ(back.transforms().size(), g.transforms().size());
    for (std::size_t i = 0; i < g.transforms().size(); ++i) {
      const Transform& a = g.transforms()[i];
      const Transform& b = back.transforms()[i];
      EXPECT_EQ(a.from, b.from);
      EXPECT_EQ(a.to, b.to);
      // Shortest round-trip digits: bit-exact, well inside the 1e-12 asked for.
      EXPECT_EQ(a.to_from.matrix(), b.to_from.matrix());
      EXPECT_LE((a.to_from.matrix() - b.to_from.matrix()).norm(), 1e-12);
      EXPECT_TRUE(std::isnan(a.error_mm) ? std::isnan(b.error_mm) : a.error_mm == b.error_mm);
      EXPECT_EQ(a.date, b.date);
      EXPECT_EQ(a.timestamp_ns, b.timestamp_ns);
      EXPECT_EQ(a.valid, b.valid);
      ++compared;
    }
    EXPECT_EQ(to_yaml(back), text);
  }
  std::printf("%d transforms round-tripped bit-exactly through YAML\n", compared);
}

TEST(FrameYaml, AwkwardStringsAndNames) {
  FrameGraph g;
  std::string error;
  Transform t;
  t.from = "Null";  // YAML would read these as null / bool unless quoted
  t.to = "yes";
  t.date = "say \"hi\"\\\n\ttab \xC3\xA9";
  ASSERT_TRUE(g.set(t, error)) << error;
  const std::string text = to_yaml(g);
  FrameGraph back;
  ASSERT_TRUE(from_yaml(text, "a.yaml", back, error)) << error << "\n" << text;
  ASSERT_EQ(back.transforms().size(), 1U);
  EXPECT_EQ(back.transforms()[0].from, "Null");
  EXPECT_EQ(back.transforms()[0].to, "yes");
  EXPECT_EQ(back.transforms()[0].date, t.date);
}

TEST(FrameYaml, ReadsTheDocumentedSchema) {
  const std::string text = R"(# a stylus calibration
frames: [Reference]
transforms:
  - {from: Stylus, to: Tracker, matrix: [0, -1, 0, 10, 1, 0, 0, 20, 0, 0, 1, 30, 0, 0, 0, 1],
     error_mm: 0.31, date: "2026-12-13T22:00:00Z", valid: true}
  - from: StylusTip
    to: Stylus
    rotation: [0.7071067811865476, 0, 0, 0.7071067811865476]   # 90 deg about z
    translation_mm: [0, 0, 210.7]
    timestamp_ns: 1765663200000000000
)";
  FrameGraph g;
  std::string error;
  ASSERT_TRUE(from_yaml(text, "calib.yaml", g, error)) << error;
  EXPECT_EQ(g.frames(), (std::vector<std::string>{"Reference", "Stylus", "StylusTip", "Tracker"}));
  ASSERT_EQ(g.transforms().size(), 2U);
  const Transform& a = g.transforms()[0];
  EXPECT_EQ(a.to_from.translation(), Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(a.to_from.linear()(1, 0), 1.0);
  EXPECT_EQ(a.error_mm, 0.31);
  EXPECT_EQ(a.date, "2026-12-13T22:00:00Z");
  const Transform& b = g.transforms()[1];
  EXPECT_TRUE(std::isnan(b.error_mm));
  EXPECT_EQ(b.timestamp_ns, 1765663200000000000);
  EXPECT_LT((b.to_from * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0, 1, 210.7)).norm(), 1e-12);
  const auto tip = g.lookup("Tracker", "StylusTip");
  ASSERT_TRUE(tip.ok) << tip.error;
  EXPECT_LT((tip.to_from.translation() - Eigen::Vector3d(10, 20, 240.7)).norm(), 1e-12);

  // A result file of `sonoservo calib` carries its accuracy report: ignored.
  ASSERT_TRUE(from_yaml("frames: [Probe]\nreport:\n  command: pivot\n  rms_mm: 0.4\n",
                        "result.yaml", g, error))
      << error;
  EXPECT_TRUE(g.has_frame("Probe"));

  // Adds to what is there; an empty document adds nothing.
  ASSERT_TRUE(from_yaml("", "empty.yaml", g, error)) << error;
  EXPECT_EQ(g.transforms().size(), 2U);
  ASSERT_TRUE(
      from_yaml("transforms:\n  - {from: Probe, to: Tracker, rotation: [1, 0, 0, 0], "
                "translation_mm: [1, 2, 3]}\n",
                "more.yaml", g, error))
      << error;
  EXPECT_EQ(g.transforms().size(), 3U);
  EXPECT_EQ(g.frames().size(), 5U);
}

TEST(FrameYaml, ErrorsNameLineColumnAndProblem) {
  // Line 7, column 13 is the '[' of the short matrix.
  EXPECT_EQ(parse_error("frames: [Tracker]\n"
                        "transforms:\n"
                        "  - from: A\n"
                        "    to: B\n"
                        "    matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
                        "  - from: Stylus\n"
                        "    matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n"
                        "    to: Tracker\n"),
            "calib.yaml:7:13: matrix: expected 16 numbers, got 12");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - from: Stylus\n"
                        "    to: Tracker\n"
                        "    matrix: [1, 0.01, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
            "calib.yaml:4:13: matrix: the rotation part is not orthonormal (|R^T R - I| = "
            "0.014)");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: Stylus, to: Tracker,\n"
                        "     matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]}\n"),
            "calib.yaml:3:14: matrix: the rotation part is a reflection (det = -1)");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: Stylus, to: Tracker,\n"
                        "     matrix: [1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n"),
            "calib.yaml:3:24: matrix[3]: expected a number, got 'x'");
  EXPECT_EQ(parse_error("transforms:\n  - {from: Stylus, to: Tracker, matrix: 3}\n"),
            "calib.yaml:2:41: matrix: expected a list of 16 numbers, got a scalar");
  EXPECT_EQ(parse_error("transforms:\n  - {from: Stylus, to: Tracker, eror_mm: 3}\n"),
            "calib.yaml:2:33: unknown key 'eror_mm' in a transform (expected from, to, matrix, "
            "rotation, translation_mm, error_mm, date, timestamp_ns, valid)");
  EXPECT_EQ(parse_error("transforms:\n  - {to: Tracker, rotation: [1, 0, 0, 0]}\n"),
            "calib.yaml:2:5: transform: missing 'from'");
  EXPECT_EQ(parse_error("transforms:\n  - {from: Stylus, to: Tracker}\n"),
            "calib.yaml:2:5: transform Stylus->Tracker: needs 'matrix' (16 numbers) or "
            "'rotation' [w, x, y, z] and 'translation_mm' [x, y, z]");
  EXPECT_EQ(parse_error("transforms:\n  - {from: Stylus-1, to: Tracker}\n"),
            "calib.yaml:2:12: from: 'Stylus-1' is not a PLUS-style frame name (a letter, then "
            "letters, digits or '_')");
  EXPECT_EQ(parse_error("transforms:\n  - {from: Stylus, to: Stylus}\n"),
            "calib.yaml:2:24: transform Stylus->Stylus: from and to are the same frame");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: A, to: B, rotation: [0.5, 0, 0, 0], translation_mm: [0, 0, "
                        "0]}\n"),
            "calib.yaml:2:32: rotation: |q| = 0.5, expected a unit quaternion [w, x, y, z]");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: A, to: B, rotation: [1, 0, 0, 0], translation_mm: [0, 0]}\n"),
            "calib.yaml:2:62: translation_mm: expected 3 numbers, got 2");
  EXPECT_EQ(
      parse_error("transforms:\n"
                  "  - {from: A, to: B, rotation: [1, 0, 0, 0], translation_mm: [0, 0, 0]}\n"
                  "  - {from: B, to: A, rotation: [1, 0, 0, 0], translation_mm: [0, 0, 0]}\n"),
      "calib.yaml:3:5: transform B->A: a transform between these frames is already given "
      "at line 2");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: A, to: B, error_mm: -1, rotation: [1, 0, 0, 0], "
                        "translation_mm: [0, 0, 0]}\n"),
            "calib.yaml:2:32: error_mm: must be >= 0 mm (leave it out if unknown), got -1");
  EXPECT_EQ(parse_error("transforms:\n"
                        "  - {from: A, to: B, valid: maybe, rotation: [1, 0, 0, 0], "
                        "translation_mm: [0, 0, 0]}\n"),
            "calib.yaml:2:29: valid: expected true or false");
  EXPECT_EQ(parse_error("frames: [Good, 2bad]\n"),
            "calib.yaml:1:16: frames: '2bad' is not a PLUS-style frame name (a letter, then "
            "letters, digits or '_')");
  EXPECT_EQ(parse_error("frame: [Good]\n"),
            "calib.yaml:1:1: unknown key 'frame' (expected 'frames', 'transforms' or 'report')");
  EXPECT_EQ(parse_error("- a\n- b\n"),
            "calib.yaml:1:1: expected a map with 'frames' and 'transforms', got a list");
  const std::string syntax = parse_error("transforms:\n  - {from: A, to: B\n");
  std::printf("YAML syntax error: %s\n", syntax.c_str());
  EXPECT_TRUE(syntax.starts_with("calib.yaml:")) << syntax;
  EXPECT_NE(syntax.find("not valid YAML"), std::string::npos) << syntax;
}

TEST(FrameYaml, FailureLeavesTheGraphUnchanged) {
  FrameGraph g;
  std::string error;
  ASSERT_TRUE(g.add_frame("Keep", error));
  EXPECT_FALSE(from_yaml("frames: [New]\ntransforms:\n  - {from: A, to: B}\n", "", g, error));
  EXPECT_EQ(error.substr(0, 9), "(yaml):3:");
  EXPECT_EQ(g.frames(), std::vector<std::string>{"Keep"});
}

}  // namespace
