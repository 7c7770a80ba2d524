render: {width_px: 64, height_px: 48, gl: egl, msaa_samples: 0, arm_q_rad: [0, -1, 1, 0, 0.5, 0]}
cameras:
  camera0: {K: [300, 300, 31.5, 23.5], D: [0.01, 0, 0, 0, 0], eye_W: [0.5, -1.5, 1], target_W: [0.58, 0, 0]}
  camera1: {K: [300, 300, 31.5, 23.5], eye_W: [1.5, -1, 1], target_W: [0.58, 0, 0], up_W: [0, 0, 1]}
sim: {mode: perfect, duration_s: 2, seed: 3, filter: abg, filter_params: {theta: 0.8}, dropouts: [{start_s: 0.5, duration_s: 0.2, camera: 0}]}
