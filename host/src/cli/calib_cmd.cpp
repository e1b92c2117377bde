#include "cli/calib_cmd.hpp"

#include <CLI/CLI.hpp>

namespace sonoservo::host {
namespace {

// The options every subcommand shares.
void add_outputs(CLI::App* c, CalibOptions& o, const std::string& from, const std::string& to) {
  c->add_option("-o,--out", o.out, "write the result YAML here (atomically)");
  c->add_option("--plus-xml", o.plus_xml,
                "write the transforms as a PLUS configuration, or merge them into this file's "
                "CoordinateDefinitions if it exists");
  if (!from.empty()) {
    c->add_option("--from", o.from, "name of the result's source frame")->default_str(from);
    c->add_option("--to", o.to, "name of the result's target frame")->default_str(to);
  }
  c->add_flag("--quiet", o.quiet, "print only errors");
}

}  // namespace

CLI::App* add_calib_command(CLI::App& app, CalibOptions& o) {
  auto* calib = app.add_subcommand(
      "calib",
      "calibration and registration: pivot, points, ultrasound, hand-eye, port, EPT, "
      "chain error budget (docs/calibration.md)");
  calib->require_subcommand(1);

  auto* pivot = calib->add_subcommand(
      "pivot", "stylus tip offset and pivot point from poses of a stylus pivoting about its tip");
  pivot
      ->add_option("--poses", o.poses,
                   "stylus poses: CSV (t_s + 12 matrix numbers, or t_s x y z qw qx qy qz) or "
                   "SEQUENCE.igs.mha:StylusToReference")
      ->required();
  pivot->add_flag("--no-robust", o.no_robust, "plain least squares, no reweighting");
  add_outputs(pivot, o, "StylusTip", "Stylus");

  auto* reg = calib->add_subcommand(
      "register", "paired-point rigid registration (FRE, residuals, leave-one-out TRE)");
  reg->add_option("--moving", o.moving, "CSV of x,y,z [mm] in the moving frame")->required();
  reg->add_option("--fixed", o.fixed, "CSV of the same points, same order, in the fixed frame")
      ->required();
  reg->add_option("--outlier-mm", o.outlier_mm,
                  "drop points whose residual exceeds this [mm] (0: keep all)");
  reg->add_option("--fle-mm", o.fle_mm,
                  "fiducial localisation error RMS [mm] for the predicted TRE");
  reg->add_option("--target", o.target, "target point x,y,z [mm] (moving frame) for the TRE")
      ->delimiter(',')
      ->expected(3);
  add_outputs(reg, o, "Image", "Reference");

  auto* us = calib->add_subcommand(
      "us-pointer", "ultrasound probe calibration with a tracked pointer tip as the target");
  us->add_option("--data", o.data,
                 "CSV: u_px, v_px, tip x,y,z in the reference [mm], T_reference_probe "
                 "(12 numbers, top 3x4 row by row)")
      ->required();
  us->add_option("--c-medium", o.c_medium_m_s, "speed of sound in the medium [m/s]")
      ->capture_default_str();
  us->add_option("--c-scanner", o.c_scanner_m_s, "speed of sound the scanner assumes [m/s]")
      ->capture_default_str();
  us->add_option("--scale", o.scale_mm_px, "fix the pixel size sx,sy [mm/px] instead of estimating")
      ->delimiter(',')
      ->expected(2);
  us->add_option("--outlier-mm", o.outlier_mm, "drop observations beyond this residual [mm]");
  us->add_option("--evaluate", o.evaluate,
                 "held-out CSV of one fixed target seen from several probe poses: u_px, v_px, "
                 "T_reference_probe (12 numbers): precision and accuracy as report 001 §3.5.3");
  us->add_option("--truth", o.truth, "the evaluation target's true position x,y,z [mm]")
      ->delimiter(',')
      ->expected(3);
  add_outputs(us, o, "Image", "Probe");

  auto* mock = calib->add_subcommand(
      "mock-probe",
      "probe frame from three pointer-touched points: origin, on +x, in the xy plane");
  mock->add_option("--points", o.points, "CSV with three rows x,y,z [mm]: origin, +x, +y")
      ->required();
  add_outputs(mock, o, "MockProbe", "Reference");

  auto* he = calib->add_subcommand(
      "hand-eye", "AX = XB: the tracker (camera) on the gripper from robot and tracker poses");
  he->add_option("--robot", o.robot, "robot poses T_base_gripper (CSV or SEQUENCE:FromToTo)")
      ->required();
  he->add_option("--tracker", o.tracker,
                 "tracker poses T_camera_target of a fixed target (CSV or SEQUENCE:FromToTo)")
      ->required();
  he->add_option("--method", o.method, "tsai, park, daniilidis or refined")->capture_default_str();
  he->add_option("--max-dt", o.max_dt_s, "pairing tolerance of the two series [s]")
      ->capture_default_str();
  add_outputs(he, o, "Camera", "Gripper");

  auto* marker = calib->add_subcommand(
      "marker", "AX = YB: marker-to-wrist T_W^M and image-to-robot T_R^I (servoing paper eq. 1)");
  marker->add_option("--robot", o.robot, "wrist poses T_robot_wrist (CSV or SEQUENCE:FromToTo)")
      ->required();
  marker->add_option("--image", o.tracker, "marker poses T_image_marker (CSV or SEQUENCE:...)")
      ->required();
  marker->add_option("--max-dt", o.max_dt_s, "pairing tolerance of the two series [s]")
      ->capture_default_str();
  add_outputs(marker, o, "", "");

  auto* port = calib->add_subcommand(
      "port", "the port (fulcrum) from tracked shaft lines: the point nearest to all of them");
  port->add_option("--lines", o.lines, "CSV: point x,y,z and direction dx,dy,dz per line")
      ->required();
  add_outputs(port, o, "", "");

  auto* ept = calib->add_subcommand("ept", "sub-sample peak of an energy profile (EPT alignment)");
  ept->add_option("--profile", o.profile, "CSV: position [mm], energy")->required();
  ept->add_option("--fit", o.fit, "gaussian or parabolic")->capture_default_str();
  add_outputs(ept, o, "", "");

  auto* chain = calib->add_subcommand(
      "chain-error",
      "error budget of a chain of transforms: covariance propagation and Monte "
      "Carlo, each link's share");
  chain->add_option("--chain", o.chain, "chain YAML (docs/calibration.md)")->required();
  chain->add_option("--point", o.target, "point x,y,z [mm] in the chain's first frame")
      ->delimiter(',')
      ->expected(3);
  chain->add_option("--samples", o.samples, "Monte Carlo samples")->capture_default_str();
  chain->add_option("--seed", o.seed, "Monte Carlo seed")->capture_default_str();
  add_outputs(chain, o, "", "");

  for (CLI::App* c : {pivot, reg, us, mock, he, marker, port, ept, chain}) {
    c->callback([&o, c] { o.command = c->get_name(); });
  }
  return calib;
}

int run_calib(const CalibOptions& o) {
  if (o.command == "pivot") return run_calib_pivot(o);
  if (o.command == "register") return run_calib_register(o);
  if (o.command == "us-pointer") return run_calib_us_pointer(o);
  if (o.command == "mock-probe") return run_calib_mock_probe(o);
  if (o.command == "hand-eye") return run_calib_hand_eye(o);
  if (o.command == "marker") return run_calib_marker(o);
  if (o.command == "port") return run_calib_port(o);
  if (o.command == "ept") return run_calib_ept(o);
  if (o.command == "chain-error") return run_calib_chain_error(o);
  return 2;
}

}  // namespace sonoservo::host
