// `sonoservo experiment NAME [--real-time]`: the servoing paper's experiments on the lock-step
// world (host/src/world/experiments.hpp) or in real time across processes
// (experiment_realtime.hpp), printed as tables beside the paper's figures and written
// as a Markdown report with SVG plots and CSV logs (docs/experiments.md).
#pragma once

#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct ExperimentCmdOptions {
  std::string name;     ///< table1, rotation, velocity, port or all
  std::string out_dir;  ///< report directory (empty: print only)
  std::string board;    ///< board file (default: the PHANToM Premium 1.5)
  std::uint64_t seed = 1;
  int subrays = 3;               ///< simulator partial-volume sub-rays (3: its default quality)
  bool quick = false;            ///< shorter holds and fewer steps (a smoke run, not the figures)
  bool require_targets = false;  ///< exit 1 when a target of the issue is missed
  bool quiet = false;
  /// Run sonoservo sim world + track live (track follow) as processes in wall-clock time
  /// (experiment_realtime.hpp) instead of the lock-step world.
  bool real_time = false;
  std::string ctl_path;  ///< --real-time: sonoservo-ctl (default: beside this program)
};

CLI::App* add_experiment_command(CLI::App& app, ExperimentCmdOptions& opt);
int run_experiment(const ExperimentCmdOptions& opt);

}  // namespace sonoservo::host
