// The console's positioning accuracy test (pure logic): the poses it visits around a start
// point and the statistics of commanded vs reached tool positions. The following report tests
// its hand-eye calibration by moving the robot through poses and comparing where it should be
// with where the tracker sees it; without a tracker the console compares the command with the
// robot's own encoders (positioning error) and the rounds with each other (repeatability,
// ISO 9283 RP = mean + 3 standard deviations of the distance to each pose's barycentre).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace sonoservo::host {

using Vec3 = std::array<double, 3>;

/// Axis-aligned box [mm] the test poses must stay inside.
struct Box {
  Vec3 min{-1e9, -1e9, -1e9};
  Vec3 max{1e9, 1e9, 1e9};
};

/// `n` poses within `radius_mm` of `centre`: first ±x, ±y, ±z at the radius, then the eight
/// cube corners at the radius, then the six axis points at half the radius, then the centre.
/// Poses outside `keep_inside` are moved toward the centre until inside (shrunk by halves).
std::vector<Vec3> accuracy_poses(const Vec3& centre, std::size_t n, double radius_mm,
                                 const Box& keep_inside = {});

/// One visit: where the tool was sent and where the encoders say it came to rest [mm].
struct Visit {
  std::size_t pose = 0;  ///< index into the pose list
  std::size_t round = 0;
  Vec3 commanded{};
  Vec3 reached{};
};

struct AccuracySummary {
  std::size_t visits = 0;
  double mean_error_mm = 0.0;  ///< mean |reached − commanded|
  double rms_error_mm = 0.0;
  double max_error_mm = 0.0;
  /// ISO 9283 positional repeatability over the rounds [mm]; < 0 with fewer than 2 rounds.
  double repeatability_mm = -1.0;
  double max_spread_mm = -1.0;  ///< largest distance of a reached point to its barycentre [mm]
};

double distance(const Vec3& a, const Vec3& b);

/// Statistics of the visits (empty: all zero, repeatability −1).
AccuracySummary summarise(const std::vector<Visit>& visits);

/// The report's lines: one per visit and the summary, with what the numbers mean.
std::string accuracy_report(const std::vector<Visit>& visits, const AccuracySummary& s,
                            bool tracker);

}  // namespace sonoservo::host
