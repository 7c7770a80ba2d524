# trackgrasp — the default scenario: the paper's experiment (Allen et al., IEEE T-RA 9(2), 1993):
# the oval track, the train at 20 cm/s, 256 x 256 frames, the 15-cycle vision latency, the
# 100 ms look-ahead, the 20 ms trajectory period. `trackgrasp sim` runs it (built in as
# `--scenario default`: this file is compiled into the binary).
#
# Every field is optional: a missing field takes the default written here, so this file
# doubles as the reference for the schema. Unknown keys, wrong types, non-finite numbers and
# out-of-range values are errors naming the file and the dotted key (world.track.radius_m).
# Units are in the key names (_m metres, _rad radians, _s seconds, _mps metres per second).
#
# Frames (world/include/trackgrasp/world/world.hpp): W has its origin in the plane of the
# table surface, directly below the robot's axis 1, z up, x from the robot towards the track.
# S is the PUMA 560's shoulder (DH base) frame.

world:
  # The shoulder in W. 0.31 m above the table puts the rail top (0.01 m) 0.30 m below the
  # shoulder: with the 0.15 m gripper pointing down the wrist centre is then 0.10-0.15 m below
  # the shoulder, where PUMA560.md shows the whole track in reach. The pedestal's foot
  # (0.672 m below the shoulder) is at z = -0.362, on a floor beside the table.
  X_WS:
    p_m: [0.0, 0.0, 0.31]
    rpy_rad: [0.0, 0.0, 0.0]     # R = Rz(yaw) Ry(pitch) Rx(roll); none: q1 = 0 points along W x
  gripper_length_m: 0.15         # T6 (wrist centre) to the jaw tips along the approach axis

  table:                         # a horizontal rectangle; its surface is z = centre_W z
    size_x_m: 1.3
    size_y_m: 1.6
    centre_W: [0.9, 0.0, 0.0]    # metres: spans x 0.25..1.55 (the robot stands off its near edge)
    texture_seed: 7              # deterministic procedural texture (gradients everywhere)

  track:                         # a stadium: two straights and two half circles, 0.6 m x 0.3 m
    straight_m: 0.3
    radius_m: 0.15
    centre_W: [0.58, 0.0, 0.01]  # metres: 0.58 m from axis 1; z = rail top, 0.01 m above the table
    yaw_rad: 0.17453292519943295 # 10 deg: the paper's track, "slightly rotated in the plane"
    long_axis_yaw0_rad: 1.5707963267948966  # 90 deg: long axis perpendicular to the robot's line
    # Arc length s = 0 is the start of the first straight (the one far from the robot);
    # s grows counter-clockwise seen from above.

  train:                         # the locomotive, a box with a procedural texture
    length_m: 0.18
    width_m: 0.05
    height_m: 0.06
    s0_m: 0.0                    # arc length of the train's centre at t = 0
    texture_seed: 3
    speed:
      # Piecewise-linear speed over time, held before the first and after the last knot.
      # t_s: seconds, strictly increasing, rounded to ticks of 1/6,000,000 s; v_mps may be
      # negative (the train backs up, still facing +s). A ramp through zero is a reversal, e.g.
      #   knots: [{t_s: 0.0, v_mps: 0.2}, {t_s: 4.0, v_mps: 0.2}, {t_s: 5.0, v_mps: -0.2}]
      knots:
        - {t_s: 0.0, v_mps: 0.2}   # 20 cm/s, inside the paper's 10-30 cm/s

  light:
    p_W: [0.2, -0.6, 2.0]        # metres: a point light; the train's shadow falls on the table
    ambient: 0.35                # fractions of full brightness, each in [0, 1]
    diffuse: 0.65

# The renderer (render/): image size, GL backend, sensor effects, and the arm's fixed pose for
# `trackgrasp render` (a hover pose: tool pointing down, jaw tips 0.12 m over the near straight).
render:
  width_px: 256
  height_px: 256
  gl: osmesa                 # or egl (surfaceless): OSMesa is gone from Mesa 25.1 on
  msaa_samples: 0            # 4: anti-aliased edges, ~2.5x slower
  distort: false             # true: apply each camera's D to the rendered frames
  near_m: 0.05
  far_m: 20.0
  noise_sigma_grey: 2.0      # Gaussian pixel noise, grey levels
  gain_flicker: 0.01         # per-frame gain, relative σ
  seed: 1
  arm_q_rad: [0.293639056089305, 1.00721416766597, -3.68361112235631, 0.0, -0.465195698899457, -1.45169019590507]
  jaw_opening_m: 0.09

