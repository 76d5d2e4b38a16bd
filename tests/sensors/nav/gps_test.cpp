// GPS: fixes only at the surface, noise statistics, determinism.
#include "sensors/nav/gps.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seatwin::sensors::nav {
namespace {

sim::TrajectorySample At(double z_m) {
  sim::TrajectorySample t;
  t.X_WB = sim::MakePose(10.0, 20.0, z_m, 0.0, 0.0, 0.3);
  return t;
}

TEST(Gps, FixesOnlyAtTheSurface) {
  GpsConfig c;
  c.dropout_probability = 0.0;
  c.horizontal_sigma_m = 0.0;
  const GpsModel g(c);
  const GpsMeasurement at_surface = g.Sample(At(0.0), 1, 0);
  ASSERT_TRUE(at_surface.fix.valid);
  EXPECT_LT((at_surface.fix.p_W_xy - Eigen::Vector2d(10.0, 20.0)).norm(), 1e-12);
  EXPECT_FALSE(g.Sample(At(1.0), 1, 0).fix.valid);  // antenna 0.2 m under water
  EXPECT_TRUE(g.Sample(At(0.7), 1, 0).fix.valid);   // mast still 0.1 m out
}

TEST(Gps, HorizontalNoiseAndDropoutMatchTheConfiguration) {
  const GpsModel g(GpsConfig{});
  const int n = 100000;
  double s2 = 0.0, s = 0.0;
  int valid = 0;
  for (int k = 0; k < n; ++k) {
    const GpsMeasurement m = g.Sample(At(0.0), 3, static_cast<std::uint64_t>(k));
    if (!m.fix.valid) continue;
    ++valid;
    const double e = m.fix.p_W_xy.x() - m.truth.p_WA.x();
    s += e;
    s2 += e * e;
  }
  EXPECT_NEAR(1.0 - valid / double(n), 0.05, 0.003);  // 4σ of a binomial fraction over 10⁵
  EXPECT_NEAR(std::sqrt(s2 / valid - (s / valid) * (s / valid)), 1.5, 0.02 * 1.5);
  EXPECT_EQ(g.Sample(At(0.0), 3, 5).fix, g.Sample(At(0.0), 3, 5).fix);
}

}  // namespace
}  // namespace seatwin::sensors::nav
