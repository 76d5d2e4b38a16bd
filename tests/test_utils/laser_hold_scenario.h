#pragma once
/// @file
/// The laser tests' scenario: the vehicle holds station 2.5 m over the default tank's floor objects with the
/// scanner looking down, scans of 56 steps at 25 Hz (step_stride 50), and the navigation sensors that
/// `seatwin slam` reads. Its text ends inside `sensors.laser_scanner`, so a test may append keys of that
/// section (indented four spaces) or a top-level section.

#include <string>

namespace seatwin::test {

/// The scenario named `name`, `duration_s` long (written as given, e.g. "7.0").
inline std::string LaserHoldScenario(const std::string& name, const std::string& duration_s) {
  return "schema_version: 1\n"
         "random_seed: 4\n"
         "name: " +
         name +
         "\n"
         "duration_s: " +
         duration_s +
         "\n"
         R"(world:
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
)";
}

}  // namespace seatwin::test
