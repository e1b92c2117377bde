# A 6-joint serial arm described only by standard Denavit–Hartenberg parameters (PUMA 560
# geometry, as published by Corke and Armstrong-Hélouvry), to show that a lab adds a robot with
# a board file and no code: kinematics.type serial_dh, inverse kinematics by damped least
# squares. Drives, limits and simulation parameters are plausible guesses, not measured.
# Units: mm, rad, s; effort N·m.
name: puma560
id: 4
bus: sim
period_us: 1000
kinematics:
  type: serial_dh
  dh:
    - {a_mm: 0, alpha_rad: 1.5707963267948966, d_mm: 0, theta_rad: 0}
    - {a_mm: 431.8, alpha_rad: 0, d_mm: 0, theta_rad: 0}
    - {a_mm: 20.32, alpha_rad: -1.5707963267948966, d_mm: 150.05, theta_rad: 0}
    - {a_mm: 0, alpha_rad: 1.5707963267948966, d_mm: 431.8, theta_rad: 0}
    - {a_mm: 0, alpha_rad: -1.5707963267948966, d_mm: 0, theta_rad: 0}
    - {a_mm: 0, alpha_rad: 0, d_mm: 0, theta_rad: 0}
  tool_mm: [0, 0, 100]    # tool point 100 mm beyond the flange
joints:
  - name: waist
    type: revolute
    range: {min: -2.8, max: 2.8}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 1
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
  - name: shoulder
    type: revolute
    range: {min: -3.9, max: 0.8}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 2
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
  - name: elbow
    type: revolute
    range: {min: -0.8, max: 3.9}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 3
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
  - name: wrist_roll
    type: revolute
    range: {min: -2.5, max: 2.5}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 4
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
  - name: wrist_pitch
    type: revolute
    range: {min: -1.7, max: 1.7}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 5
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
  - name: flange
    type: revolute
    range: {min: -3.0, max: 3.0}
    limits: {velocity: 2.0, acceleration: 20, effort: 100, following_error: 0.02}
    gear_ratio: 60
    encoder_counts_per_rev: 4096
    node_id: 6
    drive: {mode: position}
    sim: {inertia: 0.5, viscous: 0.5, coulomb: 1.0, stiction: 1.2, effort_max: 120,
          position_loop_hz: 30}
workspace:               # a box around the working pose, base frame, mm
  shape: box
  min_mm: [-250, -300, -120]
  max_mm: [60, 0, 160]
  reaction: hold
poses:
  home: [0, -0.8, 1.6, 0, 0.8, 0]     # tool at about (-95, -150, 3) mm
  view: [0.3, -0.6, 1.4, 0, 0.7, 0]   # tool at about (7, -155, 79) mm
path:
  v_max_mm_s: 100
  a_max_mm_s2: 1000
  j_max_mm_s3: 10000
safety:
  cartesian_speed_max_mm_s: 150
  goal_step_max_mm: 50
watchdogs:
  host_hold_ms: 100
  host_stop_ms: 500
  goal_stale_ms: 500
  drive_heartbeat_ms: 20
overrun:
  max_consecutive: 3
