# Every member of the closed sensor set of sensors/sensor.h on one vehicle, briefly (a CI check that each
# sensor samples, streams and is read back; not a thesis scenario): the vehicle starts at the surface (GPS
# fixes), dives to 3 m above a gently rough seabed and flies two short lines with a down-looking multibeam
# and a down-looking laser-line scanner (its default, 4 x 4 binned camera), DVL, AHRS, depth and USBL.
schema_version: 1
random_seed: 5
name: all_sensors_short
description: "Every sensor of the closed set (AHRS, depth, DVL, USBL, GPS, multibeam, laser scanner), briefly."
duration_s: 0.5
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
