// `sonoservo calib` file handling (host/src/cli/calib_io): CSV tables and their errors, pose
// files, pairing by timestamp, atomic writes, PLUS sequence import of the shared samples.
#include "cli/calib_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace sonoservo::host::calib_io {
namespace {

namespace fs = std::filesystem;

class CalibIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sonoservo-calib-io-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name, const std::string& text) {
    std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

TEST_F(CalibIo, CsvSkipsHeaderCommentsAndBlankLines) {
  const std::string p = file("a.csv", "x,y,z\n# a comment\n1,2,3\n\n4;5;6  # trailing\n7\t8 9\n");
  std::vector<CsvRow> rows;
  std::string err;
  ASSERT_TRUE(read_csv(p, {3}, rows, err)) << err;
  ASSERT_EQ(rows.size(), 3U);
  EXPECT_EQ(rows[0].line, 3U);
  EXPECT_EQ(rows[1].line, 5U);
  EXPECT_DOUBLE_EQ(rows[2].values[2], 9.0);
}

TEST_F(CalibIo, CsvErrorsNameTheFileLineAndProblem) {
  std::vector<CsvRow> rows;
  std::string err;
  EXPECT_FALSE(read_csv(file("b.csv", "1,2,3\n4,five,6\n"), {3}, rows, err));
  EXPECT_NE(err.find("b.csv:2: 'five' is not a number"), std::string::npos) << err;
  EXPECT_FALSE(read_csv(file("c.csv", "1,2,3\n4,5\n"), {3}, rows, err));
  EXPECT_NE(err.find("c.csv:2: expected 3 numbers, got 2"), std::string::npos) << err;
  EXPECT_FALSE(read_csv(file("d.csv", "1,2,3\n4,5,nan\n"), {3}, rows, err));
  EXPECT_NE(err.find("d.csv:2: not a finite number"), std::string::npos) << err;
  EXPECT_FALSE(read_csv(file("e.csv", "# nothing\n"), {3}, rows, err));
  EXPECT_NE(err.find("no data rows"), std::string::npos) << err;
  EXPECT_FALSE(read_csv((dir_ / "missing.csv").string(), {3}, rows, err));
  EXPECT_NE(err.find("missing.csv: cannot open"), std::string::npos) << err;
  EXPECT_FALSE(read_csv(file("f.csv", "1,2\n1,2,3\n"), {}, rows, err));
  EXPECT_NE(err.find("f.csv:2: expected 2 numbers, got 3"), std::string::npos) << err;
}

TEST_F(CalibIo, PosesFromMatrixAndQuaternionRows) {
  // 90 deg about z, translation (1, 2, 3): as a matrix row and as a quaternion row.
  const std::string p = file("p.csv",
                             "t_s,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n"
                             "0.5, 0,-1,0,1, 1,0,0,2, 0,0,1,3\n"
                             "0.6, 1,2,3, 0.70710678118654752,0,0,0.70710678118654752\n");
  std::vector<Pose> poses;
  std::string err;
  ASSERT_TRUE(read_pose_csv(p, poses, err)) << err;
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_TRUE(poses[0].pose.isApprox(poses[1].pose, 1e-9));
  EXPECT_NEAR((poses[0].pose * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(), 0.0,
              1e-12);
  EXPECT_DOUBLE_EQ(poses[1].t_s, 0.6);
  EXPECT_FALSE(read_pose_csv(file("q.csv", "0, 2,0,0,0, 0,1,0,0, 0,0,1,0\n"), poses, err));
  EXPECT_NE(err.find("q.csv:1: the rotation part is not a rotation"), std::string::npos) << err;
  EXPECT_FALSE(read_pose_csv(file("r.csv", "0, 0,0,0, 0,0,0,0\n"), poses, err));
  EXPECT_NE(err.find("r.csv:1: the quaternion's norm"), std::string::npos) << err;
}

TEST_F(CalibIo, PairingByTimestamp) {
  std::vector<Pose> a(3);
  std::vector<Pose> b(4);
  for (std::size_t i = 0; i < 3; ++i) {
    a[i].t_s = 0.1 * static_cast<double>(i);
    a[i].line = i + 2;
    a[i].pose.translation() = Eigen::Vector3d(static_cast<double>(i), 0, 0);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    b[i].t_s = 0.1 * static_cast<double>(i) + 0.001;  // 1 ms later, and one more
    b[i].pose.translation() = Eigen::Vector3d(0, static_cast<double>(i), 0);
  }
  std::vector<Eigen::Isometry3d> pa;
  std::vector<Eigen::Isometry3d> pb;
  std::string err;
  ASSERT_TRUE(pair_by_time(a, "robot.csv", b, "tracker.csv", 0.005, pa, pb, err)) << err;
  ASSERT_EQ(pa.size(), 3U);
  EXPECT_DOUBLE_EQ(pb[2].translation().y(), 2.0);
  a[1].t_s = 0.15;  // 49 ms from the nearest
  EXPECT_FALSE(pair_by_time(a, "robot.csv", b, "tracker.csv", 0.005, pa, pb, err));
  EXPECT_NE(err.find("robot.csv:3: mismatched timestamps"), std::string::npos) << err;
  // Without timestamps the rows pair by order, and the counts must match.
  for (Pose& p : a) p.t_s = std::nan("");
  EXPECT_FALSE(pair_by_time(a, "robot.csv", b, "tracker.csv", 0.005, pa, pb, err));
  EXPECT_NE(err.find("pair by order"), std::string::npos) << err;
  b.pop_back();
  EXPECT_TRUE(pair_by_time(a, "robot.csv", b, "tracker.csv", 0.005, pa, pb, err)) << err;
}

TEST_F(CalibIo, AtomicWriteReplacesAndLeavesNoTemporary) {
  const std::string p = (dir_ / "out.yaml").string();
  std::string err;
  ASSERT_TRUE(write_atomic(p, "first\n", err)) << err;
  ASSERT_TRUE(write_atomic(p, "second\n", err)) << err;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "second");
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_FALSE(write_atomic((dir_ / "no/such/dir/x.yaml").string(), "x", err));
  EXPECT_NE(err.find("cannot create"), std::string::npos) << err;
}

TEST_F(CalibIo, PoseSpecRejectsABadTransformName) {
  std::vector<Pose> poses;
  std::string err;
  EXPECT_FALSE(read_poses("scan.igs.mha:Probe", poses, err));
  EXPECT_NE(err.find("is not a transform name"), std::string::npos) << err;
}

// The PLUS sample: ProbeToReference is not stored, but ProbeToTracker and ReferenceToTracker are.
TEST(CalibIoPlus, ProbeToReferenceThroughTheTracker) {
  const std::string path =
      std::string(SONOSERVO_SHARED_DATA_DIR) + "/plus/NwirePhantomFreehandCropped.igs.mha";
  if (!fs::exists(path)) GTEST_SKIP() << "no PLUS sample at " << path << " (../shared absent)";
  std::vector<Pose> via;
  std::vector<Pose> probe;
  std::vector<Pose> ref;
  std::size_t skipped = 0;
  std::string err;
  ASSERT_TRUE(read_pose_sequence(path, "Probe", "Reference", via, skipped, err)) << err;
  ASSERT_TRUE(read_poses(path + ":ProbeToTrackerTransform", probe, err)) << err;
  ASSERT_TRUE(read_poses(path + ":ReferenceToTracker", ref, err)) << err;
  ASSERT_FALSE(via.empty());
  ASSERT_EQ(probe.size(), ref.size());
  EXPECT_EQ(via.size() + skipped, probe.size());
  ASSERT_EQ(skipped, 0U);
  // The file's matrices carry six digits: inverted as general 4x4 matrices (the sequence
  // reader) and as isometries (here) they agree to about 1e-6 relative.
  const Eigen::Matrix4d expect = ref[0].pose.matrix().inverse() * probe[0].pose.matrix();
  EXPECT_LT((via[0].pose.matrix() - expect).norm(), 1e-6 * expect.norm());
  EXPECT_TRUE(std::isfinite(via[0].t_s));
  // StylusToTracker is INVALID in every frame of this sample: nothing usable.
  EXPECT_FALSE(read_poses(path + ":StylusToTracker", probe, err));
  EXPECT_NE(err.find("no frame has a usable StylusToTracker"), std::string::npos) << err;
}

}  // namespace
}  // namespace sonoservo::host::calib_io
