# cliff_survey, the full variant for users: repeated lawnmower lines across a 3 m seabed step (cliff) with
# the multibeam at its default physical level; the footprint bias of the outer beams on the steep face and the
# DR drift show up at the cliff edge. CI runs cliff_survey_short.
schema_version: 1
random_seed: 3
name: cliff_survey
description: "Repeated lawnmower across a 3 m seabed step, default physical multibeam (full)."
duration_s: 6000.0
world:
  objects:
    - name: cliff
      seabed:
        extent_m: [260.0, 260.0]
        resolution_m: 0.5
        depth_m: 30.0
        relief_m: 0.5
        random_pockmarks: 0
        boulders: 40
        cliff: true
        cliff_height_m: 3.0
        cliff_width_m: 1.0
        cliff_offset_m: 0.0
        cliff_azimuth_deg: 90.0
        lava_ridge: false
mission:
  type: lawnmower
  vertical_mode: depth
  depth_m: 20.0
  speed_mps: 0.8
  start: {translation_m: [-60.0, -60.0, 20.0], rpy_deg: [0.0, 0.0, 0.0]}
  lawnmower: {origin_m: [-60.0, -60.0], line_heading_deg: 0.0, line_length_m: 120.0, line_spacing_m: 15.0,
              line_count: 9, passes: repeated, repeat_count: 2}
sensors:
  dvl: {velocity_sigma_mps: 0.004, beam_bias_sigma_mps: 0.002, scale_factor_sigma: 0.003}
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  mbes:
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
expect:
  # measured at this seed: ATE 1.088 -> 0.367 m, map-to-truth 0.0385 -> 0.0346 m, CBEE 0.864 -> 0.828,
  # #Cells 133.3 k -> 127.4 k
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.5}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.95}
  - {metric: slam.cbee, below_ratio_of: dr.cbee, ratio: 0.98}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 0.98}
