#pragma once
/// @file
/// Collision checks of an arm's link shapes (the URDF collision primitives of `ChainModel::shapes`) with FCL
/// (Pan, Chitta & Manocha 2012): against an occupancy-map snapshot (FCL's octree: every occupied leaf a box) and
/// against the arm itself (pairs of shapes at least `self_min_segment_gap` segments apart along the chain; closer
/// pairs are joined by a joint and touch by design).
///
/// Frames: W the map's world frame, B the chain's base (X_WB fixed), L a link, S a shape:
///   X_WS(q) = X_WB · X_BL(q) · X_LS.
///
/// Not for concurrent use: FCL's CollisionObject constructor recomputes the shared geometries' local bounding
/// boxes (same values each time), so two threads must not call Check on one checker at once.

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "manip/kinematics.h"

namespace octomap {
class OcTree;
}

namespace seatwin::manip {

struct CollisionOptions {
  double padding_m = 0.0;        ///< every shape grown by this much against the map (not against itself)
  int self_min_segment_gap = 2;  ///< shape pairs on segments closer than this are never checked
};

struct CollisionReport {
  bool map = false;          ///< a link shape overlaps an occupied voxel
  bool self = false;         ///< two checked link shapes overlap
  int first_map_shape = -1;  ///< index into ChainModel::shapes of the first shape in contact with the map
  bool any() const { return map || self; }
};

class ArmCollisionChecker {
 public:
  /// @pre `arm` outlives the checker
  ArmCollisionChecker(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB, CollisionOptions options = {});
  ~ArmCollisionChecker();

  /// Replaces the obstacles by an occupancy snapshot (OccupancyMap::Snapshot); nullptr clears them.
  void SetObstacles(std::shared_ptr<const octomap::OcTree> tree_W);

  CollisionReport Check(const JointVector& q) const;
  bool InCollision(const JointVector& q) const { return Check(q).any(); }

  /// X_WS(q) of every shape, in ChainModel::shapes order.
  std::vector<Eigen::Isometry3d> ShapePoses(const JointVector& q) const;

 private:
  struct Geometry;
  const ArmKinematics& arm_;
  Eigen::Isometry3d X_WB_;
  CollisionOptions options_;
  std::unique_ptr<Geometry> geometry_;
};

/// One rigid primitive of the true world (the tank's slabs, the obstacles): a LinkShape whose `X_LS` is its pose
/// X_WS in W (`segment` unused).
using WorldShape = LinkShape;

/// The arm against the TRUE world (never the map), exact for the primitives: FCL's primitive–primitive
/// collision (contact when the closed shapes intersect) and distance (GJK on the primitives, libccd).
struct TrueContact {
  int contacts = 0;             ///< (arm shape, world shape) pairs in contact
  double min_distance_m = 0.0;  ///< smallest distance over the pairs (0 when in contact)
  int closest_world_shape = -1;
};

class TrueWorldChecker {
 public:
  /// @pre `arm` outlives the checker
  TrueWorldChecker(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB, std::vector<WorldShape> world);
  ~TrueWorldChecker();
  /// The contacts at q; with_distance: also the smallest distance (else min_distance_m is +inf unless in contact).
  TrueContact Check(const JointVector& q, bool with_distance = true) const;
  const std::vector<WorldShape>& world() const { return world_; }

 private:
  struct Geometry;
  const ArmKinematics& arm_;
  Eigen::Isometry3d X_WB_;
  std::vector<WorldShape> world_;
  std::unique_ptr<Geometry> geometry_;
};

}  // namespace seatwin::manip
