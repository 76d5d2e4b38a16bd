#include "slam/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include <chrono>

#include "sim/rng.h"
#include "slam/pose_slam.h"
#include "tests/slam/pose_slam_fixtures.h"

namespace seatwin::slam {
namespace {

using sim::Matrix6d;
using sim::PoseVec;
using sim::Vector6d;

// the augmentation step of Eq (47) between two poses: horizontal step, the rest absolute
sim::Gaussian6 Step(const PoseVec& from, const PoseVec& to, double sigma_xy, double sigma_abs) {
  sim::Gaussian6 q{to, Matrix6d::Zero()};
  q.mean.head<2>() = to.head<2>() - from.head<2>();
  q.cov.diagonal() << sigma_xy * sigma_xy, sigma_xy * sigma_xy, Vector6d::Constant(sigma_abs * sigma_abs).tail<4>();
  return q;
}

TEST(PoseGraph, ChainWithOneLoopClosureDistributesTheMisclosureAsTheClosedForm) {
  // nodes on a line, node 0 fixed by its prior; odometry steps of 1 m (σ_o), one closure 0 → n measuring
  // x_n = n + δ (σ_l). Linear least squares: every step takes the same share of the misclosure,
  // x_k = k + δ·k·σ_o² / (n σ_o² + σ_l²), and var(x_n) = n σ_o² σ_l² / (n σ_o² + σ_l²).
  const int n = 6;
  const double so = 0.1, sl = 0.05, delta = 0.3;
  PoseGraph g;
  for (int k = 0; k <= n; ++k) g.AddNode(sim::MakePose(k + 0.05 * std::sin(k), 0, 0, 0, 0, 0));  // perturbed
  g.AddPrior(0, {PoseVec::Zero(), Matrix6d::Identity() * 1e-10});
  for (int k = 1; k <= n; ++k)
    g.AddAugmentation(k - 1, k, Step(sim::MakePose(k - 1, 0, 0, 0, 0, 0), sim::MakePose(k, 0, 0, 0, 0, 0), so, 1e-3),
                      false, 0.0);
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(1, 6);
  U(0, 0) = 1.0;
  g.AddRegistration(0, n, sim::MakePose(n + delta, 0, 0, 0, 0, 0), Matrix6d::Identity() * sl * sl, U);
  PoseGraphConfig cfg;
  cfg.huber_scale = 0.0;  // plain least squares: the closed form
  const PoseGraph::Result r = g.Solve(cfg);
  ASSERT_TRUE(r.converged) << r.report;
  const double share = delta * so * so / (n * so * so + sl * sl);
  for (int k = 0; k <= n; ++k) EXPECT_NEAR(r.poses[k](0), k + share * k, 1e-7) << k;
  ASSERT_EQ(r.covariances.size(), static_cast<std::size_t>(n + 1));
  EXPECT_NEAR(r.covariances[n](0, 0), n * so * so * sl * sl / (n * so * so + sl * sl), 1e-9);
}

struct Square {
  std::vector<PoseVec> truth;
  PoseGraph graph;
};

// a square loop of 8 poses turning 90° at the corners, exact chained-heading augmentation from a DR that
// drifts in heading, exact registrations between consecutive and loop-closing poses
Square MakeSquare(double heading_drift_rad, double outlier_m) {
  Square s;
  for (int k = 0; k < 8; ++k) {
    const int side = k / 2;
    const double a = side * M_PI / 2;
    const Eigen::Vector2d corner[4] = {{0, 0}, {40, 0}, {40, 40}, {0, 40}};
    const Eigen::Vector2d p = corner[side] + (k % 2) * 20.0 * Eigen::Vector2d(std::cos(a), std::sin(a));
    s.truth.push_back(sim::MakePose(p.x(), p.y(), 20.0, 0.01, -0.02, sim::WrapAngle(a)));
  }
  // DR: each pose's heading off by k·drift, positions chained with it
  std::vector<PoseVec> dr = s.truth;
  for (int k = 1; k < 8; ++k) {
    dr[k](5) = sim::WrapAngle(s.truth[k](5) + k * heading_drift_rad);
    const Eigen::Vector2d step = s.truth[k].head<2>() - s.truth[k - 1].head<2>();
    const double c = std::cos(k * heading_drift_rad), sn = std::sin(k * heading_drift_rad);
    dr[k].head<2>() = dr[k - 1].head<2>() + Eigen::Vector2d(c * step.x() - sn * step.y(), sn * step.x() + c * step.y());
  }
  for (const auto& x : dr) s.graph.AddNode(x);
  s.graph.AddPrior(0, {s.truth[0], Matrix6d::Identity() * 1e-8});
  for (int k = 1; k < 8; ++k) {
    sim::Gaussian6 q = Step(dr[k - 1], dr[k], 0.05, 0.01);
    q.cov(5, 5) = 0.02 * 0.02;  // the heading random walk over the step
    s.graph.AddAugmentation(k - 1, k, q, true, dr[k - 1](5));
  }
  // exact registrations 10⁴× more certain than the augmentation (σ 0.5 mm, 5e-5 rad): the optimum is the
  // truth to ≈ 1e-8 of the DR's step errors
  const Matrix6d R = (Vector6d() << 2.5e-7, 2.5e-7, 2.5e-7, 2.5e-9, 2.5e-9, 2.5e-9).finished().asDiagonal();
  const Eigen::MatrixXd U = Eigen::MatrixXd::Identity(6, 6);
  for (int k = 1; k < 8; ++k) s.graph.AddRegistration(k - 1, k, sim::TailToTail(s.truth[k - 1], s.truth[k]), R, U);
  PoseVec closure = sim::TailToTail(s.truth[0], s.truth[7]);
  s.graph.AddRegistration(0, 7, closure, R, U);
  PoseVec wrong = sim::TailToTail(s.truth[2], s.truth[6]);
  wrong(0) += outlier_m;
  if (outlier_m != 0.0) s.graph.AddRegistration(2, 6, wrong, R, U);
  return s;
}

double WorstError(const std::vector<PoseVec>& a, const std::vector<PoseVec>& b) {
  double w = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) w = std::max(w, sim::PoseDifference(a[k], b[k]).head<3>().norm());
  return w;
}

TEST(PoseGraph, SquareLoopWithExactRegistrationsSolvesToTheTruth) {
  const Square s = MakeSquare(0.01, 0.0);
  const PoseGraph::Result r = s.graph.Solve();
  ASSERT_TRUE(r.converged) << r.report;
  // the DR starts metres off (0.01 rad/step over 40 m legs); the registrations are exact and far more
  // certain than the augmentation, so the optimum is the truth to the registrations' weight (≪ 1 mm)
  std::vector<PoseVec> dr;
  for (std::size_t k = 0; k < s.graph.nodes(); ++k) dr.push_back(s.graph.initial(k));
  EXPECT_GT(WorstError(dr, s.truth), 1.0);
  EXPECT_LT(WorstError(r.poses, s.truth), 1e-4);
  for (std::size_t k = 0; k < s.truth.size(); ++k)
    EXPECT_LT(std::abs(sim::WrapAngle(r.poses[k](5) - s.truth[k](5))), 1e-6) << k;
}

TEST(PoseGraph, HuberLossLimitsTheDamageOfAWrongRegistration) {
  // one registration 2 m off (4000σ): plain least squares spreads it over the loop; Huber (3σ) bounds its
  // pull but cannot reject it outright, since beyond 3σ its cost is linear and the chain of registrations it
  // contradicts is robust too (L1 ties): measured 0.70 m → 0.30 m
  const Square s = MakeSquare(0.01, 2.0);
  PoseGraphConfig plain;
  plain.huber_scale = 0.0;
  PoseGraphConfig huber;
  const PoseGraph::Result rp = s.graph.Solve(plain), rh = s.graph.Solve(huber);
  const double e_plain = WorstError(rp.poses, s.truth), e_huber = WorstError(rh.poses, s.truth);
  ASSERT_TRUE(rh.converged) << rh.report;
  std::cout << "[report] worst position error with a 2 m wrong registration: least squares " << e_plain << " m, Huber "
            << e_huber << " m\n";
  EXPECT_GT(e_plain, 0.05);
  EXPECT_LT(e_huber, 0.5 * e_plain);
}

TEST(PoseGraph, SurveyFixtureBesideTheEkf) {
  // the fixture surveys of pose_slam_test (lawnmower over a rough seabed, white DVL and AHRS noise): the graph
  // of each finished run (same submaps, augmentation and accepted registrations) solved from the DR poses
  const auto truth = test::LawnmowerTruth({});
  double dr_sq = 0, ekf_sq = 0, graph_sq = 0, nees_ekf = 0, nees_graph = 0, ms = 0;
  int poses = 0;
  const int runs = 3;
  for (int run = 0; run < runs; ++run) {
    const test::Survey s = test::RunBiasedSurvey(
        truth, test::RoughSeabed(30.0), test::NoisySurveySpec(0.05, 0.002, 100 + run), Eigen::Vector3d::Zero());
    const PoseSlam slam = test::RunSlam(s, PoseSlamConfig::Recommended25D());
    const auto t0 = std::chrono::steady_clock::now();
    const PoseGraph::Result r = PoseGraphOf(slam).Solve();
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(r.converged) << r.report;
    ASSERT_EQ(r.covariances.size(), slam.size());
    std::vector<PoseVec> dr;
    for (const auto& m : s.submaps) dr.push_back(m.X_WI.mean);
    const double d = test::PositionRmse(s, dr), e = test::PositionRmse(s, slam.poses()),
                 g = test::PositionRmse(s, r.poses);
    dr_sq += d * d, ekf_sq += e * e, graph_sq += g * g;
    for (std::size_t i = 0; i < slam.size(); ++i) {
      const PoseVec xt = test::TrueSubmapPose(s, s.submaps[i]);
      const Vector6d ee = sim::PoseDifference(slam.pose(i), xt), eg = sim::PoseDifference(r.poses[i], xt);
      nees_ekf += sim::MahalanobisSq<6>(ee, slam.covariance(i) + Matrix6d::Identity() * 1e-14);
      nees_graph += sim::MahalanobisSq<6>(eg, r.covariances[i] + Matrix6d::Identity() * 1e-14);
      ++poses;
    }
  }
  const double dr = std::sqrt(dr_sq / runs), ekf = std::sqrt(ekf_sq / runs), graph = std::sqrt(graph_sq / runs);
  std::cout << "[report] " << runs << " fixture surveys: position RMSE DR " << dr << " m, EKF " << ekf << " m, graph "
            << graph << " m; mean NEES EKF " << nees_ekf / poses << ", graph " << nees_graph / poses << " (" << poses
            << " poses); graph solve " << ms / runs << " ms per survey\n";
  EXPECT_LT(graph, 0.7 * dr);
  EXPECT_LT(graph, 1.3 * ekf);
  EXPECT_LT(nees_graph / poses, 20.0);
}

// the pose SLAM's considered AHRS roll/pitch bias (common to every submap, kept out of the state) is in the
// graph's reported marginals as in the EKF's covariance(i): without it the graph back end reported roll and
// pitch σ of the chain alone (its NEES 54–101 against the EKF's 7–15 on cliff_survey_short, docs/slam.md)
TEST(PoseGraph, MarginalsCarryThePoseSlamsConsideredAttitudeBias) {
  const auto truth = test::LawnmowerTruth({});
  const test::Survey s = test::RunBiasedSurvey(truth, test::RoughSeabed(30.0), test::NoisySurveySpec(0.05, 0.002, 100),
                                               Eigen::Vector3d::Zero());
  PoseSlamConfig config = PoseSlamConfig::Recommended25D();
  const double sigma_b = 0.5 * M_PI / 180.0;  // ≫ the chain's own roll/pitch σ
  config.attitude_bias_sigma_rad = Eigen::Vector2d(sigma_b, 0.5 * sigma_b);
  const PoseSlam slam = test::RunSlam(s, config);
  const PoseGraph::Result r = PoseGraphOf(slam).Solve();
  ASSERT_EQ(r.covariances.size(), slam.size());
  for (std::size_t i = 0; i < slam.size(); ++i) {
    // 2.5D registrations leave roll and pitch alone: both back ends hold the same chain there, plus the bias
    for (int k : {3, 4}) {
      const double ekf = slam.covariance(i)(k, k), graph = r.covariances[i](k, k);
      EXPECT_NEAR(graph / ekf, 1.0, 0.05) << "submap " << i << " axis " << k;
    }
    EXPECT_GE(r.covariances[i](3, 3), sigma_b * sigma_b);
    const Matrix6d considered = slam.covariance(i) - slam.state_covariance().block<6, 6>(6 * i, 6 * i);
    EXPECT_TRUE(considered.isApprox(slam.considered_covariance()));
  }
}

}  // namespace
}  // namespace seatwin::slam

