#include "manip/observation_guard.h"

#include <cmath>

#include "manip/arm_scene.h"

namespace seatwin::manip {

ObservationGuard::ObservationGuard(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                                   ObservationGuardConfig config)
    : arm_(arm), X_WB_(X_WB), c_(config) {}

ObservationGuard::Key ObservationGuard::VoxelKey(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d k = (p_W / c_.resolution_m).array().floor();
  return {std::llround(k.x()), std::llround(k.y()), std::llround(k.z())};
}

std::vector<Eigen::Vector3d> ObservationGuard::Unobserved(const OccupancyMap& map, const JointVector& q,
                                                          const Eigen::Vector3d& o_W, double motion_s) const {
  std::vector<Eigen::Vector3d> unknown;
  const std::vector<Eigen::Isometry3d> X_BL = arm_.SegmentPoses(q);
  for (const LinkShape& shape : arm_.model().shapes) {
    const Eigen::Isometry3d X_WS = X_WB_ * X_BL[shape.segment] * shape.X_LS;
    const Eigen::AlignedBox3d box = ShapeScanBox(shape, X_WS, c_.margin_m, c_.box_W);
    for (const Eigen::Vector3d& v : map.UnknownVoxelsWhere(box, ShapeTest(shape, X_WS, c_.margin_m))) {
      if ((v - o_W).norm() < c_.near_m) continue;
      const Key key = VoxelKey(v);
      if (presumed_keys_.count(key) > 0) continue;
      const auto waived = waived_until_s_.find(key);
      if (waived != waived_until_s_.end() && motion_s < waived->second) continue;
      unknown.push_back(v);
    }
  }
  return unknown;
}

bool ObservationGuard::NearArm(const JointVector& q, const Eigen::Vector3d& p_W) const {
  const std::vector<Eigen::Isometry3d> X_BL = arm_.SegmentPoses(q);
  for (const LinkShape& shape : arm_.model().shapes) {
    if (InsideShape(shape, X_WB_ * X_BL[shape.segment] * shape.X_LS, p_W, c_.keep_clear_m)) return true;
  }
  return false;
}

ObservationGuard::TimeOut ObservationGuard::OnTimeOut(const std::vector<Eigen::Vector3d>& unknown_W,
                                                      const JointVector& q_now, const JointVector& q_goal,
                                                      double motion_s) {
  TimeOut out;
  for (const Eigen::Vector3d& v : unknown_W) {
    const Key key = VoxelKey(v);
    if (NearArm(q_now, v) || NearArm(q_goal, v)) {
      waived_until_s_[key] = motion_s + c_.waive_s;
      ++out.waived;
      continue;
    }
    if (!presumed_keys_.insert(key).second) continue;
    presumed_W_.push_back(v);
    ++out.presumed;
  }
  return out;
}

}  // namespace seatwin::manip
