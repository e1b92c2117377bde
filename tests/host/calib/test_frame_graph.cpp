// The frame graph: validation, shortest-path composition against world-pose ground truth and
// the two seed chains written as data (servoing paper eqs. 1 and 4; the probe-following
// report's T_GOAL), the error budget along a path, and the failure messages.
#include "calib/frame_graph.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace {

using sonoservo::host::calib::test::random_iso;
using sonoservo::host::calib::test::seeded;

using sonoservo::host::calib::check_rigid;
using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::FrameGraph;
using sonoservo::host::calib::FrameLookup;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::Transform;

Transform edge(const std::string& from, const std::string& to, const Iso3& to_from,
               double error_mm = std::numeric_limits<double>::quiet_NaN()) {
  Transform t;
  t.from = from;
  t.to = to;
  t.to_from = to_from;
  t.error_mm = error_mm;
  return t;
}

void add(FrameGraph& g, const Transform& t) {
  std::string error;
  ASSERT_TRUE(g.set(t, error)) << error;
}

double diff(const Iso3& a, const Eigen::Matrix4d& b) {
  return (a.matrix() - b).norm();
}

TEST(FrameGraph, ComposesAndInverts) {
  std::mt19937_64 rng = seeded(0xF6A0'0001);
  FrameGraph g;
  const Iso3 t_tracker_stylus = random_iso(rng, 300.0);
  const Iso3 t_stylus_tip = random_iso(rng, 300.0);
  add(g, edge("Stylus", "Tracker", t_tracker_stylus, 0.3));
  add(g, edge("StylusTip", "Stylus", t_stylus_tip, 0.4));

  FrameLookup r = g.lookup("Tracker", "StylusTip");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT(diff(r.to_from, (t_tracker_stylus * t_stylus_tip).matrix()), 1e-12);
  EXPECT_EQ(r.path, (std::vector<std::string>{"StylusTip", "Stylus", "Tracker"}));
  EXPECT_NEAR(r.error_mm, 0.5, 1e-15);  // sqrt(0.3^2 + 0.4^2)

  r = g.lookup("StylusTip", "Tracker");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT(diff(r.to_from, (t_tracker_stylus * t_stylus_tip).inverse().matrix()), 1e-12);
  EXPECT_EQ(r.path, (std::vector<std::string>{"Tracker", "Stylus", "StylusTip"}));

  r = g.lookup("Stylus", "Stylus");
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.to_from.isApprox(Iso3::Identity(), 0.0));
  EXPECT_EQ(r.path, std::vector<std::string>{"Stylus"});
  EXPECT_EQ(r.error_mm, 0.0);

  EXPECT_EQ(g.frames(), (std::vector<std::string>{"Stylus", "StylusTip", "Tracker"}));
  EXPECT_EQ(g.transforms().size(), 2U);
}

TEST(FrameGraph, UnknownErrorMakesThePathErrorUnknown) {
  FrameGraph g;
  add(g, edge("A", "B", Iso3::Identity(), 0.2));
  add(g, edge("B", "C", Iso3::Identity()));
  EXPECT_NEAR(g.lookup("B", "A").error_mm, 0.2, 1e-15);
  EXPECT_TRUE(std::isnan(g.lookup("C", "A").error_mm));
}

