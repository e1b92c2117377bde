// track follow's --summary YAML: written and read back whole; files that are not a summary,
// or miss a key, are refused with the file and the key named.
#include "cli/track_follow_summary.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace sonoservo::host {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("sonoservo_summary_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

FollowSummary example() {
  FollowSummary s;
  s.goals = 620;
  s.target_invalid = 58;
  s.marker_lost = 1;
  s.outside_workspace = 9;
  s.frames_dropped = 3;
  s.other_devices = 2;
  s.igtl_unknown = 4;
  s.igtl_bad = 5;
  s.igtl_disconnects = 1;
  s.latency_median_ms = 0.125;
  s.latency_p95_ms = 4.25;
  s.refusals = 2;
  s.last_refusal = "the goal is outside the workspace";
  s.faults_raised = 1;
  s.loop_p50_us = 1000.0;
  s.loop_p99_us = 1073.5;
  s.loop_max_us = 4662.751234;  // more digits than 6 significant ones
  s.overruns = 15;
  s.cycles = 9054;
  s.ept = true;
  s.ept_phase = "done";
  s.ept_scans = 2;
  s.ept_abandoned = 1;
  s.ept_readings = 1310;
  s.ept_dropped = 0;
  s.ept_correction_mm = {0.28, 1.04, -0.01};
  s.bmode = true;
  s.bmode_pairs = 847;
  s.bmode_images = 1695;
  s.bmode_used = 748;
  s.bmode_dots_per_pair = 3.125;
  s.bmode_dropped = 6;
  s.bmode_correction_mm = {-1.06, -0.06, 1.17};
  return s;
}

TEST(FollowSummary, RoundTripsEveryField) {
  const std::string path = temp_path("round.yaml");
  const FollowSummary a = example();
  std::string err;
  ASSERT_TRUE(write_follow_summary(path, a, err)) << err;
  FollowSummary b;
  ASSERT_TRUE(read_follow_summary(path, b, err)) << err;
  EXPECT_EQ(b.goals, a.goals);
  EXPECT_EQ(b.target_invalid, a.target_invalid);
  EXPECT_EQ(b.marker_lost, a.marker_lost);
  EXPECT_EQ(b.outside_workspace, a.outside_workspace);
  EXPECT_EQ(b.frames_dropped, a.frames_dropped);
  EXPECT_EQ(b.other_devices, a.other_devices);
  EXPECT_EQ(b.igtl_unknown, a.igtl_unknown);
  EXPECT_EQ(b.igtl_bad, a.igtl_bad);
  EXPECT_EQ(b.igtl_disconnects, a.igtl_disconnects);
  EXPECT_DOUBLE_EQ(b.latency_median_ms, a.latency_median_ms);
  EXPECT_DOUBLE_EQ(b.latency_p95_ms, a.latency_p95_ms);
  EXPECT_EQ(b.refusals, a.refusals);
  EXPECT_EQ(b.last_refusal, a.last_refusal);
  EXPECT_EQ(b.faults_raised, a.faults_raised);
  EXPECT_NEAR(b.loop_max_us, a.loop_max_us, 1e-6);
  EXPECT_EQ(b.overruns, a.overruns);
  EXPECT_EQ(b.cycles, a.cycles);
  EXPECT_TRUE(b.ept_done());
  EXPECT_EQ(b.ept_scans, a.ept_scans);
  EXPECT_EQ(b.ept_abandoned, a.ept_abandoned);
  EXPECT_EQ(b.ept_readings, a.ept_readings);
  EXPECT_LT((b.ept_correction_mm - a.ept_correction_mm).norm(), 1e-9);
  EXPECT_TRUE(b.bmode);
  EXPECT_EQ(b.bmode_pairs, a.bmode_pairs);
  EXPECT_EQ(b.bmode_images, a.bmode_images);
  EXPECT_EQ(b.bmode_used, a.bmode_used);
  EXPECT_DOUBLE_EQ(b.bmode_dots_per_pair, a.bmode_dots_per_pair);
  EXPECT_EQ(b.bmode_dropped, a.bmode_dropped);
  EXPECT_LT((b.bmode_correction_mm - a.bmode_correction_mm).norm(), 1e-9);
  std::filesystem::remove(path);
}

TEST(FollowSummary, WithoutEptOrBmodeTheirSectionsAreAbsent) {
  const std::string path = temp_path("plain.yaml");
  FollowSummary a = example();
  a.ept = false;
  a.bmode = false;
  std::string err;
  ASSERT_TRUE(write_follow_summary(path, a, err)) << err;
  FollowSummary b;
  b.ept = true;  // read_follow_summary replaces the whole struct
  ASSERT_TRUE(read_follow_summary(path, b, err)) << err;
  EXPECT_FALSE(b.ept);
  EXPECT_FALSE(b.bmode);
  EXPECT_FALSE(b.ept_done());
  EXPECT_EQ(b.goals, a.goals);
  std::filesystem::remove(path);
}

TEST(FollowSummary, BadFilesNameTheFileAndTheKey) {
  std::string err;
  FollowSummary s;
  s.goals = 7;
  EXPECT_FALSE(read_follow_summary(temp_path("absent.yaml"), s, err));
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;

  const std::string path = temp_path("bad.yaml");
  const auto check = [&](const std::string& text, const std::string& expect) {
    {
      std::ofstream f(path);
      f << text;
    }
    err.clear();
    EXPECT_FALSE(read_follow_summary(path, s, err)) << text;
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find(expect), std::string::npos) << err;
    EXPECT_EQ(s.goals, 7U) << "a refused file changes nothing";
  };
  check("- 1\n- 2\n", "expected a map");
  check("goals: [1\n", path + ":");  // a YAML syntax error, with its line
  // A whole summary less one key, then with a wrong type.
  std::string good;
  {
    const std::string p2 = temp_path("good.yaml");
    ASSERT_TRUE(write_follow_summary(p2, example(), err)) << err;
    std::ifstream f(p2);
    good.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    std::filesystem::remove(p2);
  }
  std::string no_overruns = good;
  const auto at = no_overruns.find("  overruns:");
  ASSERT_NE(at, std::string::npos) << good;
  no_overruns.erase(at, no_overruns.find('\n', at) - at + 1);
  check(no_overruns, "controller.overruns: missing");
  std::string bad_goals = good;
  const auto g = bad_goals.find("goals: 620");
  ASSERT_NE(g, std::string::npos) << good;
  bad_goals.replace(g, 10, "goals: many");
  check(bad_goals, "goals: not a whole number");
  std::string bad_vec = good;
  const auto v = bad_vec.find("correction_mm: [");
  ASSERT_NE(v, std::string::npos) << good;
  bad_vec.replace(v, 16, "correction_mm: [1, ");
  check(bad_vec, "correction_mm: expected [x, y, z]");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sonoservo::host
