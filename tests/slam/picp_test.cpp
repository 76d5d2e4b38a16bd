#include "slam/picp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "bench/picp_pairs.h"
#include "test_utils/numeric_jacobian.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam {
namespace {

sim::Vector6d Err(const sim::PoseVec& est, const sim::PoseVec& truth) { return sim::PoseDifference(est, truth); }

bench::PicpPairSpec NeesSpec() {
  bench::PicpPairSpec s;
  // curvature biases of the local planes cancel on this relief (bench/picp_pairs.h), so the error is the
  // point noise's alone; a smaller P_q0 keeps 50 registrations fast
  s.points = 900;
  s.spacing_m = 0.3;
  s.relief_m = 2.0;
  s.surface = bench::PicpPairSpec::Surface::kCosines;
  s.sigma_h_m = 0.02;
  s.sigma_v_m = 0.02;
  s.P_q0 *= 0.04;
  return s;
}

TEST(Picp, ConfigRejectsMorePlanePointsThanTheFitHolds) {
  PicpConfig c;
  EXPECT_TRUE(c.Validate().empty());
  c.plane_points = 64;
  EXPECT_TRUE(c.Validate().empty());
  c.plane_points = 65;  // the plane fit keeps at most 64 neighbours
  EXPECT_NE(c.Validate().find("plane_points must be <= 64"), std::string::npos);
}

TEST(Picp, PointToPlaneJacobianMatchesNumeric) {
  // s(q) = νᵀ(q ⊕ n − p_µ) has ∂s/∂q = νᵀ J1⊕
  const sim::PoseVec q = sim::MakePose(1, -2, 0.5, 0.1, -0.05, 0.7);
  const Eigen::Vector3d n(3.0, -1.0, 20.0), nu = Eigen::Vector3d(0.1, 0.2, 1.0).normalized(), pmu(2, 1, 19);
  sim::Matrix36d J1;
  Eigen::Matrix3d J2;
  sim::CompoundPoint(q, n, &J1, &J2);
  const auto f = [&](const sim::Vector6d& x) {
    Eigen::Matrix<double, 1, 1> s;
    s(0) = nu.dot(sim::CompoundPoint(x, n) - pmu);
    return s;
  };
  EXPECT_LT((nu.transpose() * J1 - seatwin::test::NumericJacobian<1, 6>(f, q)).norm(), 1e-6);
  // and the point-to-point error e = r − q ⊕ n has ∂e/∂q = −J1⊕
  const auto g = [&](const sim::Vector6d& x) -> Eigen::Vector3d { return -sim::CompoundPoint(x, n); };
  EXPECT_LT((-J1 - seatwin::test::NumericJacobian<3, 6>(g, q)).norm(), 1e-6);
}

TEST(Picp, PerfectInitialGuessConverges) {
  const bench::PicpPair pair = bench::MakePicpPair(NeesSpec(), 0);
  sim::Gaussian6 q0{pair.q_true, pair.q0.cov};
  const RegistrationResult r = Register(pair.ref, pair.moved, q0);
  EXPECT_EQ(r.termination, PicpTermination::kConverged) << r.message;
  EXPECT_LE(r.iterations, 6);
  EXPECT_GE(r.point_to_plane_iterations, 1);
  const sim::Vector6d e = Err(r.q, pair.q_true);
  for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(e(k)), 4.0 * std::sqrt(r.covariance(k, k))) << k;
  EXPECT_EQ(r.degenerate_directions, 0);
}

