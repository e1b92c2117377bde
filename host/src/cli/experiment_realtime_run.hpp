// Internal to `sonoservo experiment --real-time` (experiment_realtime.cpp): one run of the real
// processes and the reading of their logs. A Run starts `sonoservo sim world` and a tracker
// (`sonoservo track live` or `track follow`) as child processes on loopback, in a folder of its
// own, waits for them with bounded timeouts and stops them; join_logs pairs each volume the
// tracker analysed with sim world's truth for that volume, by the volume's wall-clock stamp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cli/experiment_realtime.hpp"
#include "cli/spawn.hpp"
#include "world/experiments.hpp"

namespace sonoservo::host::realtime {

/// Beyond a run's expected length, what a tracker may take [s]: startup, homing, a loaded machine.
constexpr double kTrackerMarginS = 60.0;

/// `v` with `prec` decimals ("%.*f").
std::string num(double v, int prec = 3);

/// A CSV with a header; rows cut short (a process stopped mid-line) are skipped.
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
  /// The column named `n`, or -1.
  [[nodiscard]] int col(const std::string& n) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == n) return static_cast<int>(i);
    }
    return -1;
  }
};

/// Reads the CSV at `path` into `out`; false with `error` set when it cannot be opened or is empty.
bool read_csv(const std::string& path, Csv& out, std::string& error);
/// Column indices of `want` by name; false with the first missing one named in `error`, after
/// `what`.
bool columns(const Csv& c, const std::vector<std::string>& want, std::vector<std::size_t>& idx,
             const std::string& what, std::string& error);
/// A cell as a number (strtod; 0 when it is not one).
double dbl(const std::string& s);
/// A cell as an integer (strtoll, base 10; 0 when it is not one).
std::int64_t i64(const std::string& s);

/// One run of sim world and a tracker, in a folder of its own (opt.log_dir/NAME, or a temporary
/// folder removed with the Run). Destroying it stops both children (5 s, 3 s grace).
class Run {
 public:
  /// `opt` must outlive the Run.
  Run(const RealtimeOptions& opt, const std::string& name) : opt_(opt), name_(name) {}
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;
  ~Run();

  /// Makes the folder and finds the programs (sonoservo, sonoservo-ctl); false with `error`.
  bool open(std::string& error);
  /// The file `f` in the run's folder.
  [[nodiscard]] std::string path(const std::string& f) const { return (dir_ / f).string(); }
  /// Starts sim world (with the port board when `servo_scene`, then `extra`) and waits, at most
  /// 20 s, for its controller and OpenIGTLink port files.
  bool start_world(const std::vector<std::string>& extra, bool servo_scene, std::string& error);
  /// Runs `track SUB` (then `extra`) against the world until it exits, at most `timeout_s` [s],
  /// and then stops the world; `status` is the tracker's exit status. False, with the child's
  /// output tail in `error`, on a timeout or when the world exits first.
  bool run_tracker(const std::string& sub, const std::vector<std::string>& extra, double timeout_s,
                   int& status, std::string& error);

  /// When the tracker was started / seen to have exited [ns, wall clock].
  [[nodiscard]] std::int64_t tracker_start_ns() const { return tracker_start_ns_; }
  [[nodiscard]] std::int64_t tracker_end_ns() const { return tracker_end_ns_; }
  /// The tail (4000 characters) of the tracker's stdout and stderr.
  [[nodiscard]] std::string tracker_out() const;

 private:
  const RealtimeOptions& opt_;
  std::string name_;
  std::filesystem::path dir_;
  bool temp_ = false;
  std::string prog_;
  std::string ctl_;
  ChildProcess world_;
  ChildProcess tracker_;
  int ctl_port_ = 0;
  int igtl_port_ = 0;
  std::int64_t tracker_start_ns_ = 0;
  std::int64_t tracker_end_ns_ = 0;
};

/// The analysed volumes of a run, each with its truth.
struct Joined {
  std::vector<world::Sample> samples;
  std::vector<std::int64_t> stamp_ns;  ///< per sample: the volume's wall-clock stamp [ns]
  std::int64_t t0_ns = 0;              ///< sample t_s = (stamp − t0) [s]
  std::size_t volumes = 0;             ///< rendered by sim world
  double volumes_per_s = 0.0;
  std::size_t unmatched = 0;                            ///< analysed volumes without a truth row
  Eigen::Vector3d true_port = Eigen::Vector3d::Zero();  ///< robot frame [mm]
};

/// Joins sim world's truth log and track live's log: each tracked row to the truth row nearest
/// its stamp (within 2 ms). False with `error` when a log is unreadable or nothing matched.
bool join_logs(const std::string& truth_path, const std::string& track_path, Joined& j,
               std::string& error);

/// One servo run: sim world (with `world_extra`) and `track live --log track.csv` (then
/// `live_extra`) for `expected_s` [s] plus kTrackerMarginS; the logs joined into `j`, the
/// tracker's output tail in `tracker_out`.
bool servo_run(Run& run, const std::vector<std::string>& world_extra,
               const std::vector<std::string>& live_extra, double expected_s, Joined& j,
               std::string& tracker_out, std::string& error);

}  // namespace sonoservo::host::realtime
