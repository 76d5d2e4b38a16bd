#include "slam/pose_slam.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <iostream>

#include "test_utils/numeric_jacobian.h"
#include "tests/slam/pose_slam_fixtures.h"

namespace seatwin::slam {
namespace {

using sim::Matrix6d;
using sim::PoseVec;
using sim::Vector6d;

const auto kPoseDiff = [](const PoseVec& a, const PoseVec& b) { return sim::PoseDifference(a, b); };

// the configuration the fixtures are scored with (see the report in the final note)
PoseSlamConfig TestConfig() { return PoseSlamConfig::Recommended25D(); }

test::Survey NoisySurvey(std::uint64_t seed, double sigma_dvl = 0.05) {
  const auto truth = test::LawnmowerTruth({});
  return test::RunBiasedSurvey(truth, test::RoughSeabed(30.0), test::NoisySurveySpec(sigma_dvl, 0.002, seed),
                               Eigen::Vector3d::Zero());
}

std::vector<PoseVec> DrPoses(const test::Survey& s) {
  std::vector<PoseVec> out;
  for (const auto& m : s.submaps) out.push_back(m.X_WI.mean);
  return out;
}

TEST(PoseSlam, BlendedCorrectionIsEachSubmapsOwnAtItsEndsAndContinuousBetween) {
  // a DR pose between the centres of submaps a and b, whose corrections differ by 0.4 m and 2 deg of yaw
  const sim::PoseVec X_WB = sim::MakePose(10.0, 5.0, 20.0, 0.01, -0.02, 0.6);
  const sim::PoseVec Xa_dr = sim::MakePose(8.0, 4.0, 20.0, 0.0, 0.0, 0.55),
                     Xb_dr = sim::MakePose(12.0, 6.0, 20.0, 0, 0, 0.65);
  const sim::PoseVec Xa = sim::MakePose(8.1, 3.9, 20.05, 0.0, 0.0, 0.56);
  const sim::PoseVec Xb = sim::MakePose(12.4, 6.2, 19.9, 0.0, 0.0, 0.65 + 2.0 * M_PI / 180.0);
  const sim::PoseVec Pa = sim::Compound(Xa, sim::TailToTail(Xa_dr, X_WB));  // PoseSlam::CorrectedPose's rule
  const sim::PoseVec Pb = sim::Compound(Xb, sim::TailToTail(Xb_dr, X_WB));
  EXPECT_LT(sim::PoseDifference(BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xb_dr, Xb, 0.0), Pa).norm(), 1e-12);
  EXPECT_LT(sim::PoseDifference(BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xb_dr, Xb, 1.0), Pb).norm(), 1e-12);
  const sim::PoseVec mid = BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xb_dr, Xb, 0.5);
  EXPECT_LT((mid.head<3>() - 0.5 * (Pa.head<3>() + Pb.head<3>())).norm(), 1e-12);
  EXPECT_NEAR(sim::PoseDifference(mid, Pa)(5), 0.5 * sim::PoseDifference(Pb, Pa)(5), 1e-9) << "half the yaw";
  // continuous: a small change of alpha moves the pose a little
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    const sim::PoseVec p0 = BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xb_dr, Xb, k / 100.0);
    const sim::PoseVec p1 = BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xb_dr, Xb, (k + 1) / 100.0);
    worst = std::max(worst, (p1.head<3>() - p0.head<3>()).norm());
  }
  EXPECT_LT(worst, 1.01 * (Pb.head<3>() - Pa.head<3>()).norm() / 100.0);
  // equal corrections: the blend is that correction at any alpha
  EXPECT_LT(sim::PoseDifference(BlendedCorrectedPose(X_WB, Xa_dr, Xa, Xa_dr, Xa, 0.37), Pa).norm(), 1e-12);
}

TEST(PoseSlam, ChiSquareQuantileMatchesTables) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 3), 7.8147, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 1), 6.6349, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 6), 16.8119, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.5, 2), 2.0 * std::log(2.0), 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 3), 16.2662, 1e-4);
}

