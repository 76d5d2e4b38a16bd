#include "sensors/mbes/acoustics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace seatwin::sensors::mbes {
namespace {

TEST(Acoustics, MackenzieMatchesPublishedExample) {
  // docs/physics.md §4.1: Mediterranean, 13 °C, 38 ‰, 50 m gives 1504.6 m/s; 0 °C/35 ‰/0 m is the constant term
  EXPECT_NEAR(MackenzieSoundSpeed(13.0, 38.0, 50.0), 1504.6, 0.1);
  EXPECT_DOUBLE_EQ(MackenzieSoundSpeed(0.0, 35.0, 0.0), 1448.96);
  // speed grows with temperature and depth
  EXPECT_GT(MackenzieSoundSpeed(14.0, 38.0, 50.0), MackenzieSoundSpeed(13.0, 38.0, 50.0));
  EXPECT_NEAR(MackenzieSoundSpeed(13.0, 38.0, 150.0) - MackenzieSoundSpeed(13.0, 38.0, 50.0), 1.63, 0.01);
}

TEST(Acoustics, AinslieMcColmMatchesTable) {
  // docs/physics.md §4.2, T = 10 °C, S = 35, D = 10 m, pH 8
  EXPECT_NEAR(AinslieMcColmAbsorptionDbPerM(200e3, 10.0, 35.0, 10.0, 8.0), 0.056, 0.002);
  EXPECT_NEAR(AinslieMcColmAbsorptionDbPerM(400e3, 10.0, 35.0, 10.0, 8.0), 0.101, 0.002);
  EXPECT_NEAR(AinslieMcColmAbsorptionDbPerM(900e3, 10.0, 35.0, 10.0, 8.0), 0.322, 0.004);
}

TEST(Acoustics, LambertLaw) {
  EXPECT_DOUBLE_EQ(LambertBackscatterDb(-27.0, 1.0), -27.0);
  EXPECT_NEAR(LambertBackscatterDb(-27.0, std::cos(60.0 * std::numbers::pi / 180.0)), -27.0 - 6.0206, 1e-4);
}

TEST(Acoustics, PatternsHaveHalfPowerAtHalfWidth) {
  for (BeamPattern p : {BeamPattern::kSinc2, BeamPattern::kGaussian}) {
    EXPECT_DOUBLE_EQ(BeamPowerPattern(p, 0.0, 0.02), 1.0);
    EXPECT_NEAR(BeamPowerPattern(p, 0.01, 0.02), 0.5, 1e-4);
    EXPECT_NEAR(BeamPowerPattern(p, -0.01, 0.02), 0.5, 1e-4);
  }
  // sinc² nulls at x = 1/0.886 widths
  EXPECT_NEAR(BeamPowerPattern(BeamPattern::kSinc2, 0.02 / 0.88589, 0.02), 0.0, 1e-12);
}

TEST(Acoustics, IntegratedPatternsMatchClosedForms) {
  // ∫ sinc²(a x) dx over R = π/a → w/0.88589; the Gaussian integral is w·√(π/(4 ln 2))
  const double w = 0.02;
  EXPECT_NEAR(IntegratedBeamPattern(BeamPattern::kGaussian, w, 5 * w),
              w * std::sqrt(std::numbers::pi / (4 * std::numbers::ln2)), 1e-9);
  // sinc² tails decay as 1/x²: over ±40 widths the missing part is ≈ 2/(a²·40w)·… < 0.2 %
  EXPECT_NEAR(IntegratedBeamPattern(BeamPattern::kSinc2, w, 40 * w) / (w / 0.88589), 1.0, 3e-3);
}

}  // namespace
}  // namespace seatwin::sensors::mbes
