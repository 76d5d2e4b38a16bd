#include "slam/usbl_aided.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "sim/assert.h"
#include "slam/pose_slam.h"

namespace seatwin::slam {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

double NoiseOr(const sim::NominalCalibration& c, const char* sensor, const char* key, double fallback) {
  const auto it = c.noise.find(sensor);
  if (it == c.noise.end()) return fallback;
  const auto jt = it->second.find(key);
  return jt == it->second.end() ? fallback : jt->second;
}

}  // namespace

std::string UsblAidedConfig::Validate() const {
  std::ostringstream err;
  if (const std::string e = dr.Validate(); !e.empty()) err << "dr: " << e;
  if (!(range_sigma_m >= 0.0) || !(range_sigma_fraction >= 0.0)) err << "range sigmas must be >= 0; ";
  if (!(bearing_sigma_rad >= 0.0) || !(elevation_sigma_rad >= 0.0)) err << "angle sigmas must be >= 0; ";
  if (!(extra_sigma_m >= 0.0)) err << "extra_sigma_m must be >= 0; ";
  if (range_sigma_m + extra_sigma_m <= 0.0) err << "range_sigma_m + extra_sigma_m must be > 0; ";
  if (!(latency_s >= 0.0)) err << "latency_s must be >= 0; ";
  if (!(sound_speed_mps > 0.0)) err << "sound_speed_mps must be > 0; ";
  if (!(gate_probability > 0.0 && gate_probability < 1.0)) err << "gate_probability must be in (0, 1); ";
  return err.str();
}

UsblAidedConfig UsblAidedConfigFromCalibration(const sim::NominalCalibration& c, UsblAidedConfig cfg) {
  if (const auto it = c.X_BS.find("usbl"); it != c.X_BS.end()) cfg.r_BT_B_m = it->second.head<3>();
  cfg.range_sigma_m = NoiseOr(c, "usbl", "range_sigma_m", cfg.range_sigma_m);
  cfg.range_sigma_fraction = NoiseOr(c, "usbl", "range_sigma_fraction", cfg.range_sigma_fraction);
  cfg.bearing_sigma_rad = NoiseOr(c, "usbl", "bearing_rad", cfg.bearing_sigma_rad);
  cfg.elevation_sigma_rad = NoiseOr(c, "usbl", "elevation_rad", cfg.elevation_sigma_rad);
  cfg.p_WU_W_m.x() = NoiseOr(c, "usbl", "transceiver_x_W_m", cfg.p_WU_W_m.x());
  cfg.p_WU_W_m.y() = NoiseOr(c, "usbl", "transceiver_y_W_m", cfg.p_WU_W_m.y());
  cfg.p_WU_W_m.z() = NoiseOr(c, "usbl", "transceiver_z_W_m", cfg.p_WU_W_m.z());
  cfg.latency_s = NoiseOr(c, "usbl", "latency_s", cfg.latency_s);
  cfg.sound_speed_mps = c.assumed_sound_speed_mps;
  return cfg;
}

Matrix3d UsblFixCovariance(const Vector3d& p_W, const UsblAidedConfig& cfg) {
  // polar coordinates of the fix seen from the transceiver
  const Vector3d d = p_W - cfg.p_WU_W_m;
  const double rho = d.norm();
  const double b = std::atan2(d.y(), d.x()), e = std::atan2(d.z(), d.head<2>().norm());
  const double cb = std::cos(b), sb = std::sin(b), ce = std::cos(e), se = std::sin(e);
  Matrix3d J;
  J << ce * cb, -rho * ce * sb, -rho * se * cb,  //
      ce * sb, rho * ce * cb, -rho * se * sb,    //
      se, 0.0, rho * ce;
  const double sr = cfg.range_sigma_m + cfg.range_sigma_fraction * rho;
  const Vector3d var(sr * sr, cfg.bearing_sigma_rad * cfg.bearing_sigma_rad,
                     cfg.elevation_sigma_rad * cfg.elevation_sigma_rad);
  Matrix3d R = J * var.asDiagonal() * J.transpose();
  R += Matrix3d::Identity() * cfg.extra_sigma_m * cfg.extra_sigma_m;
  return 0.5 * (R + R.transpose());
}

