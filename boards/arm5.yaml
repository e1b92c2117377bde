# arm5 — the 5-DOF arm of the probe-following report (Aalamifar, Khurana: "Enabling
# technologies for robot assisted ultrasound tomography", 2013; a ROBODOC): a SCARA-like arm
# carrying an end effector with a mock ultrasound probe and a MicronTracker camera.
#
# Report §3.3.1: link 1 rotation about z, link 2 rotation about z, link 3 translation along z,
# link 4 rotation about y, link 5 rotation about z; the roll axis is missing (5 DOF). §3.8: the
# arm moves only 250 mm along z. §3.7.2: a goal outside the predefined workspace stops all
# motion and returns to the workspace view pose; the robot's own force sensors turn it off
# above a threshold; a lost marker stops motion until it is seen again. §3.7.1: the menu has
# homing, workspace view, following, start-up, shut-down and stop.
#
# Units: lengths mm, angles rad, joint values rad (joints 1, 2, 4, 5) or mm (joint 3), velocity
# rad/s or mm/s, effort N·m or N, inertia kg·m² or kg, times as the key says.
#
# GUESSES, to be measured: every dimension below except the 250 mm z travel (the report gives
# no link lengths), joint ranges, gear ratios, encoders, inertias, friction, the drives' loop
# bandwidth, the force threshold, the home and view poses (the report's figures are lost) and
# the workspace box. The bus (CANopen, cyclic position) and node ids are placeholders: the real
# ROBODOC is driven through its own robot server.

name: arm5
id: 3
bus: canopen
period_us: 1000

# Standard DH, T = Rz(θ) Tz(d) Tx(a) Rx(α), joint variable added to θ (revolute) or d (prismatic).
# A SCARA (joints 1, 2 about vertical axes, joint 3 sliding along them) carrying a two-axis
# wrist whose axes meet at the wrist centre W (frame 3's origin): joint 4 pitches about the
# horizontal "y" axis (z3 after α3 = −π/2), joint 5 turns about the axis perpendicular to it and
# to the probe (α5 = −π/2: the probe axis z5 is not joint 5's axis, so joints 4 and 5 point the
# probe; roll about the probe is the DOF the report forgoes). The θ offsets make q = 0 the arm
# stretched along +x with the probe pointing straight down; q4 > 0 tilts the probe toward −x,
# q5 > 0 toward +y. This is the decoupled form the kinematics module solves in closed form.
kinematics:
  type: arm5
  dh:
    - {a_mm: 400, alpha_rad: 0, d_mm: 750, theta_rad: 0}        # 1 shoulder; column 750 high
    - {a_mm: 300, alpha_rad: 0, d_mm: 0, theta_rad: 0}          # 2 elbow
    - {a_mm: 0, alpha_rad: -1.5707963267948966, d_mm: 0, theta_rad: 0}    # 3 quill (z travel)
    - {a_mm: 0, alpha_rad: -1.5707963267948966, d_mm: 0,
       theta_rad: -1.5707963267948966}                          # 4 pitch about y
    - {a_mm: 0, alpha_rad: -1.5707963267948966, d_mm: 0,
       theta_rad: 1.5707963267948966}                           # 5 wrist tilt
  tool_mm: [0, 0, 270]    # probe tip on the probe axis: 150 mm W→flange + 120 mm mock probe

# Harmonic drives 100:1 on the arm joints, 50:1 on the wrist, a 10 mm-lead screw on the quill
# (gear_ratio 2π/10 rad/mm); 4096-count motor encoders. Position drives: each drive closes its
# own loop (the simulation emulates it with a PD at position_loop_hz).
joints:
  - name: shoulder
    type: revolute
    range: {min: -2.0, max: 2.0}                 # ±115°
    limits: {velocity: 1.0, acceleration: 5, effort: 150, following_error: 0.005}
    gear_ratio: 100
    encoder_counts_per_rev: 4096
    node_id: 1
    drive: {mode: position}
    sim: {inertia: 6.0, viscous: 2.0, coulomb: 5.0, stiction: 6.0, effort_max: 200,
          position_loop_hz: 20}
  - name: elbow
    type: revolute
    range: {min: -2.4, max: 2.4}                 # ±137°
    limits: {velocity: 1.0, acceleration: 5, effort: 80, following_error: 0.005}
    gear_ratio: 100
    encoder_counts_per_rev: 4096
    node_id: 2
    drive: {mode: position}
    sim: {inertia: 2.0, viscous: 1.0, coulomb: 3.0, stiction: 3.5, effort_max: 120,
          position_loop_hz: 20}
  - name: quill
    type: prismatic
    range: {min: -250, max: 0}                   # mm; report: 250 mm along z (0 = top)
    limits: {velocity: 100, acceleration: 500, effort: 400, following_error: 1.0}
    gear_ratio: 0.6283185307179586               # rad/mm = 2π / 10 mm lead
    encoder_counts_per_rev: 4096
    node_id: 3
    drive: {mode: position}
    sim: {inertia: 15.0, viscous: 0.05, coulomb: 30.0, stiction: 40.0, effort_max: 600,
          position_loop_hz: 20}                  # kg, N·s/mm, N; no gravity in the simulation
  - name: pitch
    type: revolute
    range: {min: -1.4, max: 1.4}                 # ±80°
    limits: {velocity: 1.5, acceleration: 10, effort: 20, following_error: 0.01}
    gear_ratio: 50
    encoder_counts_per_rev: 4096
    node_id: 4
    drive: {mode: position}
    sim: {inertia: 0.3, viscous: 0.2, coulomb: 1.0, stiction: 1.2, effort_max: 30,
          position_loop_hz: 20}
  - name: tilt
    type: revolute
    range: {min: -1.4, max: 1.4}                 # ±80°
    limits: {velocity: 1.5, acceleration: 10, effort: 10, following_error: 0.01}
    gear_ratio: 50
    encoder_counts_per_rev: 4096
    node_id: 5
    drive: {mode: position}
    sim: {inertia: 0.05, viscous: 0.05, coulomb: 0.5, stiction: 0.6, effort_max: 15,
          position_loop_hz: 20}

# The predefined workspace of the probe tip (report §3.7.2), in front of the arm around the
# cylindrical phantom (30 cm diameter, §3.2.2). With the probe pointing down the tip spans
# z 230…480 (quill travel) and a horizontal radius under 700 mm (stretched arm); every corner is
# reachable probe-down.
workspace:
  shape: box
  min_mm: [450, -200, 240]
  max_mm: [650, 200, 470]
  reaction: view_pose        # report: stop, return to the workspace view pose, leave following

poses:
  home: [-0.6, 1.2, -20, 0, 0]      # elbow bent, quill near the top, probe down: tip (577.7, −56.5, 460)
  view: [-0.5, 1.0, -80, 0, 0]      # camera over the phantom: tip (614.3, −47.9, 400)

path:
  v_max_mm_s: 50
  a_max_mm_s2: 200
  j_max_mm_s3: 2000

safety:
  cartesian_speed_max_mm_s: 100
  goal_step_max_mm: 30
  force_threshold_n: 40             # report: the arm's own force sensors trip above a threshold

watchdogs:
  host_hold_ms: 100                 # report: a lost marker → stop until it is seen again
  host_stop_ms: 500
  goal_stale_ms: 500
  drive_heartbeat_ms: 20            # CANopen heartbeat

overrun:
  max_consecutive: 3
