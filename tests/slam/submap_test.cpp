#include "slam/submap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "test_utils/numeric_jacobian.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam {
namespace {

using test::Seabed;

// a straight line at constant heading with a little roll and pitch, noise-free sensors
test::Survey Line(const Seabed& seabed, double x0, double y0, double heading, double length_m,
                  SubmapConfig sub = {}) {
  sim::Vector6d nu;
  nu << 1.0, 0, 0, 0, 0, 0;
  const auto truth =
      test::IntegrateTruth(sim::MakePose(x0, y0, 10.0, 0.04, -0.03, heading), test::ConstantTwist(nu), length_m, 0.01);
  test::SurveySpec spec;
  spec.mbes.X_BS = sim::MakePose(0.3, 0.0, 0.5, 0.0, 0.0, 0.0);
  spec.submap = sub;
  return test::RunSurvey(truth, seabed, spec);
}

SubmapConfig OneSubmap() {
  SubmapConfig c;
  c.min_size_m = c.max_size_m = 1e6;
  return c;
}

TEST(Submap, PolarJacobianMatchesNumeric) {
  Eigen::Matrix<double, 3, 2> J;
  PolarToCartesian(12.0, 0.4, &J);
  const auto f = [](const Eigen::Vector2d& d) { return PolarToCartesian(d(0), d(1), nullptr); };
  EXPECT_TRUE(J.isApprox(seatwin::test::NumericJacobian<3, 2>(f, Eigen::Vector2d(12.0, 0.4)), 1e-7));
}

TEST(Submap, QCovarianceGrowsFromTheCentre) {
  // hand-made S_temp: 9 pings 1 m apart, every o_k with P_o = diag(σ²)
  std::vector<PingDisplacement> D(9);
  std::vector<sim::MbesPing> M(9);
  const double sx = 0.1, sz = 0.05;
  for (int k = 0; k < 9; ++k) {
    D[k].ping_index = M[k].ping_index = k;
    D[k].o << 1.0, 0.0, 10.0, 0, 0, 0;
    D[k].P_o = (sim::Vector6d() << sx * sx, sx * sx, sz * sz, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
    D[k].X_WB << k, 0, 10, 0, 0, 0;
  }
  const Submap s = FormSubmap(D, M, SubmapConfig{}, 0);
  ASSERT_EQ(s.mp, 4u);
  for (int k = 0; k < 9; ++k) {
    const int dk = std::abs(k - 4);
    EXPECT_NEAR(s.Q[k].mean(0), k - 4.0, 1e-12);
    EXPECT_NEAR(s.Q[k].cov(0, 0), dk * sx * sx, 1e-12) << k;
    EXPECT_NEAR(s.Q[k].cov(2, 2), dk == 0 ? 0.0 : 2 * sz * sz, 1e-12) << k;
    EXPECT_NEAR(s.Q[k].cov(5, 5), 1e-6, 1e-15);
  }
}

TEST(Submap, NadirPointCovarianceIsTheRangeVariance) {
  std::vector<PingDisplacement> D(1);
  D[0].X_WB << 0, 0, 10, 0, 0, 0.7;
  D[0].o << 0, 0, 10, 0, 0, 0.7;
  sim::MbesPing p;
  p.beam_angle_rad = {0.0f};
  p.range_m = {20.0f};
  p.valid = {1};
  p.intensity_db = {0.0f};
  p.sigma_range_m = {0.05f};
  p.sigma_angle_rad = {0.01f};
  const Submap s = FormSubmap(D, {p}, SubmapConfig{}, 0);
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_NEAR(s.points.points[0].z(), 20.0, 1e-6);
  EXPECT_NEAR(s.points.covariances[0](2, 2), 0.05 * 0.05, 1e-9);
  // across-track (y in I): r·σ_β
  EXPECT_NEAR(s.points.covariances[0](1, 1), std::pow(20.0 * 0.01, 2), 1e-6);
}

TEST(Submap, TailToTailGuessMapsReciprocalLinesBelowOneMillimetre) {
  const Seabed seabed = test::RoughSeabed(30.0);
  const test::Survey a = Line(seabed, -20, 0, 0.0, 40.0, OneSubmap());
  const test::Survey b = Line(seabed, 20, 4, M_PI, 40.0, OneSubmap());
  ASSERT_EQ(a.submaps.size(), 1u);
  ASSERT_EQ(b.submaps.size(), 1u);
  const Submap& A = a.submaps[0];
  const Submap& B = b.submaps[0];
  // the guess of Eq (49) from the states
  const sim::PoseVec q0 = sim::TailToTail(A.X_WI.mean, B.X_WI.mean);
  double worst = 0.0, literal = 0.0;
  const Eigen::Matrix3d R_B = sim::RotationFromRpy(B.X_WI.mean(3), B.X_WI.mean(4), B.X_WI.mean(5));
  for (const Eigen::Vector3d& p : B.points.points) {
    const Eigen::Vector3d p_W = sim::CompoundPoint(A.X_WI.mean, sim::CompoundPoint(q0, p));
    worst = std::max(worst, std::abs(seabed.depth(p_W.x(), p_W.y()) - p_W.z()));
    // the literal reading: clouds W-aligned (p_Ia = R_mp·p_I) but poses with the vehicle attitude
    const Eigen::Vector3d p_lit = sim::CompoundPoint(A.X_WI.mean, sim::CompoundPoint(q0, R_B * p));
    literal += (p_lit - p_W).norm() / B.points.size();
  }
  std::cout << "[report] frame convention: worst residual " << worst * 1e3 << " mm; literal reading mean offset "
            << literal << " m\n";
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(literal, 1.0);
  EXPECT_GT(B.points.size(), 4000u);
}

TEST(Submap, FlatSeabedClosesAtMaxSize) {
  SubmapConfig c;
  c.min_size_m = 10;
  c.max_size_m = 25;
  const test::Survey s = Line(test::FlatSeabed(30.0), 0, 0, 0.3, 60.0, c);
  ASSERT_GE(s.submaps.size(), 2u);
  EXPECT_EQ(s.submaps[0].closed_by, SubmapClose::kMaxSize);
  EXPECT_NEAR(s.submaps[0].size_m, 25.0, 0.6);
  // the boundary contains every point and its depth interval is the seabed's
  EXPECT_NEAR(s.submaps[0].B.z_min_m, 30.0, 1e-3);
  EXPECT_NEAR(s.submaps[0].B.z_max_m, 30.0, 1e-3);
  EXPECT_GT(s.submaps[0].B.Area(), 25.0 * 30.0);
  EXPECT_LT(NormalOccupancy(s.submaps[0].points.points, c), c.normal_occupancy_fraction);
}

TEST(Submap, RoughSeabedClosesOnNormalOccupancy) {
  SubmapConfig c;
  c.min_size_m = 10;
  c.max_size_m = 70;
  const test::Survey s = Line(test::RoughSeabed(30.0), -20, 0, 0.0, 70.0, c);
  ASSERT_GE(s.submaps.size(), 1u);
  std::cout << "[report] occupancy " << NormalOccupancy(s.submaps[0].points.points, c) << " size " << s.submaps[0].size_m << "\n";
  EXPECT_EQ(s.submaps[0].closed_by, SubmapClose::kNormalOccupancy);
  EXPECT_GE(s.submaps[0].size_m, 10.0);
  EXPECT_LT(s.submaps[0].size_m, 70.0);
}

TEST(Submap, EachSweepIsASubmap) {
  SubmapConfig c;
  c.close_on_sweep = true;
  SubmapBuilder b(c);
  int closed = 0;
  for (int k = 0; k < 10; ++k) {
    sim::MbesPing p;
    p.ping_index = k;
    p.sweep_index = k / 4;
    PingDisplacement d;
    d.ping_index = k;
    if (auto s = b.Add(p, d)) {
      EXPECT_EQ(s->O.size(), 4u);
      EXPECT_EQ(s->closed_by, SubmapClose::kSweepCompleted);
      ++closed;
    }
  }
  EXPECT_EQ(closed, 2);
  EXPECT_EQ(b.pending_pings(), 2u);
  EXPECT_TRUE(b.Flush().has_value());
  EXPECT_FALSE(b.Flush().has_value());
}

TEST(Boundary, OverlapOfShiftedSquares) {
  std::vector<Eigen::Vector3d> a, b;
  for (double x : {0.0, 10.0})
    for (double y : {0.0, 10.0}) {
      a.emplace_back(x, y, 20.0);
      b.emplace_back(x + 5.0, y, 20.0);
    }
  a.emplace_back(5, 5, 21);  // interior point, and depth span 1 m
  b.emplace_back(10, 5, 21);
  const BoundaryVolume A = ComputeBoundary(a), B = ComputeBoundary(b);
  EXPECT_EQ(A.polygon_xy_W.size(), 4u);
  EXPECT_NEAR(A.Area(), 100.0, 1e-9);
  EXPECT_NEAR(BoundaryOverlapFraction(A, B), 0.5, 1e-9);
  // moving B by its own pose change
  const BoundaryVolume M = MoveBoundary(A, sim::MakePose(5, 5, 0, 0, 0, 0), sim::MakePose(5, 5, 0, 0, 0, M_PI / 2));
  EXPECT_NEAR(BoundaryOverlapFraction(A, M), 1.0, 1e-9);
  const BoundaryVolume far = MoveBoundary(A, sim::PoseVec::Zero(), sim::MakePose(50, 0, 0, 0, 0, 0));
  EXPECT_EQ(BoundaryOverlapFraction(A, far), 0.0);
}

// a hand-made submap: pings along x at y = ±w, their points centred on the origin of I
Submap PingRows(const Eigen::Matrix3d& P_pos, double grow_per_ping, double tilt = 0.1) {
  Submap s;
  s.X_WI.mean = sim::MakePose(0, 0, 0, 0, 0, 0.3);
  const int pings = 11;
  for (int k = 0; k < pings; ++k) {
    sim::Gaussian6 q{sim::Vector6d::Zero(), sim::Matrix6d::Zero()};
    q.cov.topLeftCorner<3, 3>() = P_pos * (1.0 + grow_per_ping * std::abs(k - pings / 2));
    s.Q.push_back(q);
    for (double y : {-10.0, -3.0, 4.0, 9.0}) {
      s.points.Add(Eigen::Vector3d(k - pings / 2, y + 0.5, 10.0 + tilt * y), Eigen::Matrix3d::Identity() * 1e-4);
      s.point_ping.push_back(static_cast<std::uint32_t>(k));
    }
  }
  return s;
}

TEST(Submap, NavigationCovarianceOfEqualShiftsIsTheirCovariance) {
  // equal shift covariances P: the translation block is P (rotated into I)
  Eigen::Matrix3d P;
  P << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.0025;
  Submap s = PingRows(P, 0.0);
  // centre the cloud on I's origin so that the translation block is δt' itself
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : s.points.points) c += p;
  c /= static_cast<double>(s.points.size());
  for (auto& p : s.points.points) p -= c;
  const sim::Matrix6d C = SubmapNavigationCovariance(s);
  const Eigen::Matrix3d R = sim::RotationFromRpy(0, 0, 0.3);
  const Eigen::Matrix3d expected = R.transpose() * P * R;
  EXPECT_LT((C.topLeftCorner(3, 3) - expected).norm(), 1e-9) << C;
  // isotropic σ² on a level cloud (yaw decoupled from roll and pitch): the closed form in the header
  const double sig2 = 0.01;
  const Submap iso = PingRows(Eigen::Matrix3d::Identity() * sig2, 0.0, 0.0);
  double sum_r2 = 0.0, sum_nk2_rk2 = 0.0, N = 0.0, sum_n2 = 0.0;
  Eigen::Vector3d ci = Eigen::Vector3d::Zero();
  for (const auto& p : iso.points.points) ci += p;
  ci /= static_cast<double>(iso.points.size());
  std::vector<Eigen::Vector3d> ping_sum(iso.Q.size(), Eigen::Vector3d::Zero());
  std::vector<double> nk(iso.Q.size(), 0.0);
  for (std::size_t i = 0; i < iso.points.size(); ++i) {
    const Eigen::Vector3d d = iso.points.points[i] - ci;
    sum_r2 += d.head<2>().squaredNorm();
    ping_sum[iso.point_ping[i]] += d;
    nk[iso.point_ping[i]] += 1.0;
    N += 1.0;
  }
  for (std::size_t k = 0; k < nk.size(); ++k)
    sum_nk2_rk2 += ping_sum[k].head<2>().squaredNorm(), sum_n2 += nk[k] * nk[k];
  const double yaw_var = sig2 * (N * N / sum_n2) * sum_nk2_rk2 / (sum_r2 * sum_r2);
  EXPECT_NEAR(SubmapNavigationCovariance(iso)(5, 5), yaw_var, 1e-6 * yaw_var);
  // shifts growing away from the centre (a random walk) give a larger covariance
  const sim::Matrix6d G = SubmapNavigationCovariance(PingRows(P, 0.5));
  EXPECT_GT(G(0, 0), C(0, 0));
  EXPECT_GT(G(5, 5), SubmapNavigationCovariance(PingRows(P, 0.0))(5, 5));
  // nothing to offset without navigation errors
  EXPECT_EQ(SubmapNavigationCovariance(PingRows(Eigen::Matrix3d::Zero(), 0.0)), sim::Matrix6d::Zero());
}

}  // namespace
}  // namespace seatwin::slam