namespace seatwin::slam {
namespace {

// a lawnmower of 4 lines flown alternately east and west (2 submaps a line, heading 0 or π, 10 m apart), DR
// augmentations on the true steps, registrations between neighbouring lines as a cloud rolled by the bias b
// gives them: z = ⊖(x_i ⊕ B) ⊕ (x_n ⊕ B) (sim::Compound / sim::TailToTail, B = roll b), noise drawn from R,
// on the 2.5D rows x, y, z, yaw (the EKF's U)
PoseGraph RolledLawnmower(double bias_rad, std::vector<sim::PoseVec>* truth) {
  const double deg = M_PI / 180.0;
  truth->clear();
  for (int line = 0; line < 4; ++line)
    for (int k = 0; k < 2; ++k)
      truth->push_back(sim::MakePose(line % 2 == 0 ? -15.0 + 30.0 * k : 15.0 - 30.0 * k, 10.0 * line, 20.0, 0.0, 0.0,
                                     line % 2 == 0 ? 0.0 : M_PI));
  PoseGraph g;
  for (const auto& x : *truth) g.AddNode(x);
  g.AddPrior(0, {(*truth)[0], Matrix6d::Identity() * 1e-6});
  for (std::size_t n = 1; n < truth->size(); ++n)
    g.AddAugmentation(n - 1, n, Step((*truth)[n - 1], (*truth)[n], 0.2, 0.05 * deg), false, 0.0);
  const PoseVec B = sim::MakePose(0, 0, 0, bias_rad, 0, 0);
  const Vector6d sigma = (Vector6d() << 0.02, 0.02, 0.02, 0.05 * deg, 0.05 * deg, 0.05 * deg).finished();
  const Matrix6d R = sigma.cwiseAbs2().asDiagonal();
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(4, 6);
  U(0, 0) = U(1, 1) = U(2, 2) = U(3, 5) = 1.0;
  std::uint64_t draw = 0;
  for (std::size_t i = 0; i < truth->size(); ++i)
    for (std::size_t n = i + 1; n < truth->size(); ++n) {
      if (n / 2 != i / 2 + 1) continue;  // neighbouring lines only
      PoseVec z = sim::TailToTail(sim::Compound((*truth)[i], B), sim::Compound((*truth)[n], B));
      sim::Rng rng(5, sim::StreamId("rolled_lawnmower"), draw++);
      for (int k = 0; k < 6; ++k) z(k) += sigma(k) * rng.Normal();
      g.AddRegistration(i, n, z, R, U);
    }
  return g;
}

TEST(PoseGraph, RollBiasOfTheCloudsIsRecoveredOnALawnmowerWithOppositeLines) {
  const double deg = M_PI / 180.0;
  std::vector<PoseVec> truth;
  PoseGraphConfig with_bias;
  with_bias.estimate_roll_bias = true;
  for (double b : {1.0 * deg, 0.0, -0.5 * deg}) {
    const PoseGraph g = RolledLawnmower(b, &truth);
    const PoseGraph::Result r = g.Solve(with_bias);
    ASSERT_TRUE(r.converged) << r.report;
    ASSERT_GT(r.roll_bias_sigma_rad, 0.0);
    // opposite lines see 2b of relative roll, measured to 0.05°: b̂ within 3σ̂ of b, σ̂ well below 0.1°
    // (measured: 1.003 ± 0.020°, 0.003 ± 0.020°, −0.497 ± 0.020°)
    EXPECT_LT(std::abs(r.roll_bias_rad - b), 3.0 * r.roll_bias_sigma_rad) << b / deg << " " << r.roll_bias_rad / deg;
    EXPECT_LT(r.roll_bias_sigma_rad, 0.1 * deg);
    EXPECT_LT(WorstError(r.poses, truth), 0.08);
    // without the bias the same graph has no b: 0 reported
    EXPECT_EQ(g.Solve().roll_bias_rad, 0.0);
  }
}

// mean |z − h(x, y)| of the survey's soundings (every 7th point) with each submap's cloud turned back by b
// (slam::RolledSubmap, as the run places them) and placed with x_i: the map's distance to the analytic
// seabed, the twin's slam.map_to_truth_mean_m in closed form
double MapToSeabedMean(const test::Survey& s, const test::Seabed& seabed, const std::vector<PoseVec>& poses,
                       double b_rad) {
  double acc = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Submap m = RolledSubmap(s.submaps[i], b_rad);
    const Eigen::Matrix3d R = sim::RotationFromRpy(poses[i](3), poses[i](4), poses[i](5));
    for (std::size_t k = 0; k < m.points.size(); k += 7) {
      const Eigen::Vector3d p = R * m.points.points[k] + poses[i].head<3>();
      acc += std::abs(p.z() - seabed.depth(p.x(), p.y()));
      ++n;
    }
  }
  return acc / static_cast<double>(n);
}

TEST(PoseGraph, RolledSubmapTurnsEachPingsBeamsAboutTheBodyXAxisThroughTheSensor) {
  // one point of a ping whose vehicle pose in the W-aligned frame I_a is T = (t, yaw 90°, roll 2°), in a submap
  // whose frame I has yaw 30°: closed form with Eigen's AngleAxis, p_I' = R_Iᵀ(T·(p_S + Rx(b)(T⁻¹·R_I p_I − p_S)))
  const double deg = M_PI / 180.0, b = 1.5 * deg;
  Submap s;
  s.X_WI.mean = sim::MakePose(5.0, -3.0, 20.0, 0.0, 0.0, 30.0 * deg);
  s.Q.push_back({sim::MakePose(2.0, 1.0, 0.3, 2.0 * deg, 0.0, 90.0 * deg), Matrix6d::Zero()});
  const Eigen::Vector3d p_I(1.0, 4.0, 9.0), p_S(0.6, 0.0, 0.3);
  s.points.Add(p_I, Eigen::Matrix3d::Identity() * 1e-4);
  s.point_ping.push_back(0);
  const Eigen::Matrix3d R_I(Eigen::AngleAxisd(30.0 * deg, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d R_T = (Eigen::AngleAxisd(90.0 * deg, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(2.0 * deg, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  const Eigen::Vector3d t_T(2.0, 1.0, 0.3);
  const Eigen::Vector3d p_B = R_T.transpose() * (R_I * p_I - t_T);
  const Eigen::Vector3d expected = R_I.transpose() *
                                   (R_T * (p_S + Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX()) * (p_B - p_S)) + t_T);
  const Submap r = RolledSubmap(s, b, p_S);
  EXPECT_LT((r.points.points[0] - expected).norm(), 1e-12)
      << r.points.points[0].transpose() << " / " << expected.transpose();
  // b = 0 leaves the cloud as it was; the covariance is turned, not scaled
  EXPECT_LT((RolledSubmap(s, 0.0, p_S).points.points[0] - p_I).norm(), 1e-12);
  EXPECT_NEAR(r.points.covariances[0].trace(), 3e-4, 1e-15);
}

TEST(PoseGraph, RollBiasAlternatedWithTheRegistrationsRemovesWhatOneSolveLeaves) {
  // the fixture lawnmower (4 legs flown alternately, 12 m apart, 10 m altitude over a rocky seabed) with the
  // multibeam's mount rolled by 1° while the pings report it level (processing's nominal mount): the clouds
  // are formed tilted. One solve estimates b on the registrations made with the tilted clouds; the
  // alternation re-registers with the clouds turned back by b̂ (slam::SolveRollBiasAlternating).
  const double deg = M_PI / 180.0, b = 1.0 * deg;
  const test::Seabed seabed = test::RockySeabed(30.0);
  test::SurveySpec spec = test::NoisySurveySpec(0.02, 0.002, 41);
  spec.mbes.X_BS = sim::MakePose(0, 0, 0, b, 0, 0);
  spec.mbes.X_BS_reported = PoseVec::Zero();
  const test::Survey s = test::RunBiasedSurvey(test::LawnmowerTruth({}), seabed, spec, Eigen::Vector3d::Zero());
  const PoseSlamConfig config = PoseSlamConfig::Recommended25D();
  const PoseSlam slam = test::RunSlam(s, config);
  PoseGraphConfig graph;
  graph.estimate_roll_bias = true;
  const PoseGraph::Result one = PoseGraphOf(slam).Solve(graph);
  const RollBiasAlternation alt = SolveRollBiasAlternating(slam, s.submaps, config, graph);
  std::vector<PoseVec> dr;
  for (const auto& m : s.submaps) dr.push_back(m.X_WI.mean);
  const double map_dr = MapToSeabedMean(s, seabed, dr, 0.0),
               map_one = MapToSeabedMean(s, seabed, one.poses, one.roll_bias_rad),
               map_alt = MapToSeabedMean(s, seabed, alt.result.poses, alt.result.roll_bias_rad);
  // the floor: the true poses with the true bias
  std::vector<PoseVec> truth;
  for (const auto& m : s.submaps) truth.push_back(test::TrueSubmapPose(s, m));
  const double map_floor = MapToSeabedMean(s, seabed, truth, b);
  int accepted = 0;
  for (const auto& r : slam.registrations()) accepted += r.accepted ? 1 : 0;
  std::cout << "[report] " << s.submaps.size() << " submaps, " << accepted << "/" << slam.registrations().size()
            << " registrations accepted\n";
  std::cout << "[report] roll bias 1°: b̂ one solve " << one.roll_bias_rad / deg << "°, alternated";
  for (double x : alt.roll_bias_steps_rad) std::cout << " " << x / deg;
  std::cout << "°; map to seabed DR " << map_dr << ", one solve " << map_one << ", alternated " << map_alt
            << ", true poses and bias " << map_floor << " m; position RMSE one " << test::PositionRmse(s, one.poses)
            << ", alternated " << test::PositionRmse(s, alt.result.poses) << " m\n";
  ASSERT_TRUE(alt.result.converged) << alt.result.report;
  EXPECT_GE(alt.roll_bias_steps_rad.size(), 2u);
  EXPECT_LT(std::abs(alt.result.roll_bias_rad - b), 0.05 * deg);
  // measured (seed 41): b̂ 1.017° then 1.013°; map to seabed DR 0.119, one solve 0.119 (every registration
  // gated: b̂ = 0), alternated 0.0417, true poses and bias 0.0267 m; position RMSE 0.092 → 0.063 m
  EXPECT_LT(map_alt, 2.0 * map_floor);
  EXPECT_LT(map_alt, 0.5 * map_one);
  EXPECT_LT(test::PositionRmse(s, alt.result.poses), test::PositionRmse(s, one.poses));
}

}  // namespace
}  // namespace seatwin::slam
