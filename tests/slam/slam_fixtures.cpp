#include "tests/slam/slam_fixtures.h"

#include <algorithm>
#include <cmath>

namespace seatwin::slam::test {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d Rot(const Vector3d& rpy) { return sim::RotationFromRpy(rpy.x(), rpy.y(), rpy.z()); }

// derivative of [p η] for the kinematics ṗ = R(η)ν, η̇ = T(η)ω
sim::Vector6d Kinematics(const sim::Vector6d& pe, const sim::Vector6d& nu) {
  sim::Vector6d d;
  d.head<3>() = Rot(pe.tail<3>()) * nu.head<3>();
  d.tail<3>() = sim::BodyRateToEulerRate(pe.tail<3>()) * nu.tail<3>();
  return d;
}

}  // namespace

std::vector<TruthSample> IntegrateTruth(const sim::PoseVec& X0, const TwistProfile& twist, double duration_s,
                                        double dt) {
  std::vector<TruthSample> out;
  const auto n = static_cast<std::int64_t>(std::llround(duration_s / dt));
  const sim::TimeNs dt_ns = sim::SecondsToNs(dt);
  sim::Vector6d pe = X0;
  for (std::int64_t k = 0; k <= n; ++k) {
    const double t = k * dt;
    TruthSample s;
    s.t_ns = k * dt_ns;
    s.x.head<6>() = pe;
    s.x.segment<6>(6) = twist(t);
    out.push_back(s);
    // rk4 step
    const sim::Vector6d k1 = Kinematics(pe, twist(t));
    const sim::Vector6d k2 = Kinematics(pe + 0.5 * dt * k1, twist(t + 0.5 * dt));
    const sim::Vector6d k3 = Kinematics(pe + 0.5 * dt * k2, twist(t + 0.5 * dt));
    const sim::Vector6d k4 = Kinematics(pe + dt * k3, twist(t + dt));
    pe += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  for (auto& s : out)
    for (int i = 3; i < 6; ++i) s.x(i) = sim::WrapAngle(s.x(i));
  return out;
}

std::vector<TruthSample> RandomWalkTruth(const DrState& x0, const Vector3d& sl, const Vector3d& sa, double duration_s,
                                         double dt, sim::Rng& rng) {
  std::vector<TruthSample> out;
  const auto n = static_cast<std::int64_t>(std::llround(duration_s / dt));
  const sim::TimeNs dt_ns = sim::SecondsToNs(dt);
  DrState x = x0;
  for (std::int64_t k = 0; k <= n; ++k) {
    out.push_back({k * dt_ns, x});
    x = DrPredict(x, dt);
    for (int i = 0; i < 3; ++i) {
      x(DrIndex::kLin + i) += sl(i) * std::sqrt(dt) * rng.Normal();
      x(DrIndex::kAng + i) += sa(i) * std::sqrt(dt) * rng.Normal();
    }
  }
  return out;
}

const TruthSample& TruthAt(const std::vector<TruthSample>& truth, sim::TimeNs t) {
  auto it = std::upper_bound(truth.begin(), truth.end(), t,
                             [](sim::TimeNs a, const TruthSample& s) { return a < s.t_ns; });
  if (it == truth.begin()) return truth.front();
  return *(it - 1);
}

std::vector<NavRecord> GenerateNav(const std::vector<TruthSample>& truth, const NavSensorSpec& spec,
                                   std::uint64_t seed) {
  std::vector<std::pair<std::pair<sim::TimeNs, int>, NavRecord>> recs;
  const sim::TimeNs t_end = truth.back().t_ns;
  const auto sched = [&](double rate, int order, auto&& make) {
    const sim::Schedule s(rate);
    for (std::int64_t k = 0; s.TickTime(k) <= t_end; ++k)
      recs.push_back({{s.TickTime(k), order}, make(k, s.TickTime(k))});
  };
  // ahrs: rpy of S in W and rates of S in S
  sched(spec.ahrs_rate_hz, 0, [&](std::int64_t k, sim::TimeNs t) -> NavRecord {
    const DrState& x = TruthAt(truth, t).x;
    sim::Rng rng(seed, sim::StreamId("ahrs"), k);
    const Matrix3d R_BS = Rot(spec.X_B_ahrs.tail<3>());
    sim::AhrsSample a;
    a.t_ns = t;
    a.rpy_rad = sim::RpyFromRotation(Rot(x.segment<3>(3)) * R_BS);
    a.w_S_radps = R_BS.transpose() * x.segment<3>(9);
    for (int i = 0; i < 3; ++i) {
      a.rpy_rad(i) = sim::WrapAngle(a.rpy_rad(i) + spec.sigma_rpy_rad(i) * rng.Normal());
      a.w_S_radps(i) += spec.sigma_rate_radps(i) * rng.Normal();
    }
    return a;
  });
  // dvl: velocity of S over ground in S
  sched(spec.dvl_rate_hz, 1, [&](std::int64_t k, sim::TimeNs t) -> NavRecord {
    const DrState& x = TruthAt(truth, t).x;
    sim::Rng rng(seed, sim::StreamId("dvl"), k);
    const Matrix3d R_BS = Rot(spec.X_B_dvl.tail<3>());
    sim::DvlSample d;
    d.t_ns = t;
    d.valid = true;
    d.v_S = R_BS.transpose() * (x.segment<3>(6) + x.segment<3>(9).cross(spec.X_B_dvl.head<3>()));
    for (int i = 0; i < 3; ++i) d.v_S(i) += spec.sigma_dvl_mps(i) * rng.Normal();
    return d;
  });
  // depth of the sensor
  sched(spec.depth_rate_hz, 2, [&](std::int64_t k, sim::TimeNs t) -> NavRecord {
    const DrState& x = TruthAt(truth, t).x;
    sim::Rng rng(seed, sim::StreamId("depth"), k);
    sim::DepthSample d;
    d.t_ns = t;
    d.depth_m = x(2) + (Rot(x.segment<3>(3)) * spec.X_B_depth.head<3>()).z() + spec.sigma_depth_m * rng.Normal();
    return d;
  });
  std::stable_sort(recs.begin(), recs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<NavRecord> out;
  out.reserve(recs.size());
  for (auto& r : recs) out.push_back(std::move(r.second));
  return out;
}

bool Seabed::Intersect(const Vector3d& o, const Vector3d& d, double max_range, double* range) const {
  const auto f = [&](double s) {
    const Vector3d p = o + s * d;
    return depth(p.x(), p.y()) - p.z();  // > 0 above the seabed
  };
  if (f(0.0) <= 0.0) return false;
  const double step = 0.25;
  double a = 0.0;
  for (double b = step; a < max_range; a = b, b += step) {
    b = std::min(b, max_range);
    if (f(b) <= 0.0) {
      // bisection to 1e-9 m
      for (int i = 0; i < 60 && b - a > 1e-10; ++i) {
        const double m = 0.5 * (a + b);
        (f(m) > 0.0 ? a : b) = m;
      }
      *range = 0.5 * (a + b);
      return true;
    }
    if (b >= max_range) break;
  }
  return false;
}

Seabed FlatSeabed(double depth_m) {
  return {[depth_m](double, double) { return depth_m; }};
}

Seabed RoughSeabed(double depth_m) {
  return {[depth_m](double x, double y) {
    double h = depth_m + 0.8 * std::sin(2 * M_PI * x / 17.0) * std::cos(2 * M_PI * y / 13.0) +
               0.5 * std::sin(2 * M_PI * (x + 0.6 * y) / 9.0);
    // pockmarks and a mound
    h += 1.5 * std::exp(-((x - 12) * (x - 12) + (y - 4) * (y - 4)) / 18.0);
    h += 1.2 * std::exp(-((x + 10) * (x + 10) + (y + 8) * (y + 8)) / 12.0);
    h -= 1.0 * std::exp(-((x - 30) * (x - 30) + (y + 6) * (y + 6)) / 25.0);
    return h;
  }};
}

sim::MbesPing SimulatePing(const Seabed& seabed, const sim::PoseVec& X_WB, const MbesSpec& spec, sim::TimeNs t,
                           std::uint64_t ping_index, std::uint64_t seed) {
  sim::MbesPing p;
  p.t_ns = t;
  p.ping_index = ping_index;
  const sim::PoseVec X_BS_reported = spec.X_BS_reported.value_or(spec.X_BS);
  p.p_BS_B = X_BS_reported.head<3>();
  p.q_BS = sim::ToQuaternion(X_BS_reported);
  const sim::PoseVec X_WS = sim::Compound(X_WB, spec.X_BS);
  const Matrix3d R_WS = Rot(X_WS.tail<3>());
  sim::Rng rng(seed, sim::StreamId("mbes"), ping_index);
  for (int i = 0; i < spec.beams; ++i) {
    const double beta = -spec.half_aperture_rad + 2.0 * spec.half_aperture_rad * i / (spec.beams - 1);
    const double dr = spec.sigma_range_m * rng.Normal();
    const double da = spec.sigma_angle_rad * rng.Normal();
    const double b_true = beta + da;  // the reported angle is β, the beam really went along β + δβ
    const Vector3d dir = R_WS * Vector3d(0, std::sin(b_true), std::cos(b_true));
    double r = 0.0;
    const bool hit = seabed.Intersect(X_WS.head<3>(), dir, spec.max_range_m, &r);
    p.beam_angle_rad.push_back(static_cast<float>(beta));
    p.range_m.push_back(static_cast<float>(hit ? r + dr : 0.0));
    p.valid.push_back(hit ? 1 : 0);
    p.intensity_db.push_back(0.0f);
    p.sigma_range_m.push_back(static_cast<float>(spec.reported_sigma_range_m));
    p.sigma_angle_rad.push_back(static_cast<float>(spec.reported_sigma_angle_rad));
  }
  return p;
}

Survey RunSurvey(const std::vector<TruthSample>& truth, const Seabed& seabed, const SurveySpec& spec) {
  Survey out;
  out.truth = truth;
  const std::vector<NavRecord> nav = GenerateNav(truth, spec.nav, spec.seed);
  DeadReckoningEkf ekf(spec.dr);
  ekf.Initialize(truth.front().t_ns, truth.front().x + spec.init_error, spec.P0);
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

sim::PoseVec TrueSubmapPose(const Survey& s, const Submap& m) {
  return TruthAt(s.truth, m.ping_t_ns[m.mp]).x.head<6>();
}

TwistProfile ConstantTwist(const sim::Vector6d& nu) {
  return [nu](double) { return nu; };
}

double ChiSquareQuantile(double p, double k) {
  // inverse normal by Acklam-free bisection on erfc
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (phi(m) < p ? lo : hi) = m;
  }
  const double z = 0.5 * (lo + hi);
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

std::pair<double, double> NeesBand95(int runs, int dim) {
  const double k = static_cast<double>(runs) * dim;
  return {ChiSquareQuantile(0.025, k) / runs, ChiSquareQuantile(0.975, k) / runs};
}

}  // namespace seatwin::slam::test
