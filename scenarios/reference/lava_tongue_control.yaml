# Control run for lava_tongue_rollbias: identical, without the mount misalignment.
# The multibeam at its default physical level; CI runs lava_tongue_control_short.
schema_version: 1
random_seed: 5
name: lava_tongue_control
description: "Control run of lava_tongue_rollbias: the same survey without the roll misalignment (full)."
duration_s: 6000.0
world:
  objects:
    - name: lava
      seabed:
        extent_m: [260.0, 260.0]
        resolution_m: 0.5
        depth_m: 40.0
        relief_m: 0.8
        random_pockmarks: 0
        boulders: 40
        cliff: false
        lava_ridge: true
        ridge_start_m: [-100.0, -10.0]
        ridge_azimuth_deg: 10.0
        ridge_length_m: 200.0
        ridge_width_m: 25.0
        ridge_height_m: 4.0
mission:
  type: lawnmower
  vertical_mode: altitude
  altitude_m: 12.0
  speed_mps: 0.8
  start: {translation_m: [-60.0, -60.0, 25.0], rpy_deg: [0.0, 0.0, 0.0]}
  lawnmower: {origin_m: [-60.0, -60.0], line_heading_deg: 0.0, line_length_m: 120.0, line_spacing_m: 15.0,
              line_count: 9, passes: crossing}
sensors:
  dvl: {velocity_sigma_mps: 0.004, beam_bias_sigma_mps: 0.002, scale_factor_sigma: 0.003}
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  mbes:
    X_BS_error: {rpy_deg: [0.0, 0.0, 0.0]}
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
expect:
  # measured at this seed: ATE 1.237 -> 0.325 m, map-to-truth 0.0746 -> 0.0369 m, CBEE 0.934 -> 0.911,
  # #Cells 153.9 k -> 140.2 k
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.5}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.7}
  - {metric: slam.cbee, below_ratio_of: dr.cbee, ratio: 0.99}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 0.95}
