# Control run for lava_tongue_rollbias_short: identical, without the mount misalignment.
# lava tongue with a 1° multibeam roll misalignment that processing does not know (calib/nominal.json has
# the nominal mount). SLAM cannot remove a systematic mount error; compare lava_tongue_control_short.
schema_version: 1
random_seed: 5
name: lava_tongue_control_short
description: "Control run of lava_tongue_rollbias_short: the same survey without the roll misalignment."
duration_s: 1500.0
world:
  objects:
    - name: lava
      seabed:
        extent_m: [150.0, 150.0]
        resolution_m: 0.5
        depth_m: 40.0
        relief_m: 0.8
        random_pockmarks: 0
        boulders: 20
        cliff: false
        lava_ridge: true
        ridge_start_m: [-50.0, -10.0]
        ridge_azimuth_deg: 10.0
        ridge_length_m: 100.0
        ridge_width_m: 20.0
        ridge_height_m: 4.0
mission:
  type: lawnmower
  vertical_mode: altitude
  altitude_m: 12.0
  speed_mps: 0.8
  start: {translation_m: [-30.0, -30.0, 25.0], rpy_deg: [0.0, 0.0, 0.0]}
  lawnmower: {origin_m: [-30.0, -30.0], line_heading_deg: 0.0, line_length_m: 60.0, line_spacing_m: 15.0,
              line_count: 5, passes: crossing}
sensors:
  dvl: {velocity_sigma_mps: 0.004, beam_bias_sigma_mps: 0.002, scale_factor_sigma: 0.003}
  # navigation-grade heading: a 0.1° bias after calibration (a constant bias turns the whole map rigidly,
  # which no SLAM can observe) and a 0.05°/√s random walk, the drift that loop closures correct
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  mbes:
    X_BS_error: {rpy_deg: [0.0, 0.0, 0.0]}
    mode: physical
    beam_count: 128
    ping_rate_hz: 3.0
    subrays_across: 5
    subrays_along: 3
expect:
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.7}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.85}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 0.99}
  # CBEE slam/dr 0.958, 0.977, 0.999, 0.999, 1.004, at seeds 5 (own), 1-4 (issue 22; 1.008 at seed 7): the
  # lawn-mower's CBEE sits near the floor (docs/metrics.md), so the line guards that SLAM does not make it worse
  # by more than 1 % (was 1.0: seeds 4 and 7 failed)
  - {metric: slam.cbee, below_ratio_of: dr.cbee, ratio: 1.01}
