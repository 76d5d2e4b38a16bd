# Short CI variant of tank_pipe_laser_slam: three of its holds, half an orbit around a pipe-and-valve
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
# Metrics: dr.* (dead reckoning at the laser images) and slam.* (every scan a submap of slam::LaserSlam, the same
# range-gated points placed with its poses); #Cells on a 3D grid of 0.05 m (the multibeam runs' #Cells code with a
# smaller cell: the thesis's 6232 cells exceed the 5120 that the whole 16 x 8 x 5 m tank holds at 0.5 m, and at
# 0.05 m this run's DR map occupies 6557-6753 cells; the 0.5 m count is *.cells_0.5m; kLaserCellM in
# scenarios/laser_dead_reckoning.h).
schema_version: 1
random_seed: 19
name: tank_pipe_laser_slam_short
description: "Girona 500 orbits a pipe-and-valve structure in a CIRS-like tank, laser scans at station-keeping holds (short)."
duration_s: 140.0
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
  orbit: {center_m: [0.0, 0.0], radius_m: 3.0, laps: 0.5, start_angle_deg: 180.0, stop_angles_deg: [180.0, 270.0, 0.0],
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
  # measured, DR -> SLAM (ratio): `seatwin run` of this file at each seed, --threads 1 (docs/laser_slam.md "An honest
  # heading, the heading floor, a continuous trajectory"; #Cells on the 0.05 m grid; 8 of 8 registrations accepted):
  #   seed | ATE (m)                  | #Cells               | map-to-truth mean (m)    | SLAM NEES, two-sided
  #   19   | 0.1584 -> 0.1220 (0.770) | 6753 -> 6631 (0.982) | 0.0165 -> 0.0136 (0.826) | 12.3, 0.78
  #   1    | 0.0716 -> 0.0876 (1.223) | 6557 -> 6441 (0.982) | 0.0145 -> 0.0147 (1.017) | 6.7, 1.00
  #   2    | 0.2287 -> 0.1572 (0.688) | 7318 -> 7035 (0.961) | 0.0230 -> 0.0162 (0.703) | 18.5, 0.22
  #   3    | 0.0330 -> 0.0198 (0.599) | 6455 -> 6450 (0.999) | 0.0102 -> 0.0089 (0.870) | 1.8, 0.56
  #   4    | 0.0689 -> 0.0296 (0.430) | 6710 -> 6393 (0.953) | 0.0126 -> 0.0094 (0.748) | 3.9, 1.00
  #   5    | 0.0852 -> 0.0605 (0.711) | 6405 -> 6389 (0.998) | 0.0176 -> 0.0134 (0.763) | 2.7, 0.78
  # The thesis: #Cells 6232 -> 5062 (-18.77 %). SLAM beats DR on all three at seeds 19, 2, 3, 4, 5, and the bounds
  # below hold there (#Cells: "beats", ratio 1.0; it was 0.99, which seeds 3 and 5 missed at 0.998-0.999).
  # At seed 1 it loses on ATE and map-to-truth: that run's AHRS heading bias is 1.28 deg (the magnetic bias, 2.5 sigma of 0.5 deg), common to DR and SLAM and unobservable
  # from scan-to-scan registration; the truth turned by it about the start has an ATE of 0.094 m, above DR's 0.072 m
  # (tests/slam/heading_floor.py), so no registration-based SLAM can beat DR there but by DR's luck.
  - {metric: vehicle.mission_complete, above: 0.5}
  - {metric: dr.ate_rmse_m, below: 1.0}
  - {metric: dr.cells, above: 1000}
  - {metric: slam.submaps, above: 2.5}
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.9}
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 1.0}
  - {metric: slam.map_to_truth_mean_m, below_ratio_of: dr.map_to_truth_mean_m, ratio: 0.95}
  # the SLAM's NEES (6 dof): 1.8-18.5 at the six seeds above; 55-798 before the heading was chained (docs/laser_slam.md)
  - {metric: slam.nees_mean, below: 25}