TEST(PoseSlam, AugmentationJacobiansMatchNumeric) {
  const PoseVec x = sim::MakePose(3, -4, 20, 0.1, -0.05, 2.9);
  const Vector6d q = (Vector6d() << 1.5, -0.7, 21, 0.02, 0.03, -3.0).finished();
  Matrix6d Jx, Jq;
  AugmentPose(x, q, &Jx, &Jq);
  const auto fx = [&](const PoseVec& v) { return AugmentPose(v, q, nullptr, nullptr); };
  const auto fq = [&](const Vector6d& v) { return AugmentPose(x, v, nullptr, nullptr); };
  EXPECT_TRUE(Jx.isApprox(seatwin::test::NumericJacobian<6, 6>(fx, x, kPoseDiff), 1e-7));
  EXPECT_TRUE(Jq.isApprox(seatwin::test::NumericJacobian<6, 6>(fq, q, kPoseDiff), 1e-7));
}

TEST(PoseSlam, ChainedHeadingAugmentationJacobiansAndRotation) {
  const PoseVec x = sim::MakePose(3, -4, 20, 0.1, -0.05, 2.9);
  const double yaw_dr = 2.85;  // S_n's heading was corrected by +0.05 rad
  const Vector6d q = (Vector6d() << 1.5, -0.7, 21, 0.02, 0.03, -3.0).finished();
  Matrix6d Jx, Jq;
  const PoseVec y = AugmentPoseChainedHeading(x, yaw_dr, q, &Jx, &Jq);
  const auto fx = [&](const PoseVec& v) { return AugmentPoseChainedHeading(v, yaw_dr, q, nullptr, nullptr); };
  const auto fq = [&](const Vector6d& v) { return AugmentPoseChainedHeading(x, yaw_dr, v, nullptr, nullptr); };
  EXPECT_TRUE(Jx.isApprox(seatwin::test::NumericJacobian<6, 6>(fx, x, kPoseDiff), 1e-7));
  EXPECT_TRUE(Jq.isApprox(seatwin::test::NumericJacobian<6, 6>(fq, q, kPoseDiff), 1e-7));
  // the DR step turned by the correction, its length kept; the heading shifted by it
  const Eigen::Vector2d step = y.head<2>() - x.head<2>();
  EXPECT_NEAR(step.norm(), q.head<2>().norm(), 1e-12);
  EXPECT_NEAR(std::atan2(step.y(), step.x()) - std::atan2(q(1), q(0)), 0.05, 1e-12);
  EXPECT_NEAR(sim::WrapAngle(y(5) - q(5)), 0.05, 1e-12);
  EXPECT_EQ(y(2), q(2));
  // no correction: Eq (47)
  const PoseVec y0 = AugmentPoseChainedHeading(x, x(5), q, nullptr, nullptr);
  EXPECT_LT(sim::PoseDifference(y0, AugmentPose(x, q, nullptr, nullptr)).norm(), 1e-12);
}

TEST(PoseSlam, ChainedHeadingGrowsTheRelativeHeadingUncertaintyWithTime) {
  const test::Survey s = NoisySurvey(3);
  ASSERT_GE(s.submaps.size(), 4u);
  PoseSlamConfig literal = TestConfig(), chained = TestConfig();
  literal.overlap_fraction = chained.overlap_fraction = 1.0;  // no registrations
  chained.heading_random_walk_rad_per_sqrt_s = 0.001;
  PoseSlam a(literal), b(chained);
  for (const auto& m : s.submaps) a.AddSubmap(m), b.AddSubmap(m);
  ASSERT_TRUE(a.registrations().empty() && b.registrations().empty());
  const std::size_t last = s.submaps.size() - 1;
  // without registrations the poses stay the dead-reckoning ones either way
  for (std::size_t i = 0; i <= last; ++i) {
    EXPECT_LT(sim::PoseDifference(a.pose(i), b.pose(i)).norm(), 1e-9) << i;
  }
  // yaw variance: absolute per submap in Eq (47); chained, it grows by σ² Δt per step
  const double dt_s = 1e-9 * static_cast<double>(s.submaps[last].ping_t_ns[s.submaps[last].mp] -
                                                 s.submaps[0].ping_t_ns[s.submaps[0].mp]);
  EXPECT_LT(a.covariance(last)(5, 5), 1e-3 * 1e-3 * dt_s * 0.1);
  EXPECT_NEAR(b.covariance(last)(5, 5) - b.covariance(0)(5, 5), 1e-3 * 1e-3 * dt_s, 0.2 * 1e-3 * 1e-3 * dt_s);
}

