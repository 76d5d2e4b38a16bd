// The coarse (FPFH + RANSAC) registration and its pICP refinement on simulated laser scans of a pipe-and-valve
// structure (issue 19 acceptance: a known offset >= 1 m and >= 30 deg recovered to <= 5 cm and <= 2 deg before
// pICP), the determinism of the coarse stage, and the lone-pipe degeneracy.
#include "slam/coarse_registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <thread>

#include "sim/rng.h"
#include "slam/laser_slam.h"
#include "slam/picp.h"
#include "tests/slam/laser_scan_fixtures.h"

namespace seatwin::slam {
namespace {

constexpr double kDeg = M_PI / 180.0;

double TranslationError(const sim::PoseVec& est, const sim::PoseVec& truth) {
  return (est.head<3>() - truth.head<3>()).norm();
}
double RotationError(const sim::PoseVec& est, const sim::PoseVec& truth) {
  const Eigen::Matrix3d d = sim::RotationFromRpy(est(3), est(4), est(5)).transpose() *
                            sim::RotationFromRpy(truth(3), truth(4), truth(5));
  return Eigen::AngleAxisd(d).angle();
}

// two scans of the structure from bearings 40 deg apart, 2.5–2.8 m away (partial views, different rays)
struct TwoScans {
  testing::SimScan a, b;
  sim::PoseVec X_WS_a, X_WS_b, q_true;
};
TwoScans StructureScans() {
  const testing::Structure s = testing::PipeAndValveStructure();
  const Eigen::Vector3d target(0.0, 0.0, 4.4);
  TwoScans t;
  t.X_WS_a = testing::LookAt(target, -100.0 * kDeg, 2.5, 1.6);
  t.X_WS_b = testing::LookAt(target, -60.0 * kDeg, 2.8, 1.3);
  testing::ScanPattern pat;
  t.a = testing::ScanStructure(s, t.X_WS_a, pat, 11);
  t.b = testing::ScanStructure(s, t.X_WS_b, pat, 12);
  t.q_true = sim::TailToTail(t.X_WS_a, t.X_WS_b);
  return t;
}

TEST(CoarseRegistration, ConfigValidates) {
  CoarseRegistrationConfig c;
  EXPECT_TRUE(c.Validate().empty());
  c.feature_radius_m = c.normal_radius_m;
  EXPECT_NE(c.Validate().find("feature_radius_m"), std::string::npos);
}

TEST(CoarseRegistration, RecoversALargeOffsetBetweenTwoScansOfThePipeStructure) {
  const TwoScans t = StructureScans();
  // the acceptance's offset: at least 1 m and 30 deg between the two scans' frames
  ASSERT_GE(t.q_true.head<3>().norm(), 1.0);
  ASSERT_GE(RotationError(t.q_true, sim::PoseVec::Zero()), 30.0 * kDeg);
  ASSERT_GT(t.a.cloud_S.size(), 3000u);
  ASSERT_GT(t.b.cloud_S.size(), 3000u);
  const CoarseRegistrationResult r = CoarseRegister(t.a.cloud_S.points, Eigen::Vector3d::Zero(), t.b.cloud_S.points,
                                                    Eigen::Vector3d::Zero());
  std::cout << "coarse: " << r.message << "; error " << TranslationError(r.q, t.q_true) << " m, "
            << RotationError(r.q, t.q_true) / kDeg << " deg (offset " << t.q_true.head<3>().norm() << " m, "
            << RotationError(t.q_true, sim::PoseVec::Zero()) / kDeg << " deg)\n";
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LE(TranslationError(r.q, t.q_true), 0.05);
  EXPECT_LE(RotationError(r.q, t.q_true), 2.0 * kDeg);
}

TEST(CoarseRegistration, FailsOnACloudWithoutTheStructure) {
  // the structure against points strewn through a 2 m cube (no surface): no hypothesis brings a quarter of
  // them within the inlier distance of the structure
  const TwoScans t = StructureScans();
  std::vector<Eigen::Vector3d> strewn;
  for (std::uint64_t i = 0; i < 8000; ++i) {
    sim::Rng rng(5, sim::StreamId("strewn"), i);
    strewn.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 2.0 + rng.Uniform(-1, 1));
  }
  const CoarseRegistrationResult r = CoarseRegister(t.a.cloud_S.points, Eigen::Vector3d::Zero(), strewn,
                                                    Eigen::Vector3d::Zero());
  std::cout << r.message << "\n";
  EXPECT_FALSE(r.success) << r.message;
  EXPECT_LT(r.inlier_fraction, 0.25);
}

TEST(CoarseRegistration, IsByteIdenticalAcrossRunsAndThreads) {
  const TwoScans t = StructureScans();
  CoarseRegistrationConfig c;
  c.iterations = 3000;
  const auto run = [&] {
    return CoarseRegister(t.a.cloud_S.points, Eigen::Vector3d::Zero(), t.b.cloud_S.points, Eigen::Vector3d::Zero(), c);
  };
  const CoarseRegistrationResult r0 = run();
  CoarseRegistrationResult r1, r2;
  // two registrations at once on two threads: no shared random state (PCL's RANSAC uses std::rand; ours not)
  std::thread th1([&] { r1 = run(); });
  std::thread th2([&] { r2 = run(); });
  th1.join();
  th2.join();
  for (const CoarseRegistrationResult* r : {&r1, &r2}) {
    EXPECT_EQ(0, std::memcmp(r0.q.data(), r->q.data(), sizeof(double) * 6));
    EXPECT_EQ(r0.best_correspondence_inliers, r->best_correspondence_inliers);
    EXPECT_EQ(r0.inlier_rms_m, r->inlier_rms_m);
  }
  // another seed draws other hypotheses (the seed reaches the RANSAC)
  c.seed = 2;
  const CoarseRegistrationResult r3 = run();
  EXPECT_NE(0, std::memcmp(r0.q.data(), r3.q.data(), sizeof(double) * 6));
}

TEST(CoarseRegistration, PicpRefinesTheCoarseResultWithTheLaserCovariances) {
  const TwoScans t = StructureScans();
  const CoarseRegistrationResult c = CoarseRegister(t.a.cloud_S.points, Eigen::Vector3d::Zero(), t.b.cloud_S.points,
                                                    Eigen::Vector3d::Zero());
  ASSERT_TRUE(c.success);
  sim::Vector6d sd;
  sd << 0.05, 0.05, 0.05, 2 * kDeg, 2 * kDeg, 2 * kDeg;
  const sim::Gaussian6 q0{c.q, sd.cwiseAbs2().asDiagonal()};
  const PicpConfig pc = LaserPicpConfig();
  const RegistrationResult r = Register(t.a.cloud_S, t.b.cloud_S, q0, pc);
  const sim::Vector6d e = sim::PoseDifference(r.q, t.q_true);
  const double nees = e.dot(r.covariance.ldlt().solve(e));
  std::cout << "picp: " << r.message << " (" << ToString(r.termination) << ", " << r.iterations
            << " iterations); error " << TranslationError(r.q, t.q_true) * 1e3 << " mm, "
            << RotationError(r.q, t.q_true) / kDeg << " deg; coarse " << TranslationError(c.q, t.q_true) * 1e3
            << " mm; NEES " << nees << "\n";
  // pICP's local planes on pipes of 6–8 cm radius sampled every ~2 cm leave a few mm of bias (NEES ~ 400
  // against its independent-point covariance: slam/laser_slam.h adds a registration floor for it)
  EXPECT_EQ(r.termination, PicpTermination::kConverged);
  EXPECT_LT(TranslationError(r.q, t.q_true), 0.01);
  EXPECT_LT(RotationError(r.q, t.q_true), 0.3 * kDeg);
}

}  // namespace
}  // namespace seatwin::slam
