#include "slam/usbl_aided.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "test_utils/numeric_jacobian.h"
#include "tests/slam/pose_slam_fixtures.h"

namespace seatwin::slam {
namespace {

using Eigen::Vector3d;

TEST(UsblAided, MeasurementJacobianMatchesNumeric) {
  DrState x = DrState::Zero();
  x << 3, -2, 25, 0.1, -0.2, 2.4, 1.1, 0.2, -0.05, 0.01, 0.02, 0.05, 3, -2;
  const Vector3d r_BT(0.2, -0.1, -0.6);
  Eigen::Matrix<double, 3, 14> H;
  UsblPredict(x, r_BT, 0.4, &H);
  const auto f = [&](const DrState& v) { return UsblPredict(v, r_BT, 0.4, nullptr); };
  EXPECT_TRUE(H.isApprox(seatwin::test::NumericJacobian<3, 14>(f, x), 1e-7));
}

TEST(UsblAided, FixCovarianceIsThePolarNoisePropagated) {
  UsblAidedConfig c;
  c.p_WU_W_m = Vector3d(1, 2, 1);
  c.range_sigma_m = 0.1;
  c.range_sigma_fraction = 0.002;
  c.bearing_sigma_rad = 0.004;
  c.elevation_sigma_rad = 0.006;
  const Vector3d p(60, -40, 35);
  const Eigen::Matrix3d R = UsblFixCovariance(p, c);
  // along the line of sight: the range variance
  const Vector3d d = p - c.p_WU_W_m;
  const double rho = d.norm();
  const Vector3d u = d / rho;
  EXPECT_NEAR(u.dot(R * u), std::pow(0.1 + 0.002 * rho, 2), 1e-12);
  // horizontal across the line of sight: (ρ cos ε σ_β)²
  const Vector3d h = Vector3d(-d.y(), d.x(), 0).normalized();
  const double ce = d.head<2>().norm() / rho;
  EXPECT_NEAR(h.dot(R * h), std::pow(rho * ce * 0.004, 2), 1e-10);
  // the third axis: ρ σ_ε
  const Vector3d v = u.cross(h).normalized();
  EXPECT_NEAR(v.dot(R * v), std::pow(rho * 0.006, 2), 1e-10);
}

struct AidedRun {
  double dr_final_m = 0.0, aided_max_m = 0.0, aided_rms_m = 0.0;
  int applied = 0, gated = 0, gated_outliers = 0, outliers = 0, recoveries = 0;
  double mean_nis = 0.0;
};

// DR and the aided filter side by side on a lawnmower with a biased DVL and USBL fixes
AidedRun RunAided(const Vector3d& dvl_bias, const test::UsblSimSpec& usbl, bool compensate, std::uint64_t seed) {
  test::LawnmowerSpec lm;
  lm.legs = 5;
  lm.leg_length_m = 150.0;
  lm.spacing_m = 20.0;
  lm.dt_s = 0.02;
  const auto truth = test::LawnmowerTruth(lm);
  const test::SurveySpec spec = test::NoisySurveySpec(0.01, 0.002, seed);
  std::vector<test::NavRecord> nav = test::GenerateNav(truth, spec.nav, seed);
  for (auto& r : nav)
    if (auto* d = std::get_if<sim::DvlSample>(&r)) d->v_S += dvl_bias;
  const std::vector<sim::UsblFix> fixes = test::SimulateUsbl(truth, usbl, seed);
  UsblAidedConfig cfg;
  cfg.dr = spec.dr;
  cfg.r_BT_B_m = usbl.r_BT_B_m;
  cfg.p_WU_W_m = usbl.p_WU_W_m;
  cfg.range_sigma_m = usbl.range_sigma_m;
  cfg.range_sigma_fraction = usbl.range_sigma_fraction;
  cfg.bearing_sigma_rad = usbl.bearing_sigma_rad;
  cfg.elevation_sigma_rad = usbl.elevation_sigma_rad;
  cfg.latency_s = usbl.latency_s;
  cfg.sound_speed_mps = usbl.sound_speed_mps;
  cfg.compensate_delay = compensate;
  DeadReckoningEkf dr(spec.dr);
  UsblAidedFilter aided(cfg);
  const DrMatrix P0 = DrMatrix::Identity() * 1e-6;
  dr.Initialize(truth.front().t_ns, truth.front().x, P0);
  aided.Initialize(truth.front().t_ns, truth.front().x, P0);
  AidedRun out;
  std::size_t fi = 0;
  double nis_sum = 0.0, sq = 0.0;
  int n = 0;
  const sim::Schedule pings(1.0);
  std::int64_t k = 1;
  const auto fix_index = [&](std::size_t i) { return static_cast<int>(i + 1); };
  for (const auto& r : nav) {
    const sim::TimeNs t = std::visit([](const auto& s) { return s.t_ns; }, r);
    while (fi < fixes.size() && fixes[fi].t_ns <= t) {
      const bool outlier = usbl.outlier_every > 0 && fix_index(fi) % usbl.outlier_every == 0;
      const UsblUpdateResult u = aided.Update(fixes[fi]);
      out.outliers += outlier ? 1 : 0;
      out.recoveries += u.recovered ? 1 : 0;
      if (u.applied) {
        ++out.applied;
        nis_sum += u.nis;
      }
      if (u.gated) {
        ++out.gated;
        out.gated_outliers += outlier ? 1 : 0;
      }
      ++fi;
    }
    while (pings.TickTime(k) < t) {
      const sim::TimeNs tp = pings.TickTime(k);
      const Vector3d p_true = test::TruthAt(truth, tp).x.head<3>();
      const double e_dr = (dr.OnPing(tp, k).X_WB.head<3>() - p_true).norm();
      const double e_a = (aided.OnPing(tp, k).X_WB.head<3>() - p_true).norm();
      out.dr_final_m = e_dr;
      if (tp > sim::SecondsToNs(60.0)) {
        out.aided_max_m = std::max(out.aided_max_m, e_a);
        sq += e_a * e_a;
        ++n;
      }
      ++k;
    }
    std::visit(
        [&](const auto& s) {
          dr.Update(s);
          aided.Update(s);
        },
        r);
  }
  out.aided_rms_m = std::sqrt(sq / std::max(n, 1));
  out.mean_nis = nis_sum / std::max(out.applied, 1);
  return out;
}

TEST(UsblAided, BoundsTheDrift) {
  test::UsblSimSpec usbl;
  usbl.p_WU_W_m = Vector3d(0, 40, 1);
  const AidedRun r = RunAided(Vector3d(0.03, 0.01, 0.0), usbl, true, 11);
  std::cout << "[report] USBL-aided: DR final error " << r.dr_final_m << " m, aided max " << r.aided_max_m << " m, rms "
            << r.aided_rms_m << " m; " << r.applied << " fixes applied, " << r.gated << " gated, " << r.recoveries
            << " recoveries\n";
  EXPECT_GT(r.dr_final_m, 4.0);
  EXPECT_LT(r.aided_max_m, 2.0);
  EXPECT_LT(r.aided_rms_m, 0.8);
}

TEST(UsblAided, GrossOutliersAreRejectedAndGoodFixesConsistent) {
  test::UsblSimSpec usbl;
  usbl.p_WU_W_m = Vector3d(0, 40, 1);
  usbl.outlier_every = 7;
  usbl.latency_s = 0.8;
  const AidedRun r = RunAided(Vector3d::Zero(), usbl, true, 12);
  std::cout << "[report] outliers: " << r.gated_outliers << "/" << r.outliers << " gated, "
            << r.gated - r.gated_outliers << " good fixes gated, " << r.applied << " applied, mean NIS " << r.mean_nis
            << " (3 expected)\n";
  ASSERT_GT(r.outliers, 20);
  EXPECT_EQ(r.recoveries, 0);
  EXPECT_EQ(r.gated_outliers, r.outliers);
  EXPECT_LE(r.gated - r.gated_outliers, r.applied / 50);
  EXPECT_GT(r.mean_nis, 2.0);
  EXPECT_LT(r.mean_nis, 4.5);
  EXPECT_LT(r.aided_max_m, 2.0);
}

TEST(UsblAided, DelayCompensationRemovesTheLatencyBias) {
  test::UsblSimSpec usbl;
  usbl.p_WU_W_m = Vector3d(0, 40, 1);
  usbl.latency_s = 2.0;  // 2 m behind at 1 m/s
  const AidedRun on = RunAided(Vector3d::Zero(), usbl, true, 13);
  const AidedRun off = RunAided(Vector3d::Zero(), usbl, false, 13);
  std::cout << "[report] 2 s latency: rms error " << on.aided_rms_m << " m compensated, " << off.aided_rms_m
            << " m not; mean NIS " << on.mean_nis << " vs " << off.mean_nis << "\n";
  EXPECT_LT(on.aided_rms_m, 0.6 * off.aided_rms_m);
}

TEST(UsblAided, InvalidAndUninitialisedFixesAreIgnored) {
  UsblAidedFilter f(UsblAidedConfig{});
  sim::UsblFix fix;
  fix.valid = true;
  EXPECT_FALSE(f.Update(fix).applied);
  f.Initialize(0, DrState::Zero(), DrMatrix::Identity());
  fix.valid = false;
  EXPECT_FALSE(f.Update(fix).applied);
  fix.valid = true;
  fix.t_ns = sim::SecondsToNs(1.0);
  fix.p_W = Vector3d(0.5, 0.0, 0.0);
  EXPECT_TRUE(f.Update(fix).applied);
  EXPECT_GT(f.filter().state()(0), 0.0);
}

TEST(UsblAided, ConfigFromCalibration) {
  sim::NominalCalibration c;
  c.X_BS["usbl"] = sim::MakePose(0.1, 0.2, -0.7, 0, 0, 0);
  c.noise["usbl"] = {{"range_sigma_m", 0.2}, {"bearing_rad", 0.01}, {"transceiver_y_W_m", 33.0}};
  c.assumed_sound_speed_mps = 1480.0;
  const UsblAidedConfig u = UsblAidedConfigFromCalibration(c);
  EXPECT_EQ(u.r_BT_B_m, Vector3d(0.1, 0.2, -0.7));
  EXPECT_EQ(u.range_sigma_m, 0.2);
  EXPECT_EQ(u.bearing_sigma_rad, 0.01);
  EXPECT_EQ(u.elevation_sigma_rad, UsblAidedConfig{}.elevation_sigma_rad);
  EXPECT_EQ(u.p_WU_W_m.y(), 33.0);
  EXPECT_EQ(u.sound_speed_mps, 1480.0);
  EXPECT_TRUE(u.Validate().empty());
}

}  // namespace
}  // namespace seatwin::slam