# cameras: absent = the default rig (two cameras 1.58 m from the track centre, 1.0 m baseline,
# fx 300 px, 256 x 256). Give a rig file instead:
#   cameras:
#     rig_file: rig.yml
# or a ROS camera_info pair with OpenCV's extrinsics.yml (what calibrate/render write beside a rig):
#   cameras:
#     camera_info: [rig.left.yaml, rig.right.yaml]
#     extrinsics: rig.extrinsics.yml
#     X_WC0: [16 numbers, row by row]   # optional; default identity (camera 0 = world frame)
# or each camera: camera0/camera1: {K: [fx,fy,cx,cy], D: [...], eye_W: [...], target_W: [...], up_W: [...]}

# The arm side (control/control_config.hpp; every value here is the default).
control:
  link:                        # host → trajectory generator serial line, 8N1
    baud: 38400                # a 46-byte packet takes 11.98 ms
    latency_s: 0.0
    jitter_s: 0.0
    drop_probability: 0.0
    corrupt_probability: 0.0
    seed: 1
  trajectory:                  # the trajectory generator's task
    period_s: 0.02             # 20 ms; 0.03 is the other 1993 option
    # host_horizon_s: a packet's position is for capture + this. `trackgrasp sim` derives it
    # (sim.latency_cycles / 60 + sim.lookahead_s = 0.35 s) and refuses a value here;
    # `trackgrasp arm` reads it (default 0.35).
    abg_theta: 0.5             # α-β-γ fading memory, over packet positions
    max_extrapolation_s: 0.5   # then the estimate is stale and the schema holds
    heading_alpha: 0.15        # heading smoothing over packets, (0, 1]; 1: the packet's as is
    tool_max_speed_mps: 0.5    # the tool point between planner and IK (tool_shaper.hpp)
    tool_max_accel_mps2: 1.5   # 0: targets go to the IK unshaped
    tool_braking_fraction: 0.8
    tool_joint_fraction: 0.8   # of joints 1-3's speed/acceleration limits the shaped motion may use
  servo:                       # PD per joint with the speed/acceleration limits
    step_us: 1000              # 1 kHz
    natural_frequency_radps: 25
    damping_ratio: 1.0
    braking_fraction: 0.8
    max_extrapolation_s: 0.1
  gripper:
    open_width_m: 0.09
    closing_time_s: 0.15       # also the schema's GRASP duration
  grasp:                       # the motor programs (docs/grasp_schema.md)
    safety_height_m: 0.08
    grasp_height_m: 0.03
    stable_residual_m: 0.005
    stable_steps: 25
    settle_tolerance_m: 0.01
    abort_residual_m: 0.015
    abort_coast_s: 0.1             # ... or when the prediction runs this far past the newest setpoint
    intercept_s: 0.6
    profile: quintic
    abort_retreat_s: 0.2
    lift_height_m: 0.1
    lift_s: 0.5
    closed_loop_intercept: true   # false: the paper's open-loop INTERCEPT and GRASP
    settle_jaw_tolerance_rad: 0.17   # stable only with the jaws within this of the command
    approach_s: 0.5                  # drive to the first hover over this long (0: jump)
    park_until_stable: false         # true: hold the start pose until the predictions are
                                     #   stable and min_track_m is run, then approach
    min_track_m: 2.5                 # INTERCEPT only after the train ran this far (m): 1.6 laps
    q6_room_gate: true               # INTERCEPT only with q6 room for the turn (ours);
    q6_room_margin_rad: 0.3          #   false: the 1993 half turn at the limit, any time
    straight_curvature_1pm: 0        # > 0: plan the contact onto a straight (|curvature| <=
                                     #   this a lap earlier); 0: wherever (the paper's)
    straight_entry_s: 0              # the plan's contact at least this long into the straight
    close_jaw_tolerance_rad: 0       # > 0: close only once the measured jaws are within this
    close_wait_s: 0.3                #   of the command (and the tool within settle_tolerance_m);
                                     #   abort after waiting this long past the contact time
    consistency_lag_s: 0             # > 0: stable / close only while the latest prediction
    consistency_heading_rad: 0.05    #   agrees with the one held this long ago (heading, and
    consistency_m: 0.005             #   position across it); 0: off

