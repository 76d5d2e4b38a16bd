#pragma once
/// @file
/// The arm in the rendered world and the scanner's view of it (issue 21): the links' collision shapes as
/// triangle meshes, one posed instance of a `render::PosedScene` per link, re-posed from the joints; the
/// scanner's pose through the gantry and the pan-and-tilt; a scan of that scene; and the removal of the arm's
/// own returns by its model before they reach the map.
///
/// Frames: W world, B gantry base (X_WB), L link, S shape (X_LS), H head, O scanner optical frame:
///   X_WL(q) = X_WB X_BL(q),   X_WO(q, q_pt) = X_WB X_BH(q) X_HO(q_pt)

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "manip/kinematics.h"
#include "manip/occupancy_map.h"
#include "manip/posed_ray_scene.h"
#include "render/posed_scene.h"
#include "scenes/scene.h"

namespace seatwin::manip {

/// The triangle mesh of one shape in its link frame L (scenes/mesh_builders; `segments` facets around).
scenes::TriangleMesh ShapeMesh(const LinkShape& shape, int segments);

/// The static world plus the arm's links as posed instances.
class ArmScene {
 public:
  /// @pre `arm` outlives this object
  ArmScene(const scenes::Scene& static_W, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB, int segments = 24);

  /// Poses every link instance at X_WL(q).
  void SetJoints(const JointVector& q);

  const render::PosedScene& scene() const { return *scene_; }
  /// The same scene as a render::RayScene (for the sensor models; manip/posed_ray_scene.h).
  const render::RayScene& ray_scene() const { return *rays_; }

  /// Object ids from this one on are the arm's (one object per link with shapes, in chain order).
  int first_arm_object() const { return first_arm_object_; }

 private:
  const ArmKinematics& arm_;
  Eigen::Isometry3d X_WB_;
  std::vector<int> instance_segments_;  ///< chain segment of every instance
  int first_arm_object_ = 0;
  std::unique_ptr<render::PosedScene> scene_;
  std::unique_ptr<PosedRayScene> rays_;
};

/// X_WO: the scanner's optical frame in W from the arm's joints (its head link) and the pan-and-tilt's.
Eigen::Isometry3d ScannerPose(const ArmKinematics& arm, const ArmKinematics& pan_tilt, const Eigen::Isometry3d& X_WB,
                              const JointVector& q_arm, const JointVector& q_pan_tilt);

/// A stand-in scan pattern (not the laser scanner's model): rows × cols rays from O's origin with directions
/// (tan a, tan b, 1)/‖·‖ in O, a and b evenly over [−fov/2, fov/2] (rad).
struct ScanPattern {
  int rows = 32;
  int cols = 32;
  double fov_x_rad = 1.2;
  double fov_y_rad = 1.2;
  double max_range_m = 5.0;
};

/// The hits of one scan of `scene` from X_WO (valid hits only, in pattern order).
std::vector<render::Hit> Scan(const render::PosedScene& scene, const Eigen::Isometry3d& X_WO,
                              const ScanPattern& pattern);

/// The points of `hits` that lie outside every link shape grown by margin_m at q (the arm's own returns removed).
std::vector<Eigen::Vector3d> RemoveArmPoints(const std::vector<render::Hit>& hits, const ArmKinematics& arm,
                                             const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m);

/// Sets free the map voxels the arm fills at q: those whose centres lie inside a link shape grown by
/// 0.87 × resolution (half a voxel diagonal), so no remaining voxel overlaps a shape. Returns the voxels set.
std::size_t ClearArmVolume(OccupancyMap& map, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                           const JointVector& q);

/// The unknown voxels (centres) whose centres lie within margin_m of a link shape at q: the shell round the arm
/// where it stands that the arm itself hides from the scanner (behind it, or nearer than the scanner's minimum
/// range). With unknown = occupied the planner's snapshot leaves them free (OccupancyMap::Snapshot's assumed_free_W):
/// the arm stands there without touching anything, and read as occupied they would make every start invalid once
/// the arm's shapes are padded.
std::vector<Eigen::Vector3d> UnknownNearArm(const OccupancyMap& map, const ArmKinematics& arm,
                                            const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m);

/// One mapping step of the loop: scan `scene` from X_WO, drop the arm's own returns (margin_m), insert the rest as
/// rays from X_WO's origin (pattern.max_range_m), then clear the arm's volume. Returns the points inserted.
std::size_t MapScan(OccupancyMap& map, const render::PosedScene& scene, const Eigen::Isometry3d& X_WO,
                    const ScanPattern& pattern, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                    const JointVector& q, double margin_m);

/// Whether p_W lies inside `shape` at pose X_WS grown by margin_m.
bool InsideShape(const LinkShape& shape, const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& p_W, double margin_m);

/// InsideShape for many points of one posed shape: X_SW = X_WS⁻¹ computed once instead of per point (the same
/// arithmetic, so the same answer point by point).
class ShapeTest {
 public:
  ShapeTest(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m)
      : shape_(&shape), X_SW_(X_WS.inverse()), margin_m_(margin_m) {}
  bool operator()(const Eigen::Vector3d& p_W) const;

 private:
  const LinkShape* shape_;
  Eigen::Isometry3d X_SW_;
  double margin_m_;
};

/// The axis-aligned box in W that holds every p_W InsideShape(shape, X_WS, p_W, margin_m) accepts:
///   centre t_WS, half-extents |R_WS| e_S + 1e-6 m (|·| elementwise),
/// e_S the grown shape's half-extents in S (box size/2 + m; cylinder (r + m, r + m, L/2 + m); sphere r + m); the
/// 1e-6 m covers rounding.
Eigen::AlignedBox3d ShapeBoundsW(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m);

/// The box a voxel loop over a posed shape grown by margin_m scans (OccupancyMap::SetFreeWhere, UnknownVoxelsWhere):
/// B = the cube of half-edge |size| + margin_m round t_WS (what the loops scanned before) ∩ clip_W; empty when B is;
/// else ShapeBoundsW's corners clamped into B, per axis. The voxels it overlaps are a subset of B's and, the voxel keys
/// being monotone in the coordinates, hold every voxel of B whose centre InsideShape accepts: a loop over it accepts
/// the same voxels in the same key order as over B, and tests ~10–30× fewer (the cube bounds an arm link loosely).
Eigen::AlignedBox3d ShapeScanBox(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m,
                                 const Eigen::AlignedBox3d& clip_W);
Eigen::AlignedBox3d ShapeScanBox(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m);

}  // namespace seatwin::manip
