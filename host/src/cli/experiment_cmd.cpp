#include "cli/experiment_cmd.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "board/board_loader.hpp"
#include "cli/experiment_realtime.hpp"
#include "report/svg_plot.hpp"
#include "world/experiments.hpp"
#include "world/following.hpp"
#include "world/world_geometry.hpp"

#ifndef SONOSERVO_PORT_BOARD
#define SONOSERVO_PORT_BOARD "boards/phantom_premium_1_5.yaml"
#endif
#ifndef SONOSERVO_ARM_BOARD
#define SONOSERVO_ARM_BOARD "boards/arm5.yaml"
#endif

namespace sonoservo::host {

namespace {

using world::ExperimentReport;

// The paper's Table 1: location (x, y, z) and σ x, y, z, magnitude [mm].
constexpr double kPaperTable1[5][7] = {{28, 50, 100, 0.37, 0.32, 0.28, 0.56},
                                       {48, 30, 100, 0.05, 0.17, 0.09, 0.20},
                                       {48, 50, 100, 0.24, 0.45, 0.34, 0.61},
                                       {48, 70, 100, 0.25, 0.35, 0.43, 0.61},
                                       {48, 50, 50, 0.44, 0.50, 0.46, 0.81}};
// Targets of issue 7.
constexpr double kMeanErrorTargetMm = 0.5;
constexpr double kSdTargetMm = 0.3;
constexpr double kOvershootTargetMm = 0.5;
constexpr double kPortTargetMm = 1.0;
constexpr double kFollowingTargetMm = 1.0;

struct Out {
  std::string md;   // the Markdown report
  bool met = true;  // every target met
  bool quiet = false;
  std::string tag;  // appended to every section title (", real time")
  void line(const std::string& s) {
    md.append(s).append("\n");
    if (!quiet) std::printf("%s\n", s.c_str());
  }
  void title(const std::string& s) {
    std::string t = s;
    if (!tag.empty()) t.append(" (").append(tag).append(")");
    line(t);
  }
  void notes(const std::vector<std::string>& n) {
    if (!n.empty()) line("");
    for (const std::string& x : n) line("- " + x);
  }
};

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string xyz(const Eigen::Vector3d& v, int prec = 0) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.*f, %.*f, %.*f)", prec, v.x(), prec, v.y(), prec, v.z());
  return b;
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return static_cast<bool>(f);
}

// Writes the samples as CSV (time, true and tracked tip in the paper's image axes, target).
std::string samples_csv(const std::vector<world::Sample>& log, int d) {
  std::string s =
      "t_s,true_x,true_y,true_z,tracked,trk_x,trk_y,trk_z,target_x,target_y,target_z,"
      "error_mm,model_tip_error_mm,port_error_mm,mode\n";
  char b[320];
  for (const world::Sample& x : log) {
    const Eigen::Vector3d t = world::paper_from_image_point(x.true_tip_image, d);
    const Eigen::Vector3d k = world::paper_from_image_point(x.tracked_tip_image, d);
    const Eigen::Vector3d g = world::paper_from_image_point(x.target_image, d);
    std::snprintf(
        b, sizeof b, "%.3f,%.3f,%.3f,%.3f,%d,%.3f,%.3f,%.3f,%.1f,%.1f,%.1f,%.3f,%.3f,%.3f,%u\n",
        x.t_s, t.x(), t.y(), t.z(), x.tracked ? 1 : 0, k.x(), k.y(), k.z(), g.x(), g.y(), g.z(),
        x.true_error_mm, x.model_tip_error_mm, x.port_error_mm, static_cast<unsigned>(x.mode));
    s.append(b);
  }
  return s;
}