TEST(FrameGraph, SetReplacesTheEdgeInEitherDirection) {
  std::mt19937_64 rng = seeded(0xF6A0'0002);
  FrameGraph g;
  add(g, edge("Probe", "Reference", random_iso(rng, 300.0)));
  add(g, edge("Image", "Probe", random_iso(rng, 300.0)));
  const Iso3 t_probe_reference = random_iso(rng, 300.0);
  add(g, edge("Reference", "Probe", t_probe_reference, 0.8));  // stored the other way round
  ASSERT_EQ(g.transforms().size(), 2U);
  EXPECT_EQ(g.transforms()[0].from, "Reference");  // keeps its place
  const FrameLookup r = g.lookup("Reference", "Probe");
  ASSERT_TRUE(r.ok);
  EXPECT_LT(diff(r.to_from, t_probe_reference.inverse().matrix()), 1e-12);
  EXPECT_EQ(r.error_mm, 0.8);
  ASSERT_NE(g.find("Probe", "Reference"), nullptr);
  EXPECT_EQ(g.find("Probe", "Reference")->to, "Probe");
  EXPECT_EQ(g.find("Probe", "Tracker"), nullptr);

  EXPECT_TRUE(g.remove("Probe", "Reference"));
  EXPECT_FALSE(g.remove("Probe", "Reference"));
  EXPECT_EQ(g.transforms().size(), 1U);
  EXPECT_TRUE(g.has_frame("Reference"));  // the frame stays, isolated
  EXPECT_EQ(g.lookup("Reference", "Image").error,
            "no path from Image to Reference: Image is connected to {Probe}; Reference has no "
            "transforms");
}

TEST(FrameGraph, RefusesBadTransforms) {
  FrameGraph g;
  std::string error;
  EXPECT_FALSE(g.set(edge("Probe", "Probe", Iso3::Identity()), error));
  EXPECT_EQ(error, "a transform from 'Probe' to itself is not allowed");
  EXPECT_FALSE(g.set(edge("", "Probe", Iso3::Identity()), error));
  EXPECT_EQ(error, "the 'from' frame name is empty");
  EXPECT_FALSE(g.set(edge("Image-A", "Probe", Iso3::Identity()), error));
  EXPECT_EQ(error,
            "frame name 'Image-A' is not a PLUS-style identifier (a letter, then letters, digits "
            "or '_')");
  EXPECT_FALSE(g.set(edge("Probe", "1Tracker", Iso3::Identity()), error));
  EXPECT_FALSE(g.set(edge("Probe", "Tra cker", Iso3::Identity()), error));

  Iso3 bad = Iso3::Identity();
  bad.matrix()(0, 1) = 0.01;  // not orthonormal
  EXPECT_FALSE(g.set(edge("Probe", "Tracker", bad), error));
  EXPECT_EQ(error,
            "transform Probe->Tracker: the rotation part is not orthonormal (|R^T R - I| = "
            "0.014)");
  Iso3 tiny = Iso3::Identity();
  tiny.matrix()(0, 1) = 1e-8;  // within 1e-6: accepted
  EXPECT_TRUE(g.set(edge("Probe", "Tracker", tiny), error)) << error;

  Iso3 mirror = Iso3::Identity();
  mirror.matrix()(2, 2) = -1.0;
  EXPECT_FALSE(g.set(edge("Probe", "Tracker", mirror), error));
  EXPECT_EQ(error, "transform Probe->Tracker: the rotation part is a reflection (det = -1)");

  Iso3 nan = Iso3::Identity();
  nan.matrix()(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(g.set(edge("Probe", "Tracker", nan), error));
  EXPECT_EQ(error,
            "transform Probe->Tracker: the matrix has a non-finite entry at row 2, column 4");

  Iso3 last = Iso3::Identity();
  last.matrix()(3, 0) = 0.5;
  EXPECT_FALSE(g.set(edge("Probe", "Tracker", last), error));
  EXPECT_EQ(error, "transform Probe->Tracker: the last row is (0.5 0 0 1), expected (0 0 0 1)");

  EXPECT_FALSE(g.set(edge("Probe", "Tracker", Iso3::Identity(), -0.1), error));
  EXPECT_EQ(error, "transform Probe->Tracker: error_mm must be >= 0 mm or unknown (got -0.1)");

  // Nothing refused changed the graph.
  ASSERT_EQ(g.transforms().size(), 1U);
  EXPECT_EQ(g.transforms()[0].to_from.matrix()(0, 1), 1e-8);
  EXPECT_EQ(g.frames(), (std::vector<std::string>{"Probe", "Tracker"}));

  EXPECT_FALSE(g.add_frame("9lives", error));
  EXPECT_TRUE(g.add_frame("Reference", error));
  std::string why;
  EXPECT_TRUE(check_rigid(Eigen::Matrix4d::Identity(), why));
}

TEST(FrameGraph, LookupMessages) {
  FrameGraph g;
  add(g, edge("StylusTip", "Stylus", Iso3::Identity()));
  add(g, edge("Reference", "Tracker", Iso3::Identity()));
  EXPECT_EQ(g.lookup("Reference", "Stylus").error,
            "no path from Stylus to Reference: Stylus is connected to {StylusTip}; Reference to "
            "{Tracker}");
  const FrameLookup r = g.lookup("Foo", "Stylus");
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.path.empty());
  EXPECT_EQ(r.error, "unknown frame 'Foo' (known frames: {Reference, Stylus, StylusTip, Tracker})");
  EXPECT_TRUE(g.lookup("Stylus", "Bar").error.starts_with("unknown frame 'Bar' ("));
  EXPECT_TRUE(g.lookup("Foo", "Bar").error.starts_with("unknown frames 'Bar' and 'Foo' ("));
  EXPECT_EQ(FrameGraph().lookup("A", "A").error, "unknown frame 'A' (the frame graph is empty)");
}

TEST(FrameGraph, InvalidTransformsAreNotUsed) {
  FrameGraph g;
  add(g, edge("A", "B", make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0))));
  Transform bc = edge("B", "C", make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 1, 0)));
  bc.valid = false;
  add(g, bc);
  FrameLookup r = g.lookup("C", "A");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "no valid path from A to C: the transform B->C is marked invalid");
  // A longer valid detour is used instead of the invalid short cut.
  add(g, edge("B", "D", make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1))));
  add(g, edge("D", "C", make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 1, -1))));
  r = g.lookup("C", "A");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.path, (std::vector<std::string>{"A", "B", "D", "C"}));
  EXPECT_LT((r.to_from.translation() - Eigen::Vector3d(1, 1, 0)).norm(), 1e-15);
}

