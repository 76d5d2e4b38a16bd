# harbour_pantilt: the twin of the thesis's 3D experiment, the Sant Feliu de Guíxols harbour dataset (thesis
# Ch.2 §5.2, Figures 11–13; Ch.7 §7.1.2): the Girona 500 AUV "with the multibeam mounted on a pan and tilt unit",
# a DVL, an AHRS, a pressure sensor, and a USBL "mounted on the ASC navigating on the surface" (MORPH trials, 2015);
# "one and a half loops following a zero-shaped trajectory at one corner of the harbor" in front of the pier wall;
# one submap per sweep of the pan and tilt [Th, Table 1 note]. The thesis's figures: #Cells DR 34 559, SLAM 32 570
# (−5.76 %), USBL-aided 32 057 (−7.24 %); the DR map shows the wall twice, 1.33 m apart, "the first and second laps
# of the mission" (the issue's "two laps": the first lap and the half lap that follows it). Each choice below says
# where it comes from ([Th] the thesis, [S] a public spec quoted from memory, not checked against a datasheet in
# this repo; [D] derived; [A] an assumption). 3D: no CBEE. CI runs harbour_pantilt_short. Figures beside the
# thesis's: docs/slam_twins.md.
schema_version: 1
random_seed: 11
name: harbour_pantilt
description: "Twin of the thesis's Sant Feliu experiment: Girona 500, pan-and-tilt multibeam (down- to forward-looking), 1.5 laps of a zero-shaped loop along a harbour corner, USBL from a surface craft."
duration_s: 6000.0   # the run stops at the mission's end
world:
  objects:
    - name: harbour
      # [A] the corner's size is not given (Figure 11 is a map image); a 120 m quay and a 60 m return with a
      # breakwater; the DR map's #Cells (docs/slam_twins.md) is the check of the area against the thesis's 34 559
      harbour: {quay_length_m: 120.0, return_length_m: 60.0, depth_at_wall_m: 10.0, seabed_slope_deg: 3.0,
                seabed_extent_m: 90.0, blocks: 24, breakwater: true}
# Vehicle: the Girona 500 [Th], the model's default (docs/vehicle.md: UWSim g500 dynamics, five thrusters).
mission:
  type: zero_loop
  vertical_mode: depth
  depth_m: 4.0       # [A] not given
  speed_mps: 0.5     # [A] the Girona 500's usual survey speed; not given
  start: {translation_m: [10.0, 9.0, 4.0], rpy_deg: [0.0, 0.0, 0.0]}
  zero_loop: {center_m: [48.0, 19.0], heading_deg: 0.0, straight_length_m: 70.0, width_m: 20.0, laps: 1.5}  # [Th] 1.5 loops
sensors:
  # DVL: the Girona 500's Teledyne RDI Explorer 600 kHz [S; design/PHYSICS.md: COLA2 talks to an Explorer], as the
  # tank twin draws it (tank_pipe_laser_slam.yaml): ±0.3 % ± 0.2 cm/s as the output's white noise and as a
  # per-run error of each beam (bias 1.4 mm/s = 2 mm/s of the output, scale 0.3 %), 0.7 m minimum range.
  dvl: {min_range_m: 0.7, velocity_sigma_fraction: 0.003, velocity_sigma_mps: 0.002, beam_bias_sigma_mps: 0.0014,
        scale_factor_sigma: 0.003}
  # AHRS: the thesis does not name it. The model's MEMS defaults (docs/physics.md §5.2: 0.1°, 0.1°, 0.5° white;
  # roll/pitch bias 0.05°) [A]; a 0.1° constant heading bias after the start's alignment (a constant bias turns the
  # map rigidly, which no SLAM can observe, and ATE is not aligned) and a 0.05°/√s heading random walk [A: a
  # magnetic/MEMS heading near the steel quay], the 2.5D scenarios' figure. It is drawn per seed: the DR wall's
  # thickness is measured at each seed beside the thesis's one realisation (1.33 m), not tuned to it.
  ahrs: {heading_bias_sigma_deg: 0.1, heading_random_walk_deg_per_sqrt_s: 0.05}
  depth: {}
  # USBL on the surface craft [Th]: the transceiver 1 m below the surface off the corner; the model's defaults
  # (0.05 m + 0.1 % of range, 0.3°, 0.5 Hz, 2 % outliers, 5 % dropouts; sensors/nav/usbl.h) [A].
  usbl: {transceiver_W_m: [60.0, 45.0, 1.0]}
  mbes:
    X_BS: {translation_m: [0.6, 0.0, 0.3], rpy_deg: [0.0, 0.0, 0.0]}
    mode: physical   # every other key at its default (256 beams, 7 x 5 sub-rays, 20 Hz)
    max_range_m: 50.0
    # "mechanically scanning an spherical sector, from a down looking configuration to a forward looking one"
    # [Th Ch.7 §7.1]: tilt 0–90°; 3°/s [A] (a sweep of 30 s, ≈ 15 m of track at 0.5 m/s)
    pan_tilt: {enabled: true, tilt_min_deg: 0.0, tilt_max_deg: 90.0, tilt_speed_deg_s: 3.0}
expect:
  # the thesis's direction (the SLAM map more consistent than DR's). Measured at seeds 11, 1, 2, 3
  # (docs/slam_twins.md): slam/dr #Cells 0.886, 0.920, 0.956, 0.930 (thesis 0.942); wall 0.168, 0.252, 0.570,
  # 0.176 (DR wall 1.70, 1.12, 0.81, 0.92 m; thesis 1.33 m); ATE 0.378, 0.968, 0.766, 0.862
  - {metric: slam.cells, below_ratio_of: dr.cells, ratio: 1.0}
  - {metric: slam.wall_thickness_m, below_ratio_of: dr.wall_thickness_m, ratio: 1.0}
  - {metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 1.0}
