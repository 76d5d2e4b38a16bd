#include "slam/dr_ekf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "sim/rng.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam {
namespace {

using test::NavRecord;
using test::TruthSample;

// feeds nav records in order, calling OnPing at every ping time (after the records of that time)
std::vector<PingDisplacement> RunDr(DeadReckoningEkf& ekf, const std::vector<NavRecord>& nav,
                                    const std::vector<sim::TimeNs>& pings) {
  std::vector<PingDisplacement> out;
  std::size_t p = 0;
  for (const NavRecord& r : nav) {
    const sim::TimeNs t = std::visit([](const auto& s) { return s.t_ns; }, r);
    while (p < pings.size() && pings[p] < t) out.push_back(ekf.OnPing(pings[p], p)), ++p;
    std::visit([&](const auto& s) { ekf.Update(s); }, r);
  }
  while (p < pings.size()) out.push_back(ekf.OnPing(pings[p], p)), ++p;
  return out;
}

std::vector<sim::TimeNs> PingTimes(double rate_hz, sim::TimeNs t_end) {
  std::vector<sim::TimeNs> t;
  const sim::Schedule s(rate_hz);
  for (std::int64_t k = 1; s.TickTime(k) <= t_end; ++k) t.push_back(s.TickTime(k));
  return t;
}

DrConfig ConfigFor(const test::NavSensorSpec& spec) {
  DrConfig c;
  c.X_B_dvl = spec.X_B_dvl;
  c.X_B_ahrs = spec.X_B_ahrs;
  c.X_B_depth = spec.X_B_depth;
  return c;
}

test::NavSensorSpec MountedSpec() {
  test::NavSensorSpec spec;
  spec.X_B_dvl = sim::MakePose(-0.5, 0.1, 0.4, 0.0, 0.0, M_PI / 4);
  spec.X_B_ahrs = sim::MakePose(0.2, 0.0, -0.1, 0.0, 0.0, M_PI / 2);
  spec.X_B_depth = sim::MakePose(-0.8, 0.0, -0.2, 0, 0, 0);
  return spec;
}

TEST(DrEkf, ZeroNoiseStraightRunEqualsTruth) {
  sim::Vector6d nu;
  nu << 1.2, 0.1, 0.05, 0, 0, 0;
  const sim::PoseVec X0 = sim::MakePose(5, -3, 12, 0.03, -0.05, M_PI / 6);
  const auto truth = test::IntegrateTruth(X0, test::ConstantTwist(nu), 120.0, 0.01);
  const test::NavSensorSpec spec = MountedSpec();
  DeadReckoningEkf ekf(ConfigFor(spec));
  DrMatrix P0 = DrMatrix::Identity() * 1e-4;
  ekf.Initialize(0, truth.front().x, P0);
  const auto pings = PingTimes(4.0, truth.back().t_ns);
  const auto out = RunDr(ekf, test::GenerateNav(truth, spec, 1), pings);
  ASSERT_EQ(out.size(), pings.size());
  double worst = 0.0;
  sim::Vector6d prev = truth.front().x.head<6>();
  for (const auto& d : out) {
    const DrState& xt = test::TruthAt(truth, d.t_ns).x;
    worst = std::max(worst, (d.X_WB.head<3>() - xt.head<3>()).norm());
    // the displacement is the truth's horizontal increment
    EXPECT_NEAR(d.o(0), xt(0) - prev(0), 1e-6);
    EXPECT_NEAR(d.o(1), xt(1) - prev(1), 1e-6);
    EXPECT_NEAR(d.o(2), xt(2), 1e-6);
    prev = xt.head<6>();
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(ekf.out_of_order_count(), 0);
}

TEST(DrEkf, ManoeuvringDriftBelowTwoPerMille) {
  const auto twist = [](double t) {
    sim::Vector6d nu;
    nu << 1.0 + 0.2 * std::sin(0.05 * t), 0.05 * std::sin(0.11 * t), 0.03 * std::cos(0.07 * t),
        0.01 * std::sin(0.3 * t), 0.01 * std::cos(0.2 * t), 0.06 * std::sin(0.021 * t);
    return nu;
  };
  const sim::PoseVec X0 = sim::MakePose(0, 0, 20, 0, 0, 0.3);
  const auto truth = test::IntegrateTruth(X0, twist, 400.0, 0.002);
  const test::NavSensorSpec spec = MountedSpec();
  DeadReckoningEkf ekf(ConfigFor(spec));
  ekf.Initialize(0, truth.front().x, DrMatrix::Identity() * 1e-6);
  const auto pings = PingTimes(2.0, truth.back().t_ns);
  const auto out = RunDr(ekf, test::GenerateNav(truth, spec, 2), pings);
  double dist = 0.0;
  for (std::size_t i = 1; i < truth.size(); ++i) dist += (truth[i].x.head<3>() - truth[i - 1].x.head<3>()).norm();
  const DrState& xt = test::TruthAt(truth, out.back().t_ns).x;
  const double err = (out.back().X_WB.head<3>() - xt.head<3>()).norm();
  std::cout << "[report] manoeuvring DR drift: " << err << " m over " << dist << " m = " << 100.0 * err / dist
            << " %\n";
  EXPECT_LT(err / dist, 0.002);
}

TEST(DrEkf, NeesInsideBandOverMonteCarlo) {
  const int runs = 50;
  const Eigen::Vector3d sl = Eigen::Vector3d::Constant(0.02), sa = Eigen::Vector3d::Constant(0.004);
  test::NavSensorSpec spec;
  spec.X_B_dvl = sim::MakePose(-0.5, 0.1, 0.4, 0, 0, 0);
  spec.X_B_depth = sim::MakePose(-0.8, 0.0, -0.2, 0, 0, 0);
  spec.ahrs_rate_hz = 25.0;
  spec.sigma_dvl_mps.setConstant(0.01);
  spec.sigma_rpy_rad << 0.005, 0.005, 0.02;
  spec.sigma_rate_radps.setConstant(0.002);
  spec.sigma_depth_m = 0.02;
  DrConfig cfg = ConfigFor(spec);
  cfg.sigma_lin_accel = sl;
  cfg.sigma_ang_accel = sa;
  cfg.max_step_s = 0.02;
  DrState x_nom = DrState::Zero();
  x_nom << 0, 0, 10, 0, 0, 0.5, 1.0, 0, 0, 0, 0, 0.02, 0, 0;
  Eigen::Matrix<double, 12, 1> sig0;
  sig0 << 0.5, 0.5, 0.3, 0.02, 0.02, 0.05, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01;
  DrMatrix P0 = DrMatrix::Zero();
  P0.topLeftCorner<12, 12>() = sig0.cwiseAbs2().asDiagonal();

  double nees_state = 0.0, nees_o = 0.0;
  for (int run = 0; run < runs; ++run) {
    sim::Rng rng(1234, sim::StreamId("dr_nees"), run);
    DrState x0 = x_nom;
    for (int i = 0; i < 12; ++i) x0(i) += sig0(i) * rng.Normal();
    x0.segment<2>(12) = x0.head<2>();
    const auto truth = test::RandomWalkTruth(x0, sl, sa, 30.0, 0.02, rng);
    DeadReckoningEkf ekf(cfg);
    ekf.Initialize(0, x_nom, P0);
    const auto pings = PingTimes(5.0, truth.back().t_ns);
    const auto out = RunDr(ekf, test::GenerateNav(truth, spec, 100 + run), pings);
    // 12-state NEES at the end (just after the last ping: x, y unchanged by the reset)
    Eigen::Matrix<double, 12, 1> e = test::TruthAt(truth, ekf.time_ns()).x.head<12>() - ekf.state().head<12>();
    for (int i = 3; i < 6; ++i) e(i) = sim::WrapAngle(e(i));
    nees_state += e.dot(ekf.covariance().topLeftCorner<12, 12>().ldlt().solve(e));
    // NEES of the last displacement o_k
    const auto& d = out.back();
    const DrState& xt = test::TruthAt(truth, d.t_ns).x;
    const DrState& xp = test::TruthAt(truth, out[out.size() - 2].t_ns).x;
    sim::Vector6d ot;
    ot << xt(0) - xp(0), xt(1) - xp(1), xt(2), xt(3), xt(4), xt(5);
    sim::Vector6d eo = ot - d.o;
    for (int i = 3; i < 6; ++i) eo(i) = sim::WrapAngle(eo(i));
    nees_o += eo.dot(d.P_o.ldlt().solve(eo));
  }
  nees_state /= runs;
  nees_o /= runs;
  const auto band12 = test::NeesBand95(runs, 12);
  const auto band6 = test::NeesBand95(runs, 6);
  std::cout << "[report] DR NEES (12 states) " << nees_state << " band [" << band12.first << ", " << band12.second
            << "]; o_k NEES " << nees_o << " band [" << band6.first << ", " << band6.second << "]\n";
  EXPECT_GT(nees_state, band12.first);
  EXPECT_LT(nees_state, band12.second);
  EXPECT_GT(nees_o, band6.first);
  EXPECT_LT(nees_o, band6.second);
}

TEST(DrEkf, AutoInitialisesFromFirstAhrs) {
  DeadReckoningEkf ekf(DrConfig{});
  sim::DvlSample dvl;
  dvl.t_ns = 0;
  dvl.valid = true;
  EXPECT_FALSE(ekf.Update(dvl).applied);  // before initialisation
  sim::AhrsSample a;
  a.t_ns = 1000;
  a.rpy_rad << 0.1, 0.0, 1.0;
  EXPECT_TRUE(ekf.Update(a).applied);
  EXPECT_TRUE(ekf.initialized());
  EXPECT_NEAR(ekf.state()(5), 1.0, 1e-12);
  // an older sample is not applied and is counted
  dvl.t_ns = 500;
  EXPECT_FALSE(ekf.Update(dvl).applied);
  EXPECT_EQ(ekf.out_of_order_count(), 1);
}

TEST(DrEkf, ConfigFromCalibrationReadsMountsAndNoise) {
  sim::NominalCalibration c;
  c.X_BS["dvl"] = sim::MakePose(1, 2, 3, 0, 0, 0.5);
  c.X_BS["pressure"] = sim::MakePose(-1, 0, 0, 0, 0, 0);
  c.noise["dvl"]["velocity_mps"] = 0.003;
  c.noise["ahrs"]["yaw_rad"] = 0.01;
  const DrConfig cfg = DrConfigFromCalibration(c);
  EXPECT_EQ(cfg.X_B_dvl, c.X_BS["dvl"]);
  EXPECT_EQ(cfg.X_B_depth, c.X_BS["pressure"]);
  EXPECT_DOUBLE_EQ(cfg.sigma_dvl_mps.y(), 0.003);
  EXPECT_DOUBLE_EQ(cfg.sigma_ahrs_rpy_rad.z(), 0.01);
  EXPECT_TRUE(cfg.Validate().empty());
  DrConfig bad;
  bad.max_step_s = 0;
  EXPECT_FALSE(bad.Validate().empty());
}

TEST(DrEkf, PingAttitudeCovarianceCarriesTheAhrsBiasAndHeadingRandomWalk) {
  // 60 s of AHRS samples at 10 Hz: the filter averages them as white noise, so without the bias terms its
  // roll and pitch σ falls well below the sensor's; a constant AHRS bias cannot be averaged (issue 22)
  sim::NominalCalibration c;
  c.noise["ahrs"]["roll_rad"] = 0.002;
  c.noise["ahrs"]["pitch_rad"] = 0.003;
  c.noise["ahrs"]["yaw_rad"] = 0.004;
  c.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = 5e-4;
  const DrConfig white = DrConfigFromCalibration(c);
  EXPECT_EQ(white.attitude_bias_sigma_rad, Eigen::Vector2d::Zero());  // off unless asked for
  EXPECT_EQ(white.heading_bias_sigma_rad, 0.0);
  const DrConfig floored = DrConfigFromCalibration(c, {}, /*honest_attitude=*/true);
  EXPECT_EQ(floored.attitude_bias_sigma_rad, Eigen::Vector2d(0.002, 0.003));  // no bias key: the grade
  EXPECT_EQ(floored.heading_bias_sigma_rad, 0.004);
  EXPECT_EQ(floored.heading_random_walk_rad_per_sqrt_s, 5e-4);
  c.noise["ahrs"]["roll_pitch_bias_rad"] = 0.001;
  c.noise["ahrs"]["heading_bias_rad"] = 0.0015;
  const DrConfig split = DrConfigFromCalibration(c, {}, true);
  EXPECT_EQ(split.attitude_bias_sigma_rad, Eigen::Vector2d(0.001, 0.001));
  EXPECT_EQ(split.heading_bias_sigma_rad, 0.0015);
  const auto run = [](const DrConfig& cfg) {
    DeadReckoningEkf ekf(cfg);
    for (int k = 0; k <= 600; ++k) {
      sim::AhrsSample a;
      a.t_ns = 1'000'000'000LL + k * 100'000'000LL;
      a.rpy_rad << 0.01, -0.02, 0.5;
      ekf.Update(a);
    }
    return ekf.OnPing(61'050'000'000LL, 0);
  };
  const PingDisplacement w = run(white), f = run(floored);
  EXPECT_LT(std::sqrt(w.P_X_WB(3, 3)), 0.5 * 0.002);
  EXPECT_LT(std::sqrt(w.P_X_WB(4, 4)), 0.5 * 0.003);
  EXPECT_NEAR(f.P_X_WB(3, 3), w.P_X_WB(3, 3) + 0.002 * 0.002, 1e-15);
  EXPECT_NEAR(f.P_X_WB(4, 4), w.P_X_WB(4, 4) + 0.003 * 0.003, 1e-15);
  // heading: + bias² + q²·(t − t_first_sample), 60.05 s after the first AHRS sample
  EXPECT_NEAR(f.P_X_WB(5, 5), w.P_X_WB(5, 5) + 0.004 * 0.004 + 5e-4 * 5e-4 * 60.05, 1e-15);
  // the displacement (what the submap's points are formed with) is not floored: a bias common to the pings
  // of a submap cancels in its frame I
  EXPECT_EQ(f.P_o, w.P_o);
  EXPECT_EQ(f.P_X_WB(0, 0), w.P_X_WB(0, 0));
}

// Monte Carlo of the AHRS's generating process (sensors/nav/ahrs.h: a constant bias, a heading random walk
// and white noise, written here separately): with the bias terms the ping pose's attitude NEES per axis is ≈ 1;
// the white-noise filter alone claims a σ that these errors exceed by far.
TEST(DrEkf, PingAttitudeFloorsMatchAMonteCarloOfAnAhrsWithBiasAndRandomWalk) {
  const double white_rad = 0.002, bias_rad = 0.002, q = 5e-4, rate_hz = 10.0, T_s = 100.0;
  sim::NominalCalibration c;
  c.noise["ahrs"]["roll_rad"] = c.noise["ahrs"]["pitch_rad"] = c.noise["ahrs"]["yaw_rad"] = std::hypot(white_rad,
                                                                                                       bias_rad);
  c.noise["ahrs"]["roll_pitch_bias_rad"] = c.noise["ahrs"]["heading_bias_rad"] = bias_rad;
  c.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = q;
  DrConfig honest = DrConfigFromCalibration(c, {}, true), plain = DrConfigFromCalibration(c);
  honest.max_step_s = plain.max_step_s = 1.0 / rate_hz;  // at rest: one prediction step per sample
  const int trials = 300;
  Eigen::Vector3d z2_honest = Eigen::Vector3d::Zero(), z2_plain = Eigen::Vector3d::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    sim::Rng bias_rng(7, 1, static_cast<std::uint64_t>(trial));
    const Eigen::Vector3d b(bias_rng.Normal(0, bias_rad), bias_rng.Normal(0, bias_rad), bias_rng.Normal(0, bias_rad));
    DeadReckoningEkf e_h(honest), e_p(plain);
    double walk = 0.0;
    const int n = static_cast<int>(T_s * rate_hz);
    for (int k = 0; k <= n; ++k) {
      sim::Rng rng(7, 2 + static_cast<std::uint64_t>(trial), static_cast<std::uint64_t>(k));
      if (k > 0) walk += q * std::sqrt(1.0 / rate_hz) * rng.Normal();
      sim::AhrsSample a;
      a.t_ns = static_cast<sim::TimeNs>(std::llround(1e9 * k / rate_hz));
      a.rpy_rad = b + Eigen::Vector3d(0, 0, walk);
      for (int i = 0; i < 3; ++i) a.rpy_rad(i) += white_rad * rng.Normal();
      e_h.Update(a);
      e_p.Update(a);
    }
    const sim::TimeNs t_ping = static_cast<sim::TimeNs>(1e9 * T_s) + 1'000'000;
    const PingDisplacement h = e_h.OnPing(t_ping, 0), p = e_p.OnPing(t_ping, 0);
    for (int i = 0; i < 3; ++i) {  // the true attitude is zero
      z2_honest(i) += h.X_WB(3 + i) * h.X_WB(3 + i) / h.P_X_WB(3 + i, 3 + i) / trials;
      z2_plain(i) += p.X_WB(3 + i) * p.X_WB(3 + i) / p.P_X_WB(3 + i, 3 + i) / trials;
    }
  }
  std::cout << "attitude e2/s2 (roll pitch yaw): with the bias terms " << z2_honest.transpose() << ", white model "
            << z2_plain.transpose() << "\n";
  // mean of 300 χ²₁ draws: σ ≈ √(2/300) ≈ 0.08
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(z2_honest(i), 1.0, 0.3) << i;
    EXPECT_GT(z2_plain(i), 5.0) << i;
  }
}

}  // namespace
}  // namespace seatwin::slam