void table1(const ExperimentReport& r, Out& o) {
  o.title("### Table 1: position control at five image locations");
  o.line("");
  o.line(
      "| location (x, y, z) mm | mean error mm | σ x | σ y | σ z | σ mag | tracked σ mag | "
      "paper σ x, y, z, mag |");
  o.line("|---|---|---|---|---|---|---|---|");
  for (std::size_t i = 0; i < r.holds.size() && i < 5; ++i) {
    const world::HoldStats& h = r.holds[i];
    const double* p = kPaperTable1[i];
    const bool ok = h.mean_abs_error_mm <= kMeanErrorTargetMm && h.sd_magnitude_mm <= kSdTargetMm &&
                    h.samples > 0;
    o.met = o.met && ok;
    o.line("| " + xyz(h.target_paper) + " | " + f2(h.mean_abs_error_mm) + " | " +
           f2(h.sd_paper.x()) + " | " + f2(h.sd_paper.y()) + " | " + f2(h.sd_paper.z()) + " | " +
           f2(h.sd_magnitude_mm) + " | " + f2(h.sd_tracked_magnitude_mm) + " | " + f2(p[3]) + ", " +
           f2(p[4]) + ", " + f2(p[5]) + ", " + f2(p[6]) + (ok ? " |" : " | **missed** |"));
  }
  o.line("");
  o.line(
      "Targets: mean error ≤ 0.5 mm and σ magnitude ≤ 0.3 mm at every location (paper: 0.8 mm "
      "mean, σ 0.20–0.81 mm).");
}

void rotation(const ExperimentReport& r, Out& o, report::Plot& plot) {
  o.title("### Fig. 8: error against instrument rotation, location (48, 50, 85)");
  o.line("");
  o.line("| θ deg | mean error mm | σ mag mm | tracked volumes |");
  o.line("|---|---|---|---|");
  report::Series mean{"mean error [mm]", {}, {}, true};
  report::Series sd{"σ magnitude [mm]", {}, {}, true};
  for (const world::HoldStats& h : r.holds) {
    o.line("| " + f2(h.theta_deg) + " | " + f2(h.mean_abs_error_mm) + " | " +
           f2(h.sd_magnitude_mm) + " | " + std::to_string(h.tracked) + " of " +
           std::to_string(h.samples) + " |");
    mean.x.push_back(h.theta_deg);
    mean.y.push_back(h.mean_abs_error_mm);
    sd.x.push_back(h.theta_deg);
    sd.y.push_back(h.sd_magnitude_mm);
  }
  o.line("");
  o.line("Paper: σ recorded at 4 angles over about 180° (40–200°); the ridges merge outside it.");
  plot = {"Error against instrument rotation (Fig. 8)",
          "rotation θ [deg]",
          "[mm]",
          {mean, sd},
          640,
          400};
}

void velocity(const ExperimentReport& r, Out& o, report::Plot& plot, int d) {
  o.title("### Fig. 9: (40, 50, 50) → (40, 50, 90) at several speeds");
  o.line("");
  o.line(
      "| speed mm/s | waypoints | overshoot past target mm | past rest mm | rise (90 %) s | "
      "settling (1 mm) s | largest x/y deviation mm | final error mm |");
  o.line("|---|---|---|---|---|---|---|---|");
  plot = {
      "Instrument depth during the traverse (Fig. 9)", "time [s]", "z (depth) [mm]", {}, 640, 400};
  for (const world::Traverse& t : r.traverses) {
    const bool ok = t.overshoot_mm <= kOvershootTargetMm;
    o.met = o.met && ok;
    const std::string wp =
        t.waypoint_spacing_mm > 0.0 ? "every " + f2(t.waypoint_spacing_mm) + " mm" : "—";
    o.line("| " + f2(t.speed_mm_s) + " | " + wp + " | " + f2(t.overshoot_mm) + " | " +
           f2(t.overshoot_past_rest_mm) + " | " + f2(t.rise_s) + " | " + f2(t.settling_s) + " | " +
           f2(t.max_lateral_mm) + " | " + f2(t.final_error_mm) + (ok ? " |" : " **missed** |"));
    report::Series s{
        f2(t.speed_mm_s) + " mm/s" + (t.waypoint_spacing_mm > 0.0 ? " (waypoints)" : ""),
        {},
        {},
        false};
    const double t0 = t.log.empty() ? 0.0 : t.log.front().t_s;
    for (const world::Sample& x : t.log) {
      s.x.push_back(x.t_s - t0);
      s.y.push_back(world::paper_from_image_point(x.true_tip_image, d).z());
    }
    plot.series.push_back(std::move(s));
  }
  o.line("");
  o.line(
      "Target: overshoot ≤ 0.5 mm up to 10 mm/s (paper: overshoot in z above 3 mm/s). "
      "Waypoints: the servo aims at points this far ahead on the straight image path instead of "
      "at the target (the paper's waypoints); they keep the x/y deviation down.");
}

