// The laser SLAM (slam/laser_slam.h) on simulated holds: scans of the analytic structures of
// laser_scan_fixtures.h taken while the vehicle holds station, a dead reckoning that drifts between holds
// (its error drawn inside its own stated covariance), the pose-based EKF fed by coarse + pICP registrations.
#include "slam/laser_slam.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <iostream>

#include "sim/rng.h"
#include "tests/slam/laser_scan_fixtures.h"

namespace seatwin::slam {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr sim::TimeNs kStepNs = 20'000'000;  // 50 mirror steps per second

// the scanner on the payload area: 0.4 m forward, 0.3 m down, looking forward and 45 deg down
// (S: z forward along the optical axis, x to starboard, y completing the frame)
sim::PoseVec ScannerMount() {
  const Eigen::Vector3d z(std::cos(45 * kDeg), 0, std::sin(45 * kDeg)), x(0, 1, 0);
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  const Eigen::Vector3d rpy = sim::RpyFromRotation(R);
  return sim::MakePose(0.4, 0.0, 0.3, rpy.x(), rpy.y(), rpy.z());
}

struct Hold {
  sim::PoseVec X_WB_true;
  sim::PoseVec X_WB_dr;  // the dead reckoning's belief during the hold
};

// the navigation's stated uncertainty: horizontal drift per transit, absolute depth and attitude
struct NavNoise {
  double transit_sigma_m = 0.3;
  double depth_sigma_m = 0.02;
  double rp_sigma_rad = 0.2 * kDeg;
  double yaw_sigma_rad = 1.5 * kDeg;
  double step_sigma_m = 0.0005;  // horizontal random walk per mirror step while holding station
};

// the DR outputs at the steps of a hold (PingDisplacement at each mirror step, sim: static during the hold)
std::vector<PingDisplacement> HoldDisplacements(const Hold& h, const sim::PoseVec* prev_dr, int steps,
                                                sim::TimeNs t0_ns, std::uint64_t first_index, const NavNoise& nn) {
  std::vector<PingDisplacement> D(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    PingDisplacement& d = D[static_cast<std::size_t>(k)];
    d.t_ns = t0_ns + k * kStepNs;
    d.ping_index = first_index + static_cast<std::uint64_t>(k);
    d.X_WB = h.X_WB_dr;
    d.o = h.X_WB_dr;
    d.o.head<2>().setZero();
    const bool transit = k == 0 && prev_dr != nullptr;
    if (transit) d.o.head<2>() = h.X_WB_dr.head<2>() - prev_dr->head<2>();
    const double sh = transit ? nn.transit_sigma_m : nn.step_sigma_m;
    sim::Vector6d sd;
    sd << sh, sh, nn.depth_sigma_m, nn.rp_sigma_rad, nn.rp_sigma_rad, nn.yaw_sigma_rad;
    d.P_o = sd.cwiseAbs2().asDiagonal();
    d.P_X_WB = d.P_o;
  }
  return D;
}

struct HoldScan {
  LaserScan scan;
  std::vector<PingDisplacement> D;
};

HoldScan ScanHold(const testing::Structure& s, const Hold& h, const sim::PoseVec* prev_dr, std::uint64_t id,
                  const NavNoise& nn) {
  testing::ScanPattern pat;
  const sim::PoseVec X_BS = ScannerMount();
  const testing::SimScan sim_scan = testing::ScanStructure(s, sim::Compound(h.X_WB_true, X_BS), pat, 100 + id);
  HoldScan out;
  out.scan.id = id;
  out.scan.X_BS = X_BS;
  const sim::TimeNs t0 = static_cast<sim::TimeNs>(id) * 600'000'000'000;
  for (int k = 0; k < pat.steps; ++k) out.scan.step_t_ns.push_back(t0 + k * kStepNs);
  out.scan.points_S = sim_scan.cloud_S;
  out.scan.point_step = sim_scan.step;
  out.D = HoldDisplacements(h, prev_dr, pat.steps, t0, id * 1000, nn);
  return out;
}

// runs the laser SLAM over the holds; returns it
LaserSlam RunHolds(const testing::Structure& s, const std::vector<Hold>& holds, const LaserSlamConfig& cfg,
                   const NavNoise& nn = {}) {
  LaserSlam slam(cfg);
  for (std::size_t i = 0; i < holds.size(); ++i) {
    const HoldScan hs = ScanHold(s, holds[i], i == 0 ? nullptr : &holds[i - 1].X_WB_dr, i, nn);
    slam.AddHold({hs.scan}, {hs.D});
  }
  return slam;
}

TEST(LaserSlam, ConfigValidates) {
  EXPECT_TRUE(LaserSlamConfig::Recommended().Validate().empty());
  LaserSlamConfig c = LaserSlamConfig::Recommended();
  c.max_candidates = 0;
  EXPECT_NE(c.Validate().find("max_candidates"), std::string::npos);
  c = LaserSlamConfig::Recommended();
  c.rotation_gate_probability = 1.0;
  EXPECT_NE(c.Validate().find("rotation_gate"), std::string::npos);
}

// a pICP cut at its iteration limit is fused only when, with settle_window > 0, its last steps stayed in the box
TEST(LaserSlam, APicpAtItsIterationLimitIsSettledOnlyWhenItsLastStepsStayedSmall) {
  LaserSlamConfig c = LaserSlamConfig::Recommended();
  c.slam.picp.max_iterations = 8;
  RegistrationResult r;
  r.termination = PicpTermination::kMaxIterations;
  r.iterations = 8;
  r.step_m = {0.2, 0.05, 0.01, 0.004, 0.003, 0.004, 0.002, 0.003};  // chattering a few mm near the optimum
  r.step_rad = std::vector<double>(8, 0.001);
  EXPECT_FALSE(PicpSettled(r, c)) << "off by default: the iteration limit means not converged";
  c.settle_window = 5;
  EXPECT_TRUE(PicpSettled(r, c));
  r.termination = PicpTermination::kDegenerate;  // degenerate at the limit: the same rule
  EXPECT_TRUE(PicpSettled(r, c));
  r.step_m[3] = 0.006;  // one of the last five steps beyond 5 mm: still walking
  EXPECT_FALSE(PicpSettled(r, c));
  r.step_m[3] = 0.004;
  r.step_rad[7] = 0.003;  // or beyond 0.002 rad
  EXPECT_FALSE(PicpSettled(r, c));
  c.settle_window = 9;  // more steps asked than were taken
  r.step_rad[7] = 0.001;
  EXPECT_FALSE(PicpSettled(r, c));
  c.settle_window = 5;
  r.termination = PicpTermination::kTooFewAssociations;
  EXPECT_FALSE(PicpSettled(r, c));
  r.termination = PicpTermination::kConverged;
  r.iterations = 3;
  EXPECT_TRUE(PicpSettled(r, c));
  c.settle_step_m = 0.0;
  EXPECT_NE(c.Validate().find("settle"), std::string::npos);
}

TEST(LaserSlam, SubmapPointsAreTheScanPointsInTheCentralBodyFrame) {
  // with noise-free navigation, X_WI ⊕ p_I is the true point up to the laser noise (≤ 5σ), and the point
  // covariance is the laser model's turned into I plus nothing else at a perfect hold
  const testing::Structure s = testing::PipeAndValveStructure();
  const Hold h{sim::MakePose(-1.0, -2.2, 3.0, 0, 0, 80 * kDeg), sim::MakePose(-1.0, -2.2, 3.0, 0, 0, 80 * kDeg)};
  NavNoise nn;
  nn.step_sigma_m = 0.0;
  const HoldScan hs = ScanHold(s, h, nullptr, 0, nn);
  const Submap sm = FormLaserSubmap({hs.scan}, {hs.D}, 0);
  ASSERT_EQ(sm.points.size(), hs.scan.points_S.size());
  ASSERT_GT(sm.points.size(), 1000u);
  const sim::PoseVec X_WS = sim::Compound(h.X_WB_true, hs.scan.X_BS);
  const Eigen::Matrix3d R_IS = sim::RotationFromRpy(hs.scan.X_BS(3), hs.scan.X_BS(4), hs.scan.X_BS(5));
  for (std::size_t i = 0; i < sm.points.size(); i += 97) {
    const Eigen::Vector3d p_W = sim::CompoundPoint(sm.X_WI.mean, sm.points.points[i]);
    EXPECT_LT((p_W - sim::CompoundPoint(X_WS, hs.scan.points_S.points[i])).norm(), 1e-9);
    // the attitude's uncertainty adds the lever-arm term only; the laser part is R_IS P_S R_ISᵀ
    const Eigen::Matrix3d P_laser = R_IS * hs.scan.points_S.covariances[i] * R_IS.transpose();
    const Eigen::Matrix3d extra = sm.points.covariances[i] - P_laser;
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(extra).eigenvalues().minCoeff(), -1e-12);
  }
}

