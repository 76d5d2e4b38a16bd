#pragma once
// Shared settings of the scanner-arm calibration tests (arm_calib_test.cpp, arm_calib_images_test.cpp,
// arm_calib_residual_test.cpp): the scanner camera and the true mounts.

#include "manip/arm_calib.h"
#include "optics/laser_scanner_config.h"

namespace seatwin::manip::test {

/// A half-size scanner camera (960 × 600, the default's field of view), in water.
inline optics::LaserScannerConfig SmallCamera() {
  optics::LaserScannerConfig c;
  c.camera.width_px = 960;
  c.camera.height_px = 600;
  c.camera.fx_px = c.camera.fy_px = 950.0;
  c.camera.cx_px = 479.5;
  c.camera.cy_px = 299.5;
  return c;
}

/// The truth: the design values of t3, t4, t6 off by 1–2 cm and 0.6–1.2°, as an assembled mount might be
/// (per transform ω in rad, then v in m).
inline Vector18 TrueOffset() {
  Vector18 d;
  d << 0.02, -0.015, 0.01, 0.008, -0.006, 0.01,  // t3
      -0.01, 0.02, 0.015, 0.01, 0.005, -0.008,   // t4
      0.015, -0.01, 0.02, -0.004, 0.006, 0.005;  // t6
  return d;
}

}  // namespace seatwin::manip::test