TEST(Picp, RecoversTruePoseFromDrawnGuesses) {
  double worst_t = 0.0, worst_r = 0.0, worst_t0 = 0.0;
  bench::PicpPairSpec spec = NeesSpec();
  spec.P_q0 /= 0.04;  // 0.5 m, 0.5 m, 5 cm, 0.3°, 0.3°, 1.7° (1σ)
  for (int run = 0; run < 4; ++run) {
    const bench::PicpPair pair = bench::MakePicpPair(spec, 100 + run);
    const RegistrationResult r = Register(pair.ref, pair.moved, pair.q0);
    EXPECT_EQ(r.termination, PicpTermination::kConverged) << r.message;
    const sim::Vector6d e = Err(r.q, pair.q_true);
    for (int k = 0; k < 6; ++k) EXPECT_LT(std::abs(e(k)), 4.0 * std::sqrt(r.covariance(k, k))) << run << " " << k;
    worst_t = std::max(worst_t, e.head<3>().norm());
    worst_r = std::max(worst_r, e.tail<3>().norm());
    worst_t0 = std::max(worst_t0, Err(pair.q0.mean, pair.q_true).head<3>().norm());
  }
  std::cout << "[report] pICP from drawn guesses (4 runs): worst initial translation error " << worst_t0
            << " m -> worst final " << worst_t * 1e3 << " mm, " << worst_r * 180 / M_PI << " deg\n";
  EXPECT_LT(worst_t, 0.05);
  EXPECT_LT(worst_r, 0.002);
}

TEST(Picp, CovarianceIsHonestOnIndependentNoise) {
  // the thesis residual (Eq (29)–(30)); the centroid residual is checked below
  const int runs = 50;
  double nees = 0.0, nees_h = 0.0, nees_c = 0.0;
  int converged = 0;
  PicpConfig point_residual;
  point_residual.centroid_residual = false;
  for (int run = 0; run < runs; ++run) {
    const bench::PicpPair pair = bench::MakePicpPair(NeesSpec(), 1000 + run);
    const RegistrationResult rc = Register(pair.ref, pair.moved, pair.q0);
    const sim::Vector6d ec = Err(rc.q, pair.q_true);
    nees_c += ec.dot(rc.covariance.ldlt().solve(ec));
    const RegistrationResult r = Register(pair.ref, pair.moved, pair.q0, point_residual);
    converged += r.termination == PicpTermination::kConverged ? 1 : 0;
    const sim::Vector6d e = Err(r.q, pair.q_true);
    nees += e.dot(r.covariance.ldlt().solve(e));
    const sim::Matrix6d Hinv = r.information.inverse();
    nees_h += e.dot(Hinv.ldlt().solve(e));
  }
  nees /= runs;
  nees_h /= runs;
  nees_c /= runs;
  const auto band = test::NeesBand95(runs, 6);
  std::cout << "[report] pICP NEES (independent point noise, " << runs << " runs): " << nees << " band [" << band.first
            << ", " << band.second << "]; with the plain inverse Hessian instead: " << nees_h
            << "; centroid residual (default): " << nees_c << "\n";
  EXPECT_GT(nees, band.first);
  EXPECT_LT(nees, band.second);
  // the centroid residual's first-order covariance is slightly optimistic (7.0–7.4 over three seed sets)
  EXPECT_GT(nees_c, band.first);
  EXPECT_LT(nees_c, 1.15 * band.second);
  EXPECT_GE(converged, runs - 2);
}

TEST(Picp, FlatSeabedIsDegenerateAlongXYYaw) {
  bench::PicpPairSpec s = NeesSpec();
  s.relief_m = 0.0;
  const bench::PicpPair pair = bench::MakePicpPair(s, 0);
  const RegistrationResult r = Register(pair.ref, pair.moved, pair.q0);
  EXPECT_EQ(r.termination, PicpTermination::kDegenerate) << r.message;
  ASSERT_EQ(r.degenerate_directions, 3);
  for (int k = 0; k < 3; ++k) {
    const sim::Vector6d v = r.hessian_eigenvectors.col(k);
    const double in_xy_yaw = std::sqrt(v(0) * v(0) + v(1) * v(1) + v(5) * v(5));
    EXPECT_GT(in_xy_yaw, 0.99) << v.transpose();
  }
  // observable directions are recovered; the unobservable ones get an unbounded variance
  const sim::Vector6d e = Err(r.q, pair.q_true);
  EXPECT_LT(std::abs(e(2)), 0.01);
  EXPECT_LT(std::abs(e(3)), 0.002);
  EXPECT_GT(r.covariance(0, 0), 1e4 * r.covariance(2, 2));
  EXPECT_GT(r.covariance(5, 5), 1e4 * r.covariance(3, 3));
  EXPECT_LT(r.covariance(2, 2), 1e-3);
}