void port(const ExperimentReport& r, Out& o, report::Plot& plot) {
  o.title("### Port error: the controller's port 5 mm off");
  o.line("");
  o.line(
      "| variant | final error mm | controller port error start → end mm | online estimate "
      "error mm | controller's own tip error mm |");
  o.line("|---|---|---|---|---|");
  plot = {"Controller's port error over time", "time [s]", "[mm]", {}, 640, 400};
  for (const world::PortRun& p : r.port_runs) {
    const bool online = p.port_estimate_error_mm >= 0.0;
    if (online) o.met = o.met && p.port_estimate_error_mm <= kPortTargetMm;
    o.line("| " + p.name + " | " + f2(p.final_error_mm) + " | " + f2(p.port_error_start_mm) +
           " → " + f2(p.port_error_end_mm) + " | " +
           (online ? f2(p.port_estimate_error_mm) : std::string("—")) + " | " +
           f2(p.model_tip_error_mm) + " |");
    if (online) {
      report::Series s{"port error (online estimate sent)", {}, {}, false};
      report::Series e{"tip error to target", {}, {}, false};
      for (const world::Sample& x : p.log) {
        s.x.push_back(x.t_s);
        s.y.push_back(x.port_error_mm);
        e.x.push_back(x.t_s);
        e.y.push_back(std::min(x.true_error_mm, 20.0));
      }
      plot.series.push_back(std::move(s));
      plot.series.push_back(std::move(e));
    }
  }
  o.line("");
  o.line(
      "Target: port estimate within 1 mm after 20 s of motion (paper: < 5 mm steady error it "
      "blamed on the port).");
}

struct FollowingRun {
  std::string label;
  world::FollowingOptions options;
  world::FollowingResult result;
  bool lockstep = true;  ///< the true bias is known (the real-time run does not return it)
};

void following(const std::vector<FollowingRun>& runs, Out& o, report::Plot& plot) {
  o.title("### Probe following (the report's T_GOAL chain, 5-DOF arm)");
  o.line("");
  o.line(
      "| run | probe speed mm/s | tracker | RMS error mm | mean mm | max mm | frames seen | "
      "held while occluded (motion mm) | bias (lateral, elevation, axial) mm | EPT correction mm "
      "| B-mode correction mm (pairs used) |");
  o.line("|---|---|---|---|---|---|---|---|---|---|---|");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const world::FollowingResult& r = runs[i].result;
    const world::FollowingOptions& fo = runs[i].options;
    // The target applies to the first run (the default calibration errors).
    const bool ok = i > 0 || r.rms_mm <= kFollowingTargetMm;
    o.met = o.met && ok;
    const std::string ept = !fo.ept    ? std::string("—")
                            : r.ept_ok ? xyz(r.ept_correction_mm, 2)
                                       : "failed: " + r.ept_error;
    std::string bmode = "—";
    if (fo.bmode) {
      bmode = xyz(r.bmode_correction_mm, 2);
      bmode += " (";
      bmode += std::to_string(r.bmode_used);
      bmode += " of ";
      bmode += std::to_string(r.bmode_images);
      bmode += ")";
    }
    std::string row = "| ";
    row.append(runs[i].label).append(" | ").append(f2(fo.speed_mm_s)).append(" | ");
    row.append(f2(fo.tracker_rate_hz)).append(" Hz, ").append(f2(fo.tracker_point_rms_mm));
    row.append(" mm RMS | ").append(f2(r.rms_mm)).append(" | ").append(f2(r.mean_mm));
    row.append(" | ").append(f2(r.max_mm)).append(" | ").append(std::to_string(r.visible_frames));
    row.append(" of ").append(std::to_string(r.frames)).append(" | ");
    row.append(f2(r.moved_while_occluded_mm)).append(" | ");
    row.append(runs[i].lockstep ? xyz(r.bias_mm, 2) : std::string("—")).append(" | ");
    row.append(ept).append(" | ").append(bmode).append(ok ? " |" : " | **missed** |");
    o.line(row);
  }
  o.line("");
  if (runs.size() > 1) {
    o.line(
        "EPT: the technician holds the probe still while the robot scans across its beam "
        "(±4 mm, both lateral axes, there and back, about 12 s); the energy peak corrects the "
        "lateral part of the chain's calibration error (docs/following.md). It cannot see the "
        "error along the beam. B-mode: both probes image the phantom's wires (a real second "
        "probe is assumed; the report's was a mock); the images' in-plane disagreement, less the "
        "servo error the encoders show, is integrated (3 s) into a goal correction while the "
        "probe moves; its correction is in the goal frame (lateral, elevation, axial), EPT's in "
        "the robot base frame. It cannot see the elevation error. Bias: the mean of actual − "
        "desired in the robot probe's frame.");
  }
  o.line(
      "Position only: the controller does not control orientation, so on the 5-DOF arm the "
      "probe's roll about its axis is dropped. Target ≤ 1 mm RMS (report: about 5 mm).");
  plot = {"Probe following error over time", "time [s]", "[mm]", {}, 640, 400};
  report::Series e{"|robot probe − goal| [mm]", {}, {}, false};
  for (const world::FollowingSample& x : runs.front().result.log) {
    e.x.push_back(x.t_s);
    e.y.push_back((x.actual_mm - x.desired_mm).norm());
  }
  plot.series.push_back(std::move(e));
}

