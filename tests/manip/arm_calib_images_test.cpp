// The scanner–arm calibration (manip/arm_calib.h, Palomer Ch.6 §4.2) from rendered images: the marker's passive
// images through the scanner camera's port with the default sensor noise (sensors/laser/calib_images.h), its
// corners detected (optics/calib_camera_in_air.h), Eq 4 solved; the estimate against the truth and its σ.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "manip/arm_calib.h"
#include "manip/arm_calib_views.h"
#include "manip/urdf_chain.h"
#include "optics/laser_scanner_config.h"
#include "tests/manip/arm_calib_fixture.h"

namespace seatwin::manip {
namespace {

using test::SmallCamera;
using test::TrueOffset;

constexpr int kViews = 20;
constexpr int kSeeds = 3;

struct SeedRun {
  RenderedMarkerViews views;
  ScannerArmCalibration calibration;
  Vector18 error;
  double nees = 0.0;
};

struct Fixture {
  optics::LaserScannerConfig config = SmallCamera();
  ScannerArmChains chains{ModelDirectory()};
  optics::LaserScannerOptics optics = optics::BuildOptics(config);
  scenes::ChessboardTarget board = MarkerBoard();
  ScannerArmTransforms design = chains.Design(MarkerMountDesign(board));
  ScannerArmTransforms truth = Perturb(design, TrueOffset());
  std::vector<SeedRun> runs;

  Fixture() {
    MarkerViewPlanOptions plan;
    plan.views = kViews;
    const auto configs = PlanMarkerViews(chains, optics.camera, board, design, plan, 1);
    const auto corners_M = scenes::ChessboardCorners_T(board);
    for (int s = 1; s <= kSeeds; ++s) {
      SeedRun r;
      r.views = RenderMarkerObservations(config, optics, chains, board, truth, design, configs, s);
      r.calibration = CalibrateScannerArm(chains, optics.camera, corners_M, r.views.observations, design);
      r.error = TransformError(r.calibration.estimate, truth);
      r.nees = r.error.dot(r.calibration.covariance.ldlt().solve(r.error));
      runs.push_back(r);
    }
  }
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

// seed 1 in full (each parameter within 3σ), then Σ_seeds NEES ~ χ²(18·kSeeds) when the covariance is right: inside
// its two-sided 99.9 % interval (Wilson–Hilferty: k(1 − 2/9k ± 3.29 √(2/9k))³). One test: ctest runs each test in
// its own process, and the rendering is the cost.
TEST(ManipArmCalibImages, WithinThreeSigmaOfTheTruthAndNeesOverSeedsIsChiSquare) {
  const SeedRun& r = F().runs[0];
  std::printf(
      "[figure] seed 1: %d of %d rendered views detected (the arm in %d of the images), corners against "
      "truth rms %.3f px max %.3f px\n",
      static_cast<int>(r.views.observations.size()), r.views.rendered, r.views.arm_in_image, r.views.corner_rms_px,
      r.views.corner_max_px);
  std::printf("[figure] reprojection rms %.3f px, σ̂ %.3f px, %d iterations\n", r.calibration.rms_px,
              std::sqrt(r.calibration.sigma2_px2), r.calibration.iterations);
  const char* names[3] = {"t3 (marker on Aee)", "t4 (Pb on Ab)", "t6 (S on Pt)"};
  for (int b = 0; b < 3; ++b) {
    const Vector6 e = r.error.segment<6>(6 * b), s = r.calibration.sigma.segment<6>(6 * b);
    std::printf(
        "[figure] %-19s est-true ω (%+.4f %+.4f %+.4f) mrad σ (%.4f %.4f %.4f) | v (%+.3f %+.3f %+.3f) mm "
        "σ (%.3f %.3f %.3f)\n",
        names[b], 1e3 * e(0), 1e3 * e(1), 1e3 * e(2), 1e3 * s(0), 1e3 * s(1), 1e3 * s(2), 1e3 * e(3), 1e3 * e(4),
        1e3 * e(5), 1e3 * s(3), 1e3 * s(4), 1e3 * s(5));
  }
  ASSERT_GE(r.views.observations.size(), static_cast<std::size_t>(kViews - 2));
  EXPECT_GE(r.views.arm_in_image, kViews / 2);  // the images show the arm beside the marker
  EXPECT_LT(r.views.corner_rms_px, 0.3);        // sub-pixel, and labelled as the board's corners (not a flipped grid)
  ASSERT_TRUE(r.calibration.converged && r.calibration.covariance_ok);
  for (int i = 0; i < 18; ++i) EXPECT_LT(std::abs(r.error(i)), 3.0 * r.calibration.sigma(i)) << "parameter " << i;
  // and the calibration matters: the design values are off by many σ
  const Vector18 design_error = TransformError(F().design, F().truth);
  EXPECT_GT(design_error.cwiseQuotient(r.calibration.sigma).cwiseAbs().maxCoeff(), 100.0);
  double sum = 0.0;
  for (std::size_t s = 0; s < F().runs.size(); ++s) {
    std::printf("[figure] seed %zu: NEES %.2f (%zu views, reprojection rms %.3f px)\n", s + 1, F().runs[s].nees,
                F().runs[s].views.observations.size(), F().runs[s].calibration.rms_px);
    sum += F().runs[s].nees;
  }
  const double k = 18.0 * kSeeds, a = 2.0 / (9.0 * k);
  const double lo = k * std::pow(1.0 - a - 3.29 * std::sqrt(a), 3), hi = k * std::pow(1.0 - a + 3.29 * std::sqrt(a), 3);
  std::printf("[figure] Σ NEES over %d seeds %.1f, χ²(%g) 99.9 %% interval [%.1f, %.1f]\n", kSeeds, sum, k, lo, hi);
  EXPECT_GT(sum, lo);
  EXPECT_LT(sum, hi);
}

}  // namespace
}  // namespace seatwin::manip
