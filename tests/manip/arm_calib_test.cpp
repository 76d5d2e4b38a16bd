// The scanner–arm calibration (manip/arm_calib.h, Palomer Ch.6 §4.2, Eq 3–4) on exact and on Gaussian-noised
// synthetic correspondences: recovery of t3, t4, t6 to 1e-6, and the covariance against a Monte Carlo of the
// generating process (pixel noise drawn here, separately from the solver).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "manip/arm_calib.h"
#include "manip/arm_calib_views.h"
#include "manip/urdf_chain.h"
#include "optics/laser_scanner_config.h"
#include "sim/rng.h"
#include "tests/manip/arm_calib_fixture.h"

namespace seatwin::manip {
namespace {

using test::SmallCamera;
using test::TrueOffset;

struct Fixture {
  ScannerArmChains chains{ModelDirectory()};
  optics::LaserScannerOptics optics = optics::BuildOptics(SmallCamera());
  scenes::ChessboardTarget board = MarkerBoard();
  ScannerArmTransforms design = chains.Design(MarkerMountDesign(board));
  ScannerArmTransforms truth = Perturb(design, TrueOffset());
  std::vector<MarkerConfiguration> configs = PlanMarkerViews(chains, optics.camera, board, design,
                                                             MarkerViewPlanOptions{}, 1);
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

double NormOf(const Vector18& e, int block, int part) { return e.segment<3>(6 * block + 3 * part).norm(); }

TEST(ManipArmCalib, ViewsArePlannedWithTheMarkerInSight) {
  ASSERT_EQ(F().configs.size(), 24u);
  const auto obs = SyntheticObservations(F().chains, F().optics.camera, F().board, F().truth, F().configs);
  EXPECT_GE(obs.size(), 22u);  // the true mount may push a board planned near the edge out of the image
  // the chains as the URDF: t4 t5 t6 = the pan-and-tilt's FK at the design values
  const JointVector q = Eigen::Vector2d(0.3, -0.2);
  EXPECT_LT(TransformError(F().chains.CameraPose(F().design, q), F().chains.pan_tilt().ForwardKinematics(q)).norm(),
            1e-12);
}

// the planner keeps the board whole in sight: a marker centred on the tool axis 0.03 m behind the tip, seen along
// the tool, is hidden by the tool itself at every configuration; the design mount beside the tool is not
TEST(ManipArmCalib, AMarkerHiddenBehindTheToolIsNeverPlanned) {
  Eigen::Isometry3d behind = Eigen::Isometry3d::Identity();
  behind.translation() = Eigen::Vector3d(0.0, 0.0, -0.03) - Eigen::Vector3d(0.05, 0.04, 0.0);  // board centre
  MarkerViewPlanOptions plan;
  plan.max_candidates = 60;
  plan.views = 60;
  const auto hidden = PlanMarkerViews(F().chains, F().optics.camera, F().board, F().chains.Design(behind), plan, 1);
  const auto beside = PlanMarkerViews(F().chains, F().optics.camera, F().board, F().design, plan, 1);
  std::printf("[figure] of 60 candidates: %zu planned beside the tool, %zu behind it\n", beside.size(), hidden.size());
  EXPECT_EQ(hidden.size(), 0u);
  EXPECT_GE(beside.size(), 5u);
}

TEST(ManipArmCalib, NoiseFreeCorrespondencesRecoverTheTransforms) {
  const auto obs = SyntheticObservations(F().chains, F().optics.camera, F().board, F().truth, F().configs);
  const auto corners_M = scenes::ChessboardCorners_T(F().board);
  // the design values are far off in the image: the recovery is not a start at the answer
  double start_sq = 0.0;
  for (const auto& o : obs) {
    const auto uv = PredictMarkerCorners(F().chains, F().optics.camera, corners_M, F().design, o.q_arm, o.q_pan_tilt);
    for (std::size_t i = 0; i < uv.size(); ++i) start_sq += (uv[i] - o.corners_px[i]).squaredNorm();
  }
  const double start_rms = std::sqrt(start_sq / (obs.size() * corners_M.size()));
  EXPECT_GT(start_rms, 10.0);
  const ScannerArmCalibration c = CalibrateScannerArm(F().chains, F().optics.camera, corners_M, obs, F().design);
  const Vector18 e = TransformError(c.estimate, F().truth);
  std::printf(
      "[figure] noise-free: %zu views, start rms %.1f px, final rms %.2e px, |error| max %.2e, %d iterations, "
      "Jacobian condition %.1f\n",
      obs.size(), start_rms, c.rms_px, e.cwiseAbs().maxCoeff(), c.iterations, c.jacobian_condition);
  for (int b = 0; b < 3; ++b) {
    EXPECT_LT(NormOf(e, b, 0), 1e-6) << "rotation of t" << (b == 0 ? 3 : b == 1 ? 4 : 6);
    EXPECT_LT(NormOf(e, b, 1), 1e-6) << "translation of t" << (b == 0 ? 3 : b == 1 ? 4 : 6);
  }
  EXPECT_LT(c.rms_px, 1e-6);
  EXPECT_EQ(c.jacobian_rank, 18);
  EXPECT_TRUE(c.covariance_ok);
}

// the chains' gauge: with the tilt never moved, t4 · Tz(d) Rz(α) · Rz(pan) Tz(−0.08) · t6 equals
// t4 · Rz(pan) Tz(−0.08) · Tz(d) Rz(α) t6 for every pan (all about the pan axis commute), so two directions of
// [δ4; δ6] are unseen: the Jacobian's rank drops to 16 and the covariance is refused
TEST(ManipArmCalib, WithoutTiltTheChainsHaveAGaugeAndTheCovarianceIsRefused) {
  MarkerViewPlanOptions plan;
  plan.tilt_max_rad = 0.0;
  const auto configs = PlanMarkerViews(F().chains, F().optics.camera, F().board, F().design, plan, 2);
  const auto obs = SyntheticObservations(F().chains, F().optics.camera, F().board, F().truth, configs);
  ASSERT_GE(obs.size(), 20u);
  const auto corners_M = scenes::ChessboardCorners_T(F().board);
  const ScannerArmCalibration c = CalibrateScannerArm(F().chains, F().optics.camera, corners_M, obs, F().design);
  std::printf("[figure] tilt fixed: Jacobian rank %d, condition %.2e (all configurations: rank 18)\n", c.jacobian_rank,
              c.jacobian_condition);
  EXPECT_EQ(c.jacobian_rank, 16);
  EXPECT_FALSE(c.covariance_ok);
  EXPECT_LT(c.rms_px, 1e-6);  // the corners are still fitted exactly: the data cannot tell
}

// Monte Carlo of the generating process: exact corners + N(0, σ²) pixel noise drawn here; the solver's σ̂²-scaled
// covariance against the spread of the estimates, and the NEES against χ²(18)
TEST(ManipArmCalib, CovarianceMatchesAMonteCarloOfPixelNoise) {
  const auto exact = SyntheticObservations(F().chains, F().optics.camera, F().board, F().truth, F().configs);
  const auto corners_M = scenes::ChessboardCorners_T(F().board);
  constexpr int kTrials = 40;
  constexpr double kSigmaPx = 0.25;
  std::vector<Vector18> errors;
  Matrix18 mean_cov = Matrix18::Zero();
  double nees_sum = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    sim::Rng rng(7, sim::StreamId("test.arm_calib_noise"), t);
    auto obs = exact;
    for (auto& o : obs)
      for (auto& uv : o.corners_px) uv += Eigen::Vector2d(rng.Normal(0.0, kSigmaPx), rng.Normal(0.0, kSigmaPx));
    const ScannerArmCalibration c = CalibrateScannerArm(F().chains, F().optics.camera, corners_M, obs, F().design);
    ASSERT_TRUE(c.converged && c.covariance_ok);
    const Vector18 e = TransformError(c.estimate, F().truth);
    errors.push_back(e);
    mean_cov += c.covariance / kTrials;
    nees_sum += e.dot(c.covariance.ldlt().solve(e));
  }
  Vector18 sample_var = Vector18::Zero();
  for (const Vector18& e : errors) sample_var += e.cwiseAbs2() / kTrials;  // about the truth (unbiased estimator)
  const Vector18 ratio = sample_var.cwiseQuotient(mean_cov.diagonal());
  const double nees = nees_sum / kTrials;
  std::printf("[figure] Monte Carlo (%d trials, %.2f px): NEES mean %.2f (χ²18: 18), variance ratio %.2f … %.2f\n",
              kTrials, kSigmaPx, nees, ratio.minCoeff(), ratio.maxCoeff());
  // the mean of 40 χ²(18) lies within 18 ± 3 (±3.2 standard errors); one variance from 40 draws within
  // [0.45, 1.8] of its expectation at ±3.5 standard errors (relative σ √(2/40) = 0.22)
  EXPECT_GT(nees, 15.0);
  EXPECT_LT(nees, 21.0);
  EXPECT_GT(ratio.minCoeff(), 0.45);
  EXPECT_LT(ratio.maxCoeff(), 1.8);
}

}  // namespace
}  // namespace seatwin::manip
