#!/usr/bin/env python3
"""Compare `sonoservo calib hand-eye` with OpenCV's cv2.calibrateHandEye on synthetic data.

Eye-in-hand (seed 001 §3.6: the tracker rides on the end effector and looks at a fixed marker):
T_base_target = T_base_gripper[i] X T_camera_target[i] with X = T_gripper_camera unknown.
Each trial draws a scene with a fixed seed (numpy default_rng(seed + trial)): a camera on the
gripper looks at the target from 350-450 mm, its orientation varying by up to --max-deg about
random axes and its position by +-50 mm; noise (3D RMS) is added to the measured rotation
(right perturbation) and position of both pose streams. It is the model of
tests/host/calib/test_hand_eye.cpp (same distributions, not the same random numbers).

Needs numpy and cv2 (Debian: python3-opencv; run with /usr/bin/python3 if another python3
comes first on PATH). Neither is a dependency of the build.

  scripts/compare_hand_eye_opencv.py --opencv-only            # OpenCV's five methods only
  scripts/compare_hand_eye_opencv.py --bin build/bin/sonoservo # plus sonoservo's methods

The sonoservo invocation is one function, run_sonoservo(); adjust it there if the CLI changes.
"""

import argparse
import math
import os
import re
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import cv2
except ImportError as e:  # pragma: no cover
    sys.exit(f"compare_hand_eye_opencv: needs numpy and cv2 ({e}); try /usr/bin/python3")