// Ground truth: every frame f has a world pose W_f; each edge stores W_to^-1 W_from, in a random
// direction; lookup(to, from) must give W_to^-1 W_from along a path as short as Floyd-Warshall's.
TEST(FrameGraph, RandomGraphsAgainstWorldPoses) {
  std::mt19937_64 rng = seeded(0xF6A0'0003);
  double worst = 0.0;
  int lookups = 0;
  for (int trial = 0; trial < 20; ++trial) {
    constexpr std::size_t n = 12;
    std::vector<std::string> names;
    std::vector<Iso3> world;
    for (std::size_t i = 0; i < n; ++i) {
      std::string name = "F";  // (not "F" + ...: GCC 12 -Wrestrict false positive)
      name += std::to_string(i);
      names.push_back(name);
      world.push_back(random_iso(rng, 300.0));
    }
    FrameGraph g;
    constexpr int kFar = 1000;
    std::vector<std::vector<int>> dist(n, std::vector<int>(n, kFar));
    for (std::size_t i = 0; i < n; ++i) dist[i][i] = 0;
    const auto connect = [&](std::size_t a, std::size_t b) {
      if (a == b || g.find(names[a], names[b]) != nullptr) return;
      if (rng() % 2 == 0) std::swap(a, b);
      add(g, edge(names[a], names[b], world[b].inverse() * world[a]));
      dist[a][b] = dist[b][a] = 1;
    };
    for (std::size_t i = 1; i < n; ++i) connect(i, rng() % i);
    for (int k = 0; k < 4; ++k) connect(rng() % n, rng() % n);  // cycles
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
          dist[i][j] = std::min(dist[i][j], dist[i][k] + dist[k][j]);
        }
      }
    }
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = 0; b < n; ++b) {
        const FrameLookup r = g.lookup(names[b], names[a]);
        ASSERT_TRUE(r.ok) << r.error;
        ASSERT_EQ(static_cast<int>(r.path.size()) - 1, dist[a][b]);
        ASSERT_EQ(r.path.front(), names[a]);
        ASSERT_EQ(r.path.back(), names[b]);
        worst = std::max(worst, diff(r.to_from, (world[b].inverse() * world[a]).matrix()));
        ++lookups;
      }
    }
  }
  std::printf("%d lookups on 20 random 12-frame graphs: worst |T - T_true|_F = %.3g\n", lookups,
              worst);
  EXPECT_LT(worst, 1e-9);
}