TEST(Picp, UnobservableDirectionsStayAtTheGuess) {
  // flat seabed, point-to-point forced: whatever it did along x, y and yaw is undone
  bench::PicpPairSpec s = NeesSpec();
  s.relief_m = 0.0;
  const bench::PicpPair pair = bench::MakePicpPair(s, 0);
  PicpConfig c;
  c.point_to_point_min_sigma_m = 0.0;
  const RegistrationResult r = Register(pair.ref, pair.moved, pair.q0, c);
  ASSERT_EQ(r.degenerate_directions, 3) << r.message;
  EXPECT_GE(r.point_to_point_iterations, 1);
  // the cloud's centroid has not moved horizontally, nor has the heading (roll and pitch, which are
  // observable, move the points horizontally through the lever arm from I's origin, so compare centroids)
  Eigen::Vector3d n_c = Eigen::Vector3d::Zero();
  for (const auto& p : pair.moved.points) n_c += p;
  n_c /= static_cast<double>(pair.moved.size());
  const Eigen::Vector3d shift = sim::CompoundPoint(r.q, n_c) - sim::CompoundPoint(pair.q0.mean, n_c);
  EXPECT_LT(shift.head<2>().norm(), 1e-3) << shift.transpose();
  EXPECT_LT(std::abs(sim::PoseDifference(r.q, pair.q0.mean)(5)), 1e-4);
  // (without the reset they stay where the point-to-point stage dragged them)
  c.degenerate_at_guess = false;
  const RegistrationResult dragged = Register(pair.ref, pair.moved, pair.q0, c);
  const Eigen::Vector3d drag = sim::CompoundPoint(dragged.q, n_c) - sim::CompoundPoint(pair.q0.mean, n_c);
  EXPECT_GT(drag.head<2>().norm(), 3e-3) << drag.transpose();
  // while the observable ones are the truth's
  const sim::Vector6d e = Err(r.q, pair.q_true);
  EXPECT_LT(std::abs(e(2)), 0.01);
  EXPECT_LT(std::abs(e(3)), 0.002);
  EXPECT_LT(std::abs(e(4)), 0.002);
}

TEST(Picp, PointToPointRunsOnlyFromAPoorGuess) {
  const bench::PicpPair pair = bench::MakePicpPair(NeesSpec(), 2);
  // NeesSpec's prior: 0.1 m horizontal 1σ (below the 1 m default)
  const RegistrationResult good = Register(pair.ref, pair.moved, pair.q0);
  EXPECT_NEAR(good.guess_sigma_m, 0.1, 0.03);
  EXPECT_EQ(good.point_to_point_iterations, 0);
  EXPECT_EQ(good.stage.front(), 1);
  PicpConfig c;
  c.point_to_point_min_sigma_m = 0.05;
  const RegistrationResult poor = Register(pair.ref, pair.moved, pair.q0, c);
  EXPECT_GE(poor.point_to_point_iterations, 1);
  EXPECT_EQ(poor.stage.front(), 0);
  EXPECT_EQ(poor.termination, PicpTermination::kConverged) << poor.message;
  EXPECT_LT(Err(poor.q, pair.q_true).head<3>().norm(), 0.05);
}

TEST(Picp, DisjointCloudsHaveTooFewAssociations) {
  bench::PicpPairSpec s = NeesSpec();
  s.overlap_shift_m = 100.0;
  const bench::PicpPair pair = bench::MakePicpPair(s, 0);
  const RegistrationResult r = Register(pair.ref, pair.moved, pair.q0);
  EXPECT_EQ(r.termination, PicpTermination::kTooFewAssociations);
  EXPECT_EQ(r.iterations, 0);
}

TEST(Picp, AllAssociationMethodsGiveTheSameResult) {
  bench::PicpPairSpec s = NeesSpec();
  s.points = 900;
  const bench::PicpPair pair = bench::MakePicpPair(s, 3);
  PicpConfig c;
  const RegistrationResult g = Register(pair.ref, pair.moved, pair.q0, c);
  c.association = AssociationMethod::kKdTree;
  const RegistrationResult k = Register(pair.ref, pair.moved, pair.q0, c);
  c.association = AssociationMethod::kBruteForce;
  const RegistrationResult b = Register(pair.ref, pair.moved, pair.q0, c);
  EXPECT_EQ(g.q, b.q);
  EXPECT_EQ(k.q, b.q);
  EXPECT_EQ(g.associations, b.associations);
  EXPECT_EQ(g.iterations, b.iterations);
}

