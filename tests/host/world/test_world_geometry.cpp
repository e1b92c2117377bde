#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "world/world_geometry.hpp"

namespace sonoservo::world {
namespace {

TEST(WorldGeometry, PaperCoordinatesRoundTripWithDepthOnTheDepthAxis) {
  for (int d = 0; d < 3; ++d) {
    const Eigen::Vector3d p{28, 50, 100};
    const Eigen::Vector3d q = image_point_from_paper(p, d);
    EXPECT_DOUBLE_EQ(q(d), 100.0);
    EXPECT_LT((paper_from_image_point(q, d) - p).norm(), 1e-12);
  }
}

TEST(WorldGeometry, TheInstrumentPassesThroughThePort) {
  const Eigen::Vector3d wrist{0, -209.55, 209.55};
  const Eigen::Vector3d port{0, -380, 300};
  const InstrumentState s = instrument_from_wrist(wrist, port, 350.0);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR((s.tip_mm - wrist).norm(), 350.0, 1e-9);
  const Eigen::Vector3d to_port = port - wrist;
  EXPECT_LT((to_port - to_port.dot(s.axis) * s.axis).norm(), 1e-9);  // port on the axis
  EXPECT_FALSE(instrument_from_wrist(port, port, 350.0).ok);
}

TEST(WorldGeometry, ImagePlacementShowsTheHomeTipWhereAskedAtThePitch) {
  InstrumentState home;
  home.ok = true;
  home.tip_mm = {0, -518.7, 373.6};
  home.axis = Eigen::Vector3d(0, -0.8833, 0.4688).normalized();
  const Eigen::Vector3d at{50, 85, 48};
  for (int d = 0; d < 3; ++d) {
    const double pitch = 30.0 * std::numbers::pi / 180.0;
    const Eigen::Isometry3d T = place_image(home, at, pitch, d);
    EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
    EXPECT_LT((T * at - home.tip_mm).norm(), 1e-9);
    const Eigen::Vector3d axis_i = T.linear().transpose() * home.axis;
    EXPECT_NEAR(axis_i(d), std::sin(pitch), 1e-9);  // below the face, towards depth
    EXPECT_NEAR(std::abs(axis_i((d + 2) % 3)), std::cos(pitch), 1e-9);
  }
}

TEST(WorldGeometry, PerturbTurnsAndMovesByTheGivenAmounts) {
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d P = perturb(T, 2.0, {0.3, 0.4, 0.0});
  EXPECT_NEAR(Eigen::AngleAxisd(P.linear()).angle() * 180.0 / std::numbers::pi, 2.0, 1e-9);
  EXPECT_NEAR(P.translation().norm(), 0.5, 1e-12);
}

}  // namespace
}  // namespace sonoservo::world
