#pragma once
/// @file
/// Relief-based octree subsampling (Ch.2 §3.4): the cloud is put in a cube that is split recursively into
/// eight while a cell's relief is significant, and one point is kept per leaf, so rough areas keep many
/// points and flat areas few.
///
/// Criterion ("difference from principal plane", Ch.2 §3.4 after its ref. [34]): a cell is split when the
/// mean absolute distance of its points to their least-squares (PCA) plane exceeds `threshold_m`. Two size
/// bounds make the result usable on any seabed: cells larger than `max_leaf_m` always split (a perfectly
/// flat area still keeps one point per max_leaf_m cube instead of one in total), and cells of `min_leaf_m`
/// or less never split. The kept point of a leaf is the one nearest the centroid of the leaf's points.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "slam/point_cloud.h"

namespace seatwin::slam {

/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | threshold_m | m | 0.05 | split when mean |distance to principal plane| > this |
/// | max_leaf_m | m | 2.0 | cells larger than this always split |
/// | min_leaf_m | m | 0.25 | cells this small never split |
/// | min_points | – | 4 | cells with fewer points are leaves |
struct OctreeConfig {
  double threshold_m = 0.05;
  double max_leaf_m = 2.0;
  double min_leaf_m = 0.25;
  int min_points = 4;

  std::string Validate() const;  ///< empty when valid
};

/// Result: indices of the kept points (ascending) and tree statistics.
struct OctreeSample {
  std::vector<std::size_t> kept;
  int leaves = 0;
  int max_depth = 0;
};

/// Subsamples points (any frame, metres). @pre config.Validate() is empty.
OctreeSample OctreeSubsample(const std::vector<Eigen::Vector3d>& points, const OctreeConfig& config);

/// Convenience: the subsampled cloud (points with their covariances).
PointCloud OctreeSubsample(const PointCloud& cloud, const OctreeConfig& config);

}  // namespace seatwin::slam