TEST(PoseSlam, MeasurementJacobianMatchesNumeric) {
  Eigen::VectorXd x(18);
  x << 1, 2, 20, 0.05, -0.02, 0.3, 7, -1, 21, -0.03, 0.04, 2.5, 15, 5, 19, 0.01, 0.02, -2.8;
  Eigen::MatrixXd H;
  RelativeMeasurement(x, 0, 2, &H);
  ASSERT_EQ(H.rows(), 6);
  ASSERT_EQ(H.cols(), 18);
  for (int j = 0; j < 18; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += 1e-6;
    xm(j) -= 1e-6;
    const Vector6d col =
        sim::PoseDifference(RelativeMeasurement(xp, 0, 2, nullptr), RelativeMeasurement(xm, 0, 2, nullptr)) / 2e-6;
    EXPECT_TRUE(col.isApprox(H.col(j), 1e-6) || (col - H.col(j)).norm() < 1e-8) << "column " << j;
  }
  EXPECT_TRUE(H.middleCols(6, 6).isZero());
}

TEST(PoseSlam, AugmentationWithoutUpdatesReproducesDeadReckoning) {
  const test::Survey s = NoisySurvey(5);
  ASSERT_GE(s.submaps.size(), 5u);
  PoseSlamConfig c = TestConfig();
  c.overlap_fraction = 1.0;  // nothing overlaps more than everything: no registrations
  const PoseSlam slam = test::RunSlam(s, c);
  EXPECT_TRUE(slam.registrations().empty());
  // the literal eq. (42)–(47): the Δ's telescope up to the DR filter's own corrections of the stored x_mb
  // between pings (cm); z and attitude exactly
  c.augmentation_mean = AugmentationMean::kDisplacements;
  const PoseSlam literal = test::RunSlam(s, c);
  double worst_literal = 0.0;
  for (std::size_t i = 0; i < s.submaps.size(); ++i) {
    EXPECT_LT(sim::PoseDifference(slam.pose(i), s.submaps[i].X_WI.mean).norm(), 1e-9) << i;
    const Vector6d d = sim::PoseDifference(literal.pose(i), s.submaps[i].X_WI.mean);
    worst_literal = std::max(worst_literal, d.head<2>().norm());
    EXPECT_LT(d.head<2>().norm(), 0.05) << i;
    EXPECT_LT(d.tail<4>().norm(), 1e-12) << i;
    // the same covariance either way; horizontal variance grows along the chain, depth and attitude are
    // the DR's absolute ones
    EXPECT_EQ(slam.covariance(i), literal.covariance(i));
    if (i > 0) {
      EXPECT_GT(slam.covariance(i)(0, 0), slam.covariance(i - 1)(0, 0));
    }
    EXPECT_NEAR(slam.covariance(i)(2, 2), s.submaps[i].O[s.submaps[i].mp].cov(2, 2), 1e-15);
  }
  std::cout << "[report] literal Σo_k chain vs DR X_WI: worst horizontal difference " << worst_literal << " m\n";
  // cross-covariance kept: x of the last pose is correlated with the first one's
  EXPECT_GT(slam.state_covariance()(6 * (s.submaps.size() - 1), 0), 0.0);
}

// three poses along a line with a chained prior; a measurement between the first and the last
struct Chain {
  PoseSlam slam{PoseSlamConfig{}};
  std::vector<PoseVec> truth;
};

