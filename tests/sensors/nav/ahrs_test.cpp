// AHRS: zero noise equals the truth; noise, bias and random-walk statistics; determinism.
#include "sensors/nav/ahrs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace seatwin::sensors::nav {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

AhrsConfig NoiseFree() {
  AhrsConfig c;
  c.roll_pitch_sigma_deg = c.heading_sigma_deg = 0.0;
  c.roll_pitch_bias_sigma_deg = c.heading_bias_sigma_deg = 0.0;
  c.heading_random_walk_deg_per_sqrt_s = 0.0;
  c.angular_rate_sigma_dps = c.angular_rate_bias_sigma_dps = 0.0;
  return c;
}

sim::TrajectorySample Truth(sim::TimeNs t_ns) {
  sim::TrajectorySample t;
  t.t_ns = t_ns;
  t.X_WB = sim::MakePose(1, 2, 10, 5.0 * kDeg, -2.0 * kDeg, 170.0 * kDeg);
  t.nu_B << 0.5, 0, 0, 0.01, -0.02, 0.05;
  return t;
}

TEST(Ahrs, ZeroNoiseEqualsTheTruth) {
  AhrsConfig c = NoiseFree();
  c.X_BS.rpy_deg = {0.0, 0.0, 90.0};
  const AhrsModel ahrs(c);
  AhrsState s = ahrs.InitialState(3);
  const sim::TrajectorySample t = Truth(5 * sim::kNsPerSecond);
  const AhrsMeasurement m = ahrs.Sample(t, &s, 3, 0);
  // S yawed 90° on B: heading of S = heading of B + 90°
  const Eigen::Matrix3d R_WS = sim::RotationFromRpy(t.X_WB[3], t.X_WB[4], t.X_WB[5]) *
                               sim::RotationFromRpy(0, 0, 90.0 * kDeg);
  EXPECT_LT((m.sample.rpy_rad - sim::RpyFromRotation(R_WS)).norm(), 1e-12);
  EXPECT_LT((m.sample.rpy_rad - m.truth.rpy_rad).norm(), 1e-12);
  EXPECT_LT((m.sample.w_S_radps - Eigen::Vector3d(-0.02, -0.01, 0.05)).norm(), 1e-12);
}

TEST(Ahrs, WhiteNoiseMeanAndSigmaMatchTheConfiguration) {
  AhrsConfig c = NoiseFree();
  c.roll_pitch_sigma_deg = 0.1;
  c.heading_sigma_deg = 0.5;
  c.angular_rate_sigma_dps = 0.05;
  const AhrsModel ahrs(c);
  AhrsState s = ahrs.InitialState(1);
  s.attitude_bias_rad = {0.001, -0.002, 0.01};  // constant biases show up in the mean
  const int n = 100000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double wsum = 0.0, wsum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const AhrsMeasurement m = ahrs.Sample(Truth(k * 50'000'000LL), &s, 1, static_cast<std::uint64_t>(k));
    Eigen::Vector3d e = m.sample.rpy_rad - m.truth.rpy_rad;
    e[2] = sim::WrapAngle(e[2]);
    sum += e;
    sum2 += e.cwiseProduct(e);
    const double ew = m.sample.w_S_radps.x() - m.truth.w_S_radps.x();
    wsum += ew;
    wsum2 += ew * ew;
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d sd = (sum2 / n - mean.cwiseProduct(mean)).cwiseSqrt();
  EXPECT_NEAR(sd[0], 0.1 * kDeg, 0.02 * 0.1 * kDeg);
  EXPECT_NEAR(sd[1], 0.1 * kDeg, 0.02 * 0.1 * kDeg);
  EXPECT_NEAR(sd[2], 0.5 * kDeg, 0.02 * 0.5 * kDeg);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mean[i], s.attitude_bias_rad[i], 0.02 * std::abs(s.attitude_bias_rad[i]));
  EXPECT_NEAR(std::sqrt(wsum2 / n - (wsum / n) * (wsum / n)), 0.05 * kDeg, 0.02 * 0.05 * kDeg);
}

TEST(Ahrs, HeadingRandomWalkGrowsWithTheSquareRootOfTime) {
  AhrsConfig c = NoiseFree();
  c.heading_random_walk_deg_per_sqrt_s = 0.1;
  const AhrsModel ahrs(c);
  // many independent runs (seeds) of 100 s at 1 Hz: var(w(100 s)) = q² · 100 s
  const int runs = 4000;
  double sum2 = 0.0;
  for (int r = 0; r < runs; ++r) {
    AhrsState s = ahrs.InitialState(static_cast<std::uint64_t>(r));
    AhrsMeasurement m;
    for (int k = 0; k <= 100; ++k) m = ahrs.Sample(Truth(k * sim::kNsPerSecond), &s, r, k);
    sum2 += m.truth.heading_walk_rad * m.truth.heading_walk_rad;
  }
  const double expected = 0.1 * kDeg * std::sqrt(100.0);
  EXPECT_NEAR(std::sqrt(sum2 / runs), expected, 0.05 * expected);
}

TEST(Ahrs, SameSeedSameSamples) {
  const AhrsModel ahrs(AhrsConfig{});
  AhrsState a = ahrs.InitialState(8), b = ahrs.InitialState(8);
  EXPECT_EQ(a, b);
  for (int k = 0; k < 50; ++k) {
    const auto t = Truth(k * 50'000'000LL);
    EXPECT_EQ(ahrs.Sample(t, &a, 8, k).sample, ahrs.Sample(t, &b, 8, k).sample);
  }
  EXPECT_EQ(a, b);
  AhrsState c = ahrs.InitialState(9);
  EXPECT_NE(ahrs.Sample(Truth(0), &c, 9, 0).sample, ahrs.Sample(Truth(0), &b, 8, 0).sample);
}

}  // namespace
}  // namespace seatwin::sensors::nav