report::Plot trajectory_plot(const std::vector<world::Sample>& log, int d, const char* title) {
  report::Plot p{title, "time [s]", "position in the image [mm]", {}, 640, 400};
  const char* names[3] = {"x", "y", "z (depth)"};
  for (int k = 0; k < 3; ++k) {
    report::Series s{names[k], {}, {}, false};
    report::Series t{std::string(names[k]) + " target", {}, {}, false};
    for (const world::Sample& x : log) {
      s.x.push_back(x.t_s);
      s.y.push_back(world::paper_from_image_point(x.true_tip_image, d)[k]);
      t.x.push_back(x.t_s);
      t.y.push_back(world::paper_from_image_point(x.target_image, d)[k]);
    }
    p.series.push_back(std::move(s));
    p.series.push_back(std::move(t));
  }
  return p;
}

}  // namespace

CLI::App* add_experiment_command(CLI::App& app, ExperimentCmdOptions& opt) {
  auto* c = app.add_subcommand(
      "experiment",
      "the servoing paper's experiments in lock-step simulated time, or in real time across "
      "processes with --real-time (docs/experiments.md)");
  c->add_option("name", opt.name, "table1, rotation, velocity, port, following or all")
      ->required()
      ->check(CLI::IsMember({"table1", "rotation", "velocity", "port", "following", "all"}));
  c->add_option("--out", opt.out_dir, "write NAME.md, SVG plots and CSV logs here");
  c->add_option("--board", opt.board, "board file (a port robot with simulation)");
  c->add_option("--seed", opt.seed, "simulation seed");
  c->add_option("--subrays", opt.subrays, "simulated scanner sub-rays per voxel column (1-8)")
      ->check(CLI::Range(1, 8));
  c->add_flag("--quick", opt.quick, "short holds and few steps: a smoke run, not the figures");
  c->add_flag("--require-targets", opt.require_targets, "exit 1 when a target is missed");
  c->add_flag("--quiet", opt.quiet, "print nothing but errors");
  c->add_flag("--real-time", opt.real_time,
              "run sonoservo sim world and sonoservo track live (track follow) as processes in "
              "wall-clock time and tabulate their logs");
  c->add_option("--ctl", opt.ctl_path, "--real-time: sonoservo-ctl (default: beside this program)");
  return c;
}