Chain MakeChain(const PoseVec& drift, const PoseSlamConfig& config = {}) {
  Chain c{PoseSlam{config}, {}};
  std::vector<Submap> maps(3);
  for (int i = 0; i < 3; ++i) {
    c.truth.push_back(sim::MakePose(20.0 * i, 0.0, 20.0, 0.01, -0.02, 0.1 * i));
    maps[i].id = i;
    maps[i].mp = 1;
    // o_k: [Δx Δy z φ θ ψ]; pings 0, 1 (centre), 2; the drift shows up as a Δ error on the first ping
    for (int k = 0; k < 3; ++k) {
      sim::Gaussian6 o{Vector6d::Zero(), Matrix6d::Zero()};
      o.mean.tail<4>() = c.truth[i].tail<4>();
      o.mean(0) = (i == 0 && k == 0) ? 0.0 : (k == 0 ? 10.0 : (k == 1 ? 0.0 : 10.0));
      if (k == 1) o.mean.head<2>() = (i == 0 ? Eigen::Vector2d(0, 0) : Eigen::Vector2d(0, 0));
      if (i > 0 && k == 0) o.mean.head<2>() += drift.head<2>() / 2;
      if (i > 0 && k == 1) o.mean.head<2>() += drift.head<2>() / 2;
      o.cov = (Vector6d() << 0.01, 0.01, 1e-4, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
      maps[i].O.push_back(o);
    }
    // the DR pose the submap was formed with carries the same drift
    PoseVec X = c.truth[i];
    X.head<2>() += i * drift.head<2>();
    maps[i].X_WI = {X, Matrix6d::Identity() * 1e-6};
  }
  for (auto& m : maps) c.slam.AddSubmap(m);
  return c;
}

TEST(PoseSlam, ExactRelativeMeasurementIsReproducedAndSpreadsAlongTheChain) {
  const PoseVec drift = sim::MakePose(0.4, -0.3, 0, 0, 0, 0);
  Chain c = MakeChain(drift);
  // the prior chains the drift: pose 2 off by 2·drift, pose 1 by drift
  EXPECT_NEAR((c.slam.pose(2) - c.truth[2]).head<2>().norm(), 2 * drift.head<2>().norm(), 1e-9);
  const PoseVec z = sim::TailToTail(c.truth[0], c.truth[2]);
  bool accepted = false;
  c.slam.ApplyRelativeMeasurement(0, 2, z, Matrix6d::Identity() * 1e-12, Eigen::MatrixXd::Identity(6, 6), &accepted);
  ASSERT_TRUE(accepted);
  // the measured relative pose is reproduced exactly
  // (one EKF step: the residual is the linearisation error, 1e-3 of the 0.5 m correction)
  EXPECT_LT(sim::PoseDifference(sim::TailToTail(c.slam.pose(0), c.slam.pose(2)), z).norm(), 1e-3);
  // the middle pose moved back by about half the correction (equal increments)
  EXPECT_LT((c.slam.pose(1) - c.truth[1]).head<2>().norm(), 0.2 * drift.head<2>().norm());
  // a gross outlier (10 m off) is gated and changes nothing
  const Eigen::VectorXd before = c.slam.state();
  PoseVec bad = z;
  bad(0) += 10.0;
  c.slam.ApplyRelativeMeasurement(0, 2, bad, Matrix6d::Identity() * 1e-4, Eigen::MatrixXd::Identity(6, 6), &accepted);
  EXPECT_FALSE(accepted);
  EXPECT_EQ(c.slam.state(), before);
}

TEST(PoseSlam, SubspaceUpdateIgnoresUnobservedDirections) {
  // only z and roll/pitch observed (a flat-seabed registration): an error in x of z changes nothing
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(3, 6);
  U(0, 2) = U(1, 3) = U(2, 4) = 1.0;
  PoseVec z = sim::TailToTail(MakeChain(PoseVec::Zero()).truth[0], MakeChain(PoseVec::Zero()).truth[2]);
  z(2) += 0.05;
  Chain a = MakeChain(sim::MakePose(0.4, -0.3, 0, 0, 0, 0)), b = MakeChain(sim::MakePose(0.4, -0.3, 0, 0, 0, 0));
  bool ok_a = false, ok_b = false;
  a.slam.ApplyRelativeMeasurement(0, 2, z, Matrix6d::Identity() * 1e-6, U, &ok_a);
  z(0) += 5.0;
  z(5) += 0.3;
  b.slam.ApplyRelativeMeasurement(0, 2, z, Matrix6d::Identity() * 1e-6, U, &ok_b);
  ASSERT_TRUE(ok_a && ok_b);
  EXPECT_LT((a.slam.state() - b.slam.state()).norm(), 1e-12);
  // and the observed rows are reproduced (R is tiny)
  const PoseVec h = sim::TailToTail(a.slam.pose(0), a.slam.pose(2));
  EXPECT_NEAR(h(2), z(2), 3e-3);  // 3σ of R
  EXPECT_NEAR(h(3), z(3), 3e-3);
  EXPECT_NEAR(h(4), z(4), 3e-3);
}

TEST(PoseSlam, NoiseFreeNavigationGivesTheTruth) {
  const auto truth = test::LawnmowerTruth({});
  test::SurveySpec spec = test::NoisySurveySpec(0.0, 0.0, 3);
  spec.nav.sigma_rpy_rad.setZero();
  spec.nav.sigma_rate_radps.setZero();
  spec.nav.sigma_depth_m = 0.0;
  spec.mbes.sigma_range_m = spec.mbes.sigma_angle_rad = 0.0;
  const test::Survey s = test::RunBiasedSurvey(truth, test::RoughSeabed(30.0), spec, Eigen::Vector3d::Zero());
  PoseSlamConfig c = TestConfig();
  c.augmentation_noise_scale = c.registration_covariance_scale = 1.0;
  const PoseSlam slam = test::RunSlam(s, c);
  int accepted = 0;
  for (const auto& r : slam.registrations()) accepted += r.accepted ? 1 : 0;
  EXPECT_GE(accepted, 3);
  const double rmse = test::PositionRmse(s, slam.poses());
  std::cout << "[report] noise-free: " << accepted << "/" << slam.registrations().size()
            << " registrations accepted, SLAM position RMSE " << rmse * 1e3 << " mm\n";
  EXPECT_LT(rmse, 0.01);
  for (std::size_t i = 0; i < slam.size(); ++i)
    EXPECT_LT(sim::PoseDifference(slam.pose(i), test::TrueSubmapPose(s, s.submaps[i])).tail<3>().norm(), 2e-3);
  // per-ping poses rebuilt from the corrected submap poses stay on the truth too
  double worst = 0.0;
  std::size_t ping = 0;
  for (std::size_t i = 0; i < slam.size(); ++i)
    for (std::size_t k = 0; k < s.submaps[i].O.size(); ++k, ++ping) {
      const PoseVec X = slam.CorrectedPose(i, s.dr[ping].X_WB);
      worst = std::max(worst, (X.head<3>() - test::TruthAt(s.truth, s.dr[ping].t_ns).x.head<3>()).norm());
    }
  EXPECT_EQ(ping, s.dr.size());
  EXPECT_LT(worst, 0.03);
}

TEST(PoseSlam, SurveyIsCloserToTruthThanDeadReckoningAndReportsNees) {
  // monte carlo over independent white navigation noise (drift only from DVL and AHRS noise)
  const int runs = 6;
  double dr_sq = 0.0, slam_sq = 0.0, nees = 0.0, upd_sq = 0.0, guess_sq = 0.0;
  int poses = 0, accepted = 0, attempted = 0, better = 0;
  for (int run = 0; run < runs; ++run) {
    const test::Survey s = NoisySurvey(100 + run);
    const PoseSlam slam = test::RunSlam(s, TestConfig());
    const double dr = test::PositionRmse(s, DrPoses(s)), sl = test::PositionRmse(s, slam.poses());
    better += sl < dr ? 1 : 0;
    dr_sq += dr * dr;
    slam_sq += sl * sl;
    for (std::size_t i = 0; i < slam.size(); ++i) {
      const Vector6d e = sim::PoseDifference(slam.pose(i), test::TrueSubmapPose(s, s.submaps[i]));
      nees += sim::MahalanobisSq<6>(e, slam.covariance(i) + Matrix6d::Identity() * 1e-14);
      ++poses;
    }
    // each update scored against the true relative pose
    for (const auto& r : slam.registrations()) {
      ++attempted;
      if (!r.accepted) continue;
      ++accepted;
      const PoseVec q_true = sim::TailToTail(test::TrueSubmapPose(s, s.submaps[r.ref_indices[0]]),
                                             test::TrueSubmapPose(s, s.submaps[r.new_index]));
      ASSERT_EQ(r.U.rows(), r.dof);
      ASSERT_EQ(r.U.cols(), 6);
      upd_sq += sim::PoseDifference(r.result.q, q_true).head<3>().squaredNorm();
      guess_sq += sim::PoseDifference(r.q0.mean, q_true).head<3>().squaredNorm();
    }
  }
  const double dr_rmse = std::sqrt(dr_sq / runs), slam_rmse = std::sqrt(slam_sq / runs);
  const double mean_nees = nees / poses;
  const auto band = test::NeesBand95(poses, 6);
  std::cout << "[report] " << runs << " runs: DR RMSE " << dr_rmse << " m, SLAM RMSE " << slam_rmse << " m (" << better
            << "/" << runs << " runs better); " << accepted << "/" << attempted
            << " registrations accepted, translation RMSE of accepted q̂ " << std::sqrt(upd_sq / std::max(accepted, 1))
            << " m vs guess " << std::sqrt(guess_sq / std::max(accepted, 1)) << " m; mean NEES of the " << poses
            << " submap poses " << mean_nees << " (6 dof, 95 % band [" << band.first << ", " << band.second << "])\n";
  EXPECT_LT(slam_rmse, 0.7 * dr_rmse);
  EXPECT_GE(better, runs - 1);
  EXPECT_GT(accepted, attempted / 2);
  EXPECT_LT(std::sqrt(upd_sq / accepted), 0.6 * std::sqrt(guess_sq / accepted));
  // consistency: recorded, bounded loosely (see the report for the figure)
  EXPECT_LT(mean_nees, 20.0);
}

TEST(PoseSlam, FourDofUpdatesUseOnlyXyzYawAndStillCorrectTheSurvey) {
  const test::Survey s = NoisySurvey(101);
  PoseSlamConfig four = TestConfig(), six = TestConfig();
  four.update_roll_pitch = false;
  six.update_roll_pitch = true;
  const PoseSlam a = test::RunSlam(s, four), b = test::RunSlam(s, six);
  int accepted = 0, six_dof_rows = 0;
  for (const auto& r : a.registrations()) {
    if (!r.accepted) continue;
    ++accepted;
    EXPECT_LE(r.dof, 4);
    EXPECT_LT(r.U.col(3).norm() + r.U.col(4).norm(), 1e-12);  // no roll or pitch in any row
  }
  for (const auto& r : b.registrations())
    if (r.accepted && (r.U.col(3).norm() + r.U.col(4).norm()) > 1e-6) ++six_dof_rows;
  ASSERT_GT(accepted, 0);
  EXPECT_GT(six_dof_rows, 0);  // the six-DoF filter does use them
  const double dr = test::PositionRmse(s, DrPoses(s));
  EXPECT_LT(test::PositionRmse(s, a.poses()), 0.7 * dr);
}

TEST(PoseSlam, NavigationFloorWidensTheRegistrationNoise) {
  const test::Survey s = NoisySurvey(102);
  PoseSlamConfig plain = TestConfig(), floored = TestConfig();
  floored.navigation_floor = true;
  const PoseSlam a = test::RunSlam(s, plain), b = test::RunSlam(s, floored);
  ASSERT_FALSE(a.registrations().empty());
  ASSERT_FALSE(b.registrations().empty());
  // the first registration sees the same state in both: same q̂, smaller NIS with the wider noise
  const auto& ra = a.registrations().front();
  const auto& rb = b.registrations().front();
  ASSERT_EQ(ra.new_index, rb.new_index);
  ASSERT_LT(sim::PoseDifference(ra.result.q, rb.result.q).norm(), 1e-12);
  ASSERT_GT(ra.nis, 0.0);
  EXPECT_LT(rb.nis, ra.nis);
  EXPECT_GT(SubmapNavigationCovariance(s.submaps[ra.new_index]).trace(), 0.0);
}

// the innovation ν = k·√λ v of S = H P Hᵀ + R along its eigendirection v (eigenvalue λ), planted as z = h + ν
PoseVec PlantedOff(const PoseSlam& slam, std::size_t i, std::size_t n, const Matrix6d& R, int direction, double k) {
  Eigen::MatrixXd H;
  const PoseVec h = RelativeMeasurement(slam.state(), i, n, &H);
  const Eigen::MatrixXd S = H * slam.state_covariance() * H.transpose() + R;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (S + S.transpose()));
  return h + k * std::sqrt(es.eigenvalues()(direction)) * es.eigenvectors().col(direction);
}

