#include "cli/console_accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace sonoservo::host {
namespace {

bool inside(const Vec3& p, const Box& b) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (p[i] < b.min[i] || p[i] > b.max[i]) return false;
  }
  return true;
}

}  // namespace

double distance(const Vec3& a, const Vec3& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < 3; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

std::vector<Vec3> accuracy_poses(const Vec3& centre, std::size_t n, double radius_mm,
                                 const Box& keep_inside) {
  std::vector<Vec3> dirs;  // unit-length offsets (or shorter), in visiting order
  dirs.reserve(21);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    for (const double sign : {1.0, -1.0}) {
      Vec3 d{0.0, 0.0, 0.0};
      d[axis] = sign;
      dirs.push_back(d);
    }
  }
  const double c = 1.0 / std::sqrt(3.0);
  for (const double sx : {1.0, -1.0}) {
    for (const double sy : {1.0, -1.0}) {
      for (const double sz : {1.0, -1.0}) dirs.push_back({sx * c, sy * c, sz * c});
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    dirs.push_back({dirs[i][0] * 0.5, dirs[i][1] * 0.5, dirs[i][2] * 0.5});
  }
  dirs.push_back({0.0, 0.0, 0.0});
  std::vector<Vec3> poses;
  poses.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& d = dirs[i % dirs.size()];
    double scale = radius_mm;
    Vec3 p{};
    for (int tries = 0; tries < 12; ++tries) {
      for (std::size_t k = 0; k < 3; ++k) p[k] = centre[k] + d[k] * scale;
      if (inside(p, keep_inside)) break;
      scale *= 0.5;
    }
    poses.push_back(p);
  }
  return poses;
}

AccuracySummary summarise(const std::vector<Visit>& visits) {
  AccuracySummary s;
  s.visits = visits.size();
  if (visits.empty()) return s;
  double sum = 0.0;
  double sum2 = 0.0;
  for (const auto& v : visits) {
    const double e = distance(v.reached, v.commanded);
    sum += e;
    sum2 += e * e;
    s.max_error_mm = std::max(s.max_error_mm, e);
  }
  const auto n = static_cast<double>(visits.size());
  s.mean_error_mm = sum / n;
  s.rms_error_mm = std::sqrt(sum2 / n);

  // Repeatability: per pose, the distance of each reached point to the barycentre of that
  // pose's reached points; RP = mean(l) + 3 sd(l) over every pose visited in ≥ 2 rounds.
  std::map<std::size_t, std::vector<Vec3>> by_pose;
  for (const auto& v : visits) by_pose[v.pose].push_back(v.reached);
  std::vector<double> l;
  l.reserve(visits.size());
  for (const auto& [pose, pts] : by_pose) {
    if (pts.size() < 2) continue;
    Vec3 bary{0.0, 0.0, 0.0};
    for (const auto& p : pts) {
      for (std::size_t k = 0; k < 3; ++k) bary[k] += p[k] / static_cast<double>(pts.size());
    }
    for (const auto& p : pts) l.push_back(distance(p, bary));
  }
  if (l.size() >= 2) {
    double m = 0.0;
    for (const double x : l) m += x;
    m /= static_cast<double>(l.size());
    double var = 0.0;
    for (const double x : l) var += (x - m) * (x - m);
    const double sd = std::sqrt(var / static_cast<double>(l.size() - 1));
    s.repeatability_mm = m + 3.0 * sd;
    s.max_spread_mm = *std::max_element(l.begin(), l.end());
  }
  return s;
}

std::string accuracy_report(const std::vector<Visit>& visits, const AccuracySummary& s,
                            bool tracker) {
  std::string out;
  char buf[240];
  out.append("  pose round   commanded x y z [mm]          reached x y z [mm]       error [mm]\n");
  for (const auto& v : visits) {
    std::snprintf(buf, sizeof buf, "  %4zu %5zu  %8.3f %8.3f %8.3f   %8.3f %8.3f %8.3f   %7.4f\n",
                  v.pose + 1, v.round + 1, v.commanded[0], v.commanded[1], v.commanded[2],
                  v.reached[0], v.reached[1], v.reached[2], distance(v.reached, v.commanded));
    out.append(buf);
  }
  std::snprintf(buf, sizeof buf,
                "accuracy: %zu visits, error commanded vs reached: mean %.4f mm, rms %.4f mm, "
                "max %.4f mm\n",
                s.visits, s.mean_error_mm, s.rms_error_mm, s.max_error_mm);
  out.append(buf);
  if (s.repeatability_mm >= 0.0) {
    std::snprintf(buf, sizeof buf,
                  "repeatability (ISO 9283 RP, over the rounds): %.4f mm, largest spread %.4f mm\n",
                  s.repeatability_mm, s.max_spread_mm);
    out.append(buf);
  } else {
    out.append("repeatability: needs 2 or more rounds\n");
  }
  if (!tracker) {
    out.append(
        "note: no tracker in this test, so \"reached\" is the robot's own encoder reading: this "
        "is the robot-side positioning error and repeatability only, not the hand-eye "
        "accuracy; for that, record tracked poses and run `sonoservo calib hand-eye`.\n");
  }
  return out;
}

}  // namespace sonoservo::host
