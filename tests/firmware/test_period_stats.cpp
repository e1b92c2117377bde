// Loop period statistics.
#include "app/period_stats.hpp"

#include <gtest/gtest.h>

namespace sonoservo::fw {
namespace {

TEST(PeriodStats, PercentilesOfKnownDistribution) {
  PeriodStats s;
  for (int i = 0; i < 990; ++i) s.add(1'000'000, false);
  for (int i = 0; i < 10; ++i) s.add(3'000'000, true);
  s.roll_window();
  const auto l = s.snapshot();
  // Percentiles are reported as the upper edge of their 1 µs bin.
  EXPECT_EQ(l.period_p50_ns, 1'001'000U);
  EXPECT_EQ(l.period_p99_ns, 1'001'000U);
  EXPECT_EQ(l.period_max_ns, 3'000'000U);
  EXPECT_EQ(l.overruns, 10U);
  EXPECT_EQ(l.cycles, 1000U);
  s.add(2'000'000, false);
  s.roll_window();
  EXPECT_EQ(s.snapshot().period_p50_ns, 2'000'000U);  // capped at the window's maximum
  EXPECT_EQ(s.snapshot().cycles, 1001U);
}

}  // namespace
}  // namespace sonoservo::fw