TEST(LaserSlam, RangeGateDropsTheLightCurtainAndFloorsTheRankOneCovariances) {
  // the tank scans hold ~24 % false peaks 0.24-0.73 m from the camera (the light curtain: fixed in S, so they
  // pull a registration towards "no motion"), and the stripe model's covariances are rank one (column noise
  // along the ray only); Recommended() drops points nearer than min_range_m and adds point_sigma_floor_m² I
  const testing::Structure s = testing::PipeAndValveStructure();
  const sim::PoseVec X = sim::MakePose(-1.0, -2.2, 3.0, 0, 0, 80 * kDeg);
  NavNoise nn;
  HoldScan hs = ScanHold(s, {X, X}, nullptr, 0, nn);
  const std::size_t n_true = hs.scan.points_S.size();
  ASSERT_GT(n_true, 1000u);
  const Eigen::Vector3d ray = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
  for (int k = 0; k < 500; ++k) {  // near points with a rank-one covariance along their ray
    const Eigen::Vector3d p = (0.25 + 0.001 * k) * ray;
    hs.scan.points_S.Add(p, 1e-8 * ray * ray.transpose());
    hs.scan.point_step.push_back(static_cast<std::uint32_t>(k % 100));
  }
  const LaserSlamConfig cfg = LaserSlamConfig::Recommended();
  ASSERT_GT(cfg.min_range_m, 0.75);
  const LaserScan gated = RangeGated(hs.scan, cfg.min_range_m, cfg.max_range_m, cfg.point_sigma_floor_m);
  EXPECT_EQ(gated.points_S.size(), n_true);
  ASSERT_EQ(gated.point_step.size(), gated.points_S.size());
  for (std::size_t i = 0; i < gated.points_S.size(); ++i) {
    EXPECT_GE(gated.points_S.points[i].norm(), cfg.min_range_m);
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(gated.points_S.covariances[i]).eigenvalues()(0);
    EXPECT_GE(lmin, 0.999 * cfg.point_sigma_floor_m * cfg.point_sigma_floor_m);
    EXPECT_TRUE(gated.points_S.covariances[i].isApprox(
        hs.scan.points_S.covariances[i] + Eigen::Matrix3d::Identity() * std::pow(cfg.point_sigma_floor_m, 2)));
  }
  // AddHold gates: the submap of the hold holds the structure points only
  LaserSlam slam(cfg);
  slam.AddHold({hs.scan}, {hs.D});
  ASSERT_EQ(slam.size(), 1u);
  for (const Eigen::Vector3d& p_I : slam.pose_slam().cloud(0).points)
    EXPECT_GT((p_I - hs.scan.X_BS.head<3>()).norm(), 0.9 * cfg.min_range_m);
}

