#include "cli/experiment_realtime_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "cli/session_client.hpp"

namespace sonoservo::host::realtime {

namespace {

constexpr double kStartTimeoutS = 20.0;  // sim world: until both port files exist

std::string tail_of(const std::string& path, std::size_t max_chars = 600) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "…" + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? std::string("(no output)") : s;
}

void split(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
}

// The child's stdout and stderr go to `out` (a shell that execs the program, so the pid and
// the signals are the program's).
bool spawn(ChildProcess& c, const std::vector<std::string>& argv, const std::string& out,
           std::string& error) {
  std::vector<std::string> a = {"/bin/sh", "-c", "exec \"$@\" >\"$0\" 2>&1", out};
  a.insert(a.end(), argv.begin(), argv.end());
  return c.start(a, error);
}

int read_port(const std::string& p) {
  std::ifstream f(p);
  int port = 0;
  if (!(f >> port)) return 0;
  return port;
}

struct TruthRow {
  std::int64_t ns = 0;
  bool ok = false;
  Eigen::Vector3d tip_image = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_robot = Eigen::Vector3d::Zero();
  Eigen::Vector3d port = Eigen::Vector3d::Zero();
};

}  // namespace

std::string num(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

bool read_csv(const std::string& path, Csv& out, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  std::string line;
  if (!std::getline(f, line)) {
    error = path + ": empty";
    return false;
  }
  split(line, out.names);
  std::vector<std::string> r;
  while (std::getline(f, line)) {
    split(line, r);
    if (r.size() == out.names.size()) out.rows.push_back(r);
  }
  return true;
}

bool columns(const Csv& c, const std::vector<std::string>& want, std::vector<std::size_t>& idx,
             const std::string& what, std::string& error) {
  idx.clear();
  idx.reserve(want.size());
  for (const std::string& n : want) {
    const int i = c.col(n);
    if (i < 0) {
      error = what;
      error.append(": no column '").append(n).append("'");
      return false;
    }
    idx.push_back(static_cast<std::size_t>(i));
  }
  return true;
}

double dbl(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);
}
std::int64_t i64(const std::string& s) {
  return std::strtoll(s.c_str(), nullptr, 10);
}

Run::~Run() {
  world_.stop(5000);
  tracker_.stop(3000);
  if (temp_) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
}

bool Run::open(std::string& error) {
  std::error_code ec;
  if (opt_.log_dir.empty()) {
    char tmpl[] = "/tmp/sonoservo-rt-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      error = "cannot create a temporary directory";
      return false;
    }
    dir_ = tmpl;
    temp_ = true;
  } else {
    dir_ = std::filesystem::path(opt_.log_dir) / name_;
    std::filesystem::create_directories(dir_, ec);
    if (ec) {
      error = dir_.string() + ": " + ec.message();
      return false;
    }
  }
  const std::string exe = executable_dir();
  prog_ = opt_.sonoservo.empty() ? exe + "/sonoservo" : opt_.sonoservo;
  ctl_ = opt_.ctl.empty() ? exe + "/sonoservo-ctl" : opt_.ctl;
  for (const std::string* p : {&prog_, &ctl_}) {
    if (::access(p->c_str(), X_OK) != 0) {
      error = "cannot run " + *p + " (not there or not executable)";
      return false;
    }
  }
  return true;
}

