#include "tests/slam/pose_slam_fixtures.h"

#include <cmath>

namespace seatwin::slam::test {

std::vector<TruthSample> LawnmowerTruth(const LawnmowerSpec& spec) {
  // segments: (end time, yaw rate)
  struct Seg {
    double t_end, r;
  };
  std::vector<Seg> segs;
  const double leg_s = spec.leg_length_m / spec.speed_mps;
  const double turn_r = spec.speed_mps / (0.5 * spec.spacing_m);
  const double turn_s = M_PI / turn_r;
  double t = 0.0;
  for (int k = 0; k < spec.legs; ++k) {
    segs.push_back({t += leg_s, 0.0});
    if (k + 1 < spec.legs) segs.push_back({t += turn_s, (k % 2 == 0 ? 1.0 : -1.0) * turn_r});
  }
  const double u = spec.speed_mps;
  const auto twist = [segs, u](double ts) {
    sim::Vector6d nu = sim::Vector6d::Zero();
    nu(0) = u;
    for (const Seg& s : segs)
      if (ts < s.t_end) {
        nu(5) = s.r;
        break;
      }
    return nu;
  };
  return IntegrateTruth(spec.X_WB0, twist, t, spec.dt_s);
}

std::vector<sim::UsblFix> SimulateUsbl(const std::vector<TruthSample>& truth, const UsblSimSpec& spec,
                                       std::uint64_t seed) {
  std::vector<sim::UsblFix> out;
  const sim::Schedule sched(spec.rate_hz);
  for (std::int64_t k = 1; sched.TickTime(k) <= truth.back().t_ns; ++k) {
    const sim::TimeNs t = sched.TickTime(k);
    const Eigen::Vector3d p_T = sim::CompoundPoint(TruthAt(truth, t).x.head<6>(), spec.r_BT_B_m);
    const Eigen::Vector3d d = p_T - spec.p_WU_W_m;
    const double rho = d.norm();
    double b = std::atan2(d.y(), d.x()), e = std::atan2(d.z(), d.head<2>().norm());
    sim::Rng rng(seed, sim::StreamId("usbl"), static_cast<std::uint64_t>(k));
    sim::UsblFix f;
    f.t_ns = t + sim::SecondsToNs(2.0 * rho / spec.sound_speed_mps + spec.latency_s);
    f.valid = true;
    f.slant_range_m = rho + (spec.range_sigma_m + spec.range_sigma_fraction * rho) * rng.Normal();
    b += spec.bearing_sigma_rad * rng.Normal();
    e += spec.elevation_sigma_rad * rng.Normal();
    f.bearing_rad = b;
    f.elevation_rad = e;
    f.p_W = spec.p_WU_W_m +
            f.slant_range_m * Eigen::Vector3d(std::cos(e) * std::cos(b), std::cos(e) * std::sin(b), std::sin(e));
    if (spec.outlier_every > 0 && k % spec.outlier_every == 0) f.p_W += spec.outlier_offset_W_m;
    out.push_back(f);
  }
  return out;
}

Survey RunBiasedSurvey(const std::vector<TruthSample>& truth, const Seabed& seabed, const SurveySpec& spec,
                       const Eigen::Vector3d& bias) {
  Survey out;
  out.truth = truth;
  std::vector<NavRecord> nav = GenerateNav(truth, spec.nav, spec.seed);
  for (NavRecord& r : nav)
    if (auto* d = std::get_if<sim::DvlSample>(&r)) d->v_S += bias;
  DeadReckoningEkf ekf(spec.dr);
  ekf.Initialize(truth.front().t_ns, truth.front().x, DrMatrix::Identity() * 1e-8);
  SubmapBuilder builder(spec.submap);
  const sim::Schedule pings(spec.ping_rate_hz);
  std::int64_t k = 1;
  const auto ping = [&](sim::TimeNs t) {
    const PingDisplacement d = ekf.OnPing(t, static_cast<std::uint64_t>(k));
    out.dr.push_back(d);
    const sim::MbesPing p = SimulatePing(seabed, TruthAt(truth, t).x.head<6>(), spec.mbes, t,
                                         static_cast<std::uint64_t>(k), spec.seed);
    if (auto s = builder.Add(p, d)) out.submaps.push_back(std::move(*s));
    ++k;
  };
  for (const NavRecord& r : nav) {
    const sim::TimeNs t = std::visit([](const auto& s) { return s.t_ns; }, r);
    while (pings.TickTime(k) < t) ping(pings.TickTime(k));
    std::visit([&](const auto& s) { ekf.Update(s); }, r);
  }
  if (spec.flush)
    if (auto s = builder.Flush()) out.submaps.push_back(std::move(*s));
  return out;
}

SurveySpec NoisySurveySpec(double sigma_dvl, double sigma_yaw, std::uint64_t seed) {
  SurveySpec s;
  s.seed = seed;
  s.nav.sigma_dvl_mps.setConstant(sigma_dvl);
  s.nav.sigma_rpy_rad = Eigen::Vector3d(0.002, 0.002, sigma_yaw);
  s.nav.sigma_rate_radps.setConstant(0.001);
  s.nav.sigma_depth_m = 0.02;
  s.dr.sigma_dvl_mps.setConstant(std::max(sigma_dvl, 1e-4));
  s.dr.sigma_ahrs_rpy_rad = Eigen::Vector3d(0.002, 0.002, std::max(sigma_yaw, 1e-5));
  s.dr.sigma_ahrs_rate_radps.setConstant(0.001);
  s.dr.sigma_depth_m = 0.02;
  s.mbes.beams = 64;
  s.mbes.half_aperture_rad = 1.0;
  s.mbes.sigma_range_m = 0.02;
  s.mbes.sigma_angle_rad = 0.002;
  s.submap.min_size_m = 30.0;
  s.submap.max_size_m = 50.0;
  return s;
}

Seabed RockySeabed(double depth_m) {
  return {[depth_m](double x, double y) {
    return depth_m + 0.6 * std::sin(2 * M_PI * x / 11.0) * std::cos(2 * M_PI * y / 7.0) +
           0.5 * std::sin(2 * M_PI * (0.8 * x - 0.6 * y) / 5.0) + 0.4 * std::cos(2 * M_PI * (0.3 * x + y) / 4.3) +
           0.3 * std::sin(2 * M_PI * (x + 0.2 * y) / 3.1 + 0.7 * std::sin(y / 6.0));
  }};
}

PoseSlam RunSlam(const Survey& s, const PoseSlamConfig& config) {
  PoseSlam slam(config);
  for (const Submap& m : s.submaps) slam.AddSubmap(m);
  return slam;
}

double PositionRmse(const Survey& s, const std::vector<sim::PoseVec>& poses) {
  double acc = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i)
    acc += (poses[i].head<3>() - TrueSubmapPose(s, s.submaps[i]).head<3>()).squaredNorm();
  return std::sqrt(acc / static_cast<double>(poses.size()));
}

}  // namespace seatwin::slam::test