TEST(LaserSlam, FlagsThePipeAxisDegeneracyAndLeavesItAtThePrior) {
  // a lone pipe along W's x axis (each scan sees ~1 m of it), two holds 0.2 m apart along it; the DR is
  // 0.25 m off along the pipe and 0.08 m across it at the second hold
  const testing::Structure s = testing::LonePipe(0.15, 4.0);
  const sim::PoseVec t0 = sim::MakePose(0.0, -1.5, 2.8, 0, 0, 90 * kDeg);
  const sim::PoseVec t1 = sim::MakePose(0.2, -1.5, 2.8, 0, 0, 90 * kDeg);
  const sim::PoseVec dr1 = sim::MakePose(0.45, -1.58, 2.8, 0, 0, 90 * kDeg);
  const LaserSlam slam = RunHolds(s, {{t0, t0}, {t1, dr1}}, LaserSlamConfig::Recommended());
  ASSERT_EQ(slam.registrations().size(), 1u);
  const LaserRegistrationRecord& r = slam.registrations()[0];
  std::cout << r.reason << "; coarse: " << r.coarse.message << "\n";
  // flagged: two directions (along and about the axis), the rest constrained by a clear margin
  EXPECT_EQ(r.result.termination, PicpTermination::kDegenerate);
  EXPECT_EQ(r.result.degenerate_directions, 2);
  const sim::Vector6d& ev = r.result.hessian_eigenvalues;
  EXPECT_GT(ev(2) / ev(5), 10.0 * LaserPicpConfig().degeneracy_ratio);
  // the degenerate subspace holds the translation along the pipe (W x = I's −y at yaw 90°)
  const Eigen::Matrix<double, 6, 2> V = r.result.hessian_eigenvectors.leftCols<2>();
  const sim::Vector6d axis = (sim::Vector6d() << 0, 1, 0, 0, 0, 0).finished();
  EXPECT_GT((V.transpose() * axis).norm(), 0.99) << V.transpose();
  // the coarse stage slid along the pipe; pICP ran again from the navigation and left the axis there
  EXPECT_TRUE(r.rerun_from_navigation);
  EXPECT_LT(std::abs(r.result.q(1) - r.q0.mean(1)), 0.03) << "along the axis: the navigation's guess";
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_EQ(r.dof, 4);
  // across the pipe the registration corrects the DR's 0.08 m
  const sim::PoseVec x1 = slam.pose_slam().pose(1);
  EXPECT_LT(std::abs(x1(1) - t1(1)), 0.01);
  EXPECT_LT(std::abs(x1(2) - t1(2)), 0.01);
  // along the axis the estimate stays near the prior (the constrained rows, estimated from noisy normals,
  // leak a little of the 0.3 m prior: PoseSlam's subspace update, see docs/laser_slam.md)
  std::cout << "along the axis: truth " << t1(0) << ", DR " << dr1(0) << ", SLAM " << x1(0) << "\n";
  EXPECT_LT(std::abs(x1(0) - dr1(0)), 0.05);
}

