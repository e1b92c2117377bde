// PLUS CoordinateDefinitions import and export: a hand-written realistic configuration (an
// ImageToProbe calibration with 0.107 mm/pixel, a pivot-calibrated StylusTipToStylus written
// with PLUS's six digits), exact round trips, merging into an existing configuration, and
// errors that name the file, the line and the problem.
#include "calib/plus_config.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace {

using sonoservo::host::calib::test::random_iso;
using sonoservo::host::calib::test::seeded;

using sonoservo::host::calib::check_rigid;
using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::FrameGraph;
using sonoservo::host::calib::from_plus_xml;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::merge_plus_xml;
using sonoservo::host::calib::PlusMerge;
using sonoservo::host::calib::ScaledTransform;
using sonoservo::host::calib::to_plus_xml;
using sonoservo::host::calib::Transform;

// Line numbers matter: the Transform elements are on lines 12, 14, 19, 22 and 25.
const char* const kConfig = R"(<?xml version="1.0" encoding="utf-8"?>
<PlusConfiguration version="2.1">
  <DataCollection StartupDelaySec="1.0">
    <DeviceSet Name="fCal: linear probe + optical tracker" Description="hand-written test" />
    <Device Id="TrackerDevice" Type="FakeTracker" ToolReferenceFrame="Tracker">
      <DataSources>
        <DataSource Type="Tool" Id="Probe" PortName="0" />
      </DataSources>
    </Device>
  </DataCollection>
  <CoordinateDefinitions>
    <Transform From="Image" To="TransducerOriginPixel"
      Matrix="1 0 0 -410  0 1 0 5  0 0 1 0  0 0 0 1" Date="2011.12.06 17:57:00" />
    <Transform From="Image" To="Probe"
      Matrix="-0.10689 -0.00442311 0.00199856 41.3
              0.00435636 -0.106854 -0.00349142 -5.62
              0.00214017 -0.00340646 0.106924 -12.08
              0 0 0 1" Error="0.554951" Date="011712_104430" />
    <Transform From="StylusTip" To="Stylus"
      Matrix="0.93448 -0.101261 -0.34131 210.662  0.0943383 0.994857 -0.036867 -1.7385
              0.343288 0.00225289 0.939228 2.41  0 0 0 1" Error="0.31" Date="011812_105335" />
    <Transform From="Probe" To="Reference" Persistent="FALSE" Valid="FALSE"
      Matrix="0.727805 0.681421 -0.0772372 -83.2  -0.27941 0.191789 -0.940823 144.5
              -0.626283 0.706316 0.32998 -22.9  0 0 0 1" />
    <Transform From="Reference" To="Tracker" Matrix="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" Error="-1" />
  </CoordinateDefinitions>
</PlusConfiguration>
)";

std::string import_error(const std::string& xml, std::vector<ScaledTransform>* scaled = nullptr) {
  FrameGraph g;
  std::string error;
  if (from_plus_xml(xml, "cfg.xml", g, error, scaled)) return "";
  return error;
}