Vector3d UsblPredict(const DrState& x, const Vector3d& r_BT_B, double delay_s, Eigen::Matrix<double, 3, 14>* H) {
  const Vector3d eta = x.segment<3>(DrIndex::kAtt);
  const Vector3d nu = x.segment<3>(DrIndex::kLin);
  const Matrix3d R = sim::RotationFromRpy(eta(0), eta(1), eta(2));
  const Vector3d v = r_BT_B - delay_s * nu;
  if (H != nullptr) {
    H->setZero();
    H->block<3, 3>(0, DrIndex::kPos).setIdentity();
    H->block<3, 3>(0, DrIndex::kAtt) = RotatedVectorJacobian(eta, v);
    H->block<3, 3>(0, DrIndex::kLin) = -delay_s * R;
  }
  return x.segment<3>(DrIndex::kPos) + R * v;
}

UsblAidedFilter::UsblAidedFilter(const UsblAidedConfig& config) : config_(config), dr_(config.dr) {
  SEATWIN_DEMAND(config_.Validate().empty());
}

UsblUpdateResult UsblAidedFilter::Update(const sim::UsblFix& fix) {
  UsblUpdateResult out;
  if (!fix.valid) {
    out.reason = "invalid fix";
    return out;
  }
  if (!dr_.initialized()) {
    out.reason = "not initialised";
    return out;
  }
  // predict to the record time (a late record is applied at the filter time with a longer delay)
  dr_.PredictTo(fix.t_ns);
  const double late_s = static_cast<double>(dr_.time_ns() - fix.t_ns) * 1e-9;
  const double rho = (fix.p_W - config_.p_WU_W_m).norm();
  const double delay = config_.compensate_delay ? 2.0 * rho / config_.sound_speed_mps + config_.latency_s + late_s
                                                : 0.0;
  // innovation and its covariance
  const DrState x = dr_.state();
  DrMatrix P = dr_.covariance();
  Eigen::Matrix<double, 3, 14> H;
  const Vector3d nu = fix.p_W - UsblPredict(x, config_.r_BT_B_m, delay, &H);
  const Matrix3d R = UsblFixCovariance(fix.p_W, config_);
  Matrix3d S = H * P * H.transpose() + R;
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::LDLT<Matrix3d> ldlt(S);
  out.nis = nu.dot(ldlt.solve(nu));
  const double gate = ChiSquareQuantile(config_.gate_probability, 3);
  const bool pass = out.nis < gate;
  if (!pass && config_.recover_after_gated > 0 && consecutive_gated_ >= config_.recover_after_gated) {
    // divergence recovery: widen the position uncertainty by the innovation, then update
    P.block<3, 3>(DrIndex::kPos, DrIndex::kPos) += nu * nu.transpose() + R;
    S = H * P * H.transpose() + R;
    S = 0.5 * (S + S.transpose()).eval();
    ldlt.compute(S);
    out.recovered = true;
    ++recoveries_;
  } else if (!pass) {
    ++consecutive_gated_;
    out.gated = true;
    ++gated_;
    std::ostringstream msg;
    msg << "gated: NIS " << out.nis << " > " << gate;
    out.reason = msg.str();
    return out;
  }
  // ekf update (joseph form), written back through Initialize
  const Eigen::Matrix<double, 14, 3> K = ldlt.solve(H * P).transpose();
  DrState xp = x + K * nu;
  for (int k = 0; k < 3; ++k) xp(DrIndex::kAtt + k) = sim::WrapAngle(xp(DrIndex::kAtt + k));
  const DrMatrix IKH = DrMatrix::Identity() - K * H;
  const DrMatrix Pp = IKH * P * IKH.transpose() + K * R * K.transpose();
  dr_.Initialize(dr_.time_ns(), xp, Pp);
  consecutive_gated_ = 0;
  out.applied = true;
  out.reason = out.recovered ? "applied (divergence recovery)" : "applied";
  ++applied_;
  return out;
}

}  // namespace seatwin::slam