// holds around the structure at 2–3 m, DR drifting between them
std::vector<Hold> AroundTheStructure() {
  std::vector<Hold> holds;
  const double dx[] = {0.0, 0.12, 0.25, 0.33, 0.42};
  const double dy[] = {0.0, -0.10, -0.18, -0.30, -0.36};
  const double dyaw[] = {0.0, 1.0, -1.5, 0.8, 2.0};
  for (int i = 0; i < 5; ++i) {
    const double b = (-150.0 + 25.0 * i) * kDeg;  // bearing of the vehicle from the structure
    const Eigen::Vector2d p = 2.6 * Eigen::Vector2d(std::cos(b), std::sin(b));
    const double yaw = std::atan2(-p.y(), -p.x());
    const sim::PoseVec t = sim::MakePose(p.x(), p.y(), 2.9, 0, 0, yaw);
    holds.push_back({t, sim::MakePose(p.x() + dx[i], p.y() + dy[i], 2.9, 0, 0, yaw + dyaw[i] * kDeg)});
  }
  return holds;
}

TEST(LaserSlam, RegistrationsAroundTheStructureCorrectTheDrift) {
  const std::vector<Hold> holds = AroundTheStructure();
  LaserSlamConfig cfg = LaserSlamConfig::Recommended();
  cfg.max_candidates = 2;  // (CI time: 7 registrations)
  const LaserSlam slam = RunHolds(testing::PipeAndValveStructure(), holds, cfg);
  int accepted = 0, coarse_used = 0;
  for (const LaserRegistrationRecord& r : slam.registrations()) {
    accepted += r.accepted ? 1 : 0;
    coarse_used += r.coarse_used ? 1 : 0;
    // the registration against the truth (the evaluation's per-scan registration error)
    const sim::PoseVec q_true = sim::TailToTail(holds[r.ref_index].X_WB_true, holds[r.new_index].X_WB_true);
    // scored in the rows the update used (a degenerate direction stays at the navigation's guess)
    const sim::Vector6d e_full = sim::PoseDifference(r.result.q, q_true);
    sim::Vector6d e = e_full;
    if (r.dof > 0) e = r.U.transpose() * (r.U * r.U.transpose()).ldlt().solve(r.U * e_full);
    std::cout << r.ref_index << "->" << r.new_index << ": " << r.reason << "; error " << e.head<3>().norm() * 1e3
              << " mm, " << e.tail<3>().norm() / kDeg << " deg; eig "
              << (r.result.hessian_eigenvalues / r.result.hessian_eigenvalues(5)).transpose() << "\n";
    if (r.accepted) {
      EXPECT_LT(e.head<3>().norm(), 0.05);
    }
  }
  EXPECT_GE(accepted, 4);
  EXPECT_GE(coarse_used, 1);
  double se_dr = 0.0, se_slam = 0.0;
  int nees_inside = 0;
  for (std::size_t i = 1; i < holds.size(); ++i) {
    se_dr += (holds[i].X_WB_dr.head<3>() - holds[i].X_WB_true.head<3>()).squaredNorm();
    se_slam += (slam.pose_slam().pose(i).head<3>() - holds[i].X_WB_true.head<3>()).squaredNorm();
    // the submap pose's NEES against the two-sided 95 % band of chi2_6 [1.237, 14.449]
    const sim::Vector6d e = sim::PoseDifference(slam.pose_slam().pose(i), holds[i].X_WB_true);
    const double nees = e.dot(slam.pose_slam().covariance(i).ldlt().solve(e));
    nees_inside += (nees >= 1.237 && nees <= 14.449) ? 1 : 0;
    std::cout << "hold " << i << ": NEES " << nees << "\n";
  }
  const double n = static_cast<double>(holds.size() - 1);
  const double ate_dr = std::sqrt(se_dr / n), ate_slam = std::sqrt(se_slam / n);
  std::cout << "ATE: DR " << ate_dr << " m, SLAM " << ate_slam << " m; NEES inside the two-sided band " << nees_inside
            << " of " << n << "\n";
  EXPECT_LT(ate_slam, 0.2 * ate_dr);
}

