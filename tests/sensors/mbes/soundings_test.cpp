#include "sensors/mbes/soundings.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seatwin::sensors::mbes {
namespace {

TEST(Soundings, JacobianMatchesFiniteDifferences) {
  const double r = 23.0, b = 0.7, e = 1e-6;
  Eigen::Matrix<double, 3, 2> J;
  const Eigen::Vector3d p = PolarToSensor(r, b, &J);
  EXPECT_NEAR(p.norm(), r, 1e-12);
  const Eigen::Vector3d dr = (PolarToSensor(r + e, b) - PolarToSensor(r - e, b)) / (2 * e);
  const Eigen::Vector3d db = (PolarToSensor(r, b + e) - PolarToSensor(r, b - e)) / (2 * e);
  EXPECT_TRUE(J.col(0).isApprox(dr, 1e-8));
  EXPECT_TRUE(J.col(1).isApprox(db, 1e-8));
}

TEST(Soundings, CovarianceIsRangeAlongTheBeamAndAngleAcrossIt) {
  sim::MbesPing ping;
  ping.beam_angle_rad = {0.0f, 0.5f};
  ping.range_m = {10.0f, 20.0f};
  ping.valid = {1, 0};
  ping.intensity_db = {0.0f, 0.0f};
  ping.sigma_range_m = {0.02f, 0.02f};
  ping.sigma_angle_rad = {0.001f, 0.001f};
  const auto s = PingSoundings(ping);
  ASSERT_EQ(s.size(), 1u);
  // nadir: range variance along z, angle variance (ρσ_β)² along y
  EXPECT_NEAR(s[0].P_S(2, 2), 0.02 * 0.02, 1e-10);
  EXPECT_NEAR(s[0].P_S(1, 1), std::pow(10.0 * 0.001, 2), 1e-10);
  EXPECT_NEAR(s[0].P_S(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(s[0].P_S(1, 2), 0.0, 1e-12);
}

}  // namespace
}  // namespace seatwin::sensors::mbes
