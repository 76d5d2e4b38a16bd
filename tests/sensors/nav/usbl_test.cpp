// USBL: noise-free geometry, range-growing noise, outliers and dropouts, occlusion, latency.
#include "sensors/nav/usbl.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analytic_scene.h"

namespace seatwin::sensors::nav {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

UsblConfig NoiseFree() {
  UsblConfig c;
  c.range_sigma_m = c.range_sigma_fraction = 0.0;
  c.bearing_sigma_deg = c.elevation_sigma_deg = 0.0;
  c.outlier_probability = c.dropout_probability = 0.0;
  return c;
}

sim::TrajectorySample At(const Eigen::Vector3d& p) {
  sim::TrajectorySample t;
  t.t_ns = 10 * sim::kNsPerSecond;
  t.X_WB = sim::MakePose(p.x(), p.y(), p.z(), 0.0, 0.0, 0.5);
  return t;
}

TEST(Usbl, ZeroNoiseFixIsTheTransponderPosition) {
  const UsblConfig c = NoiseFree();
  const UsblModel u(c);
  const UsblMeasurement m = u.Sample(At({30.0, 40.0, 20.5}), nullptr, {}, 1, 0);
  ASSERT_TRUE(m.fix.valid);
  EXPECT_LT((m.fix.p_W - m.truth.p_WT).norm(), 1e-9);
  EXPECT_LT((m.truth.p_WT - Eigen::Vector3d(30.0, 40.0, 20.0)).norm(), 1e-12);
  EXPECT_NEAR(m.fix.slant_range_m, std::sqrt(30.0 * 30 + 40.0 * 40 + 19.0 * 19), 1e-9);
  EXPECT_NEAR(m.fix.bearing_rad, std::atan2(40.0, 30.0), 1e-12);
  EXPECT_NEAR(m.fix.elevation_rad, std::atan2(19.0, 50.0), 1e-12);
  // stamped at the reply's arrival plus the processing latency
  EXPECT_EQ(m.fix.t_ns, 10 * sim::kNsPerSecond + sim::SecondsToNs(2.0 * m.truth.slant_range_m / 1500.0 + 0.3));
}

TEST(Usbl, RangeNoiseGrowsWithRangeAsConfigured) {
  UsblConfig c = NoiseFree();
  c.range_sigma_m = 0.05;
  c.range_sigma_fraction = 0.001;
  c.bearing_sigma_deg = 0.3;
  const UsblModel u(c);
  for (double x : {50.0, 500.0}) {
    const int n = 100000;
    double s = 0.0, s2 = 0.0, b2 = 0.0;
    for (int k = 0; k < n; ++k) {
      const UsblMeasurement m = u.Sample(At({x, 0.0, 1.5}), nullptr, {}, 2, static_cast<std::uint64_t>(k));
      const double e = m.fix.slant_range_m - m.truth.slant_range_m;
      s += e;
      s2 += e * e;
      const double eb = sim::WrapAngle(m.fix.bearing_rad - m.truth.bearing_rad);
      b2 += eb * eb;
    }
    const double sigma = 0.05 + 0.001 * x;
    EXPECT_NEAR(std::sqrt(s2 / n - (s / n) * (s / n)), sigma, 0.02 * sigma);
    EXPECT_NEAR(std::sqrt(b2 / n), 0.3 * kDeg, 0.02 * 0.3 * kDeg);
  }
}

TEST(Usbl, OutliersAndDropoutsOccurAtTheirRates) {
  UsblConfig c;
  c.outlier_probability = 0.1;
  c.dropout_probability = 0.2;
  const UsblModel u(c);
  const int n = 100000;
  int dropped = 0, outliers = 0;
  for (int k = 0; k < n; ++k) {
    const UsblMeasurement m = u.Sample(At({100, 0, 30}), nullptr, {}, 3, static_cast<std::uint64_t>(k));
    dropped += m.fix.valid ? 0 : 1;
    outliers += m.truth.outlier ? 1 : 0;
  }
  EXPECT_NEAR(dropped / double(n), 0.2, 0.02 * 0.2);
  EXPECT_NEAR(outliers / double(n), 0.1, 0.02 * 0.1);
}

TEST(Usbl, OccludedPathGivesNoFix) {
  const UsblModel u(NoiseFree());
  // a vertical wall at x = 20 between the transceiver (x = 0) and the vehicle (x = 40)
  const testing::AnalyticScene wall({testing::PlanePatch{Eigen::Vector3d::UnitX(), 20.0}});
  const UsblMeasurement m = u.Sample(At({40, 0, 10}), &wall, {}, 1, 0);
  EXPECT_FALSE(m.fix.valid);
  EXPECT_TRUE(m.truth.occluded);
  EXPECT_TRUE(u.Sample(At({10, 0, 10}), &wall, {}, 1, 0).fix.valid);
}

TEST(Usbl, SameSeedSameFixes) {
  const UsblModel u(UsblConfig{});
  EXPECT_EQ(u.Sample(At({50, 20, 30}), nullptr, {}, 4, 9).fix, u.Sample(At({50, 20, 30}), nullptr, {}, 4, 9).fix);
  EXPECT_NE(u.Sample(At({50, 20, 30}), nullptr, {}, 4, 9).fix, u.Sample(At({50, 20, 30}), nullptr, {}, 4, 10).fix);
}

}  // namespace
}  // namespace seatwin::sensors::nav