// Servoing paper (seed 000), eq. 1: T_R^I = T_R^W T_W^M T_M^I, and eq. 4: T_M^I = T_M^A T_A^I.
// T_X^Y maps points in Y into X (p_R = T_R^I p_I, eq. 2). Frames:
//   Robot       R  robot base
//   Wrist       W  the 3 d.o.f. gimbal wrist endpoint (joint encoders give T_R^W)
//   Marker      M  the instrument's local frame, defined by its shaft and passive marker
//   Instrument  A  the intermediate frame on the instrument shaft (z along the shaft)
//   Image       I  the 3D ultrasound image, mm
TEST(FrameGraph, SeedServoingPaperEquations1And4) {
  std::mt19937_64 rng = seeded(0xF6A0'0004);
  const Iso3 t_r_w = random_iso(rng, 300.0);
  const Iso3 t_w_m = random_iso(rng, 300.0);
  const Iso3 t_m_a = random_iso(rng, 300.0);
  const Iso3 t_a_i = random_iso(rng, 300.0);
  const Eigen::Matrix4d t_m_i = t_m_a.matrix() * t_a_i.matrix();  // eq. 4 by hand

  FrameGraph eq1;  // T_M^I given directly
  add(eq1, edge("Wrist", "Robot", t_r_w));
  add(eq1, edge("Marker", "Wrist", t_w_m));
  Iso3 t_m_i_iso = Iso3::Identity();
  t_m_i_iso.matrix() = t_m_i;
  add(eq1, edge("Image", "Marker", t_m_i_iso));
  const Eigen::Matrix4d t_r_i = t_r_w.matrix() * t_w_m.matrix() * t_m_i;  // eq. 1 by hand
  FrameLookup r = eq1.lookup("Robot", "Image");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.to_from.matrix() - t_r_i).norm(), 1e-9);
  EXPECT_EQ(r.path, (std::vector<std::string>{"Image", "Marker", "Wrist", "Robot"}));

  FrameGraph eq4;  // T_M^I from the shaft (T_A^I, stored inverted) and the marker (T_M^A)
  add(eq4, edge("Wrist", "Robot", t_r_w));
  add(eq4, edge("Marker", "Wrist", t_w_m));
  add(eq4, edge("Instrument", "Marker", t_m_a));
  add(eq4, edge("Instrument", "Image", t_a_i.inverse()));
  r = eq4.lookup("Marker", "Image");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.to_from.matrix() - t_m_i).norm(), 1e-9);
  r = eq4.lookup("Robot", "Image");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.to_from.matrix() - t_r_i).norm(), 1e-9);
  EXPECT_EQ(r.path, (std::vector<std::string>{"Image", "Instrument", "Marker", "Wrist", "Robot"}));
  // Eq. 2: a target in the image, in robot coordinates.
  const Eigen::Vector3d p_i(48.0, 50.0, 85.0);
  const Eigen::Vector4d p_r = t_r_i * p_i.homogeneous();
  EXPECT_LT((r.to_from * p_i - p_r.head<3>()).norm(), 1e-9);
}

