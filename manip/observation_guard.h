#pragma once
/// @file
/// Guarded motion's bookkeeping (manip/episode.h file header, docs/manipulation.md §7.1): which unknown voxels of the
/// arm's shapes at a configuration make the guard hold, and what a hold that timed out leaves behind.
///
/// Counted at q (Unobserved): the map's unknown voxels whose centres lie inside a link shape at q grown by margin_m,
/// inside box_W, farther than near_m from the optical centre o_W (nearer, the scanner observes nothing: the guard is
/// as blind there as the thesis's planner), neither presumed occupied nor waived.
///
/// A hold that timed out at q_now on a path to q_goal with the voxels U still unknown (OnTimeOut), each u ∈ U:
///  - within keep_clear_m (the planner's padding + one voxel) of a link shape at q_now — hidden by the arm where it
///    stands — or at q_goal — the goal's own space, which presumed occupied would make the goal invalid for the padded
///    planner and the transit impossible by construction — is waived: not counted until waive_s more of motion;
///  - else it is presumed occupied (the planner's snapshot sets it occupied while it is unknown) and never counted
///    again.
/// Only the voxels of U are waived: every other voxel is counted as before, so space the guard has not looked at
/// (an obstacle's side farther along the path) still makes it hold. The rule it replaces rested the whole guard for
/// waive_s of motion after a time-out that presumed nothing; in 4 of 100 short-scenario episodes the tool drove into
/// the sphere's unseen side during such a rest (docs/manipulation.md §7.3).
///
/// Frames: W the map's world frame, B the arm's base (X_WB). Voxel keys: floor(p_W / resolution_m) per axis.

#include <array>
#include <map>
#include <set>
#include <vector>

#include <Eigen/Geometry>

#include "manip/kinematics.h"
#include "manip/occupancy_map.h"

namespace seatwin::manip {

struct ObservationGuardConfig {
  double resolution_m = 0.04;  ///< the map's voxel edge
  double margin_m = 0.0;       ///< the link shapes grown by this when counting
  double near_m = 0.8;         ///< voxels nearer the optical centre than this are not counted
  double keep_clear_m = 0.09;  ///< the planner's padding + one voxel: the arm's (and the goal's) neighbourhood
  double waive_s = 1.0;        ///< time in motion a waiver lasts
  Eigen::AlignedBox3d box_W;   ///< only voxels in this box are counted
};

class ObservationGuard {
 public:
  /// @pre `arm` outlives the guard
  ObservationGuard(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB, ObservationGuardConfig config);

  /// The counted unknown voxels (centres, in the shapes' then key order) at q, with the optical centre at o_W, at
  /// time in motion motion_s.
  std::vector<Eigen::Vector3d> Unobserved(const OccupancyMap& map, const JointVector& q, const Eigen::Vector3d& o_W,
                                          double motion_s) const;

  struct TimeOut {
    std::size_t presumed = 0;  ///< voxels of U newly presumed occupied
    std::size_t waived = 0;    ///< voxels of U waived (next to the arm at q_now or in the goal's neighbourhood)
  };
  /// A hold timed out with unknown_W still unknown (file header).
  TimeOut OnTimeOut(const std::vector<Eigen::Vector3d>& unknown_W, const JointVector& q_now, const JointVector& q_goal,
                    double motion_s);

  /// Every voxel presumed occupied so far, in the order presumed.
  const std::vector<Eigen::Vector3d>& presumed_W() const { return presumed_W_; }

 private:
  using Key = std::array<long long, 3>;
  Key VoxelKey(const Eigen::Vector3d& p_W) const;
  /// whether p_W lies within keep_clear_m of a link shape at q
  bool NearArm(const JointVector& q, const Eigen::Vector3d& p_W) const;

  const ArmKinematics& arm_;
  Eigen::Isometry3d X_WB_;
  ObservationGuardConfig c_;
  std::vector<Eigen::Vector3d> presumed_W_;
  std::set<Key> presumed_keys_;
  std::map<Key, double> waived_until_s_;  ///< a waived voxel is not counted while motion_s < this
};

}  // namespace seatwin::manip
