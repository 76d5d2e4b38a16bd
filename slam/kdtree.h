#pragma once
/// @file
/// A small static 3-D kd-tree (median split on the widest axis, leaves of ≤ 8 points stored contiguously)
/// with radius, nearest and k-nearest search (the k-nearest search prunes on the distance to the cell).
/// The reference association of the pICP benchmark and tests (`slam/association.h`); nanoflann is not a
/// dependency.

#include <Eigen/Core>
#include <cstdint>
#include <span>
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

  const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  struct Node {
    std::uint32_t begin, end;  // range in pts_ / index_
    std::int32_t right = -1;   // inner nodes: the left child is the next node, right child here; −1: leaf
    int axis = 0;
    double split = 0.0;
  };
  // the k best so far, sorted ascending by (squared distance, index)
  struct Best {
    std::pair<double, std::uint32_t>* v;
    std::size_t n, k;
    void Insert(double d2, std::uint32_t j);
    double Worst() const { return v[n - 1].first; }
  };
  std::int32_t Build(std::uint32_t begin, std::uint32_t end);
  void Radius(std::int32_t node, const Eigen::Vector3d& q, double r2, std::vector<std::uint32_t>* out) const;
  void Near(std::int32_t node, const Eigen::Vector3d& q, double* best_d2, std::int64_t* best) const;
  void KNear(std::int32_t node, const Eigen::Vector3d& q, Eigen::Vector3d* off, double box_d2, Best* best) const;

  const std::vector<Eigen::Vector3d>& points_;
  std::vector<Eigen::Vector3d> pts_;  // the points in leaf order (contiguous leaves)
  std::vector<std::uint32_t> index_;  // their indices in points_
  std::vector<Node> nodes_;
};

/// Exact k nearest neighbours of queries that move a little between calls (pICP's plane neighbourhoods,
/// one query per new point, every iteration). Query i keeps the `cached` nearest points of its anchor a_i,
/// the position where the tree was last searched for it, and r_i, the distance of the farthest of them.
/// At a new position m, with δ_a = ‖m − a_i‖, every point outside the cache lies at least r_i − δ_a from m
/// (triangle inequality), so when the k-th nearest cached point lies closer than that (less a rounding
/// margin) the k nearest cached points are the k nearest of the whole set; otherwise the tree is searched
/// again and m becomes the anchor. The order is kept too: if, at the position o_i where the cached
/// distances were last evaluated, the k + 1 nearest were separated by gaps larger than 2δ_o (δ_o = ‖m − o_i‖,
/// each distance moves by at most δ_o), the k nearest at m are those at o_i, in the same order, and nothing
/// is recomputed. The output is exactly KdTree3::KNearest's indices (nearest first, ties by index).
class KNearestCache {
 public:
  /// @pre 1 ≤ k; `tree` outlives this. `cached` is raised to at least k + 1.
  KNearestCache(const KdTree3& tree, std::size_t queries, std::size_t k, std::size_t cached);

  /// The k nearest points of query i at position m (metres): indices nearest first, ties by index (fewer than
  /// k when the tree holds fewer points); valid until the next call. @pre i < queries.
  std::span<const std::uint32_t> Query(std::size_t i, const Eigen::Vector3d& m);

  std::size_t tree_searches() const { return tree_searches_; }  ///< queries answered by the tree
  std::size_t reordered() const { return reordered_; }          ///< from the cache, distances re-evaluated
  std::size_t unchanged() const { return unchanged_; }          ///< from the cache, same order as before

 private:
  // sorts the cache of query i by distance to m, records o_i, its gaps and d_k
  void Order(std::size_t i, const Eigen::Vector3d& m);

  const KdTree3& tree_;
  std::size_t k_, cached_;
  struct State {
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // a_i
    Eigen::Vector3d at = Eigen::Vector3d::Zero();      // o_i
    double radius = -1.0;                              // r_i; negative: no anchor yet
    double gap = 0.0;                                  // smallest gap among the k + 1 nearest at o_i
    double dk = 0.0;                                   // d_k at o_i
    std::uint32_t count = 0;                           // cached points (< cached_ only for small sets)
  };
  std::vector<State> state_;
  std::vector<std::uint32_t> idx_;  // cached_ slots per query, the first ones sorted at o_i
  std::vector<std::pair<double, std::uint32_t>> scratch_;
  std::size_t tree_searches_ = 0, reordered_ = 0, unchanged_ = 0;
};

}  // namespace seatwin::slam
