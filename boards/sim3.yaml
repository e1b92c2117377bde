# sim3 — a small simulated Cartesian robot: three prismatic axes x, y, z on ball screws.
#
# It has no hardware: it runs on the in-process simulated joints (bus: sim) and is the board for
# bring-up, integration tests and demos. Its workspace, home and view poses are those of the
# stand-in point robot (firmware/src/app/point_controller.hpp), so the two behave alike.
#
# Units: lengths mm, angles rad, joint values in the joint's unit (mm here), velocity mm/s,
# acceleration mm/s², effort N, times as the key says (_us, _ms). Every value here is a design
# choice for a plausible small stage, not a measurement.

name: sim3
id: 1                  # announced in WELCOME.board_id; unique per board file
bus: sim
period_us: 1000        # 1 kHz control loop

kinematics:
  type: cartesian3     # joint i moves the tool along base axis i; tool point = (q0, q1, q2)
  tool_mm: [0, 0, 0]

# Each axis: 5 mm lead screw (gear_ratio = 2π/5 rad of motor per mm), 4096-count motor encoder
# → 5/4096 = 0.0012 mm per count. Position drives (cyclic synchronous position).
joints:
  - name: x
    type: prismatic
    range: {min: -160, max: 160}            # mm; 10 mm beyond the workspace box
    limits: {velocity: 200, acceleration: 2000, effort: 200, following_error: 2.0}
    gear_ratio: 1.2566370614359172          # rad/mm = 2π / 5 mm lead
    encoder_counts_per_rev: 4096
    node_id: 1
    drive: {mode: position}
    sim: {inertia: 2.0, viscous: 0.01, coulomb: 4.0, stiction: 5.0, effort_max: 250,
          position_loop_hz: 40}             # kg, N·s/mm, N, N, N, Hz
  - name: y
    type: prismatic
    range: {min: -160, max: 160}
    limits: {velocity: 200, acceleration: 2000, effort: 200, following_error: 2.0}
    gear_ratio: 1.2566370614359172
    encoder_counts_per_rev: 4096
    node_id: 2
    drive: {mode: position}
    sim: {inertia: 1.5, viscous: 0.01, coulomb: 4.0, stiction: 5.0, effort_max: 250,
          position_loop_hz: 40}
  - name: z
    type: prismatic
    range: {min: 10, max: 260}
    limits: {velocity: 150, acceleration: 1500, effort: 200, following_error: 2.0}
    gear_ratio: 1.2566370614359172
    encoder_counts_per_rev: 4096
    node_id: 3
    drive: {mode: position}
    sim: {inertia: 1.0, viscous: 0.01, coulomb: 4.0, stiction: 5.0, effort_max: 250,
          position_loop_hz: 40}             # the simulation has no gravity

workspace:                 # where the tool point may go, base frame, mm
  shape: box
  min_mm: [-150, -150, 20]
  max_mm: [150, 150, 250]
  reaction: hold           # a goal outside: refuse it and hold

poses:                     # joint values (mm)
  home: [0, 0, 100]
  view: [0, -50, 150]

path:                      # Cartesian path generation limits
  v_max_mm_s: 80
  a_max_mm_s2: 1000
  j_max_mm_s3: 10000

safety:
  cartesian_speed_max_mm_s: 120    # tool point speed, hard limit (path v_max is below it)
  goal_step_max_mm: 50             # largest accepted jump between successive goals
  # force_threshold_n: no force sensing on a simulated stage

watchdogs:                 # the protocol's defaults (docs/protocol.md §5)
  host_hold_ms: 100
  host_stop_ms: 500
  goal_stale_ms: 500
  drive_heartbeat_ms: 20

overrun:
  max_consecutive: 3       # this many missed deadlines in a row → controlled stop
