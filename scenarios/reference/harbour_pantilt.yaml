# harbour_pantilt (thesis Ch.7 §7.1, Sant Feliu-like), the full variant for users: the multibeam on a
# pan-and-tilt unit sweeping from down- to forward-looking while the vehicle flies 1.5 laps of a larger
# zero-shaped loop in front of a harbour corner with a breakwater; one submap per sweep; a USBL gives absolute
# fixes. The multibeam at its default physical level. 3D: no CBEE. CI runs harbour_pantilt_short.
schema_version: 1
random_seed: 11
name: harbour_pantilt
description: "Pan-and-tilt multibeam, 1.5 laps of a zero-shaped loop along a harbour corner, USBL (full)."
duration_s: 6000.0
world:
  objects:
    - name: harbour
      harbour: {quay_length_m: 120.0, return_length_m: 60.0, depth_at_wall_m: 10.0, seabed_slope_deg: 3.0,
                seabed_extent_m: 90.0, blocks: 24, breakwater: true}
mission:
  type: zero_loop
  vertical_mode: depth
  depth_m: 4.0
  speed_mps: 0.5
  start: {translation_m: [10.0, 9.0, 4.0], rpy_deg: [0.0, 0.0, 0.0]}
  zero_loop: {center_m: [48.0, 19.0], heading_deg: 0.0, straight_length_m: 70.0, width_m: 20.0, laps: 1.5}
sensors:
  dvl: {velocity_sigma_mps: 0.004, beam_bias_sigma_mps: 0.002, scale_factor_sigma: 0.003}
  # 0.1° heading bias, 0.05°/√s random walk (as the 2.5D scenarios): over this larger loop the laps drift
  # apart by about the thesis's 1.33 m (Ch.7 §7.1); the short variant's smaller loop needs 0.15°/√s for it
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  usbl: {transceiver_W_m: [60.0, 45.0, 1.0]}
  mbes:
    X_BS: {translation_m: [0.6, 0.0, 0.3], rpy_deg: [0.0, 0.0, 0.0]}
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
    max_range_m: 50.0
    pan_tilt: {enabled: true, tilt_min_deg: 0.0, tilt_max_deg: 60.0, tilt_speed_deg_s: 3.0}
expect:
  # measured at this seed: DR ATE 0.96 m -> SLAM 0.45 m (USBL-aided 0.32 m); the wall 1.45 m thick in the DR
  # map (thesis: 1.33 m), 0.13 m in the SLAM map; map-to-truth 0.057 -> 0.020 m; #Cells 28.1 k -> 25.4 k
  - {metric: dr.wall_thickness_m, above: 1.0}
  - {metric: slam.wall_thickness_m, below_ratio_of: dr.wall_thickness_m, ratio: 0.3}
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.6}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.5}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 0.95}
