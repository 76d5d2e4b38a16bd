// Fig 10 of Palomer Ch.6 (manip/arm_calib_residual.h): the laser scanner's points of the arm against the arm model,
// placed with the true, the estimated and the design calibration.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "manip/arm_calib.h"
#include "manip/arm_calib_residual.h"
#include "manip/arm_calib_views.h"
#include "manip/urdf_chain.h"
#include "optics/laser_scanner_config.h"
#include "sensors/laser/laser_scan.h"
#include "sim/rng.h"
#include "tests/manip/arm_calib_fixture.h"

namespace seatwin::manip {
namespace {

// the half-size camera (arm_calib_fixture.h), and a coarse scan (every 25th mirror step)
optics::LaserScannerConfig SmallScanner() {
  optics::LaserScannerConfig c = test::SmallCamera();
  c.scan.step_stride = 25;
  return c;
}

using test::TrueOffset;

TEST(ManipArmCalibResidual, ScannedArmOverlaysTheModelWithTheCalibration) {
  const optics::LaserScannerConfig config = SmallScanner();
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  const ScannerArmChains chains(ModelDirectory());
  const scenes::ChessboardTarget board = MarkerBoard();
  const ScannerArmTransforms design = chains.Design(MarkerMountDesign(board));
  const ScannerArmTransforms truth = Perturb(design, TrueOffset());
  const auto configs = PlanMarkerViews(chains, optics.camera, board, design, MarkerViewPlanOptions{}, 1);
  // the estimate: Eq 4 on exact corners + 0.05 px noise (the rendered images' detection error, arm_calib_images_test)
  auto obs = SyntheticObservations(chains, optics.camera, board, truth, configs);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    sim::Rng rng(3, sim::StreamId("test.arm_calib_residual"), k);
    for (auto& uv : obs[k].corners_px) uv += Eigen::Vector2d(rng.Normal(0.0, 0.05), rng.Normal(0.0, 0.05));
  }
  const ScannerArmCalibration c = CalibrateScannerArm(chains, optics.camera, scenes::ChessboardCorners_T(board), obs,
                                                      design);
  const auto t0 = std::chrono::steady_clock::now();
  const auto sheets = sensors::laser::CalibrateScan(config, optics);
  const MarkerConfiguration& q = configs[0];
  const auto points_S = ScanArmInScannerFrame(config, optics, sheets, chains, truth, q.q_arm, q.q_pan_tilt, 1);
  const double scan_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ArmScanResidual r_true = ArmScanResiduals(points_S, chains, truth, q.q_arm, q.q_pan_tilt);
  const ArmScanResidual r_est = ArmScanResiduals(points_S, chains, c.estimate, q.q_arm, q.q_pan_tilt);
  const ArmScanResidual r_design = ArmScanResiduals(points_S, chains, design, q.q_arm, q.q_pan_tilt);
  std::printf(
      "[figure] %zu arm points (scan %.1f s): distance to the model rms / max: true %.3f / %.3f mm, "
      "estimated %.3f / %.3f mm, design %.2f / %.2f mm\n",
      points_S.size(), scan_s, 1e3 * r_true.rms_m, 1e3 * r_true.max_m, 1e3 * r_est.rms_m, 1e3 * r_est.max_m,
      1e3 * r_design.rms_m, 1e3 * r_design.max_m);
  EXPECT_GT(points_S.size(), 200u);
  // the true calibration leaves the scanner's own error (sub-millimetre at 0.5–0.8 m); the estimate adds little
  // to it; the design values leave the mount errors (1–2 cm, ~1°) in plain sight, as the thesis's visual check
  EXPECT_LT(r_true.rms_m, 0.5e-3);
  EXPECT_LT(r_est.rms_m, r_true.rms_m + 0.05e-3);
  EXPECT_LT(r_est.max_m, r_true.max_m + 0.1e-3);
  EXPECT_GT(r_design.rms_m, 3e-3);
}

}  // namespace
}  // namespace seatwin::manip
