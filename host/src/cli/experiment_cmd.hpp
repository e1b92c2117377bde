// `sonoservo experiment NAME`: the servoing paper's experiments on the lock-step world
// (host/src/world/experiments.hpp), printed as tables beside the paper's figures and written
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
};

CLI::App* add_experiment_command(CLI::App& app, ExperimentCmdOptions& opt);
int run_experiment(const ExperimentCmdOptions& opt);

}  // namespace sonoservo::host
