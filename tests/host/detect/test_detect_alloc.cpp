// No allocation per volume after warm-up (detector.hpp): the scratch memory is reused.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"
#include "detect_test_util.hpp"

namespace sonoservo::detect {
namespace {

TEST(DetectAlloc, NoAllocationPerVolumeAfterWarmUp) {
  DetectorOptions opt;
  opt.depth_axis = 2;
  Detector det(opt);
  PoseFilter filter;
  std::array<volume::Volume, 3> vols;
  for (int k = 0; k < 3; ++k) {
    test::render({Eigen::Vector3d(48, 50, 85), 25.0 + 5.0 * k, 180.0, 100.0 * k},
                 40 + static_cast<std::uint64_t>(k), 1.0, 2, vols[static_cast<std::size_t>(k)]);
  }
  for (const auto& v : vols) (void)det.detect(v);  // warm-up: buffers grow to the largest use
  int ok = 0;
  sonoservo::test::alloc_count_start();
  for (int i = 0; i < 12; ++i) {
    const Detection& d = det.detect(vols[static_cast<std::size_t>(i % 3)]);
    ok += d.ok() ? 1 : 0;
    (void)filter.update(d, 0.04 * i);
  }
  EXPECT_EQ(sonoservo::test::alloc_count_stop(), 0)
      << "allocations in detect() / PoseFilter::update";
  EXPECT_GE(ok, 8);
}

}  // namespace
}  // namespace sonoservo::detect
