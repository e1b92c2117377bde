// Helpers shared by the calibration tests: seeded generators (the seed is printed so a failure
// can be replayed), random rigid transforms, and the errors of an estimate against the truth.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib::test {

inline constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

/// A generator with a fixed seed, printed ("seed 0x...").
inline std::mt19937_64 seeded(std::uint64_t seed) {
  std::printf("seed 0x%llx\n", static_cast<unsigned long long>(seed));
  return std::mt19937_64(seed);
}

/// A rotation about a random axis by a random angle (Gaussian rotation vector of unit scale)
/// and a translation uniform in ±half_mm on each axis.
inline Iso3 random_iso(std::mt19937_64& rng, double half_mm) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> t(-half_mm, half_mm);
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) w[i] = n(rng);
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = t(rng);
  return make_iso(exp_so3(w), p);
}

/// Isotropic Gaussian noise of 3D RMS `rms3d` (each axis rms3d / sqrt 3).
inline Eigen::Vector3d gaussian3(std::mt19937_64& rng, double rms3d) {
  std::normal_distribution<double> n(0.0, rms3d / std::sqrt(3.0));
  return {n(rng), n(rng), n(rng)};
}

/// Trials of the accuracy tests: >= 100 in optimised builds; unoptimised (Debug, sanitizer)
/// Eigen runs ~500x slower, so those builds run a few trials of the same test.
#ifdef __OPTIMIZE__
inline constexpr int kAccuracyTrials = 100;
#else
inline constexpr int kAccuracyTrials = 10;
#endif

/// Rotation error of an estimate [deg].
inline double rot_err_deg(const Iso3& est, const Iso3& truth) {
  return log_so3(est.linear().transpose() * truth.linear()).norm() * kDegPerRad;
}
/// Translation error of an estimate [mm].
inline double trans_err_mm(const Iso3& est, const Iso3& truth) {
  return (est.translation() - truth.translation()).norm();
}

}  // namespace sonoservo::host::calib::test