std::string wrap(const std::string& transforms) {
  return "<PlusConfiguration>\n<CoordinateDefinitions>\n" + transforms +
         "\n</CoordinateDefinitions>\n</PlusConfiguration>\n";
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(PlusConfig, RealisticConfigurationParses) {
  FrameGraph g;
  std::vector<ScaledTransform> scaled;
  std::string error;
  ASSERT_TRUE(from_plus_xml(kConfig, "fCal.xml", g, error, &scaled)) << error;
  EXPECT_EQ(g.frames(),
            (std::vector<std::string>{"Image", "Probe", "Reference", "Stylus", "StylusTip",
                                      "Tracker", "TransducerOriginPixel"}));
  ASSERT_EQ(g.transforms().size(), 4U);

  // ImageToProbe: rotation times 0.107 mm/pixel, returned apart from the rigid graph.
  ASSERT_EQ(scaled.size(), 1U);
  const ScaledTransform& s = scaled[0];
  EXPECT_EQ(s.from, "Image");
  EXPECT_EQ(s.to, "Probe");
  EXPECT_EQ(s.line, 14);
  EXPECT_EQ(s.error_mm, 0.554951);
  EXPECT_EQ(s.date, "011712_104430");
  std::printf("ImageToProbe scale (%.7f, %.7f, %.7f) mm/pixel\n", s.scale.x(), s.scale.y(),
              s.scale.z());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.scale(i), 0.107, 2e-6);
  const Eigen::Matrix3d r = s.rigid.linear();
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  Eigen::Matrix4d rebuilt = s.rigid.matrix();
  rebuilt.topLeftCorner<3, 3>() *= s.scale.asDiagonal();
  EXPECT_LT((rebuilt - s.matrix).norm(), 2e-5);  // the file's six digits
  EXPECT_EQ(s.matrix(0, 3), 41.3);

  // StylusTipToStylus: six digits are not rigid to 1e-6, so it is re-orthonormalised.
  const Transform* tip = g.find("StylusTip", "Stylus");
  ASSERT_NE(tip, nullptr);
  Eigen::Matrix4d raw;
  raw << 0.93448, -0.101261, -0.34131, 210.662, 0.0943383, 0.994857, -0.036867, -1.7385, 0.343288,
      0.00225289, 0.939228, 2.41, 0, 0, 0, 1;
  const double raw_dev = (raw.topLeftCorner<3, 3>().transpose() * raw.topLeftCorner<3, 3>() -
                          Eigen::Matrix3d::Identity())
                             .norm();
  std::printf("StylusTipToStylus as written: |R^T R - I| = %.2g\n", raw_dev);
  EXPECT_GT(raw_dev, 1e-7);
  const Eigen::Matrix3d rt = tip->to_from.linear();
  EXPECT_LT((rt.transpose() * rt - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((tip->to_from.matrix() - raw).norm(), 1e-5);
  EXPECT_EQ(tip->to_from.translation(), Eigen::Vector3d(210.662, -1.7385, 2.41));
  EXPECT_EQ(tip->error_mm, 0.31);
  EXPECT_EQ(tip->date, "011812_105335");

  const Transform* probe = g.find("Probe", "Reference");
  ASSERT_NE(probe, nullptr);
  EXPECT_FALSE(probe->valid);  // Valid="FALSE"
  EXPECT_TRUE(std::isnan(probe->error_mm));
  const Transform* ref = g.find("Reference", "Tracker");
  ASSERT_NE(ref, nullptr);
  EXPECT_TRUE(std::isnan(ref->error_mm));  // PLUS's -1 = unknown
  const auto origin = g.lookup("TransducerOriginPixel", "Image");
  ASSERT_TRUE(origin.ok);
  EXPECT_EQ(origin.to_from.translation(), Eigen::Vector3d(-410, 5, 0));
  EXPECT_EQ(g.lookup("Tracker", "Probe").error,
            "no valid path from Probe to Tracker: the transform Probe->Reference is marked "
            "invalid");
}

TEST(PlusConfig, ScaleIsAnErrorUnlessTheCallerAcceptsIt) {
  EXPECT_EQ(import_error(kConfig),
            "cfg.xml:14: Transform Image->Probe: the matrix is not rigid, it carries a scale "
            "(0.107, 0.107, 0.107) (e.g. mm/pixel of an image-to-probe calibration); the caller "
            "must accept scaled transforms to read it");
  // A mirrored image (det < 0) comes back with a negative z scale.
  std::vector<ScaledTransform> scaled;
  EXPECT_EQ(import_error(wrap(R"(<Transform From="Image" To="Probe"
      Matrix="0.2 0 0 1  0 0.2 0 2  0 0 -0.2 3  0 0 0 1" />)"),
                         &scaled),
            "");
  ASSERT_EQ(scaled.size(), 1U);
  EXPECT_EQ(scaled[0].scale, Eigen::Vector3d(0.2, 0.2, -0.2));
  EXPECT_TRUE(scaled[0].rigid.linear().isIdentity(1e-15));
  EXPECT_EQ(scaled[0].line, 3);
}

TEST(PlusConfig, RoundTripIsExact) {
  std::mt19937_64 rng = seeded(0x9105'0001);
  const char* names[] = {"Tracker", "Reference", "Probe", "Needle", "Stylus", "StylusTip"};
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    FrameGraph g;
    std::string error;
    for (std::size_t i = 1; i < 6; ++i) {
      Transform t;
      t.from = names[i];
      t.to = names[rng() % i];
      t.to_from = random_iso(rng, 500.0);
      if (i % 2 == 1) t.error_mm = std::uniform_real_distribution<double>(0.01, 2.0)(rng);
      if (i == 2) t.date = "121326_220000";
      t.valid = i != 4;
      ASSERT_TRUE(g.set(t, error)) << error;
    }
    ScaledTransform s;
    s.from = "Image";
    s.to = "Probe";
    s.rigid = random_iso(rng, 500.0);
    s.scale = Eigen::Vector3d(0.107, 0.0931, 1.0);
    s.matrix = s.rigid.matrix();
    s.matrix.topLeftCorner<3, 3>() *= s.scale.asDiagonal();
    s.error_mm = 0.5;
    const std::string xml = to_plus_xml(g, {s});
    FrameGraph back;
    std::vector<ScaledTransform> back_scaled;
    ASSERT_TRUE(from_plus_xml(xml, "rt.xml", back, error, &back_scaled)) << error << "\n" << xml;
    ASSERT_EQ(back.transforms().size(), g.transforms().size());
    for (std::size_t i = 0; i < g.transforms().size(); ++i) {
      const Transform& a = g.transforms()[i];
      const Transform& b = back.transforms()[i];
      EXPECT_EQ(a.from, b.from);
      EXPECT_EQ(a.to, b.to);
      // Re-orthonormalising an already orthonormal matrix moves it by rounding only.
      EXPECT_LT((a.to_from.matrix() - b.to_from.matrix()).norm(), 1e-12);
      EXPECT_EQ(a.to_from.translation(), b.to_from.translation());
      EXPECT_TRUE(std::isnan(a.error_mm) ? std::isnan(b.error_mm) : a.error_mm == b.error_mm);
      EXPECT_EQ(a.date, b.date);
      EXPECT_EQ(a.valid, b.valid);
      ++compared;
    }
    ASSERT_EQ(back_scaled.size(), 1U);
    EXPECT_EQ(back_scaled[0].matrix, s.matrix);  // bit-exact as written
    EXPECT_LT((back_scaled[0].scale - s.scale).norm(), 1e-12);
    EXPECT_LT((back_scaled[0].rigid.matrix() - s.rigid.matrix()).norm(), 1e-12);
  }
  std::printf("%d transforms round-tripped through PLUS XML\n", compared);
}

TEST(PlusConfig, MergeUpdatesAndKeepsTheRest) {
  FrameGraph g;
  std::string error;
  // Reference<->Probe is in the file as Probe->Reference: rewritten in the graph's direction.
  const Iso3 t_probe_reference =
      make_iso(exp_so3(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1.5, -2.5, 300.25));
  Transform a;
  a.from = "Reference";
  a.to = "Probe";
  a.to_from = t_probe_reference;
  a.error_mm = 0.42;
  a.date = "121326_231500";
  ASSERT_TRUE(g.set(a, error)) << error;
  Transform b;
  b.from = "NeedleTip";
  b.to = "Needle";
  b.to_from = make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 155.5));
  ASSERT_TRUE(g.set(b, error)) << error;

  std::string existing = kConfig;
  existing.insert(existing.find("  </CoordinateDefinitions>"),
                  "    <!-- kept comment -->\n"
                  "    <Transform From=\"Reference\" To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 "
                  "0 0 0 0 1\" />\n");
  const PlusMerge m = merge_plus_xml(existing, "fCal.xml", g);
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_NE(m.xml.find("<DataCollection StartupDelaySec=\"1.0\">"), std::string::npos) << m.xml;
  EXPECT_NE(m.xml.find("Id=\"TrackerDevice\""), std::string::npos);
  EXPECT_NE(m.xml.find("kept comment"), std::string::npos);
  EXPECT_EQ(count(m.xml, "<Transform "), 6);  // 5 kept/updated (duplicate dropped) + 1 new
  EXPECT_NE(m.xml.find("Persistent=\"FALSE\""), std::string::npos);  // other attributes stay
  EXPECT_EQ(m.xml.find("Valid=\"FALSE\""), std::string::npos);       // the new one is valid

  FrameGraph back;
  std::vector<ScaledTransform> scaled;
  ASSERT_TRUE(from_plus_xml(m.xml, "merged.xml", back, error, &scaled)) << error << "\n" << m.xml;
  const Transform* pr = back.find("Probe", "Reference");
  ASSERT_NE(pr, nullptr);
  EXPECT_EQ(pr->from, "Reference");
  EXPECT_TRUE(pr->valid);
  EXPECT_EQ(pr->error_mm, 0.42);
  EXPECT_EQ(pr->date, "121326_231500");
  EXPECT_LT((pr->to_from.matrix() - t_probe_reference.matrix()).norm(), 1e-12);
  ASSERT_NE(back.find("NeedleTip", "Needle"), nullptr);
  ASSERT_NE(back.find("StylusTip", "Stylus"), nullptr);  // only in the file: kept
  EXPECT_EQ(back.find("StylusTip", "Stylus")->date, "011812_105335");
  ASSERT_EQ(scaled.size(), 1U);  // ImageToProbe untouched
  EXPECT_EQ(scaled[0].matrix(0, 0), -0.10689);

  // A configuration without CoordinateDefinitions gets one.
  const PlusMerge fresh = merge_plus_xml(
      "<PlusConfiguration version=\"2.1\"><DataCollection/></PlusConfiguration>", "", g);
  ASSERT_TRUE(fresh.ok) << fresh.error;
  FrameGraph back2;
  ASSERT_TRUE(from_plus_xml(fresh.xml, "", back2, error)) << error;
  EXPECT_EQ(back2.transforms().size(), 2U);
  EXPECT_NE(fresh.xml.find("<DataCollection/>"), std::string::npos) << fresh.xml;

  const PlusMerge bad = merge_plus_xml("<PlusConfiguration>\n<A>\n</B>\n", "broken.xml", g);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(bad.error.starts_with("broken.xml:2: malformed XML: ")) << bad.error;
}

