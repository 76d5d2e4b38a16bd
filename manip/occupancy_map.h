#pragma once
/// @file
/// The arm's occupancy map: an OctoMap octree (Hornung et al. 2013) in the world frame W, filled from scans as rays
/// from the scanner's optical centre: every voxel a ray crosses before its hit is observed free, the voxel of the
/// hit occupied (OctoMap's log-odds update, hit 0.7 / miss 0.4, occupied above 0.5; a voxel that is both a hit
/// and crossed in one scan counts as a hit). Voxels no ray reached stay unknown.
///
/// Resolution: the edge of a leaf voxel (m), e.g. 0.02; voxel k along an axis spans [k·res, (k+1)·res).

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace octomap {
class OcTree;
class OcTreeKey;
}  // namespace octomap

namespace seatwin::manip {

enum class Occupancy { kUnknown, kFree, kOccupied };

/// How a planner reads the voxels no ray has reached.
enum class UnknownSpace { kFree, kOccupied };

class OccupancyMap {
 public:
  /// @pre resolution_m > 0
  explicit OccupancyMap(double resolution_m);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap& other);
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  double resolution_m() const { return resolution_m_; }

  /// Inserts one scan: a ray from origin_W to every hit_W. A hit farther than max_range_m (> 0) carves free space
  /// up to max_range_m and marks nothing occupied; max_range_m <= 0 means no limit.
  void InsertScan(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3d>& hits_W, double max_range_m);

  Occupancy Query(const Eigen::Vector3d& p_W) const;

  /// Sets free every full-resolution voxel overlapping box_W whose centre satisfies `inside` (e.g. the volume the
  /// arm itself fills, where no obstacle can be). Returns the number of voxels set. The inner nodes above them are
  /// then updated (log-odds = their children's maximum), only those: the same tree as OctoMap's whole-tree
  /// updateInnerOccupancy, since every operation of this class leaves every other inner node up to date.
  std::size_t SetFreeWhere(const Eigen::AlignedBox3d& box_W, const std::function<bool(const Eigen::Vector3d&)>& inside);

  /// Centres of the full-resolution voxels overlapping box_W whose centre satisfies `inside` and that no ray has
  /// reached (unknown), in key order (x, then y, then z).
  std::vector<Eigen::Vector3d> UnknownVoxelsWhere(const Eigen::AlignedBox3d& box_W,
                                                  const std::function<bool(const Eigen::Vector3d&)>& inside) const;

  /// Centre of the leaf voxel (at full resolution) containing p_W.
  Eigen::Vector3d VoxelCentre(const Eigen::Vector3d& p_W) const;

  /// Centres of the occupied voxels at full resolution (pruned blocks expanded), in the tree's order.
  std::vector<Eigen::Vector3d> OccupiedVoxelCentres() const;

  /// Counts of full-resolution voxels observed occupied and free.
  std::size_t OccupiedVoxelCount() const;
  std::size_t FreeVoxelCount() const;

  /// An immutable copy of the tree for collision checks. With UnknownSpace::kOccupied every unknown voxel that
  /// overlaps workspace_W is set occupied in the copy (the map itself is unchanged); outside workspace_W unknown stays
  /// free.
  /// Every voxel containing a point of presumed_occupied_W that is still unknown is set occupied in the copy too
  /// (space looked at and found unobservable, e.g. inside a solid: manip/episode.h, guarded motion).
  /// With UnknownSpace::kOccupied, the unknown voxels containing a point of assumed_free_W stay free in the copy (the
  /// shell round the arm where it stands that the arm hides: manip/arm_scene.h UnknownNearArm).
  std::shared_ptr<const octomap::OcTree> Snapshot(UnknownSpace unknown, const Eigen::AlignedBox3d& workspace_W,
                                                  const std::vector<Eigen::Vector3d>& presumed_occupied_W = {},
                                                  const std::vector<Eigen::Vector3d>& assumed_free_W = {}) const;

 private:
  /// Bottom-up update of the inner nodes above the leaves `keys` (lazily set), depth 15 … 0.
  void UpdateAncestors(const std::vector<octomap::OcTreeKey>& keys);

  double resolution_m_;
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace seatwin::manip