TEST(Picp, PrecomputedCentroidsGiveTheSameResult) {
  // one new cloud against two references (the second shifted): centroids computed once, results bit for bit
  bench::PicpPairSpec s = NeesSpec();
  s.points = 900;
  const bench::PicpPair pair = bench::MakePicpPair(s, 4);
  PicpConfig c;
  c.point_to_point_min_sigma_m = 0.0;  // both stages
  const NewCloudCentroids centroids = ComputeNewCloudCentroids(pair.moved, c.plane_points);
  PointCloud shifted = pair.ref;
  for (auto& p : shifted.points) p.x() += 0.3;
  sim::Gaussian6 q0_shifted = pair.q0;
  q0_shifted.mean.x() += 0.3;
  for (const auto& [ref, q0] :
       {std::pair<const PointCloud*, sim::Gaussian6>{&pair.ref, pair.q0}, {&shifted, q0_shifted}}) {
    const RegistrationResult want = Register(*ref, pair.moved, q0, c);
    const RegistrationResult got = Register(*ref, pair.moved, centroids, q0, c);
    ASSERT_EQ(want.termination, PicpTermination::kConverged);
    EXPECT_GT(want.point_to_point_iterations, 0);
    EXPECT_EQ(got.q, want.q);
    EXPECT_EQ(got.covariance, want.covariance);
    EXPECT_EQ(got.associations, want.associations);
    EXPECT_EQ(got.step_m, want.step_m);
  }
}

// `residual_variance_factor` (slam/picp.h): point covariances that understate the noise 3× in σ leave residuals 9×
// their modelled variance; σ̂₀² finds the 9 and the scaled covariance is honest again (NEES of the Monte Carlo draws
// back in the band), while on correctly modelled noise σ̂₀² stays near 1 and nothing changes.
TEST(Picp, ResidualVarianceFactorRestoresTheNeesOfUnderstatedPointNoise) {
  const int runs = 30;
  PicpConfig plain, scaled;
  scaled.residual_variance_factor = true;
  double nees_plain = 0.0, nees_scaled = 0.0, factor_true = 0.0, factor_understated = 0.0;
  for (int run = 0; run < runs; ++run) {
    bench::PicpPair pair = bench::MakePicpPair(NeesSpec(), 3000 + run);
    factor_true += Register(pair.ref, pair.moved, pair.q0, plain).variance_factor;
    for (auto* cloud : {&pair.ref, &pair.moved})
      for (Eigen::Matrix3d& P : cloud->covariances) P /= 9.0;  // the model's σ a third of the drawn one
    const RegistrationResult a = Register(pair.ref, pair.moved, pair.q0, plain);
    const RegistrationResult b = Register(pair.ref, pair.moved, pair.q0, scaled);
    factor_understated += b.variance_factor;
    EXPECT_EQ(a.q, b.q) << "the factor scales the covariance only";
    const sim::Vector6d ea = Err(a.q, pair.q_true), eb = Err(b.q, pair.q_true);
    nees_plain += ea.dot(a.covariance.ldlt().solve(ea));
    nees_scaled += eb.dot(b.covariance.ldlt().solve(eb));
  }
  nees_plain /= runs, nees_scaled /= runs, factor_true /= runs, factor_understated /= runs;
  const auto band = test::NeesBand95(runs, 6);
  std::cout << "[report] " << runs << " runs: σ̂₀² " << factor_true << " (noise as modelled), " << factor_understated
            << " (understated 3×); NEES " << nees_plain << " unscaled, " << nees_scaled << " scaled, band ["
            << band.first << ", " << band.second << "]\n";
  EXPECT_NEAR(factor_true, 1.0, 0.3);
  EXPECT_NEAR(factor_understated, 9.0 * factor_true, 0.1 * 9.0 * factor_true);
  EXPECT_GT(nees_plain, 5.0 * band.second);
  EXPECT_GT(nees_scaled, band.first);
  EXPECT_LT(nees_scaled, 1.15 * band.second);  // (the centroid residual's 15 %, above)
}

}  // namespace
}  // namespace seatwin::slam