// a hold of `steps` mirror steps with a few points only (fewer than PoseSlam's min_points: augmentation, no
// registration)
HoldScan TinyHold(const Hold& h, const sim::PoseVec* prev_dr, int steps, sim::TimeNs t0_ns, std::uint64_t id) {
  HoldScan out;
  out.scan.id = id;
  out.scan.X_BS = ScannerMount();
  for (int k = 0; k < steps; ++k) out.scan.step_t_ns.push_back(t0_ns + k * kStepNs);
  for (int i = 0; i < 10; ++i) {
    out.scan.points_S.Add(Eigen::Vector3d(0.01 * i, 0.0, 2.5), Eigen::Matrix3d::Identity() * 1e-6);
    out.scan.point_step.push_back(static_cast<std::uint32_t>(i % steps));
  }
  out.D = HoldDisplacements(h, prev_dr, steps, t0_ns, id * 1000, NavNoise{});
  return out;
}

TEST(LaserSlam, TheVelocityBiasCorrelationIsTheConstantBiasDriftTheStateLeavesOut) {
  // Monte Carlo of the generating process: one constant bias b ~ N(0, σ_b²) per run drifts the DR by b·T_k over each
  // interval between consecutive submap centres; the state holds the intervals as independent (Σ σ_b² T_k²), the
  // drift over i..n has variance E[(b Σ T_k)²]; VelocityBiasCorrelation is the difference, on x and y only
  const std::vector<sim::TimeNs> t_ns = {0, 11'000'000'000, 22'000'000'000, 40'000'000'000, 51'000'000'000};
  const double sigma = 0.002;
  sim::Rng rng(3, sim::StreamId("laser_slam_bias_mc"), 0);
  const int n = 40000;
  double drift2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double b = sigma * rng.Normal();
    double d = 0.0;
    for (std::size_t j = 2; j <= 4; ++j) d += b * 1e-9 * static_cast<double>(t_ns[j] - t_ns[j - 1]);
    drift2 += d * d;
  }
  const double state = sigma * sigma * (18.0 * 18.0 + 11.0 * 11.0 + 11.0 * 11.0);  // Σ σ_b² T_k², k = 2..4 (1 → 4)
  const sim::Matrix6d P = VelocityBiasCorrelation(t_ns, 1, 4, sigma);
  EXPECT_NEAR(P(0, 0) / (drift2 / n - state), 1.0, 0.03);
  EXPECT_EQ(P(0, 0), P(1, 1));
  sim::Matrix6d rest = P;
  rest(0, 0) = rest(1, 1) = 0.0;
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(VelocityBiasCorrelation(t_ns, 2, 3, sigma).cwiseAbs().maxCoeff(), 0.0);  // consecutive: all in the state
}

