// Workspace shapes: inside, outside, boundary, signed distances, fail-closed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "safety/workspace.hpp"

namespace sonoservo::fw {
namespace {

using V = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

Workspace box() {
  Workspace w;
  w.shape = WorkspaceShape::kBox;
  w.box_min_mm = V(-10, -20, -30);
  w.box_max_mm = V(10, 20, 30);
  return w;
}

Workspace cylinder() {
  Workspace w;
  w.shape = WorkspaceShape::kCylinder;
  w.centre_mm = V(5, 5, 999);  // z of the centre is not used
  w.radius_mm = 10.0;
  w.z_min_mm = 0.0;
  w.z_max_mm = 50.0;
  return w;
}

/// The cube |x|, |y|, |z| ≤ 1, written with normals of different lengths.
Workspace cube_polytope() {
  Workspace w;
  w.shape = WorkspaceShape::kPolytope;
  const V n[] = {V(2, 0, 0), V(-1, 0, 0), V(0, 3, 0), V(0, -1, 0), V(0, 0, 1), V(0, 0, -5)};
  const double d[] = {2, 1, 3, 1, 1, 5};
  w.n_planes = 6;
  for (std::size_t i = 0; i < 6; ++i) {
    w.normal[i] = n[i];
    w.offset_mm[i] = d[i];
  }
  return w;
}

TEST(Workspace, BoxInsideOutsideBoundary) {
  const Workspace w = box();
  EXPECT_TRUE(contains(w, V(0, 0, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(0, 0, 0)), -10.0);  // nearest faces x = ±10
  // (5, 19, 0): 5 to x faces, 1 to y = 20, 30 to z faces → −1.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(5, 19, 0)), -1.0);
  // Boundary: on the face x = 10, and on a corner.
  EXPECT_TRUE(contains(w, V(10, 0, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(10, 0, 0)), 0.0);
  EXPECT_TRUE(contains(w, V(-10, 20, -30)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(-10, 20, -30)), 0.0);
  // Just outside.
  EXPECT_FALSE(contains(w, V(10.000001, 0, 0)));
  EXPECT_GT(signed_distance(w, V(10.000001, 0, 0)), 0.0);
  // (13, 24, 0): 3 beyond x = 10 and 4 beyond y = 20 → corner distance √(9 + 16) = 5.
  EXPECT_FALSE(contains(w, V(13, 24, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(13, 24, 0)), 5.0);
  // (0, 0, −37): 7 below z = −30.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(0, 0, -37)), 7.0);
}

TEST(Workspace, CylinderInsideOutsideBoundary) {
  const Workspace w = cylinder();
  // On the axis at mid height: 10 to the wall, 25 to the caps → −10.
  EXPECT_TRUE(contains(w, V(5, 5, 25)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(5, 5, 25)), -10.0);
  // 2 above the bottom cap on the axis → −2.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(5, 5, 2)), -2.0);
  // (11, 13): offset (6, 8) from the axis, radius 10 → on the wall.
  EXPECT_TRUE(contains(w, V(11, 13, 25)));
  EXPECT_NEAR(signed_distance(w, V(11, 13, 25)), 0.0, 1e-12);
  // Caps are boundary too.
  EXPECT_TRUE(contains(w, V(5, 5, 50)));
  EXPECT_TRUE(contains(w, V(5, 5, 0)));
  // (14, 17): offset (9, 12), 15 from the axis → 5 outside.
  EXPECT_FALSE(contains(w, V(14, 17, 25)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(14, 17, 25)), 5.0);
  // 3 above the top cap.
  EXPECT_FALSE(contains(w, V(5, 5, 53)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(5, 5, 53)), 3.0);
  // Beyond the rim: 5 radially, 4 above → √(25 + 16) = √41.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(14, 17, 54)), std::sqrt(41.0));
  // The centre's z (999) plays no part: that height is far above the top cap.
  EXPECT_FALSE(contains(w, V(5, 5, 999)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(5, 5, 999)), 949.0);
}

TEST(Workspace, PolytopeInsideOutsideBoundary) {
  const Workspace w = cube_polytope();
  EXPECT_TRUE(contains(w, V(0, 0, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(0, 0, 0)), -1.0);
  // (0.5, 0.25, −0.9): distances to the six faces 0.5, 1.5, 0.75, 1.25, 1.9, 0.1 → −0.1.
  EXPECT_NEAR(signed_distance(w, V(0.5, 0.25, -0.9)), -0.1, 1e-12);
  // Boundary on a face given with a non-unit normal: (2,0,0)·(1,0,0) = 2 = d.
  EXPECT_TRUE(contains(w, V(1, 0, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(1, 0, 0)), 0.0);
  EXPECT_TRUE(contains(w, V(0, 0, -1)));
  EXPECT_FALSE(contains(w, V(0, 0, -1.000001)));
  // (3, 0, 0): (2·3 − 2)/2 = 2 outside, exact here.
  EXPECT_FALSE(contains(w, V(3, 0, 0)));
  EXPECT_DOUBLE_EQ(signed_distance(w, V(3, 0, 0)), 2.0);
  // Corner region (3, 3, 0): largest violation 2, true distance √8: a lower bound outside.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(3, 3, 0)), 2.0);
  EXPECT_LT(signed_distance(w, V(3, 3, 0)), std::sqrt(8.0));
}

TEST(Workspace, PolytopeTiltedPlane) {
  // Cube plus the cut x + y ≤ 1 given as (1, 1, 0)·p ≤ 1.
  Workspace w = cube_polytope();
  w.normal[6] = V(1, 1, 0);
  w.offset_mm[6] = 1.0;
  w.n_planes = 7;
  EXPECT_TRUE(contains(w, V(0.5, 0.5, 0)));   // on the cut
  EXPECT_FALSE(contains(w, V(0.6, 0.5, 0)));  // beyond it
  // (1, 1, 0): (2 − 1)/√2 = 1/√2 beyond the cut, 0 beyond the faces x = 1, y = 1.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(1, 1, 0)), 1.0 / std::sqrt(2.0));
  // (0, 0, 0): 1/√2 from the cut, 1 from the faces → −1/√2.
  EXPECT_DOUBLE_EQ(signed_distance(w, V(0, 0, 0)), -1.0 / std::sqrt(2.0));
}

TEST(Workspace, FailsClosed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Workspace& w : {box(), cylinder(), cube_polytope()}) {
    EXPECT_FALSE(contains(w, V(nan, 0, 0)));
    EXPECT_EQ(signed_distance(w, V(0, nan, 0)), kInf);
    EXPECT_FALSE(contains(w, V(0, 0, kInf)));
  }
  Workspace empty = cube_polytope();
  empty.n_planes = 0;  // no constraint at all: refuse rather than allow everything
  EXPECT_FALSE(contains(empty, V(0, 0, 0)));
  EXPECT_EQ(signed_distance(empty, V(0, 0, 0)), kInf);
  Workspace too_many = cube_polytope();
  too_many.n_planes = Workspace::kMaxPlanes + 1;
  EXPECT_FALSE(contains(too_many, V(0, 0, 0)));
  Workspace zero_normal = cube_polytope();
  zero_normal.normal[3] = V::Zero();
  EXPECT_FALSE(contains(zero_normal, V(0, 0, 0)));
  EXPECT_EQ(signed_distance(zero_normal, V(0, 0, 0)), kInf);
  Workspace bad_box = box();
  bad_box.box_max_mm.y() = nan;
  EXPECT_FALSE(contains(bad_box, V(0, 0, 0)));
  EXPECT_EQ(signed_distance(bad_box, V(0, 0, 0)), kInf);
  Workspace bad_cyl = cylinder();
  bad_cyl.radius_mm = nan;
  EXPECT_FALSE(contains(bad_cyl, V(5, 5, 25)));
  // Inverted box and negative radius contain nothing.
  Workspace inverted = box();
  std::swap(inverted.box_min_mm, inverted.box_max_mm);
  EXPECT_FALSE(contains(inverted, V(0, 0, 0)));
  EXPECT_GT(signed_distance(inverted, V(0, 0, 0)), 0.0);
  Workspace negative = cylinder();
  negative.radius_mm = -1.0;
  EXPECT_FALSE(contains(negative, V(5, 5, 25)));
}

TEST(Workspace, ContainsAgreesWithSignedDistance) {
  std::mt19937_64 rng(11);
  std::printf("seed 11\n");
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  for (const Workspace& w : {box(), cylinder(), cube_polytope()}) {
    const double scale = w.shape == WorkspaceShape::kPolytope ? 0.05 : 1.0;
    for (int i = 0; i < 2000; ++i) {
      const V p = scale * V(u(rng), u(rng), u(rng));
      EXPECT_EQ(contains(w, p), signed_distance(w, p) <= 0.0) << p.transpose();
    }
  }
}

}  // namespace
}  // namespace sonoservo::fw