TEST(PoseSlam, DirectionGateRejectsARegistrationPlanted3SigmaOff) {
  // a six-dof registration 3σ off along one direction of its innovation covariance: NIS 9 passes the joint
  // χ²_6(0.99) = 16.8 test (so the gate without the direction test applies it), the direction test
  // (9 > χ²_1(0.99) = 6.63) rejects it; 1σ off in the same direction passes both
  const PoseVec drift = sim::MakePose(0.4, -0.3, 0, 0, 0, 0);
  const Matrix6d R = (Vector6d() << 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4).finished().asDiagonal();
  const Eigen::MatrixXd U = Eigen::MatrixXd::Identity(6, 6);
  PoseSlamConfig gated;
  gated.direction_gate = true;
  for (int direction : {0, 3, 5}) {
    Chain joint = MakeChain(drift), both = MakeChain(drift, gated);
    const PoseVec z3 = PlantedOff(joint.slam, 0, 2, R, direction, 3.0);
    bool ok_joint = false, ok_both = true;
    double dir_nis = 0.0;
    const double nis = joint.slam.ApplyRelativeMeasurement(0, 2, z3, R, U, &ok_joint);
    both.slam.ApplyRelativeMeasurement(0, 2, z3, R, U, &ok_both, &dir_nis);
    EXPECT_NEAR(nis, 9.0, 1e-6) << direction;
    EXPECT_NEAR(dir_nis, 9.0, 1e-6) << direction;
    EXPECT_TRUE(ok_joint) << direction;  // what the joint test alone does
    EXPECT_FALSE(ok_both) << direction;
    Chain one = MakeChain(drift, gated);
    bool ok_one = false;
    one.slam.ApplyRelativeMeasurement(0, 2, PlantedOff(one.slam, 0, 2, R, direction, 1.0), R, U, &ok_one);
    EXPECT_TRUE(ok_one) << direction;
  }
}