TEST(LaserSlam, LoopCandidatesAreTheOlderOverlappingSubmapsAfterTheNewest) {
  // three holds at one place: the third overlaps both earlier ones; with one newest-first candidate and one loop
  // candidate it is registered to 1 (newest) and to 0 (a loop closure); without loop candidates to 1 only
  const Hold h{sim::MakePose(0, 0, 3, 0, 0, 0), sim::MakePose(0, 0, 3, 0, 0, 0)};
  HoldScan a = TinyHold(h, nullptr, 21, 0, 0), b = TinyHold(h, &h.X_WB_dr, 21, 10'000'000'000, 1),
           c = TinyHold(h, &h.X_WB_dr, 21, 20'000'000'000, 2);
  for (HoldScan* s : {&a, &b, &c}) {  // a 0.4 m cube of 27 points (a boundary volume with thickness; too few for pICP)
    s->scan.points_S = PointCloud{};
    s->scan.point_step.clear();
    for (int i = 0; i < 27; ++i) {
      s->scan.points_S.Add(Eigen::Vector3d(0.2 * (i % 3), 0.2 * (i / 3 % 3), 2.3 + 0.2 * (i / 9)),
                           Eigen::Matrix3d::Identity() * 1e-6);
      s->scan.point_step.push_back(static_cast<std::uint32_t>(i % 21));
    }
  }
  const auto run = [&](int loops) {
    LaserSlamConfig cfg = LaserSlamConfig::Recommended();
    cfg.max_candidates = 1;
    cfg.loop_candidates = loops;
    LaserSlam slam(cfg);
    for (const HoldScan* s : {&a, &b, &c}) slam.AddHold({s->scan}, {s->D});
    return slam.registrations();
  };
  const auto without = run(0), with = run(1);
  ASSERT_EQ(without.size(), 2u);  // 0 → 1, 1 → 2
  EXPECT_FALSE(without[1].loop_closure);
  ASSERT_EQ(with.size(), 3u);  // 0 → 1, 1 → 2, 0 → 2
  EXPECT_EQ(with[1].ref_index, 1u);
  EXPECT_FALSE(with[1].loop_closure);
  EXPECT_EQ(with[2].ref_index, 0u);
  EXPECT_EQ(with[2].new_index, 2u);
  EXPECT_TRUE(with[2].loop_closure);
  LaserSlamConfig bad = LaserSlamConfig::Recommended();
  bad.loop_min_gap = 1;
  EXPECT_NE(bad.Validate().find("loop_min_gap"), std::string::npos);
}

TEST(LaserSlam, TheVelocityBiasWidensTheRelativePoseByItsDriftBetweenTheCentres) {
  // closed form: a constant horizontal velocity bias b ~ N(0, σ_b²) drifts the DR by b·T between two submap
  // centres T apart, so the augmented horizontal covariance grows by (σ_b T)² per axis and nothing else changes
  const Hold h0{sim::MakePose(0, 0, 3, 0, 0, 0), sim::MakePose(0, 0, 3, 0, 0, 0)};
  const Hold h1{sim::MakePose(0.5, 0.2, 3, 0, 0, 0.1), sim::MakePose(0.5, 0.2, 3, 0, 0, 0.1)};
  const sim::TimeNs t1_ns = 30'000'000'000;  // the second hold starts 30 s after the first
  const HoldScan a = TinyHold(h0, nullptr, 101, 0, 0), b = TinyHold(h1, &h0.X_WB_dr, 101, t1_ns, 1);
  const auto run = [&](double sigma_mps) {
    LaserSlamConfig cfg = LaserSlamConfig::Recommended();
    cfg.velocity_bias_sigma_mps = sigma_mps;
    LaserSlam slam(cfg);
    slam.AddHold({a.scan}, {a.D});
    slam.AddHold({b.scan}, {b.D});
    EXPECT_EQ(slam.registrations().size(), 0u);  // (too few points: augmentation only)
    return slam.pose_slam().covariance(1);
  };
  const double sigma = 0.002, T_s = 30.0;  // centres: step 50 of each hold, 30 s apart
  sim::Matrix6d d = run(sigma) - run(0.0);
  const double expect = (sigma * T_s) * (sigma * T_s) * LaserSlamConfig::Recommended().slam.augmentation_noise_scale;
  EXPECT_NEAR(d(0, 0), expect, 1e-12);
  EXPECT_NEAR(d(1, 1), expect, 1e-12);
  EXPECT_NEAR(d(0, 1), 0.0, 1e-12);
  d.topLeftCorner<2, 2>().setZero();
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-15) << d;
  // the first submap (no predecessor) is unchanged, and WithVelocityBias itself touches O[0]'s xy block only
  const Submap sm = FormLaserSubmap({b.scan}, {b.D}, 1);
  const Submap wb = WithVelocityBias(sm, 0, sigma);
  const double T_b = 1e-9 * static_cast<double>(sm.ping_t_ns[sm.mp]);
  EXPECT_NEAR((wb.O[0].cov - sm.O[0].cov)(0, 0), (sigma * T_b) * (sigma * T_b), 1e-15);
  EXPECT_EQ((wb.O[0].cov - sm.O[0].cov).bottomRows<4>().cwiseAbs().maxCoeff(), 0.0);
  for (std::size_t k = 1; k < sm.O.size(); ++k) EXPECT_EQ(wb.O[k].cov, sm.O[k].cov);
}

TEST(LaserSlam, RotationNisIsTheMahalanobisDistanceOfTheRotationRows) {
  // closed form with diagonal covariances: d² = Σ_k ν_k² / (σ0_k² + σp_k² + σf²) over roll, pitch, yaw
  sim::Gaussian6 q0{sim::MakePose(0.1, 0.2, 0.0, 0.01, -0.02, 0.3), sim::Matrix6d::Zero()};
  RegistrationResult r;
  r.q = sim::MakePose(0.5, -0.2, 0.1, 0.01 + 0.02, -0.02, 0.3 - 0.01);  // translation differences do not enter
  sim::Vector6d s0, sp;
  s0 << 1, 1, 1, 0.001, 0.002, 0.003;
  sp << 9, 9, 9, 0.004, 0.001, 0.002;
  q0.cov = s0.cwiseAbs2().asDiagonal();
  r.covariance = sp.cwiseAbs2().asDiagonal();
  const double f = 0.004;
  // (q̂ ⊖ q̂0) in rotation: R0ᵀ R̂ as roll, pitch, yaw; for these small angles ≈ the differences (to ~1e-4 relative)
  const Eigen::Vector3d nu = sim::PoseDifference(r.q, q0.mean).tail<3>();
  EXPECT_NEAR(nu(0), 0.02, 2e-4);
  EXPECT_NEAR(nu(2), -0.01, 2e-4);
  double expect = 0.0;
  for (int k = 0; k < 3; ++k) expect += nu(k) * nu(k) / (s0(3 + k) * s0(3 + k) + sp(3 + k) * sp(3 + k) + f * f);
  EXPECT_NEAR(RotationNis(q0, r, f), expect, 1e-9 * expect);
}

TEST(LaserSlam, ARegistrationWhoseRotationDisagreesWithAConfidentNavigationIsNotFused) {
  // two scans of the structure 1 cm apart (a hold pair), the navigation's relative attitude good to 0.02° (roll,
  // pitch) and 0.05° (yaw), as the tank's DR between consecutive scans; the second scan's believed mount is turned
  // 1.5° in yaw (pICP's rotation on some tank hold pairs is 1-2° off, docs/laser_slam.md "The rotation gate")
  const testing::Structure s = testing::PipeAndValveStructure();
  const sim::PoseVec t0 = AroundTheStructure()[2].X_WB_true;
  const sim::PoseVec t1 = sim::Compound(t0, sim::MakePose(0.01, 0.0, 0.0, 0, 0, 0));
  NavNoise nn;
  nn.transit_sigma_m = 0.02;
  nn.rp_sigma_rad = 0.02 * kDeg;
  nn.yaw_sigma_rad = 0.05 * kDeg;
  const auto run = [&](double mount_turn_rad, const LaserSlamConfig& cfg) {
    LaserSlam slam(cfg);
    const HoldScan h0 = ScanHold(s, {t0, t0}, nullptr, 0, nn);
    HoldScan h1 = ScanHold(s, {t1, t1}, &t0, 1, nn);
    h1.scan.X_BS = sim::Compound(sim::MakePose(0, 0, 0, 0, 0, mount_turn_rad), h1.scan.X_BS);
    slam.AddHold({h0.scan}, {h0.D});
    slam.AddHold({h1.scan}, {h1.D});
    EXPECT_EQ(slam.registrations().size(), 1u);
    return slam.registrations().at(0);
  };
  LaserSlamConfig off = LaserSlamConfig::Recommended();
  off.rotation_gate_probability = 0.0;
  // without the gate (today's wiring before it) the turned scan passes the 6-dof χ² test with R's 0.57° floor
  const LaserRegistrationRecord turned_off = run(1.5 * kDeg, off);
  std::cout << "gate off: " << turned_off.reason << "\n";
  EXPECT_TRUE(turned_off.accepted);
  // with it the rotation, 1.5° from the navigation's, is rejected before the update
  const LaserRegistrationRecord turned = run(1.5 * kDeg, LaserSlamConfig::Recommended());
  std::cout << "gate on: " << turned.reason << "\n";
  EXPECT_FALSE(turned.accepted);
  EXPECT_EQ(turned.outcome, RegistrationOutcome::kGated);
  EXPECT_GT(turned.rotation_nis, ChiSquareQuantile(0.999, 3));
  // and a registration that agrees with the navigation passes it
  const LaserRegistrationRecord agrees = run(0.0, LaserSlamConfig::Recommended());
  std::cout << "consistent: " << agrees.reason << "; rotation NIS " << agrees.rotation_nis << "\n";
  EXPECT_TRUE(agrees.accepted) << agrees.reason;
  EXPECT_LT(agrees.rotation_nis, ChiSquareQuantile(0.999, 3));
}

}  // namespace
}  // namespace seatwin::slam
