#include "sensors/mbes/pan_tilt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/error.h"

namespace seatwin::sensors::mbes {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

PanTiltConfig Sweeping() {
  PanTiltConfig c;
  c.enabled = true;
  c.tilt_min_deg = 0.0;
  c.tilt_max_deg = 90.0;
  c.tilt_speed_deg_s = 30.0;  // 3 s per sweep
  c.encoder_noise_deg = 0.0;
  return c;
}

TEST(PanTilt, TriangleWaveAndSweepCounter) {
  const PanTiltConfig c = Sweeping();
  EXPECT_NEAR(PanTiltAt(c, 0).tilt_rad, 0.0, 1e-12);
  EXPECT_NEAR(PanTiltAt(c, sim::SecondsToNs(1.5)).tilt_rad, 45.0 * kDeg, 1e-12);
  EXPECT_EQ(PanTiltAt(c, sim::SecondsToNs(1.5)).direction, +1);
  EXPECT_EQ(PanTiltAt(c, sim::SecondsToNs(1.5)).sweep_index, 0u);
  // on the way back
  const PanTiltState back = PanTiltAt(c, sim::SecondsToNs(4.0));
  EXPECT_NEAR(back.tilt_rad, 60.0 * kDeg, 1e-9);
  EXPECT_EQ(back.direction, -1);
  EXPECT_EQ(back.sweep_index, 1u);
  EXPECT_EQ(PanTiltAt(c, sim::SecondsToNs(10.0)).sweep_index, 3u);
}

TEST(PanTilt, DisabledIsFixed) {
  PanTiltConfig c = Sweeping();
  c.enabled = false;
  const PanTiltState s = PanTiltAt(c, sim::SecondsToNs(7.0));
  EXPECT_EQ(s.tilt_rad, 0.0);
  EXPECT_EQ(s.sweep_index, 0u);
}

TEST(PanTilt, EncoderOffsetAndNoise) {
  PanTiltConfig c = Sweeping();
  c.time_offset_s = 0.1;  // readings lead the truth by 0.1 s = 3°
  PanTiltState s;
  sim::Rng rng(1, sim::StreamId("ptu"), 0);
  AdvancePanTilt(c, sim::SecondsToNs(1.0), rng, &s);
  EXPECT_NEAR(s.tilt_rad, 30.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.measured_tilt_rad, 33.0 * kDeg, 1e-12);
  // noise: sample σ over many readings
  c.time_offset_s = 0.0;
  c.encoder_noise_deg = 0.05;
  double sum2 = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    sim::Rng r(7, sim::StreamId("ptu"), static_cast<std::uint64_t>(k));
    AdvancePanTilt(c, sim::SecondsToNs(1.0), r, &s);
    sum2 += std::pow(s.measured_tilt_rad - s.tilt_rad, 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n) / kDeg, 0.05, 0.05 * 0.03);
}

TEST(PanTilt, RotationAtNinetyDegreesTiltLooksForward) {
  // the nadir axis z_S turns to M's +x; the quaternion of the chain stays well defined
  const Eigen::Matrix3d R = PanTiltRotation(0.0, 90.0 * kDeg);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  const Eigen::Quaterniond q(R);
  EXPECT_TRUE(q.toRotationMatrix().isApprox(R, 1e-12));
  // pan 90° then: nadir still forward of the panned frame = M's +y
  const Eigen::Matrix3d P = PanTiltRotation(90.0 * kDeg, 90.0 * kDeg);
  EXPECT_TRUE((P * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(PanTilt, ValidateRejectsInvertedLimits) {
  PanTiltConfig c = Sweeping();
  c.tilt_max_deg = -10.0;
  EXPECT_THROW(c.Validate("ptu"), sim::InputError);
}

}  // namespace
}  // namespace seatwin::sensors::mbes
