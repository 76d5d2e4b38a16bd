#pragma once
/// @file
/// The boundary volume B of a submap (Ch.2 Eq (19)): the horizontal convex polygon containing all points
/// plus their depth interval, both in the world frame W (NED) under the submap pose it was computed with.
/// The pose-based SLAM (Ch.2 §4.2) tests overlap by intersecting these volumes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/pose.h"

namespace seatwin::slam {

/// B: a convex polygon in the W x–y plane (counter-clockwise seen from −z, i.e. in x-north/y-east axes
/// with positive signed area) and a depth interval [z_min, z_max] in W (metres).
struct BoundaryVolume {
  std::vector<Eigen::Vector2d> polygon_xy_W;
  double z_min_m = 0.0;
  double z_max_m = 0.0;

  /// Polygon area (m²); 0 for fewer than 3 vertices.
  double Area() const;
};

/// Convex hull (Andrew's monotone chain) of the x–y of the points and their z range.
BoundaryVolume ComputeBoundary(const std::vector<Eigen::Vector3d>& p_W);

/// Buffers that `ComputeBoundaryXy` reuses between calls (capacity only; results never depend on them).
struct BoundaryScratch {
  std::vector<Eigen::Vector2d> sorted;
  std::vector<Eigen::Vector2d> hull;
  std::vector<std::uint32_t> bucket;
};

/// The same volume as `ComputeBoundary` from the points' x–y (in the points' order; sorted in place, so
/// the contents are lost) and their z range [z_min_m, z_max_m] computed by the caller, bit for bit. The
/// lexicographic sort is a bucket sort on x (a monotone key) with a comparison sort per bucket, which
/// gives the same order as one comparison sort whenever equivalent points are identical (no coordinate
/// ±0 or NaN; otherwise it falls back to the comparison sort). @pre !xy->empty() or any z range.
BoundaryVolume ComputeBoundaryXy(std::vector<Eigen::Vector2d>* xy, double z_min_m, double z_max_m,
                                 BoundaryScratch* scratch);

/// Area of the intersection of two convex polygons (Sutherland–Hodgman clipping).
double ConvexIntersectionArea(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

/// Shared fraction of two volumes: intersection volume over the smaller volume, in [0, 1]. Depth spans
/// thinner than `min_thickness_m` are padded to it (a flat seabed has a zero-thickness B).
double BoundaryOverlapFraction(const BoundaryVolume& a, const BoundaryVolume& b, double min_thickness_m = 0.5);

/// Moves B rigidly with its submap when the submap pose changes from X_WI_old to X_WI_new (both poses of I
/// in W). Only x, y, z and yaw are applied, which keeps the polygon horizontal; roll and pitch corrections
/// are ignored (they tilt B by well under its thickness for submap-sized corrections).
BoundaryVolume MoveBoundary(const BoundaryVolume& B, const sim::PoseVec& X_WI_old, const sim::PoseVec& X_WI_new);

}  // namespace seatwin::slam