# The closed loop (`trackgrasp sim`; sim/include/trackgrasp/sim/scenario.hpp).
sim:
  mode: model                  # model: the train's centre projected into both cameras + noise;
                               # perfect: the truth after the latency (the arm alone)
  duration_s: 30
  seed: 1                      # mixed into every random source: pixel noise, link, sensor
  latency_cycles: 15           # capture → centroid: the PIPE's 0.25 s
  lookahead_s: 0.1             # the paper's 100 ms beyond the compensated delays
  pixel_noise_px: 0.5          # model: σ per image axis of each centroid
  filter: best                 # abg, cv, ca, ctrv, imm, paper, local, best (docs/tracking.md)
  filter_params: {}            # NAME: number (trackgrasp filter --help lists them)
  dropouts: []                 # occlusions: [{start_s: 10, duration_s: 0.5, camera: both}]
  gate_m: 0.05                 # validation gate: XY distance from the filter's prediction (0: none)
  ray_gap_max_m: 0.02          # epipolar gate: the two centroids' rays at most this far apart (0: none)
  hold_altitude: true          # packets carry no vertical speed (the train runs on the table)
  altitude: filtered           # filtered: the filter's height; track: the rail top (world.track
                               # z), better for the render mode (docs/render_vision.md)
  warmup_measurements: 30      # measurements before the first packet (the arm holds still)
  arm_coast_m: 0               # skip measurements while the tool is this near the filtered
                               # train (m, horizontally; 0: none): the arm in the train's image
  start_tool_W: null           # the start pose's tool point [x, y, z] (m, W); null: hovering
                               # over the train's start
  start_q6: most_room          # the start's wrist turn: most_room, the jaw-across q6 + kπ
                               # highest in its range (the most room for a train that turns the
                               # jaws counter-clockwise); mid_range, the one nearest q6's middle
                               # (room both ways, for a path that may turn either way)
  host_calibration:            # the host's own rig (with oracle.true_rig: false; docs/host.md):
    views: 15                  #   chessboards rendered in the air through the true cameras
    square_m: 0.06             #   with the cameras' sensor model; 9 x 6 inner corners
    reference_square_m: 0.08   #   the board laid on the table that defines W
    seed: 2024                 #   the boards' poses
    reference_corner_W: null   #   its corner 0 (m, W); null: centred on the track, on the table

# The render mode's vision (sim.mode: render; sim/include/trackgrasp/sim/render_vision.hpp,
# docs/render_vision.md). Only read in that mode.
vision:
  sensor: {noise_sigma_grey: 1, gain_flicker: 0.002, seed: 1}
  pipe: {profile: pipe1993, smooth: 5x5, border: replicate, temporal: I0-I2,
         gradient_shift: 2, lut_gain: 32, threshold: 8, it_floor: 3}
  backend: fused               # scalar | simd | fused
  ego_threshold_grey: 3        # oracle.ego_render's mask: on the 5x5-smoothed difference
                               # (the PIPE's it_floor: 3)
  ego_dilate_px: 3
  window_radius_m: 0.12        # search window around the prediction (0: none)
  window_half_length_m: 0.1
  min_pixels: 30               # fewer moving pixels in a camera: no measurement

# What the host is handed beyond what a real hand-eye system knows (DESIGN §10; docs/host.md,
# "Oracles"). Every oracle that is on is listed in summary.json ("oracles").
oracle:
  true_rig: auto               # true: the host triangulates with the simulator's true cameras;
                               # false: with the rig it calibrates itself (sim.host_calibration);
                               # auto: false in the render mode, true in the model mode
  ego_render: false            # render mode: the ego-motion mask renders the true scene without
                               # the train (the simulator's renderer) and drops the pixels where
                               # that image changes (the arm and its shadow)
  bias_synthesis: false        # render mode: after sim.bias_calibrate_after_m tracked, a
                               # synthetic lap through the simulator's renderer maps the rendered
                               # point's error per place; the host subtracts it
