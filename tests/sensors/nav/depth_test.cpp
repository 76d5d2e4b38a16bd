// Pressure / depth: zero noise equals the truth; statistics; density mismatch; determinism.
#include "sensors/nav/depth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seatwin::sensors::nav {
namespace {

sim::TrajectorySample At(double z_m) {
  sim::TrajectorySample t;
  t.t_ns = 1000;
  t.X_WB = sim::MakePose(0, 0, z_m, 0.1, -0.05, 1.0);
  return t;
}

TEST(Depth, ZeroNoiseEqualsTheTruth) {
  DepthConfig c;
  c.pressure_sigma_pa = 0.0;
  const DepthModel d(c);
  for (double z : {0.5, 10.0, 123.4}) {
    const DepthMeasurement m = d.Sample(At(z), DepthState{}, 1, 0);
    EXPECT_NEAR(m.sample.depth_m, m.truth.depth_m, 1e-9);
    EXPECT_NEAR(m.truth.depth_m, sim::CompoundPoint(At(z).X_WB, c.X_BS.translation_m).z(), 1e-12);
    EXPECT_NEAR(m.sample.pressure_pa, 101325.0 + 1025.0 * 9.81 * m.truth.depth_m, 1e-6);
  }
  // above the surface only the atmosphere
  EXPECT_NEAR(d.Sample(At(-2.0), DepthState{}, 1, 0).sample.pressure_pa, 101325.0, 1e-9);
}

TEST(Depth, NoiseAndBiasMatchTheConfiguration) {
  DepthConfig c;
  c.bias_pa = 500.0;
  const DepthModel d(c);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const DepthMeasurement m = d.Sample(At(20.0), DepthState{}, 4, static_cast<std::uint64_t>(k));
    const double e = m.sample.pressure_pa - m.truth.pressure_pa;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 500.0, 0.02 * 500.0);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 200.0, 0.02 * 200.0);
}

TEST(Depth, AssumedDensityMismatchScalesTheDepth) {
  DepthConfig c;
  c.pressure_sigma_pa = 0.0;
  c.assumed_density_kgm3 = 1015.0;  // COLA2's 10.043 m/bar
  const DepthModel d(c);
  const DepthMeasurement m = d.Sample(At(30.0), DepthState{}, 1, 0);
  EXPECT_NEAR(m.sample.depth_m, m.truth.depth_m * 1025.0 / 1015.0, 1e-9);
}

TEST(Depth, SameSeedSameSamples) {
  const DepthModel d(DepthConfig{});
  EXPECT_EQ(d.Sample(At(5), {}, 2, 7).sample, d.Sample(At(5), {}, 2, 7).sample);
  EXPECT_NE(d.Sample(At(5), {}, 2, 7).sample, d.Sample(At(5), {}, 2, 8).sample);
  EXPECT_NE(d.Sample(At(5), {}, 2, 7).sample, d.Sample(At(5), {}, 3, 7).sample);
}

}  // namespace
}  // namespace seatwin::sensors::nav