OPENCV_METHODS = {
    "opencv-tsai": cv2.CALIB_HAND_EYE_TSAI,
    "opencv-park": cv2.CALIB_HAND_EYE_PARK,
    "opencv-horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "opencv-andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "opencv-daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
# Table name -> the CLI's --method value.
SONOSERVO_METHODS = {"sonoservo-tsai": "tsai", "sonoservo-park": "park",
                     "sonoservo-daniilidis": "daniilidis", "sonoservo-refined": "refined"}


# --- geometry ------------------------------------------------------------------------------

def exp_so3(w):
    """Rotation matrix of a rotation vector [rad] (Rodrigues)."""
    angle = float(np.linalg.norm(w))
    if angle < 1e-15:
        return np.eye(3)
    k = np.asarray(w) / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def make_iso(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def inv_iso(m):
    r = m[:3, :3]
    return make_iso(r.T, -r.T @ m[:3, 3])


def rotation_error_deg(r_est, r_true):
    c = (np.trace(r_est.T @ r_true) - 1.0) / 2.0
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def random_unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_rotation(rng, max_deg):
    return exp_so3(random_unit(rng) * rng.uniform(0.0, math.radians(max_deg)))


def gaussian3(rng, rms3d):
    return rng.normal(0.0, rms3d / math.sqrt(3.0), size=3)


# --- synthetic scene ------------------------------------------------------------------------

def make_scene(rng, poses, max_deg, noise):
    """Returns (X = T_gripper_camera, [T_base_gripper], [T_camera_target]), noisy, mm."""
    u = lambda: rng.uniform(-1.0, 1.0, size=3)
    x = make_iso(random_rotation(rng, 180.0), u() * 300.0)
    y = make_iso(random_rotation(rng, 180.0),
                 np.array([800.0, 0.0, 300.0]) + 100.0 * np.array([*rng.uniform(-1, 1, 2), 0]))
    r0 = y[:3, :3] @ exp_so3([math.pi, 0.0, 0.0])  # camera faces the target
    base_gripper, camera_target = [], []
    for _ in range(poses):
        rc = r0 @ random_rotation(rng, max_deg)
        dist = 400.0 + 50.0 * rng.uniform(-1.0, 1.0)
        tc = y[:3, 3] - rc @ np.array([0.0, 0.0, dist]) + 50.0 * u()
        base_camera = make_iso(rc, tc)
        a = base_camera @ inv_iso(x)
        b = inv_iso(base_camera) @ y
        base_gripper.append(make_iso(a[:3, :3] @ exp_so3(gaussian3(rng, math.radians(noise["robot_deg"]))),
                                     a[:3, 3] + gaussian3(rng, noise["robot_mm"])))
        camera_target.append(make_iso(b[:3, :3] @ exp_so3(gaussian3(rng, math.radians(noise["tracker_deg"]))),
                                      b[:3, 3] + gaussian3(rng, noise["tracker_mm"])))
    return x, base_gripper, camera_target


def write_pose_csv(path, poses, period_s=0.1):
    """One row per pose: t_s, then the top 3x4 of the matrix row-major (mm)."""
    with open(path, "w", encoding="ascii") as f:
        f.write("t_s," + ",".join(f"m{r}{c}" for r in range(3) for c in range(4)) + "\n")
        for i, m in enumerate(poses):
            f.write(f"{i * period_s:.3f}," + ",".join(f"{v:.9g}" for v in m[:3, :].ravel()) + "\n")


# --- the two solvers ------------------------------------------------------------------------

def run_opencv(base_gripper, camera_target, method):
    """X = T_gripper_camera by cv2.calibrateHandEye (gripper->base, target->camera inputs)."""
    r, t = cv2.calibrateHandEye([m[:3, :3] for m in base_gripper],
                                [m[:3, 3].reshape(3, 1) for m in base_gripper],
                                [m[:3, :3] for m in camera_target],
                                [m[:3, 3].reshape(3, 1) for m in camera_target],
                                method=method)
    return make_iso(r, t.ravel())


def parse_result_yaml(path):
    """The first transform's 16 row-major numbers from `transforms: [{..., matrix: [...]}]`."""
    text = open(path, encoding="utf-8").read()
    try:
        import yaml  # optional
        doc = yaml.safe_load(text)
        return np.array(doc["transforms"][0]["matrix"], dtype=float).reshape(4, 4)
    except ImportError:
        pass
    m = re.search(r"matrix:\s*\[([^\]]*)\]", text)
    if not m:
        raise RuntimeError(f"{path}: no 'matrix: [...]' found")
    return np.array([float(v) for v in m.group(1).replace("\n", " ").split(",")]).reshape(4, 4)


def run_sonoservo(binary, workdir, base_gripper, camera_target, method):
    """X = T_gripper_camera from `BIN calib hand-eye` (the one place that knows the CLI)."""
    robot = os.path.join(workdir, "robot.csv")
    tracker = os.path.join(workdir, "tracker.csv")
    out = os.path.join(workdir, "result.yaml")
    write_pose_csv(robot, base_gripper)
    write_pose_csv(tracker, camera_target)
    cmd = [binary, "calib", "hand-eye", "--robot", robot, "--tracker", tracker,
           "--method", method, "--out", out]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return parse_result_yaml(out)


# --- main -----------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--poses", type=int, default=15)
    ap.add_argument("--max-deg", type=float, default=30.0, help="orientation spread [deg]")
    ap.add_argument("--seed", type=int, default=20261213)
    ap.add_argument("--tracker-mm", type=float, default=0.23, help="3D RMS [mm]")
    ap.add_argument("--tracker-deg", type=float, default=0.15, help="3D RMS [deg]")
    ap.add_argument("--robot-mm", type=float, default=0.05, help="3D RMS [mm]")
    ap.add_argument("--robot-deg", type=float, default=0.02, help="3D RMS [deg]")
    ap.add_argument("--bin", default="build/bin/sonoservo", help="the sonoservo executable")
    ap.add_argument("--opencv-only", action="store_true", help="skip sonoservo")
    ap.add_argument("--keep", help="write the last trial's CSV / YAML into this folder")
    args = ap.parse_args()

    noise = {"tracker_mm": args.tracker_mm, "tracker_deg": args.tracker_deg,
             "robot_mm": args.robot_mm, "robot_deg": args.robot_deg}
    methods = list(OPENCV_METHODS) + ([] if args.opencv_only else list(SONOSERVO_METHODS))
    errors = {m: [] for m in methods}
    workdir = args.keep or tempfile.mkdtemp(prefix="hand_eye_")
    os.makedirs(workdir, exist_ok=True)
    for trial in range(args.trials):
        rng = np.random.default_rng(args.seed + trial)
        x, bg, ct = make_scene(rng, args.poses, args.max_deg, noise)
        for m in methods:
            if m in OPENCV_METHODS:
                est = run_opencv(bg, ct, OPENCV_METHODS[m])
            else:
                est = run_sonoservo(args.bin, workdir, bg, ct, SONOSERVO_METHODS[m])
            errors[m].append((rotation_error_deg(est[:3, :3], x[:3, :3]),
                              float(np.linalg.norm(est[:3, 3] - x[:3, 3]))))

    print(f"seed {args.seed}, {args.trials} trials, {args.poses} poses, rotations up to "
          f"{args.max_deg:g} deg, tracker noise {args.tracker_mm:g} mm / {args.tracker_deg:g} deg, "
          f"robot {args.robot_mm:g} mm / {args.robot_deg:g} deg (3D RMS)")
    print(f"{'method':<21} {'mean[deg]':>10} {'rms[deg]':>10} {'mean[mm]':>10} {'rms[mm]':>10}")
    rows = {}
    for m in methods:
        e = np.array(errors[m])
        rows[m] = (e[:, 0].mean(), math.sqrt((e[:, 0] ** 2).mean()),
                   e[:, 1].mean(), math.sqrt((e[:, 1] ** 2).mean()))
        print(f"{m:<21} {rows[m][0]:10.4f} {rows[m][1]:10.4f} {rows[m][2]:10.4f} {rows[m][3]:10.4f}")
    best_r = min(rows[m][1] for m in OPENCV_METHODS)
    best_t = min(rows[m][3] for m in OPENCV_METHODS)
    print(f"best OpenCV: rms {best_r:.4f} deg, {best_t:.4f} mm")
    if not args.opencv_only:
        r = rows["sonoservo-refined"]
        ok = r[1] <= 1.02 * best_r and r[3] <= 1.02 * best_t
        print(f"sonoservo refined / best OpenCV: {r[1] / best_r:.2f} (rotation), "
              f"{r[3] / best_t:.2f} (translation): {'OK' if ok else 'WORSE'}")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
