// pICP on full simulated submaps (DR navigation with noise, a noisy multibeam): the report the issue asks
// for. These points share navigation errors that Eq (32) ignores, so the covariance is optimistic.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "slam/octree.h"
#include "slam/picp.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam {
namespace {

test::Survey NoisyLine(const test::Seabed& seabed, double x0, double y0, double heading, std::uint64_t seed,
                       bool perturb) {
  sim::Vector6d nu;
  nu << 1.0, 0, 0, 0, 0, 0;
  const auto truth = test::IntegrateTruth(sim::MakePose(x0, y0, 10.0, 0.0, 0.0, heading), test::ConstantTwist(nu), 40.0,
                                          0.01);
  test::SurveySpec spec;
  spec.seed = seed;
  spec.nav.sigma_dvl_mps.setConstant(0.01);
  spec.nav.sigma_rpy_rad << 0.002, 0.002, 0.01;
  spec.nav.sigma_rate_radps.setConstant(0.002);
  spec.nav.sigma_depth_m = 0.02;
  spec.dr.sigma_ahrs_rpy_rad << 0.002, 0.002, 0.01;
  spec.mbes.beams = 48;
  spec.mbes.sigma_range_m = spec.mbes.reported_sigma_range_m = 0.03;
  spec.mbes.sigma_angle_rad = spec.mbes.reported_sigma_angle_rad = 0.001;
  spec.submap.min_size_m = spec.submap.max_size_m = 1e6;
  // the second line starts with a drawn position/heading error that the filter knows about
  Eigen::Matrix<double, 14, 1> sig = Eigen::Matrix<double, 14, 1>::Zero();
  sig << 0.5, 0.5, 0.05, 0.002, 0.002, 0.01, 0.01, 0.01, 0.01, 0.001, 0.001, 0.001, 0.5, 0.5;
  sim::Rng rng(seed, sim::StreamId("init_error"), 0);
  if (perturb)
    for (int i = 0; i < 12; ++i) spec.init_error(i) = sig(i) * rng.Normal();
  spec.init_error.segment<2>(12) = spec.init_error.head<2>();
  spec.P0 = DrMatrix::Identity() * 1e-8;
  spec.P0.topLeftCorner<12, 12>().diagonal() += sig.head<12>().cwiseAbs2();
  return test::RunSurvey(truth, seabed, spec);
}

TEST(SubmapRegistration, ReciprocalLinesReport) {
  const test::Seabed seabed = test::RoughSeabed(30.0);
  const int runs = 6;
  double nees = 0.0, err_t = 0.0, err0_t = 0.0;
  int converged = 0;
  for (int run = 0; run < runs; ++run) {
    const test::Survey a = NoisyLine(seabed, -20, 0, 0.0, 10 + run, false);
    const test::Survey b = NoisyLine(seabed, 20, 4, M_PI, 50 + run, true);
    const Submap& A = a.submaps.at(0);
    const Submap& B = b.submaps.at(0);
    // eq. (49)–(51) with the two (independent) DR submap poses
    sim::Matrix6d Ja, Jc;
    const sim::PoseVec q0 = sim::TailToTail(A.X_WI.mean, B.X_WI.mean, &Ja, &Jc);
    const sim::Matrix6d P0 = Ja * A.X_WI.cov * Ja.transpose() + Jc * B.X_WI.cov * Jc.transpose();
    const sim::PoseVec q_true = sim::TailToTail(test::TrueSubmapPose(a, A), test::TrueSubmapPose(b, B));
    OctreeConfig oc;
    oc.max_leaf_m = 1.0;
    const PointCloud ref = OctreeSubsample(A.points, oc), nw = OctreeSubsample(B.points, oc);
    const RegistrationResult r = Register(ref, nw, {q0, P0});
    converged += r.termination == PicpTermination::kConverged ? 1 : 0;
    const sim::Vector6d e = sim::PoseDifference(r.q, q_true);
    nees += e.dot(r.covariance.ldlt().solve(e));
    err_t += e.head<3>().norm();
    err0_t += sim::PoseDifference(q0, q_true).head<3>().norm();
    if (run == 0)
      std::cout << "[report] submap pair: " << A.points.size() << " / " << B.points.size() << " points, octree "
                << ref.size() << " / " << nw.size() << "; " << r.message << "\n";
  }
  std::cout << "[report] full submaps (" << runs << " runs): initial error " << err0_t / runs << " m -> "
            << err_t / runs * 1e3 << " mm; NEES " << nees / runs << " (6 if honest: overconfident by "
            << nees / runs / 6.0 << "x)\n";
  EXPECT_GE(converged, runs - 1);
  EXPECT_LT(err_t / runs, 0.5 * err0_t / runs);
}

}  // namespace
}  // namespace seatwin::slam