TEST(PoseSlam, FrameAnchorAddsTheCentralPingsAbsoluteZRollPitchToTheRegistrationNoise) {
  const test::Survey s = NoisySurvey(102);
  PoseSlamConfig plain = TestConfig(), anchored = TestConfig();
  plain.navigation_floor = anchored.navigation_floor = true;
  anchored.frame_anchor = true;
  const PoseSlam a = test::RunSlam(s, plain), b = test::RunSlam(s, anchored);
  ASSERT_FALSE(a.registrations().empty());
  const auto& ra = a.registrations().front();
  const auto& rb = b.registrations().front();
  ASSERT_EQ(ra.new_index, rb.new_index);
  const std::size_t i = ra.ref_indices[0], n = ra.new_index;
  // R_b − R_a = the z, roll, pitch blocks of both frames' DR covariance (the new one carried by J = ∂(q̂ ⊕ x)/∂x)
  Matrix6d Ai = Matrix6d::Zero(), An = Matrix6d::Zero();
  // (the central ping's own filter covariance P_o: without an AHRS bias term, slam/dr_ekf.h)
  Ai.block<3, 3>(2, 2) = s.submaps[i].O[s.submaps[i].mp].cov.block<3, 3>(2, 2);
  An.block<3, 3>(2, 2) = s.submaps[n].O[s.submaps[n].mp].cov.block<3, 3>(2, 2);
  Matrix6d J1, J2;
  sim::Compound(rb.result.q, PoseVec::Zero(), &J1, &J2);
  const Matrix6d expected = Ai + J2 * An * J2.transpose();
  EXPECT_LT((rb.R - ra.R - expected).norm(), 1e-9 * expected.norm());
  EXPECT_GT(expected(2, 2), 0.0);
}

