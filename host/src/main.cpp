// sonoservo: host-side command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/calib_cmd.hpp"
#include "cli/console.hpp"
#include "cli/demo.hpp"
#include "cli/experiment_cmd.hpp"
#include "cli/keygen.hpp"
#include "cli/sim_drives.hpp"
#include "cli/sim_volume.hpp"
#include "cli/sim_world.hpp"
#include "cli/track_accuracy.hpp"
#include "cli/track_file.hpp"
#include "cli/track_follow.hpp"
#include "cli/track_live.hpp"
#include "sim/ft_sim.hpp"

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
  demo->add_option("--ctl-arg", demo_opt.ctl_args,
                   "an extra argument for sonoservo-ctl, repeatable (e.g. --ctl-arg=--bus "
                   "--ctl-arg=canopen)")
      ->allow_extra_args(false);

  auto* sim = app.add_subcommand("sim", "simulated devices in their own process, for tests");
  sim->require_subcommand(1);
  sonoservo::host::FtSimOptions ft_opt;
  std::string ft_corrupt = "truncated";
  std::string ft_axis = "z";
  auto* ft = sim->add_subcommand(
      "ft",
      "simulated ATI Net F/T sensor: answers RDT start/stop/bias requests on UDP and streams "
      "force records to the last client that asked, with fault injection (docs/inputs.md)");
  ft->add_option("--listen", ft_opt.listen, "UDP address to listen on (port 0: any free port)")
      ->capture_default_str();
  ft->add_option("--port-file", ft_opt.port_file, "write the bound UDP port to this file");
  ft->add_option("--rate", ft_opt.rate_hz, "records per second while streaming [Hz]")
      ->check(CLI::Range(1.0, 10000.0))
      ->capture_default_str();
  ft->add_option("--force-n", ft_opt.force_n, "force at the first start request [N]")
      ->capture_default_str();
  ft->add_option("--ramp-n-per-s", ft_opt.ramp_n_per_s, "force change per second [N/s]")
      ->capture_default_str();
  ft->add_option("--axis", ft_axis, "axis of the force")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  ft->add_option("--counts", ft_opt.scale.counts_per_force, "counts per N")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ft->add_option("--counts-torque", ft_opt.scale.counts_per_torque, "counts per N·m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ft->add_option("--status", ft_opt.status, "status word of every record (e.g. 0x80000000)");
  ft->add_option("--stop-after", ft_opt.stop_after_s,
                 "go silent for good this many seconds after the first start (0: never)")
      ->check(CLI::NonNegativeNumber);
  ft->add_option("--ignore-starts", ft_opt.ignore_starts,
                 "ignore the first N start requests (the client must ask again)");
  ft->add_option("--drop-every", ft_opt.drop_every,
                 "do not send every Nth record (its sequence number is skipped)");
  ft->add_option("--corrupt-every", ft_opt.corrupt_every, "replace every Nth record by a bad one");
  ft->add_option("--corrupt", ft_corrupt,
                 "kind of bad record: truncated (20 bytes), long (37 "
                 "bytes) or status (error bit 31 set)")
      ->check(CLI::IsMember({"truncated", "long", "status"}))
      ->capture_default_str();
  ft->add_option("--delay-ms", ft_opt.delay_ms, "send each record this long after sampling")
      ->check(CLI::Range(0.0, 1000.0));
  ft->add_option("--duration", ft_opt.duration_s, "exit after this many seconds (0: on signal)")
      ->check(CLI::NonNegativeNumber);
  ft->add_flag("--quiet", ft_opt.quiet, "print nothing but errors");

  sonoservo::host::SimVolumeOptions vol_opt;
  auto* vol = sim->add_subcommand(
      "volume",
      "synthetic 3D ultrasound of the instrument and marker with the true pose per volume "
      "(docs/sim_ultrasound.md); several frames make a tracked sequence (.igs.mha)");
  vol->add_option("-o,--output", vol_opt.output,
                  "output file: .mha/.mhd/.nrrd/.nhdr; .igs.mha or .seq.nrrd for a sequence")
      ->required();
  vol->add_option("--truth", vol_opt.truth_path,
                  "write the true pose per volume to this CSV (or .yaml/.yml) file");
  vol->add_option("--dims", vol_opt.dims, "voxels x,y,z")->delimiter(',')->capture_default_str();
  vol->add_option("--spacing", vol_opt.spacing_mm, "voxel spacing [mm]: one value or x,y,z")
      ->delimiter(',')
      ->capture_default_str();
  vol->add_option("--depth-axis", vol_opt.depth_axis,
                  "image axis pointing away from the scan head (0, 1, 2)")
      ->capture_default_str();
  vol->add_option("--tip", vol_opt.tip_mm,
                  "tip position x,y,z [mm] in the image frame (default: inside the image)")
      ->delimiter(',');
  vol->add_option("--pitch-deg", vol_opt.pitch_deg, "axis angle below the probe-face plane [deg]")
      ->capture_default_str();
  vol->add_option("--yaw-deg", vol_opt.yaw_deg, "axis azimuth in the probe-face plane [deg]")
      ->capture_default_str();
  vol->add_option("--theta-deg", vol_opt.theta_deg, "marker rotation about the shaft [deg]")
      ->capture_default_str();
  vol->add_option("--noise", vol_opt.noise,
                  "scale of speckle, scatterers and additive noise (0: noise-free)")
      ->capture_default_str();
  vol->add_option("--attenuation", vol_opt.attenuation_db_per_cm,
                  "round-trip attenuation after TGC [dB/cm]")
      ->capture_default_str();
  vol->add_option("--seed", vol_opt.seed, "random seed (frame f uses seed + f)")
      ->capture_default_str();
  vol->add_option("--frames", vol_opt.frames, "number of volumes (> 1: a sequence)")
      ->capture_default_str();
  vol->add_option("--step", vol_opt.step_mm, "tip motion per frame x,y,z [mm]")
      ->delimiter(',')
      ->capture_default_str();
  vol->add_option("--rotate-deg", vol_opt.rotate_deg, "theta change per frame [deg]")
      ->capture_default_str();
  vol->add_option("--yaw-step-deg", vol_opt.yaw_step_deg, "yaw change per frame [deg]")
      ->capture_default_str();
  vol->add_option("--pitch-step-deg", vol_opt.pitch_step_deg, "pitch change per frame [deg]")
      ->capture_default_str();
  vol->add_option("--rate", vol_opt.frame_rate_hz, "volumes per second (sequence timestamps)")
      ->capture_default_str();
  vol->add_flag("--compress", vol_opt.compress, "zlib-compress the voxel data");
  vol->add_flag("--quiet", vol_opt.quiet, "print nothing but errors");

  sonoservo::host::SimDrivesOptions drv_opt;
  auto* drv = sim->add_subcommand(
      "drives",
      "the board's joints as simulated drives with plant dynamics: CANopen CiA 402 behind a "
      "simulated CANable (SLCAN on a pty) or Modbus TCP on loopback, with fault injection from "
      "--fault and a control socket");
  drv->add_option("--board", drv_opt.board_path,
                  "board file; every joint needs sim parameters (default: " +
                      sonoservo::host::default_sim_drives_board() + ")");
  drv->add_option("--protocol", drv_opt.protocol, "canopen (SLCAN on a pty) or modbus (TCP)")
      ->check(CLI::IsMember({"canopen", "modbus"}))
      ->capture_default_str();
  drv->add_option("--slcan-link", drv_opt.slcan_link,
                  "canopen: create a symlink here to the pty slave (the controller's tty)");
  drv->add_option("--modbus-listen", drv_opt.modbus_listen,
                  "modbus: TCP address HOST:PORT to listen on (port 0: any free port)")
      ->capture_default_str();
  drv->add_option("--control", drv_opt.control_path,
                  "UNIX socket for line commands (heartbeat-stop N, emcy N CODE, silent N, "
                  "answer N, drive-fault N [CODE], corrupt P, truncate P, delay MS, clear, "
                  "status, …)");
  drv->add_option("--fault", drv_opt.faults,
                  "inject a fault, KIND[:ARG[:ARG]][@SECONDS] (e.g. heartbeat-stop:2@3.0, "
                  "corrupt:0.01, emcy:2:0x2310@1); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  drv->add_option("--seed", drv_opt.seed,
                  "seed of the corruption/truncation RNG (0: from the clock); printed");
  drv->add_option("--ready-file", drv_opt.ready_file,
                  "once serving, write the pty slave path (canopen) or TCP port (modbus) here");
  drv->add_option("--duration", drv_opt.duration_s, "exit after this many seconds (0: on signal)")
      ->check(CLI::NonNegativeNumber);
  drv->add_flag("--quiet", drv_opt.quiet, "print nothing but errors");
  drv->add_option("--rt-priority", drv_opt.rt_priority,
                  "SCHED_FIFO priority of the simulated drives (1-99; 0: not real-time), so "
                  "that a busy computer does not make them miss their heartbeat")
      ->check(CLI::Range(0, 99));

  auto* track = app.add_subcommand("track", "the instrument tracking pipeline");
  track->require_subcommand(1);
  sonoservo::host::TrackAccuracyOptions acc_opt;
  auto* acc = track->add_subcommand(
      "accuracy",
      "detect and filter the instrument pose in synthetic volumes (sim volume) at the paper's "
      "tip locations and a grid, against the true pose: accuracy table and targets");
  acc->add_option("--trials", acc_opt.trials, "volumes per noise level (split into segments)")
      ->capture_default_str();
  acc->add_option("--frames-per-segment", acc_opt.frames_per_segment,
                  "volumes per instrument placement (the filter restarts at each)")
      ->capture_default_str();
  acc->add_option("--noise", acc_opt.noise,
                  "comma list of noise levels (scale of speckle, scatterers, additive noise)")
      ->capture_default_str();
  acc->add_option("--method", acc_opt.method,
                  "shaft detection: robust (RANSAC + intensity refinement) or paper (SVD)")
      ->capture_default_str();
  acc->add_option("--jobs", acc_opt.jobs, "worker threads")->capture_default_str();
  acc->add_option("--csv", acc_opt.csv_path, "write one row per volume to this CSV file");
  acc->add_option("--seed", acc_opt.seed, "random seed of the plan and the volumes")
      ->capture_default_str();
  acc->add_option("--theta-rate", acc_opt.theta_rate_deg_s,
                  "marker rotation rate within a segment [deg/s]")
      ->capture_default_str();
  acc->add_option("--rate", acc_opt.frame_rate_hz, "volumes per second (filter timestamps)")
      ->capture_default_str();
  acc->add_flag("--require-targets", acc_opt.require_targets, "exit 3 when a target fails");
  acc->add_flag("--quiet", acc_opt.quiet, "print only the target lines and errors");

  sonoservo::host::TrackFileOptions file_opt;
  auto* tfl = track->add_subcommand(
      "file",
      "detect and filter the instrument pose in every volume of a file (.mha/.mhd/.nrrd volume "
      "or .igs.mha/.seq.nrrd sequence): one CSV row per volume");
  tfl->add_option("input", file_opt.input, "volume or sequence file")->required();
  tfl->add_option("-o,--output", file_opt.output, "CSV file to write (default: stdout)");
  tfl->add_option("--depth-axis", file_opt.depth_axis,
                  "image axis pointing away from the scan head (0, 1, 2)")
      ->capture_default_str();
  tfl->add_option("--method", file_opt.method,
                  "shaft detection: robust (RANSAC + intensity refinement) or paper (SVD)")
      ->capture_default_str();
  tfl->add_flag("--no-filter", file_opt.no_filter,
                "report the raw detections only (no temporal filter)");
  tfl->add_option("--tip-hint", file_opt.tip_hint,
                  "rough direction towards the tip x,y,z in the image frame")
      ->delimiter(',');
  tfl->add_flag("--quiet", file_opt.quiet, "no summary line on stderr");

  sonoservo::host::CalibOptions calib_opt;
  auto* calib = sonoservo::host::add_calib_command(app, calib_opt);
  sonoservo::host::TrackLiveOptions live_opt;
  auto* live = sonoservo::host::add_track_live_command(*track, live_opt);
  sonoservo::host::TrackFollowOptions follow_opt;
  auto* follow = sonoservo::host::add_track_follow_command(*track, follow_opt);
  sonoservo::host::SimWorldOptions world_opt;
  auto* world = sonoservo::host::add_sim_world_command(*sim, world_opt);
  sonoservo::host::ExperimentCmdOptions exp_opt;
  auto* experiment = sonoservo::host::add_experiment_command(app, exp_opt);
  sonoservo::host::ConsoleOptions console_opt;
  auto* console = sonoservo::host::add_console_command(app, console_opt);

  // Like CLI11_PARSE, but every bad command line exits 2 (the project's "bad option" code;
  // CLI11's own codes are 100+), --help and --version 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (keygen->parsed()) return sonoservo::host::run_keygen(key_path, force);
  if (demo->parsed()) return sonoservo::host::run_demo(demo_opt);
  if (ft->parsed()) {
    ft_opt.axis = ft_axis[0];
    sonoservo::host::parse_corrupt_kind(ft_corrupt, ft_opt.corrupt);
    return sonoservo::host::run_ft_sim(ft_opt);
  }
  if (vol->parsed()) return sonoservo::host::run_sim_volume(vol_opt);
  if (drv->parsed()) return sonoservo::host::run_sim_drives(drv_opt);
  if (acc->parsed()) return sonoservo::host::run_track_accuracy(acc_opt);
  if (tfl->parsed()) return sonoservo::host::run_track_file(file_opt);
  if (calib->parsed()) return sonoservo::host::run_calib(calib_opt);
  if (live->parsed()) return sonoservo::host::run_track_live(live_opt);
  if (follow->parsed()) return sonoservo::host::run_track_follow(follow_opt);
  if (world->parsed()) return sonoservo::host::run_sim_world(world_opt);
  if (experiment->parsed()) return sonoservo::host::run_experiment(exp_opt);
  if (console->parsed()) return sonoservo::host::run_console(console_opt);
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
