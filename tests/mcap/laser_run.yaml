# tests/mcap: a short laser-only run with the camera's images (sensors.laser_scanner.images), for /laser/image
# (validate_export.cjs) and the laser import round trip (laser_round_trip.sh). The vehicle holds station 2.5 m
# over the default tank's floor objects, the scanner looking down: two scans of 56 steps at 25 Hz.
schema_version: 1
random_seed: 4
name: mcap_laser_images
duration_s: 4.6
world:
  objects:
    - name: tank
      tank: {}
mission:
  type: waypoints
  vertical_mode: depth
  start: {translation_m: [0.0, 0.0, 2.5], rpy_deg: [0.0, 0.0, 0.0]}
  waypoints:
    - {p_m: [0.0, 0.0, 2.5], hold_s: 30.0}
sensors:
  dvl: {}
  ahrs: {}
  depth: {}
  laser_scanner:
    scan: {step_stride: 50, camera_rate_hz: 25.0}
    images: {every_n_steps: 9}