TEST(PlusConfig, ErrorsNameFileLineAndProblem) {
  const std::string malformed = import_error(
      "<PlusConfiguration>\n  <CoordinateDefinitions>\n    <Transform From=\"A\" To=\"B\" "
      "Matrix=\"1\">\n  </CoordinateDefinitions>\n</PlusConfiguration>\n");
  std::printf("malformed XML: %s\n", malformed.c_str());
  // tinyxml2 names the element left open (line 3), not the closing tag that exposed it.
  EXPECT_EQ(malformed,
            "cfg.xml:3: malformed XML: an element is not closed, or closed by the wrong tag "
            "(XMLElement name=Transform)");
  EXPECT_EQ(import_error(""), "cfg.xml: malformed XML: the document is empty");
  EXPECT_EQ(import_error("<PlusConfiguration>\n<DataCollection/>\n</PlusConfiguration>"),
            "cfg.xml:1: no CoordinateDefinitions element under <PlusConfiguration>");
  EXPECT_EQ(
      import_error(wrap("<Transform To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>")),
      "cfg.xml:3: Transform: missing the From attribute");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Image\" Matrix=\"1\"/>")),
            "cfg.xml:3: Transform: missing the To attribute");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Image\" To=\"Probe\"/>")),
            "cfg.xml:3: Transform Image->Probe: missing the Matrix attribute");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Image\" To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 "
                              "1 0\"/>")),
            "cfg.xml:3: Transform Image->Probe: Matrix: expected 16 numbers, got 12");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Image\" To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 "
                              "1 0 0 0 0 1 0\"/>")),
            "cfg.xml:3: Transform Image->Probe: Matrix: expected 16 numbers, got more");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Image\" To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 "
                              "1 0 0 0 0 one\"/>")),
            "cfg.xml:3: Transform Image->Probe: Matrix: 'one' is not a number");
  EXPECT_EQ(
      import_error(wrap("\n<Transform From=\"A\" To=\"B\" Matrix=\"1 0.01 0 0 0 1 0 0 0 0 1 0 "
                        "0 0 0 1\"/>")),
      "cfg.xml:4: Transform A->B: Matrix: the rotation part is not orthonormal (|R^T R - I| "
      "= 0.014)");
  std::vector<ScaledTransform> scaled;
  EXPECT_EQ(import_error(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"0.1 0.05 0 0 0 0.1 0 0 0 0 "
                              "0.1 0 0 0 0 1\"/>"),
                         &scaled),
            "cfg.xml:3: Transform A->B: Matrix: the 3x3 part is neither a rotation nor a rotation "
            "times a scale (after removing the column scale (0.1, 0.111803, 0.1), |R^T R - I| = "
            "0.63)");
  EXPECT_EQ(import_error(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"1 0 0 0 0 1 0 0 0 0 -1 0 0 "
                              "0 0 1\"/>")),
            "cfg.xml:3: Transform A->B: the matrix is not rigid, it carries a scale (1, 1, -1) "
            "(e.g. mm/pixel of an image-to-probe calibration); the caller must accept scaled "
            "transforms to read it");
  EXPECT_EQ(import_error(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 "
                              "1 1\"/>")),
            "cfg.xml:3: Transform A->B: Matrix: the last row is (0 0 1 1), expected (0 0 0 1)");
  EXPECT_EQ(import_error(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"0 0 0 0 0 1 0 0 0 0 1 0 0 0 "
                              "0 1\"/>")),
            "cfg.xml:3: Transform A->B: Matrix: column 1 of the 3x3 part is zero");
  EXPECT_EQ(import_error(wrap("<Transform From=\"Tracker 1\" To=\"B\" Matrix=\"1\"/>")),
            "cfg.xml:3: Transform: 'Tracker 1' is not a PLUS-style frame name (a letter, then "
            "letters, digits or '_')");
  EXPECT_EQ(import_error(wrap("<Transform From=\"A\" To=\"A\" Matrix=\"1\"/>")),
            "cfg.xml:3: Transform A->A: From and To are the same frame");
  EXPECT_EQ(
      import_error(wrap("<Transform From=\"A\" To=\"B\" Error=\"small\" Matrix=\"1 0 0 0 0 1 0 "
                        "0 0 0 1 0 0 0 0 1\"/>")),
      "cfg.xml:3: Transform A->B: Error: 'small' is not a number");
  EXPECT_EQ(
      import_error(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 "
                        "1\"/>\n<Transform From=\"B\" To=\"A\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 "
                        "0 0 0 0 1\"/>")),
      "cfg.xml:4: Transform B->A: a transform between these frames is already given at "
      "line 3");

  // The graph is untouched by a failed import.
  FrameGraph g;
  std::string error;
  ASSERT_TRUE(g.add_frame("Keep", error));
  EXPECT_FALSE(
      from_plus_xml(wrap("<Transform From=\"A\" To=\"B\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 "
                         "0 0 1\"/>\n<Transform From=\"C\" To=\"B\"/>"),
                    "x.xml", g, error));
  EXPECT_EQ(g.frames(), std::vector<std::string>{"Keep"});
}

TEST(PlusConfig, FindsCoordinateDefinitionsAnywhere) {
  FrameGraph g;
  std::string error;
  ASSERT_TRUE(
      from_plus_xml("<Root><Other/><Nested><CoordinateDefinitions><Transform From=\"A\" "
                    "To=\"B\" Matrix=\"1 0 0 7 0 1 0 0 0 0 1 0 0 0 0 1\"/><Note/>"
                    "</CoordinateDefinitions></Nested></Root>",
                    "deep.xml", g, error))
      << error;
  ASSERT_EQ(g.transforms().size(), 1U);
  EXPECT_EQ(g.transforms()[0].to_from.translation().x(), 7.0);
  std::string why;
  EXPECT_TRUE(check_rigid(g.transforms()[0].to_from.matrix(), why)) << why;
}

}  // namespace
