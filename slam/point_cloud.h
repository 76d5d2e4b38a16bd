#pragma once
/// @file
/// A point cloud with one 3×3 covariance per point (Ch.2 Eq (18): p_i = N(p̂_i, P_pi)), in a frame named by
/// the owner (a submap's I frame). Units: metres, m².

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace seatwin::slam {

/// Points and their covariances, index-aligned. @pre points.size() == covariances.size().
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Matrix3d> covariances;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  void Add(const Eigen::Vector3d& p, const Eigen::Matrix3d& P) {
    points.push_back(p);
    covariances.push_back(P);
  }
  void Reserve(std::size_t n) {
    points.reserve(n);
    covariances.reserve(n);
  }
};

}  // namespace seatwin::slam