// Probe-following report (seed 001, sec. 3.7):
//   T_GOAL = T_BE T_ET T_MARKER T_MF T_FR T_EG^-1,  T_EG^-1 = T_TR^-1 T_ET^-1.
// Frames (T_X_Y maps Y into X):
//   RobotBase        B   robot base                        T_BE = T_RobotBase_EndEffector
//   (encoders) EndEffector      E   current robot tool tip            T_ET = T_EndEffector_Tracker
//   (hand-eye) Tracker          T   MicronTracker camera on the E-E   T_MARKER =
//   T_Tracker_FreehandMarker FreehandMarker       marker on the freehand probe      T_MF =
//   T_FreehandMarker_FreehandProbe FreehandProbe    F   freehand probe tip (US calib.)    T_FR =
//   T_FreehandProbe_RobotProbeGoal RobotProbe       R   robot probe tip now               T_TR =
//   T_Tracker_RobotProbe (mock US) RobotProbeGoal       robot probe tip where it should be (phantom
//   design) EndEffectorGoal  G   tool tip that puts the robot probe at RobotProbeGoal:
//                        T_EG = T_EndEffectorGoal_RobotProbeGoal (= T_EndEffector_RobotProbe)
// T_GOAL = T_RobotBase_EndEffectorGoal.
TEST(FrameGraph, SeedProbeFollowingGoal) {
  std::mt19937_64 rng = seeded(0xF6A0'0005);
  const Iso3 t_be = random_iso(rng, 300.0);
  const Iso3 t_et = random_iso(rng, 300.0);
  const Iso3 t_marker = random_iso(rng, 300.0);
  const Iso3 t_mf = random_iso(rng, 300.0);
  const Iso3 t_fr = random_iso(rng, 300.0);
  const Iso3 t_tr = random_iso(rng, 300.0);

  FrameGraph g;
  add(g, edge("EndEffector", "RobotBase", t_be));
  add(g, edge("Tracker", "EndEffector", t_et, 0.9));
  add(g, edge("FreehandMarker", "Tracker", t_marker, 0.25));
  add(g, edge("FreehandProbe", "FreehandMarker", t_mf, 1.2));
  add(g, edge("RobotProbeGoal", "FreehandProbe", t_fr, 0.0));
  add(g, edge("RobotProbe", "Tracker", t_tr, 0.7));
  // T_EG from the graph itself (E <- T <- R), stored as the rigid end-effector-to-probe offset
  // between the goal frames; the lookup below has to invert it.
  const FrameLookup eg = g.lookup("EndEffector", "RobotProbe");
  ASSERT_TRUE(eg.ok) << eg.error;
  add(g, edge("RobotProbeGoal", "EndEffectorGoal", eg.to_from));

  const Eigen::Matrix4d t_eg_inv = t_tr.matrix().inverse() * t_et.matrix().inverse();
  const Eigen::Matrix4d t_goal =
      t_be.matrix() * t_et.matrix() * t_marker.matrix() * t_mf.matrix() * t_fr.matrix() * t_eg_inv;
  FrameLookup r = g.lookup("RobotBase", "EndEffectorGoal");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.to_from.matrix() - t_goal).norm(), 1e-9);
  EXPECT_EQ(r.path,
            (std::vector<std::string>{"EndEffectorGoal", "RobotProbeGoal", "FreehandProbe",
                                      "FreehandMarker", "Tracker", "EndEffector", "RobotBase"}));
  EXPECT_TRUE(std::isnan(r.error_mm));  // the encoders' T_BE has no error figure

  // With the end effector at T_GOAL, the robot probe tip lands on the goal point.
  const Eigen::Vector4d tip_at_goal =
      t_goal * t_et.matrix() * t_tr.matrix() * Eigen::Vector4d(0, 0, 0, 1);
  const Eigen::Vector4d goal = t_be.matrix() * t_et.matrix() * t_marker.matrix() * t_mf.matrix() *
                               t_fr.matrix() * Eigen::Vector4d(0, 0, 0, 1);
  EXPECT_LT((tip_at_goal - goal).norm(), 1e-9);

  // Error budget of the tracked part of the chain, Tracker <- RobotProbeGoal.
  r = g.lookup("Tracker", "RobotProbeGoal");
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.error_mm, std::sqrt(0.25 * 0.25 + 1.2 * 1.2 + 0.0), 1e-15);
}

}  // namespace
