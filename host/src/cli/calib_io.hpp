// File input and output of `sonoservo calib` (docs/calibration.md): numeric CSV tables, pose
// series from CSV or PLUS sequences (.igs.mha, .seq.nrrd), pairing of two series by timestamp,
// atomic result files, progress on long inputs. Every error names the file, the line and the
// problem ("robot.csv:12: expected 13 or 8 numbers, got 11").
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sonoservo::host::calib_io {

/// One row of numbers and the line it came from (1-based).
struct CsvRow {
  std::size_t line = 0;
  std::vector<double> values;
};

/// Reads a table of numbers: comma, semicolon, tab or space separated; '#' starts a comment;
/// a first line that is not numeric is a header and skipped. Every row must have one of the
/// column counts in `allowed` (empty: any, but all rows alike). False with `error` set otherwise.
bool read_csv(const std::string& path, const std::vector<std::size_t>& allowed,
              std::vector<CsvRow>& rows, std::string& error);

/// A timestamped pose: T_to_from of the series, time [s] (NaN where the file has none).
struct Pose {
  double t_s = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::size_t line = 0;  ///< CSV line, or frame index + 1 for a sequence
};

/// Poses from a CSV file: `t_s, m00 m01 m02 m03 m10 ... m23` (13 numbers: the top 3×4 of the
/// matrix row by row, mm) or `t_s, x, y, z, qw, qx, qy, qz` (8 numbers, mm). The rotation
/// must be orthonormal within 1e-3 (it is then re-orthonormalised); quaternions are normalised.
bool read_pose_csv(const std::string& path, std::vector<Pose>& poses, std::string& error);

/// T_to_from for every frame of a PLUS sequence where it can be had from the frame's OK
/// transforms (stored either way, or through one common frame, e.g. StylusToTracker and
/// ReferenceToTracker give StylusToReference). Frames where it cannot are skipped and counted.
bool read_pose_sequence(const std::string& path, const std::string& from, const std::string& to,
                        std::vector<Pose>& poses, std::size_t& skipped, std::string& error);

/// Poses from `spec`: "file.csv", or "file.igs.mha:FromToTo" (or .seq.nrrd / .mha / .nrrd with
/// a transform name), e.g. "pivot.igs.mha:StylusToReference".
bool read_poses(const std::string& spec, std::vector<Pose>& poses, std::string& error);

/// Pairs two series by timestamp: each pose of `a` with the pose of `b` nearest in time, within
/// `max_dt_s`. Without timestamps (NaN) rows pair by order and the counts must match. False
/// with an error naming the first unmatched row otherwise.
bool pair_by_time(const std::vector<Pose>& a, const std::string& a_name, const std::vector<Pose>& b,
                  const std::string& b_name, double max_dt_s, std::vector<Eigen::Isometry3d>& out_a,
                  std::vector<Eigen::Isometry3d>& out_b, std::string& error);

/// Writes `text` to `path` atomically: a temporary file beside it, fsync, rename, fsync of the
/// directory. A reader sees the old file or the new one, never a part.
bool write_atomic(const std::string& path, const std::string& text, std::string& error);

/// Progress on stderr for long inputs: "label: 40 % (4000 of 10000)", at most every 0.5 s, only
/// when stderr is a terminal and the job is longer than `min_total`.
class Progress {
 public:
  Progress(std::string label, std::size_t total, std::size_t min_total = 2000);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void update(std::size_t done);

 private:
  std::string label_;
  std::size_t total_;
  bool active_;
  std::int64_t last_ns_ = 0;
};

}  // namespace sonoservo::host::calib_io