bool Run::start_world(const std::vector<std::string>& extra, bool servo_scene, std::string& error) {
  std::error_code ec;
  for (const char* f : {"ctl.port", "igtl.port", "truth.csv"}) std::filesystem::remove(path(f), ec);
  std::vector<std::string> a = {prog_,
                                "sim",
                                "world",
                                "--ctl",
                                ctl_,
                                "--key",
                                path("link.key"),
                                "--ctl-port-file",
                                path("ctl.port"),
                                "--igtl-port",
                                "0",
                                "--igtl-port-file",
                                path("igtl.port"),
                                "--calibration-out",
                                path("registration.yaml"),
                                "--truth-log",
                                path("truth.csv"),
                                "--ctl-log",
                                path("ctl.log"),
                                "--seed",
                                std::to_string(opt_.seed)};
  if (servo_scene) {
    a.emplace_back("--board");
    a.push_back(opt_.board);
    a.emplace_back("--subrays");
    a.push_back(std::to_string(opt_.subrays));
  }
  a.insert(a.end(), extra.begin(), extra.end());
  if (!spawn(world_, a, path("world.out"), error)) return false;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(kStartTimeoutS);
  while (std::chrono::steady_clock::now() < deadline) {
    ctl_port_ = read_port(path("ctl.port"));
    igtl_port_ = read_port(path("igtl.port"));
    if (ctl_port_ > 0 && igtl_port_ > 0) return true;
    if (!world_.running()) {
      error = "sonoservo sim world did not start: " + tail_of(path("world.out"));
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  error = "sonoservo sim world wrote no port files within " + num(kStartTimeoutS, 0) +
          " s: " + tail_of(path("world.out"));
  return false;
}

bool Run::run_tracker(const std::string& sub, const std::vector<std::string>& extra,
                      double timeout_s, int& status, std::string& error) {
  std::vector<std::string> a = {prog_,
                                "track",
                                sub,
                                "--key",
                                path("link.key"),
                                "--controller",
                                "127.0.0.1:" + std::to_string(ctl_port_),
                                "--igtl",
                                "127.0.0.1:" + std::to_string(igtl_port_),
                                "--calibration",
                                path("registration.yaml"),
                                "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  tracker_start_ns_ = wall_clock_ns();
  if (!spawn(tracker_, a, path("tracker.out"), error)) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (tracker_.running()) {
    if (std::chrono::steady_clock::now() > deadline) {
      tracker_.stop(3000);
      error = "sonoservo track " + sub + " did not finish within " + num(timeout_s, 0) +
              " s: " + tail_of(path("tracker.out"));
      return false;
    }
    if (!world_.running()) {
      tracker_.stop(3000);
      error = "sonoservo sim world exited during the run: " + tail_of(path("world.out"));
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  tracker_end_ns_ = wall_clock_ns();
  status = tracker_.stop(0);
  world_.stop(5000);
  return true;
}

std::string Run::tracker_out() const {
  return tail_of(path("tracker.out"), 4000);
}

bool join_logs(const std::string& truth_path, const std::string& track_path, Joined& j,
               std::string& error) {
  Csv truth;
  Csv track;
  if (!read_csv(truth_path, truth, error) || !read_csv(track_path, track, error)) return false;
  std::vector<std::size_t> tc;
  std::vector<std::size_t> kc;
  if (!columns(truth,
               {"wall_ns", "ok", "tip_x", "tip_y", "tip_z", "tip_robot_x", "tip_robot_y",
                "tip_robot_z", "port_x", "port_y", "port_z"},
               tc, truth_path, error) ||
      !columns(track,
               {"tracked", "tip_x", "tip_y", "tip_z", "target_x", "target_y", "target_z",
                "stamp_ns", "ctl_tip_x", "ctl_tip_y", "ctl_tip_z"},
               kc, track_path, error)) {
    return false;
  }
  std::vector<TruthRow> rows;
  rows.reserve(truth.rows.size());
  for (const auto& r : truth.rows) {
    TruthRow t;
    t.ns = i64(r[tc[0]]);
    t.ok = r[tc[1]] == "1";
    t.tip_image = {dbl(r[tc[2]]), dbl(r[tc[3]]), dbl(r[tc[4]])};
    t.tip_robot = {dbl(r[tc[5]]), dbl(r[tc[6]]), dbl(r[tc[7]])};
    t.port = {dbl(r[tc[8]]), dbl(r[tc[9]]), dbl(r[tc[10]])};
    rows.push_back(t);
  }
  std::sort(rows.begin(), rows.end(),
            [](const TruthRow& a, const TruthRow& b) { return a.ns < b.ns; });
  j.volumes = rows.size();
  if (rows.size() >= 2) {
    j.volumes_per_s = static_cast<double>(rows.size() - 1) /
                      (static_cast<double>(rows.back().ns - rows.front().ns) * 1e-9);
    j.true_port = rows.back().port;
  }
  j.samples.reserve(track.rows.size());
  j.stamp_ns.reserve(track.rows.size());
  for (const auto& r : track.rows) {
    const std::int64_t stamp = i64(r[kc[7]]);
    // The IMAGE header's stamp is 32.32 fixed point: match the nearest truth row within 2 ms.
    auto it = std::lower_bound(rows.begin(), rows.end(), stamp,
                               [](const TruthRow& a, std::int64_t s) { return a.ns < s; });
    const TruthRow* best = nullptr;
    for (auto c : {it, it == rows.begin() ? it : std::prev(it)}) {
      if (c == rows.end()) continue;
      if (best == nullptr || std::llabs(c->ns - stamp) < std::llabs(best->ns - stamp)) best = &*c;
    }
    if (best == nullptr || std::llabs(best->ns - stamp) > 2'000'000 || !best->ok) {
      ++j.unmatched;
      continue;
    }
    if (j.samples.empty()) j.t0_ns = stamp;
    world::Sample s;
    s.t_s = static_cast<double>(stamp - j.t0_ns) * 1e-9;
    s.true_tip_image = best->tip_image;
    s.tracked = r[kc[0]] == "1";
    s.tracked_tip_image = {dbl(r[kc[1]]), dbl(r[kc[2]]), dbl(r[kc[3]])};
    s.target_image = {dbl(r[kc[4]]), dbl(r[kc[5]]), dbl(r[kc[6]])};
    s.true_error_mm = (s.true_tip_image - s.target_image).norm();
    const Eigen::Vector3d ctl_tip{dbl(r[kc[8]]), dbl(r[kc[9]]), dbl(r[kc[10]])};
    s.model_tip_error_mm = (ctl_tip - best->tip_robot).norm();
    j.samples.push_back(s);
    j.stamp_ns.push_back(stamp);
  }
  if (j.samples.empty()) {
    error = track_path + ": no analysed volume matched a volume of " + truth_path;
    return false;
  }
  return true;
}

bool servo_run(Run& run, const std::vector<std::string>& world_extra,
               const std::vector<std::string>& live_extra, double expected_s, Joined& j,
               std::string& tracker_out, std::string& error) {
  if (!run.start_world(world_extra, true, error)) return false;
  std::vector<std::string> a = {"--log", run.path("track.csv")};
  a.insert(a.end(), live_extra.begin(), live_extra.end());
  int status = 0;
  if (!run.run_tracker("live", a, expected_s + kTrackerMarginS, status, error)) return false;
  tracker_out = run.tracker_out();
  if (!join_logs(run.path("truth.csv"), run.path("track.csv"), j, error)) {
    error += " (track live exit " + std::to_string(status) + ": " + tracker_out + ")";
    return false;
  }
  return true;
}

}  // namespace sonoservo::host::realtime
