# rock_orbits (thesis Ch.7, Porto Pim-like), the full variant for users: three turns around a 40 × 20 m rock
# mound with a step on one side, the multibeam down-looking at its default physical level (the thesis's
# pan-and-tilt unit was broken there). CI runs rock_orbits_short.
schema_version: 1
random_seed: 13
name: rock_orbits
description: "Three orbits around a 40 x 20 m rock with a step on one side, down-looking multibeam (full)."
duration_s: 3000.0
world:
  objects:
    - name: rock
      seabed:
        extent_m: [120.0, 120.0]
        resolution_m: 0.25
        depth_m: 25.0
        relief_m: 0.4
        random_pockmarks: 0
        boulders: 20
        cliff: true
        cliff_height_m: 2.0
        cliff_width_m: 1.0
        cliff_offset_m: 12.0
        cliff_azimuth_deg: 0.0
        lava_ridge: true
        ridge_start_m: [-20.0, 0.0]
        ridge_azimuth_deg: 0.0
        ridge_length_m: 40.0
        ridge_width_m: 20.0
        ridge_height_m: 6.0
        ridge_meander_m: 1.0
mission:
  type: orbit
  vertical_mode: depth
  depth_m: 16.0
  speed_mps: 0.5
  start: {translation_m: [-22.0, 0.0, 16.0], rpy_deg: [0.0, 0.0, -90.0]}  # on the circle, along its tangent
  orbit: {center_m: [0.0, 0.0], radius_m: 22.0, laps: 3.0, stop_angles_deg: [], stop_duration_s: 0.0,
          heading: along_track}  # bow along the circle: the across-track swath covers the rock
sensors:
  dvl: {velocity_sigma_mps: 0.004, beam_bias_sigma_mps: 0.002, scale_factor_sigma: 0.003}
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  mbes:
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
    max_range_m: 40.0
expect:
  # measured at this seed: ATE 0.601 -> 0.306 m, map-to-truth 0.094 -> 0.052 m, CBEE 0.741 -> 0.711,
  # #Cells 28.9 k -> 26.7 k (thesis Table 7.1, Porto Pim 3: CBEE -8.5 %, #Cells -4.6 %)
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.8}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.8}
  - {metric: slam.cbee, below_ratio_of: dr.cbee, ratio: 0.98}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 0.98}
