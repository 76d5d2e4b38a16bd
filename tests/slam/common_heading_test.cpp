// A heading error common to every submap (the AHRS's constant heading bias: a steel tank's magnetic bias) cannot be
// observed by relative registrations, so the SLAM must keep it in its covariance. Monte Carlo of a separately written
// generating process: a vehicle orbiting a structure (the laser tank run's geometry), its DR rotated by a drawn heading
// bias b ~ N(0, σ_b²) about the first pose plus DVL noise per step, registered by exact-but-noisy translation-only
// measurements between consecutive submaps (the laser SLAM's translation-only pICP). With the chained heading
// (slam/pose_slam.h "Chained heading"; what scenarios::ApplyNavigationBelief turns on for the laser SLAM) the
// submaps' yaw e²/σ² averages 1 and the NEES of x, y, yaw 3; with Eq (47)'s absolute heading the registrations
// collapse the first submap's yaw variance and every later submap carries the AHRS's averaged white noise only.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim/pose.h"
#include "sim/rng.h"
#include "slam/pose_slam.h"

namespace seatwin::slam {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kSigmaBiasRad = 0.5 * kDeg;  // the AHRS heading bias, 1σ
constexpr double kSigmaStepM = 0.02;          // DVL error per step between holds, 1σ per axis
constexpr double kSigmaRegM = 0.003;          // the registrations' translation noise, 1σ per axis
constexpr double kSigmaYawWhiteRad = 0.04 * kDeg;
constexpr double kSigmaStartM = 0.01;  // the first hold's position, 1σ per axis
constexpr int kSubmaps = 6;
constexpr int kDraws = 400;

// the truth: holds on an arc of radius 3 m around the structure, every 20°, facing its centre
sim::PoseVec TruthPose(int i) {
  const double a = (-100.0 + 20.0 * i) * kDeg;
  return sim::MakePose(3.0 * std::cos(a), 3.0 * std::sin(a), 2.5, 0.0, 0.0, a + M_PI);
}

struct Errors {
  double yaw_e2_s2 = 0.0;  // mean over draws and submaps of yaw e²/σ²
  double nees = 0.0;       // mean NEES of x, y, yaw (z, roll, pitch are exact here)
  double accepted_fraction = 0.0;
};

Errors MonteCarlo(double heading_random_walk) {
  PoseSlamConfig config;
  config.overlap_fraction = 1.0;  // no registrations of its own: the test's measurements only
  config.augmentation_noise_scale = 1.0;
  config.drift_sigma_fraction = 0.0;
  config.heading_random_walk_rad_per_sqrt_s = heading_random_walk;
  Errors out;
  for (int d = 0; d < kDraws; ++d) {
    sim::Rng rng(2026, sim::StreamId("common_heading_test"), static_cast<std::uint64_t>(d));
    const double b = rng.Normal(0.0, kSigmaBiasRad);
    const Eigen::Matrix2d Rb = Eigen::Rotation2Dd(b).toRotationMatrix();
    // the DR: the first position drawn from its prior, every step turned by the bias, plus DVL noise; yaw biased
    std::vector<sim::PoseVec> dr(kSubmaps);
    dr[0] = TruthPose(0);
    dr[0].head<2>() += Eigen::Vector2d(rng.Normal(0.0, kSigmaStartM), rng.Normal(0.0, kSigmaStartM));
    for (int i = 1; i < kSubmaps; ++i) {
      dr[i] = TruthPose(i);
      const Eigen::Vector2d step = TruthPose(i).head<2>() - TruthPose(i - 1).head<2>();
      dr[i].head<2>() = dr[i - 1].head<2>() + Rb * step +
                        Eigen::Vector2d(rng.Normal(0.0, kSigmaStepM), rng.Normal(0.0, kSigmaStepM));
    }
    for (auto& X : dr) X(5) += b;
    PoseSlam slam(config);
    for (int i = 0; i < kSubmaps; ++i) {
      Submap s;
      s.id = static_cast<std::uint64_t>(i);
      s.mp = 0;
      s.ping_t_ns = {static_cast<sim::TimeNs>(i) * 20'000'000'000};
      sim::Gaussian6 o{sim::Vector6d::Zero(), sim::Matrix6d::Zero()};
      if (i > 0) o.mean.head<2>() = dr[i].head<2>() - dr[i - 1].head<2>();
      o.mean.tail<4>() = dr[i].tail<4>();
      o.cov = (sim::Vector6d() << kSigmaStepM * kSigmaStepM, kSigmaStepM * kSigmaStepM, 1e-6, 1e-8, 1e-8,
               kSigmaYawWhiteRad * kSigmaYawWhiteRad)
                  .finished()
                  .asDiagonal();
      s.O = {o};
      // the first frame's prior: its position and the AHRS heading with its bias (the DR's honest attitude)
      sim::Matrix6d P0 = o.cov;
      P0(0, 0) = P0(1, 1) = kSigmaStartM * kSigmaStartM;
      P0(5, 5) += kSigmaBiasRad * kSigmaBiasRad;
      s.X_WI = {dr[i], P0};
      slam.AddSubmap(s);
    }
    // translation-only registrations between consecutive holds: the true relative translation plus noise
    Eigen::MatrixXd U = Eigen::MatrixXd::Zero(3, 6);
    U(0, 0) = U(1, 1) = U(2, 2) = 1.0;
    sim::Matrix6d R = sim::Matrix6d::Identity() * 1e-6;
    R.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * kSigmaRegM * kSigmaRegM;
    for (int i = 0; i + 1 < kSubmaps; ++i) {
      sim::PoseVec z = sim::TailToTail(TruthPose(i), TruthPose(i + 1));
      for (int k = 0; k < 3; ++k) z(k) += rng.Normal(0.0, kSigmaRegM);
      z.tail<3>() = sim::TailToTail(dr[i], dr[i + 1]).tail<3>();  // (rows not in U)
      bool accepted = false;
      slam.ApplyRelativeMeasurement(static_cast<std::size_t>(i), static_cast<std::size_t>(i + 1), z, R, U, &accepted);
      out.accepted_fraction += accepted;
    }
    for (int i = 0; i < kSubmaps; ++i) {
      const sim::Vector6d e = sim::PoseDifference(slam.pose(static_cast<std::size_t>(i)), TruthPose(i));
      const sim::Matrix6d P = slam.covariance(static_cast<std::size_t>(i));
      out.yaw_e2_s2 += e(5) * e(5) / P(5, 5);
      const Eigen::Vector3d e3(e(0), e(1), e(5));
      Eigen::Matrix3d P3;
      const int k3[3] = {0, 1, 5};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) P3(r, c) = P(k3[r], k3[c]);
      out.nees += e3.dot(P3.ldlt().solve(e3));
    }
  }
  out.yaw_e2_s2 /= kDraws * kSubmaps;
  out.nees /= kDraws * kSubmaps;
  out.accepted_fraction /= kDraws * (kSubmaps - 1);
  return out;
}

TEST(CommonHeading, ChainedHeadingKeepsAnUnobservableHeadingBiasInTheCovariance) {
  const Errors chained = MonteCarlo(1e-7);  // (a random walk of ~0: the chain, not the walk, is under test)
  const Errors absolute = MonteCarlo(0.0);
  std::cout << "[report] " << kDraws << " draws x " << kSubmaps << " submaps: yaw e2/s2 chained " << chained.yaw_e2_s2
            << ", absolute (Eq (47)) " << absolute.yaw_e2_s2 << "; NEES chained " << chained.nees << ", absolute "
            << absolute.nees << " (x, y, yaw: 3 expected); registrations accepted " << chained.accepted_fraction << ", "
            << absolute.accepted_fraction << "\n";
  // the χ² gate (gate_probability 0.99) passes what the model predicts
  EXPECT_GT(chained.accepted_fraction, 0.97);
  // 2400 samples of a χ²₁ mean: 1 ± 0.03 (1σ); the band is ±15 %
  EXPECT_NEAR(chained.yaw_e2_s2, 1.0, 0.15);
  EXPECT_NEAR(chained.nees, 3.0, 0.45);
  // without the chain the bias is "observed": overconfident by orders of magnitude
  EXPECT_GT(absolute.yaw_e2_s2, 20.0);
  EXPECT_GT(absolute.nees, 20.0);
}

}  // namespace
}  // namespace seatwin::slam
