#pragma once
/// @file
/// A small static 3-D kd-tree (median split on the widest axis, leaves of ≤ 8 points) with radius search.
/// The reference association of the pICP benchmark and tests (`slam/association.h`); nanoflann is not a
/// dependency.

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

namespace seatwin::slam {

/// Built once over a point set (metres, any frame); the points must outlive the tree.
class KdTree3 {
 public:
  explicit KdTree3(const std::vector<Eigen::Vector3d>& points);

  /// Appends to `out` the indices of all points with ‖p − q‖ ≤ radius (unordered).
  void RadiusSearch(const Eigen::Vector3d& q, double radius_m, std::vector<std::uint32_t>* out) const;

  /// Index of the nearest point (−1 for an empty tree).
  std::int64_t Nearest(const Eigen::Vector3d& q) const;

  /// The k nearest points, nearest first (ties by index), as (squared distance, index).
  void KNearest(const Eigen::Vector3d& q, std::size_t k, std::vector<std::pair<double, std::uint32_t>>* out) const;

 private:
  struct Node {
    std::uint32_t begin, end;  // range in index_ (leaves)
    std::int32_t left = -1, right = -1;
    int axis = -1;
    double split = 0.0;
  };
  std::int32_t Build(std::uint32_t begin, std::uint32_t end);
  void Radius(std::int32_t node, const Eigen::Vector3d& q, double r2, std::vector<std::uint32_t>* out) const;
  void Near(std::int32_t node, const Eigen::Vector3d& q, double* best_d2, std::int64_t* best) const;
  void KNear(std::int32_t node, const Eigen::Vector3d& q, std::size_t k,
             std::vector<std::pair<double, std::uint32_t>>* heap) const;

  const std::vector<Eigen::Vector3d>& points_;
  std::vector<std::uint32_t> index_;
  std::vector<Node> nodes_;
};

}  // namespace seatwin::slam
