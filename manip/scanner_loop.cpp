#include "manip/scanner_loop.h"

#include <cmath>
#include <utility>

#include "sim/pose.h"

namespace seatwin::manip {

optics::LaserScannerConfig ManipulatorScannerConfig() { return sensors::laser::BinnedScannerConfig(4, 256, 50, 50.0); }

double NearMinPeakDn(const ScannerLoopConfig& config) {
  return config.near_min_peak_dn * config.laser.imaging.pixel_etendue_m2_sr /
         ManipulatorScannerConfig().imaging.pixel_etendue_m2_sr;
}

std::vector<Eigen::Vector3d> RemoveArmPoints(const std::vector<Eigen::Vector3d>& points_W, const ArmKinematics& arm,
                                             const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m) {
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::vector<ShapeTest> inside;
  for (const LinkShape& shape : arm.model().shapes)
    inside.emplace_back(shape, X_WB * X_BL[shape.segment] * shape.X_LS, margin_m);
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& p_W : points_W) {
    bool on_arm = false;
    for (std::size_t s = 0; s < inside.size() && !on_arm; ++s) on_arm = inside[s](p_W);
    if (!on_arm) kept.push_back(p_W);
  }
  return kept;
}

JointVector EncoderSigmas(const ArmKinematics& chain, double sigma_m, double sigma_rad) {
  JointVector sigma(chain.dof());
  int j = 0;
  for (const KDL::Segment& segment : chain.model().chain.segments) {
    const KDL::Joint& joint = segment.getJoint();
    if (joint.getType() == KDL::Joint::None) continue;
    const bool prismatic = joint.getType() == KDL::Joint::TransAxis || joint.getType() == KDL::Joint::TransX ||
                           joint.getType() == KDL::Joint::TransY || joint.getType() == KDL::Joint::TransZ;
    sigma[j++] = prismatic ? sigma_m : sigma_rad;
  }
  return sigma;
}

JointVector ReadJoints(const JointVector& q, const JointVector& sigma, sim::Rng* rng) {
  JointVector read = q;
  for (int j = 0; j < q.size(); ++j) read[j] += sigma[j] * rng->Normal();
  return read;
}

ScannerLoop::ScannerLoop(const ScannerLoopConfig& config, std::uint64_t seed, const std::string& key_prefix,
                         std::shared_ptr<const optics::StripeTriangulator> triangulator)
    : config_(config),
      near_min_peak_dn_(NearMinPeakDn(config)),
      seed_(seed),
      model_(config.laser, sensors::laser::LaserStripeMount{}, 0.0, "manip_scanner", key_prefix,
             Eigen::Vector2d(config.column_sigma_px, 0.0)),
      triangulator_(triangulator ? std::move(triangulator) : MakeTriangulator(config, key_prefix)) {}

std::shared_ptr<const optics::StripeTriangulator> ScannerLoop::MakeTriangulator(const ScannerLoopConfig& config,
                                                                                const std::string& key_prefix) {
  config.laser.Validate(key_prefix);
  return std::make_shared<const optics::StripeTriangulator>(config.laser, Eigen::Vector2d(config.column_sigma_px, 0.0));
}

ScanBatchStats ScannerLoop::ScanUntil(double t_s, const std::function<ScannerState(double t_s)>& state_at,
                                      ArmScene* scene, OccupancyMap* map, const ArmKinematics& arm_belief,
                                      const Eigen::Isometry3d& X_WB_belief) {
  ScanBatchStats stats;
  const double rate = camera_rate_hz();
  for (; static_cast<double>(next_image_) / rate <= t_s + 1e-12; ++next_image_) {
    const double t_k = static_cast<double>(next_image_) / rate;
    const ScannerState x = state_at(t_k);
    scene->SetJoints(x.q_arm);
    sim::TrajectorySample truth;
    truth.t_ns = sim::SecondsToNs(t_k);
    truth.X_WB = sim::FromIsometry(x.X_WO_true);  // the mount is the identity: C = O
    const sensors::laser::LaserStripesOutput out = model_.Sample(truth, scene->ray_scene(), {}, seed_, next_image_);
    const sim::LaserStripes& rec = out.stripes;
    std::vector<Eigen::Vector3d> points_W;
    for (std::size_t i = 0; i < rec.u_px.size(); ++i) {
      const optics::StripePoint p = triangulator_->Triangulate(rec.step, Eigen::Vector2d(rec.u_px[i], rec.v_px[i]));
      if (!p.valid) continue;
      if (p.p_C.norm() < config_.min_range_m) {  // the scanner's minimum range: the light curtain, the arm's root
        ++stats.short_range;
        continue;
      }
      if (p.p_C.norm() < config_.near_range_m && rec.intensity_dn[i] < near_min_peak_dn_) {  // the curtain
        ++stats.dim_near;
        continue;
      }
      points_W.push_back(x.X_WO_belief * p.p_C);
    }
    const JointVector& q_read = x.q_arm_belief.size() > 0 ? x.q_arm_belief : x.q_arm;
    const std::vector<Eigen::Vector3d> kept = RemoveArmPoints(points_W, arm_belief, X_WB_belief, q_read,
                                                              config_.arm_margin_m);
    map->InsertScan(x.X_WO_belief.translation(), kept, config_.max_range_m);
    ++stats.images;
    stats.detections += rec.u_px.size();
    stats.arm_points += points_W.size() - kept.size();
    stats.inserted += kept.size();
  }
  const ScannerState end = state_at(t_s);
  ClearArmVolume(*map, arm_belief, X_WB_belief, end.q_arm_belief.size() > 0 ? end.q_arm_belief : end.q_arm);
  return stats;
}

}  // namespace seatwin::manip