// the AHRS's roll/pitch bias, common to every submap, is a considered parameter: the estimate, the state
// covariance and the registrations stay as without it; only the reported marginals carry it
TEST(PoseSlam, ConsideredAttitudeBiasWidensOnlyTheReportedRollAndPitch) {
  const test::Survey s = NoisySurvey(102);
  PoseSlamConfig plain = TestConfig(), considered = TestConfig();
  considered.attitude_bias_sigma_rad << 0.002, 0.003;
  const PoseSlam a = test::RunSlam(s, plain), b = test::RunSlam(s, considered);
  ASSERT_FALSE(a.registrations().empty());
  ASSERT_EQ(a.registrations().size(), b.registrations().size());
  for (std::size_t k = 0; k < a.registrations().size(); ++k)
    EXPECT_EQ(a.registrations()[k].accepted, b.registrations()[k].accepted) << k;
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.state_covariance(), b.state_covariance());
  Matrix6d extra = Matrix6d::Zero();
  extra(3, 3) = 0.002 * 0.002, extra(4, 4) = 0.003 * 0.003;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((b.covariance(i) - a.covariance(i) - extra).norm(), 1e-15) << i;
  PoseSlamConfig bad = TestConfig();
  bad.attitude_bias_sigma_rad.x() = -1.0;
  EXPECT_FALSE(bad.Validate().empty());
}

