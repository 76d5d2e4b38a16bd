// The laser registration's options beyond the thesis (slam/picp.h: `estimate_rotation`, `robust_scale_m`;
// slam/laser_slam.h: `VoxelMeans`), each against what it must do on simulated laser scans of the pipe-and-valve
// structure (laser_scan_fixtures.h) or against its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "slam/laser_slam.h"
#include "slam/picp.h"
#include "tests/slam/laser_scan_fixtures.h"

namespace seatwin::slam {
namespace {

constexpr double kDeg = M_PI / 180.0;

// two scans of `s` from bearings 15 deg apart, 2.5–2.6 m away; ref in S_a, new in S_b
struct TwoScans {
  testing::SimScan a, b;
  sim::PoseVec q_true;  // X_{S_a S_b}
};
TwoScans Scans(const testing::Structure& s_a, const testing::Structure& s_b) {
  const Eigen::Vector3d target(0.0, 0.0, 4.4);
  const sim::PoseVec X_WS_a = testing::LookAt(target, -100.0 * kDeg, 2.5, 1.6);
  const sim::PoseVec X_WS_b = testing::LookAt(target, -85.0 * kDeg, 2.6, 1.5);
  const testing::ScanPattern pat;
  return {testing::ScanStructure(s_a, X_WS_a, pat, 21), testing::ScanStructure(s_b, X_WS_b, pat, 22),
          sim::TailToTail(X_WS_a, X_WS_b)};
}

sim::Gaussian6 Guess(const sim::PoseVec& q, const Eigen::Vector3d& dt_m, double sigma_m, double sigma_rad) {
  sim::PoseVec g = q;
  g.head<3>() += dt_m;
  sim::Vector6d sd;
  sd << sigma_m, sigma_m, sigma_m, sigma_rad, sigma_rad, sigma_rad;
  return {g, sd.cwiseAbs2().asDiagonal()};
}

TEST(LaserRegistrationOptions, TranslationOnlyKeepsTheGuessRotationAndFindsTheTranslation) {
  const testing::Structure s = testing::PipeAndValveStructure();
  const TwoScans t = Scans(s, s);
  const sim::Gaussian6 q0 = Guess(t.q_true, {0.03, -0.02, 0.015}, 0.05, 0.5 * kDeg);
  PicpConfig cfg = LaserPicpConfig();
  cfg.estimate_rotation = false;
  const RegistrationResult r = Register(t.a.cloud_S, t.b.cloud_S, q0, cfg);
  const double e_m = (r.q.head<3>() - t.q_true.head<3>()).norm();
  std::cout << r.message << "; translation error " << 1e3 * e_m << " mm (guess 39 mm)\n";
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(r.q(k), q0.mean(k), 1e-12) << "the rotation is the guess's";
  EXPECT_LT(e_m, 0.005);
  // the rotation directions are reported unobserved: eigenvalue 0 along the three rotation axes
  EXPECT_GE(r.degenerate_directions, 3);
  EXPECT_EQ(r.hessian_eigenvalues.head<3>().norm(), 0.0);
  EXPECT_TRUE((r.hessian_eigenvectors.block<3, 3>(3, 0).isIdentity())) << r.hessian_eigenvectors;
  EXPECT_GT(r.hessian_eigenvalues(3), 0.0);
  // the same registration estimating all six: the rotation moves (the option is not a no-op)
  const RegistrationResult r6 = Register(t.a.cloud_S, t.b.cloud_S, q0, LaserPicpConfig());
  EXPECT_GT((r6.q.tail<3>() - q0.mean.tail<3>()).norm(), 1e-6);
}

TEST(LaserRegistrationOptions, GemanMcClureStopsASurfaceTheReferenceNeverSawFromPulling) {
  // the new scan sees a 4 cm plate on the floor that the reference scan did not (it was put there between
  // the scans): its points lie 4 cm above the reference's floor, inside the association gate
  const testing::Structure s = testing::PipeAndValveStructure();
  testing::Structure s_plate = s;
  s_plate.boxes.push_back({Eigen::Vector3d(-1.2, -1.9, s.floor_z_m - 0.04), Eigen::Vector3d(1.2, -0.9, s.floor_z_m)});
  const TwoScans t = Scans(s, s_plate);
  std::size_t on_plate = 0;
  for (const Eigen::Vector3d& p : t.b.truth_W) on_plate += std::abs(p.z() - (s.floor_z_m - 0.04)) < 1e-6;
  const double plate_fraction = static_cast<double>(on_plate) / static_cast<double>(t.b.truth_W.size());
  ASSERT_GT(plate_fraction, 0.1) << "the plate must be in the new scan's view";
  const sim::Gaussian6 q0 = Guess(t.q_true, {0.0, 0.0, 0.0}, 0.03, 0.3 * kDeg);
  PicpConfig plain = LaserPicpConfig();
  plain.estimate_rotation = false;
  PicpConfig robust = plain;
  robust.robust_scale_m = 0.01;
  // each registration with the plate against the same one without it (the same scans otherwise): what the plate moves
  const TwoScans t0 = Scans(s, s);
  const auto shift_m = [&](const PicpConfig& cfg) {
    const RegistrationResult with = Register(t.a.cloud_S, t.b.cloud_S, q0, cfg);
    const RegistrationResult without = Register(t0.a.cloud_S, t0.b.cloud_S, q0, cfg);
    std::cout << "  with the plate: " << with.message << "; error " << 1e3 * (with.q - t.q_true).head<3>().norm()
              << " mm; without: " << 1e3 * (without.q - t.q_true).head<3>().norm() << " mm\n";
    return (with.q.head<3>() - without.q.head<3>()).norm();
  };
  const double plain_m = shift_m(plain), robust_m = shift_m(robust);
  std::cout << "plate " << 100 * plate_fraction << " % of the new points; it moves the estimate by " << 1e3 * plain_m
            << " mm (plain), " << 1e3 * robust_m << " mm (Geman-McClure, c = 1 cm)\n";
  EXPECT_GT(plain_m, 0.002) << "without the option the plate pulls";
  EXPECT_LT(robust_m, 0.2 * plain_m);
  EXPECT_LT(robust_m, 5e-4);
}

TEST(LaserRegistrationOptions, VoxelMeansAreTheMeansOfTheirCellsWithTheirCovariancesOverNSquared) {
  Submap sm;
  const Eigen::Matrix3d P1 = Eigen::Vector3d(1e-4, 4e-4, 9e-4).asDiagonal();
  const Eigen::Matrix3d P2 = Eigen::Vector3d(4e-4, 1e-4, 1e-4).asDiagonal();
  // three points in the cell [0, 0.03)³, one in [0.03, 0.06) × [0, 0.03)², one at negative x
  sm.points.Add({0.001, 0.002, 0.003}, P1), sm.point_ping.push_back(7);
  sm.points.Add({0.031, 0.010, 0.010}, P2), sm.point_ping.push_back(8);
  sm.points.Add({0.011, 0.012, 0.013}, P2), sm.point_ping.push_back(9);
  sm.points.Add({0.021, 0.022, 0.029}, P1), sm.point_ping.push_back(10);
  sm.points.Add({-0.001, 0.0, 0.0}, P1), sm.point_ping.push_back(11);
  const double floor_m = 0.002;
  const Submap out = VoxelMeans(sm, 0.03, floor_m);
  ASSERT_EQ(out.points.size(), 3u);
  const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() * floor_m * floor_m;
  // ascending cells: x index −1, then (0, 0, 0), then (1, 0, 0)
  EXPECT_TRUE(out.points.points[0].isApprox(Eigen::Vector3d(-0.001, 0.0, 0.0)));
  EXPECT_TRUE(out.points.covariances[0].isApprox(P1 + F));
  EXPECT_TRUE(out.points.points[1].isApprox(Eigen::Vector3d(0.033, 0.036, 0.045) / 3.0));
  EXPECT_TRUE(out.points.covariances[1].isApprox((2.0 * P1 + P2) / 9.0 + F));
  EXPECT_EQ(out.point_ping[1], 9u) << "the middle point of the cell in input order";
  EXPECT_TRUE(out.points.points[2].isApprox(Eigen::Vector3d(0.031, 0.010, 0.010)));
  EXPECT_TRUE(out.points.covariances[2].isApprox(P2 + F));
  EXPECT_EQ(out.point_ping[2], 8u);
}

}  // namespace
}  // namespace seatwin::slam
