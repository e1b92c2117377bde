// sonoservo: host-side command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/demo.hpp"
#include "cli/keygen.hpp"

namespace {
int run(int argc, char** argv) {
  CLI::App app{"sonoservo: host tools for image-guided robot servoing"};
  app.require_subcommand(1);

  std::string key_path;
  bool force = false;
  auto* keygen = app.add_subcommand("keygen", "write a new pre-shared link key (mode 0600)");
  keygen->add_option("path", key_path, "key file to create")->required();
  keygen->add_flag("--force", force, "replace an existing file");

  sonoservo::host::DemoOptions demo_opt;
  auto* demo = app.add_subcommand(
      "demo", "run the embedded default: controller and simulated robot, scripted targets");
  demo->add_option("--ctl", demo_opt.ctl_path,
                   "sonoservo-ctl executable (default: beside this one)");
  demo->add_option("--dwell", demo_opt.dwell_s, "seconds per target")
      ->check(CLI::Range(0.2, 60.0))
      ->capture_default_str();
  demo->add_option("--rate", demo_opt.goal_rate_hz, "GOAL rate [Hz]")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  demo->add_flag("--quiet", demo_opt.quiet, "print only failures");

  CLI11_PARSE(app, argc, argv);
  if (keygen->parsed()) return sonoservo::host::run_keygen(key_path, force);
  if (demo->parsed()) return sonoservo::host::run_demo(demo_opt);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