int run_experiment(const ExperimentCmdOptions& opt) {
  const std::string board_path = opt.board.empty() ? SONOSERVO_PORT_BOARD : opt.board;
  fw::Board board;
  std::string error;
  if (!fw::load_board(board_path, board, error)) {
    std::fprintf(stderr, "sonoservo experiment: %s\n", error.c_str());
    return 1;
  }
  world::ExperimentOptions eo;
  eo.world.seed = opt.seed;
  eo.world.subrays = opt.subrays;
  eo.waypoints_mm = 2.0;  // each speed also with the paper's waypoints
  if (opt.quick) {
    eo.settle_s = 5.0;
    eo.hold_s = 2.0;
    eo.rotation_steps = 4;
    eo.speeds_mm_s = {5.0, 10.0};
    eo.port_motion_s = 10.0;
  }
  if (!opt.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "sonoservo experiment: --out %s: %s\n", opt.out_dir.c_str(),
                   ec.message().c_str());
      return 1;
    }
  }
  const int d = eo.world.depth_axis;
  Out o;
  o.quiet = opt.quiet;
  const bool rt = opt.real_time;
  RealtimeOptions ro;
  ro.board = board_path;
  ro.arm_board = SONOSERVO_ARM_BOARD;
  ro.ctl = opt.ctl_path;
  ro.log_dir =
      opt.out_dir.empty() ? "" : (std::filesystem::path(opt.out_dir) / "realtime-logs").string();
  ro.seed = opt.seed;
  ro.subrays = opt.subrays;
  ro.quick = opt.quick;
  ro.quiet = opt.quiet;
  if (rt) {
    o.tag = "real time";
    o.line("## Experiments in real time across processes (sonoservo sim world + track live; seed " +
           std::to_string(opt.seed) + ", board " + board_path + (opt.quick ? ", quick" : "") + ")");
  } else {
    o.line("## Experiments on the lock-step world (seed " + std::to_string(opt.seed) + ", board " +
           board_path + (opt.quick ? ", quick" : "") + ")");
  }
  o.line("");
  std::vector<std::string> notes;
  // The lock-step experiment, or its real-time run (with notes for under the table).
  auto run_one =
      [&](world::ExperimentReport (*lockstep)(const fw::Board&, const world::ExperimentOptions&),
          RealtimeReport (*realtime)(const RealtimeOptions&)) {
        notes.clear();
        if (!rt) return lockstep(board, eo);
        RealtimeReport r = realtime(ro);
        notes = std::move(r.notes);
        return std::move(r.report);
      };
  const bool all = opt.name == "all";
  std::vector<std::pair<std::string, report::Plot>> plots;
  std::vector<std::pair<std::string, std::string>> csvs;
  auto failed = [&](const ExperimentReport& r) {
    if (r.error.empty()) return false;
    std::fprintf(stderr, "sonoservo experiment%s: %s\n", rt ? " --real-time" : "", r.error.c_str());
    return true;
  };
  if (all || opt.name == "table1") {
    const ExperimentReport r = run_one(&world::run_table1, &realtime_table1);
    if (failed(r)) return 1;
    table1(r, o);
    o.notes(notes);
    plots.emplace_back("table1_trajectory", trajectory_plot(r.log, d,
                                                            "Tip through the Table 1 "
                                                            "locations (Fig. 7)"));
    csvs.emplace_back("table1", samples_csv(r.log, d));
    o.line("");
  }
  if (all || opt.name == "rotation") {
    const ExperimentReport r = run_one(&world::run_rotation, &realtime_rotation);
    if (failed(r)) return 1;
    report::Plot p;
    rotation(r, o, p);
    o.notes(notes);
    plots.emplace_back("rotation", p);
    csvs.emplace_back("rotation", samples_csv(r.log, d));
    o.line("");
  }
  if (all || opt.name == "velocity") {
    const ExperimentReport r = run_one(&world::run_velocity, &realtime_velocity);
    if (failed(r)) return 1;
    report::Plot p;
    velocity(r, o, p, d);
    o.notes(notes);
    plots.emplace_back("velocity", p);
    o.line("");
  }
  if (all || opt.name == "port") {
    const ExperimentReport r = run_one(&world::run_port, &realtime_port);
    if (failed(r)) return 1;
    report::Plot p;
    port(r, o, p);
    o.notes(notes);
    plots.emplace_back("port", p);
    for (const world::PortRun& pr : r.port_runs) {
      if (pr.port_estimate_error_mm >= 0.0)
        csvs.emplace_back("port_online", samples_csv(pr.log, d));
    }
    o.line("");
  }
  if (all || opt.name == "following") {
    fw::Board arm;
    if (!fw::load_board(SONOSERVO_ARM_BOARD, arm, error)) {
      std::fprintf(stderr, "sonoservo experiment: %s\n", error.c_str());
      return 1;
    }
    world::FollowingOptions fo;
    fo.seed = opt.seed;
    fo.occlude_from_s = opt.quick ? 6.0 : 20.0;
    fo.occlude_to_s = opt.quick ? 8.0 : 22.0;
    fo.duration_s = opt.quick ? 12.0 : 40.0;
    std::vector<FollowingRun> runs;
    notes.clear();
    if (rt) {
      // The default calibration errors with an occlusion; then (not with --quick) the freehand
      // ultrasound calibration 1.5 mm off with a 14 s hold, without and with each correction.
      std::vector<std::pair<std::string, world::FollowingOptions>> variants = {
          {"real time", world::FollowingOptions{}}};
      if (!opt.quick) {
        world::FollowingOptions off;
        off.us_calibration_mm = 1.5;
        variants.emplace_back("real time, US calibration 1.5 mm off", off);
        off.ept = true;
        variants.emplace_back("real time, the same + EPT", off);
        off.ept = false;
        off.bmode = true;
        variants.emplace_back("real time, the same + B-mode", off);
        off.ept = true;
        variants.emplace_back("real time, the same + B-mode + EPT", off);
      }
      for (const auto& [label, variant] : variants) {
        RealtimeFollowing rf = realtime_following(ro, variant);
        runs.push_back({label, rf.options, std::move(rf.result)});
        runs.back().result.error = std::move(rf.error);
        runs.back().lockstep = false;
        for (std::string& n : rf.notes) notes.push_back(std::move(n));
      }
    } else {
      // The default calibration errors, with and without EPT, then a freehand ultrasound
      // calibration 1.5 mm off (a lateral bias EPT can see), with and without, and with B-mode
      // alignment alone and with EPT.
      runs.push_back({"calibration errors of docs/calibration.md", fo, {}});
      // The EPT runs at full length even for --quick (the scan alone takes 12 s; the
      // lock-step following costs about 10 ms of computing per simulated second).
      world::FollowingOptions full = fo;
      full.duration_s = 40.0;
      full.occlude_from_s = 20.0;
      full.occlude_to_s = 22.0;
      runs.push_back({"the same + EPT", full, {}});
      runs.back().options.ept = true;
      runs.push_back({"US calibration 1.5 mm off", full, {}});
      runs.back().options.us_calibration_mm = 1.5;
      runs.push_back({"US calibration 1.5 mm off + EPT", runs.back().options, {}});
      runs.back().options.ept = true;
      // B-mode alignment (the report's second loop), alone and with EPT.
      runs.push_back({"US calibration 1.5 mm off + B-mode", runs.back().options, {}});
      runs.back().options.ept = false;
      runs.back().options.bmode = true;
      runs.push_back({"US calibration 1.5 mm off + B-mode + EPT", runs.back().options, {}});
      runs.back().options.ept = true;
      for (FollowingRun& fr : runs) fr.result = world::run_following(arm, fr.options);
    }
    for (const FollowingRun& fr : runs) {
      if (fr.result.error.empty()) continue;
      std::fprintf(stderr, "sonoservo experiment%s: %s\n", rt ? " --real-time" : "",
                   fr.result.error.c_str());
      return 1;
    }
    report::Plot p;
    following(runs, o, p);
    o.notes(notes);
    plots.emplace_back("following", p);
    o.line("");
  }
  o.line(o.met ? "All targets met." : "Some targets were missed (marked **missed**).");
  if (!opt.out_dir.empty()) {
    const std::filesystem::path dir(opt.out_dir);
    std::string md = o.md;
    md.append("\n");
    for (const auto& [name, plot] : plots) {
      if (!write_file((dir / (name + ".svg")).string(), report::to_svg(plot))) {
        std::fprintf(stderr, "sonoservo experiment: cannot write %s.svg in %s\n", name.c_str(),
                     opt.out_dir.c_str());
        return 1;
      }
      md.append("![").append(plot.title).append("](").append(name).append(".svg)\n\n");
    }
    for (const auto& [name, text] : csvs) {
      if (!write_file((dir / (name + ".csv")).string(), text)) {
        std::fprintf(stderr, "sonoservo experiment: cannot write %s.csv\n", name.c_str());
        return 1;
      }
    }
    if (!write_file((dir / (opt.name + ".md")).string(), md)) {
      std::fprintf(stderr, "sonoservo experiment: cannot write %s.md\n", opt.name.c_str());
      return 1;
    }
    if (!opt.quiet) std::printf("report: %s/%s.md\n", opt.out_dir.c_str(), opt.name.c_str());
  }
  return (opt.require_targets && !o.met) ? 1 : 0;
}

}  // namespace sonoservo::host
