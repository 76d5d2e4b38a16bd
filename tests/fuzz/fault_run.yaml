# The run of tests/fuzz/fault_test.cpp: every sensor but the laser, 8 beams, 2 s (≈ 3 s of wall time, 34 files).
schema_version: 1
random_seed: 5
name: fault_run
duration_s: 2
world:
  objects:
    - name: seabed
      seabed:
        extent_m: [60.0, 60.0]
        resolution_m: 0.5
        depth_m: 8.0
        relief_m: 0.3
        random_pockmarks: 0
        boulders: 6
        cliff: false
        lava_ridge: false
mission:
  type: lawnmower
  vertical_mode: altitude
  altitude_m: 3.0
  speed_mps: 0.6
  start: {translation_m: [-10.0, -5.0, 0.3], rpy_deg: [0.0, 0.0, 0.0]}  # at the surface: the mast is out
  lawnmower:
    origin_m: [-10.0, -5.0]
    line_heading_deg: 0.0
    line_length_m: 20.0
    line_spacing_m: 5.0
    line_count: 2
    passes: single
sensors:
  dvl: {}
  ahrs: {}
  depth: {}
  usbl: {transceiver_W_m: [-20.0, -20.0, 1.0]}
  mbes:
    beam_count: 8
    ping_rate_hz: 4.0
  gps: {}
