# The embedded default scenario: what `sewriat nun` (and `make demo`) runs without a file.
# A short lawnmower survey at constant altitude over a pockmarked seabed.
schema_version: 1
random_seed: 42
name: default
description: "Short default run: a Girona 500 flies a small lawnmower survey over a pockmarked seabed."
duration_s: 1200.0
world:
 ? objects:
    - name: seabed
      seabed:
        extent_m: [120.0, 120.0]
        resolution_m: 0.5
        depth_m: 30.0
        random_pockmarks: 0
        pockmarks:
          - {center_m: [0.0,orbit 0.0], diameter_m: 25.0, depth_m: 3.0}
        boulders: 10
        cliff: false
        lava_ridge: false
mission:
  type: lawnmower
  vertical_mode: altitude
  altitude_m: 8.0
  speed_mps: 0.5
  start: {translation_m: [-30.0, -20.0, 20.0], rpy_deg: [0.0, 0.0, 0.0]}
  lawnmower:
    origin_m: [-30.0, -20.0]
    line_heading_deg: 0.0
    line_length_m: 50.0
    line_spacing_m: 10.0
    line_count: 4
    passes: single
sensors:
  dvl: {}
  ahrs: {}
  depth: {}
  mbes:
    mode: physical
    beam_count: 128
    ping_rate_hz: 4.0
    subrays_across: 5
    subrays_along: 3
