# Thesis Ch.5 (CIRS tank, Girona 500 with the laser scanner): an orbit with eight holds around a pipe-and-valve
# structure on the floor of a CIRS-like water tank (16 x 8 x 5 m; thesis Ch.5 §4, Ch.7 §7.2.2). The vehicle faces the
# structure (orbit heading towards_center) 3 m from its centre, 1.8-2.3 m horizontally from its edge and 2.5-3.5 m
# along the scanner's line of sight; it holds station at each stop (the thesis's zero-velocity control) for two
# scan periods, so one complete scan lies inside every hold (the scanner scans back to back; scans in transit are
# the motion-distorted ones). The laser scanner sits in the payload area looking forward 45 deg down.
#
# Scan setting (thesis-like, not chosen to be fast): the full mirror range, steps -1375..1375 every 5th
# (551 steps of 0.04 deg mechanical, 0.08 deg optical), one image per step at 50 Hz: 11.0 s a scan, 0.09 Hz
# (the thesis: 0.09 Hz at full resolution to 6 Hz at low); the default vehicle camera, 1920 x 1200 binned
# 4 x 4 to 480 x 300 px (sensors/laser/laser_stripes.h); the detector's column noise assumed 0.2 px (measured on this scenario's truth).
#
# Navigation at Girona 500's grade with the tank's short ranges: RDI Explorer 600 kHz DVL (0.3 % of speed
# + 2 mm/s, 5 Hz; minimum slant range 0.7 m, the tank floor 2.5 m below). The Explorer's ±0.3 % ± 0.2 cm/s is its
# long-term accuracy, i.e. a per-run error, so it is also drawn as one: each beam's constant bias 1.4 mm/s (= √2 sin 30°
# · 2 mm/s, a 2 mm/s 1-sigma output bias, sensors/nav/dvl.h) and scale error 0.3 % (beam_bias_sigma_mps,
# scale_factor_sigma; the white part kept at the same figures, an upper bound). In a tank the bias also runs while
# the vehicle holds station, so DR drifts ~2 mm/s during the holds (the thesis: "the AUV drift accumulated in the
# mission produces a non-consistent map when using the DR navigation", Ch.7 §7.2.2). AHRS defaults (0.1 deg roll/pitch,
# 0.5 deg heading noise, 0.01 deg/sqrt(s) heading random walk, magnetic heading bias 0.5 deg 1 sigma: steel tank
# walls), depth sensor in fresh water (density 1000, both true and assumed).
#
# Metrics: dr.* (dead reckoning at the laser images) and slam.* (the laser SLAM), #Cells on the 0.05 m 3D grid of
# the short run's header (the 0.5 m count is *.cells_0.5m); docs/scenarios.md "tank_pipe_laser_slam".
schema_version: 1
random_seed: 1
name: tank_pipe_laser_slam
description: "Girona 500 orbits a pipe-and-valve structure in a CIRS-like tank, laser scans at station-keeping holds."
duration_s: 330.0
world:
  objects:
    - name: tank
      tank: {prism: false, gauge_blocks: false, propeller: false, amphora: false, panel: false}
    - name: structure
      pipes: {length_m: 2.4, width_m: 1.4, pipe_diameter_m: 0.2, axis_height_m: 0.5, bend_radius_m: 0.3,
              riser_height_m: 1.0}
      X_WO: {translation_m: [0.0, 0.0, 4.9], rpy_deg: [0.0, 0.0, 0.0]}  # the floor plate (0.1 m) on the tank floor
mission:
  type: orbit
  vertical_mode: depth
  depth_m: 2.5
  speed_mps: 0.3
  start: {translation_m: [-3.0, 0.0, 2.5], rpy_deg: [0.0, 0.0, 0.0]}  # on the circle, facing the structure
  orbit: {center_m: [0.0, 0.0], radius_m: 3.0, laps: 1.0, start_angle_deg: 180.0, stop_angles_deg: [180.0, 225.0, 270.0, 315.0, 0.0, 45.0, 90.0, 135.0],
          stop_duration_s: 22.0, heading: towards_center}
sensors:
  dvl: {min_range_m: 0.7, velocity_sigma_fraction: 0.003, velocity_sigma_mps: 0.002, beam_bias_sigma_mps: 0.0014,
        scale_factor_sigma: 0.003}
  ahrs: {}
  depth: {water_density_kgm3: 1000.0, assumed_density_kgm3: 1000.0}
  laser_scanner:
    X_BS: {translation_m: [0.6, 0.0, 0.4], rpy_deg: [45.0, 0.0, 90.0]}  # camera z forward, 45 deg down
    column_sigma_px: 0.2  # measured here: median |column error| 0.126 px, 95th percentile 0.43 px (sigma ~0.2)
    scan: {step_begin: -1375, step_end: 1375, step_stride: 5, camera_rate_hz: 50.0}
# The DR filter does not model the DVL's per-run bias and scale error (it assumes white noise only),
# so its relative poses between submaps are optimistic (dr.nees_mean 148 over 6 dof on the short run, seed 19). The
# laser SLAM models both: the bias as (sigma_b T)^2 on each horizontal axis of the relative pose between consecutive
# scans, T the time between their centres, sigma_b = 1.4 mm/s / (sqrt(2) sin 30 deg) = 2 mm/s, the vehicle's belief
# in calib/nominal.json (noise.dvl.velocity_bias_mps; slam::WithVelocityBias, scenarios::VelocityBiasBelief), and the scale error as 0.3 % of the horizontal
# distance between them (drift_sigma_fraction: the DVL's scale_factor_sigma). (Was: augmentation_noise_scale 25, the
# measured NEES per dof.)
slam: {drift_sigma_fraction: 0.003}
expect:
  # the mission (every hold) flown and both estimates scored. Measured (`seatwin run` of this file, --threads 1;
  # DR -> SLAM, ratio; #Cells on the 0.05 m grid; docs/laser_slam.md "Means, translation, Geman-McClure"):
  #   seed | ATE (m)                  | #Cells                 | map-to-truth mean (m)    | accepted
  #   1    | 0.0784 -> 0.1044 (1.332) | 9256 -> 9101 (0.983)   | 0.0137 -> 0.0145 (1.058) | 22 of 22
  #   2    | 0.2984 -> 0.2095 (0.702) | 11118 -> 10382 (0.934) | 0.0326 -> 0.0201 (0.617) | 22 of 22
  #   3    | 0.0361 -> 0.0201 (0.557) | 9115 -> 9099 (0.998)   | 0.0106 -> 0.0087 (0.827) | 22 of 22
  # Seed 1's AHRS heading bias is 1.06-1.26 deg (the short run's seed 1 too): unobservable by the registrations, it
  # rotates DR and SLAM alike; SE(3)-aligned SLAM's ATE is 0.78 of DR's there (0.79 at seed 2, 0.84 at 3).
  # Thesis: #Cells 6232 -> 5062 (-18.77 %). No slam-beats-DR bound (seed 1).
  - {metric: vehicle.mission_complete, above: 0.5}
  - {metric: dr.ate_rmse_m, below: 1.0}
  - {metric: dr.cells, above: 10}
