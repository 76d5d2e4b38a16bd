// The detector error model of calibration step 1 (optics/corner_phase_model.h): its fit, its inverse, the grid's
// line directions.
#include "optics/corner_phase_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

namespace seatwin::optics {
namespace {

// a model with random coefficients of `amplitude_px` and sites spread over phases and directions
CornerPhaseModel RandomModel(double amplitude_px, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-amplitude_px, amplitude_px);
  CornerPhaseModel m;
  for (int i = 0; i < kCornerPhaseTerms; ++i)
    for (int a = 0; a < 2; ++a) m.coefficients(i, a) = u(gen);
  return m;
}
std::vector<CornerSite> RandomSites(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(0.0, 1000.0), ang(-std::numbers::pi, std::numbers::pi);
  std::vector<CornerSite> s;
  for (int i = 0; i < n; ++i) s.push_back({{pos(gen), pos(gen)}, ang(gen), ang(gen)});
  return s;
}

// (C1) is linear in its coefficients: exact residuals give them back to rounding
TEST(CornerPhaseModel, FitRecoversTheCoefficientsOfExactResiduals) {
  const CornerPhaseModel truth = RandomModel(0.01, 1);
  const std::vector<CornerSite> sites = RandomSites(600, 2);
  std::vector<Eigen::Vector2d> r;
  for (const auto& s : sites) r.push_back(truth.Error(s));
  const CornerPhaseModel fit = FitCornerPhaseModel(sites, r);
  EXPECT_LT((fit.coefficients - truth.coefficients).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(FitCornerPhaseModel(std::span(sites).first(89), std::span(r).first(89)), std::invalid_argument);
}

// (C1) depends on the phase only (a whole-pixel shift changes nothing) and on θ modulo π
TEST(CornerPhaseModel, ErrorIsPeriodicInThePixelAndInTheLineDirection) {
  const CornerPhaseModel m = RandomModel(0.01, 3);
  for (const auto& s : RandomSites(50, 4)) {
    const CornerSite moved{s.uv_px + Eigen::Vector2d(7.0, -3.0), s.theta_x_rad + std::numbers::pi,
                           s.theta_y_rad - std::numbers::pi};
    EXPECT_LT((m.Error(moved) - m.Error(s)).norm(), 1e-12);
  }
}

// (C2) inverts the detector: a corner detected at u + e(u) is corrected back to u (errors up to ≈ 0.07 px, as
// the default camera's; the iteration is a contraction there)
TEST(CornerPhaseModel, CorrectInvertsTheError) {
  const CornerPhaseModel m = RandomModel(0.01, 5);
  double worst = 0.0, largest_error = 0.0;
  for (const auto& s : RandomSites(200, 6)) {
    const Eigen::Vector2d detected = s.uv_px + m.Error(s);
    largest_error = std::max(largest_error, m.Error(s).norm());
    worst = std::max(worst, (m.Correct(detected, s.theta_x_rad, s.theta_y_rad) - s.uv_px).norm());
  }
  EXPECT_GT(largest_error, 0.05);
  EXPECT_LT(worst, 1e-8);
}

// the grid's line directions: an axis-aligned grid and the same grid turned by 30°
TEST(CornerPhaseModel, GridLineDirectionsFollowTheGrid) {
  for (const double turn : {0.0, std::numbers::pi / 6.0}) {
    const Eigen::Rotation2Dd R(turn);
    std::vector<Eigen::Vector2d> c;
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 9; ++x) c.push_back(Eigen::Vector2d(300, 200) + R * Eigen::Vector2d(40.0 * x, 40.0 * y));
    const auto theta = GridLineDirections(c, 9, 6);
    ASSERT_EQ(theta.size(), c.size());
    for (const auto& t : theta) {
      EXPECT_NEAR(t.x(), turn, 1e-12);
      EXPECT_NEAR(t.y(), turn + std::numbers::pi / 2.0, 1e-12);
    }
  }
  EXPECT_THROW(GridLineDirections(std::vector<Eigen::Vector2d>(10), 9, 6), std::invalid_argument);
}

}  // namespace
}  // namespace seatwin::optics
