# lava_tongue_rollbias (thesis Ch.2 §5, Santorini-like), the full variant for users: a down-looking survey
# over a lava tongue with a 1° multibeam roll misalignment that processing does not know (calib/nominal.json
# has the nominal mount). SLAM cannot remove a systematic mount error; compare lava_tongue_control.
# The multibeam at its default physical level; CI runs lava_tongue_rollbias_short.
schema_version: 1
random_seed: 5
name: lava_tongue_rollbias
description: "Down-looking survey over a lava tongue with an unknown 1 deg multibeam roll misalignment (full)."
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
    X_BS_error: {rpy_deg: [1.0, 0.0, 0.0]}
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
expect:
  # measured at this seed: 1 of 118 registrations accepted (the misaligned swaths do not register
  # consistently); ATE 1.237 -> 1.184 m, map-to-truth 0.190 -> 0.187 m (the control run: 0.325 m, 0.037 m)
  - {metric: dr.map_to_truth_mean_m, above: 0.12}
  - {metric: slam.map_to_truth_mean_m, above: 0.12}