TEST(PoseSlam, MergesConsecutivePatchesDeterministically) {
  // a low overlap threshold makes runs of consecutive candidates (§4.2)
  const test::Survey s = NoisySurvey(8);
  PoseSlamConfig c = TestConfig();
  c.overlap_fraction = 0.05;
  const PoseSlam a = test::RunSlam(s, c);
  bool merged = false;
  for (const auto& r : a.registrations()) {
    for (std::size_t k = 1; k < r.ref_indices.size(); ++k) EXPECT_EQ(r.ref_indices[k], r.ref_indices[k - 1] + 1);
    EXPECT_LE(r.ref_indices.size(), static_cast<std::size_t>(c.max_merge));
    merged = merged || r.ref_indices.size() > 1;
  }
  EXPECT_TRUE(merged);
  // the same input gives bit-identical output
  const PoseSlam b = test::RunSlam(s, c);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.state_covariance(), b.state_covariance());
  ASSERT_EQ(a.registrations().size(), b.registrations().size());
  for (std::size_t k = 0; k < a.registrations().size(); ++k)
    EXPECT_EQ(a.registrations()[k].result.q, b.registrations()[k].result.q);
  // without merging every patch is registered alone
  c.merge_consecutive = false;
  const PoseSlam unmerged = test::RunSlam(s, c);
  for (const auto& r : unmerged.registrations()) EXPECT_EQ(r.ref_indices.size(), 1u);
}

}  // namespace
}  // namespace seatwin::slam
