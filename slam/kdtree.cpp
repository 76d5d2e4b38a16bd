#include "slam/kdtree.h"

#include <algorithm>
#include <limits>

namespace seatwin::slam {

KdTree3::KdTree3(const std::vector<Eigen::Vector3d>& points) : points_(points) {
  index_.resize(points.size());
  for (std::uint32_t i = 0; i < index_.size(); ++i) index_[i] = i;
  nodes_.reserve(2 * points.size() / 8 + 2);
  if (!points.empty()) Build(0, static_cast<std::uint32_t>(points.size()));
}

std::int32_t KdTree3::Build(std::uint32_t begin, std::uint32_t end) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({begin, end});
  if (end - begin <= 8) return id;
  // widest axis, median split
  Eigen::Vector3d lo = points_[index_[begin]], hi = lo;
  for (std::uint32_t i = begin; i < end; ++i) lo = lo.cwiseMin(points_[index_[i]]), hi = hi.cwiseMax(points_[index_[i]]);
  int axis;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return points_[a](axis) < points_[b](axis); });
  const double split = points_[index_[mid]](axis);
  const std::int32_t l = Build(begin, mid);
  const std::int32_t r = Build(mid, end);
  nodes_[id].left = l;
  nodes_[id].right = r;
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  return id;
}

void KdTree3::RadiusSearch(const Eigen::Vector3d& q, double radius, std::vector<std::uint32_t>* out) const {
  if (!nodes_.empty()) Radius(0, q, radius * radius, out);
}

void KdTree3::Radius(std::int32_t n, const Eigen::Vector3d& q, double r2, std::vector<std::uint32_t>* out) const {
  const Node& node = nodes_[n];
  if (node.left < 0) {
    for (std::uint32_t i = node.begin; i < node.end; ++i)
      if ((points_[index_[i]] - q).squaredNorm() <= r2) out->push_back(index_[i]);
    return;
  }
  // points left of the split have coordinate ≤ split, right ones ≥ split
  const double d = q(node.axis) - node.split;
  if (d <= 0 || d * d <= r2) Radius(node.left, q, r2, out);
  if (d >= 0 || d * d <= r2) Radius(node.right, q, r2, out);
}

std::int64_t KdTree3::Nearest(const Eigen::Vector3d& q) const {
  std::int64_t best = -1;
  double d2 = std::numeric_limits<double>::infinity();
  if (!nodes_.empty()) Near(0, q, &d2, &best);
  return best;
}

void KdTree3::Near(std::int32_t n, const Eigen::Vector3d& q, double* best_d2, std::int64_t* best) const {
  const Node& node = nodes_[n];
  if (node.left < 0) {
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const double d2 = (points_[index_[i]] - q).squaredNorm();
      if (d2 < *best_d2 || (d2 == *best_d2 && index_[i] < *best)) *best_d2 = d2, *best = index_[i];
    }
    return;
  }
  const double d = q(node.axis) - node.split;
  const std::int32_t first = d <= 0 ? node.left : node.right;
  const std::int32_t second = d <= 0 ? node.right : node.left;
  Near(first, q, best_d2, best);
  if (d * d <= *best_d2) Near(second, q, best_d2, best);
}

void KdTree3::KNearest(const Eigen::Vector3d& q, std::size_t k,
                       std::vector<std::pair<double, std::uint32_t>>* out) const {
  out->clear();
  if (nodes_.empty() || k == 0) return;
  KNear(0, q, k, out);
  std::sort_heap(out->begin(), out->end());
}

void KdTree3::KNear(std::int32_t n, const Eigen::Vector3d& q, std::size_t k,
                    std::vector<std::pair<double, std::uint32_t>>* heap) const {
  const Node& node = nodes_[n];
  if (node.left < 0) {
    // max-heap of the k best (largest on top)
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const std::pair<double, std::uint32_t> c{(points_[index_[i]] - q).squaredNorm(), index_[i]};
      if (heap->size() < k) {
        heap->push_back(c);
        std::push_heap(heap->begin(), heap->end());
      } else if (c < heap->front()) {
        std::pop_heap(heap->begin(), heap->end());
        heap->back() = c;
        std::push_heap(heap->begin(), heap->end());
      }
    }
    return;
  }
  const double d = q(node.axis) - node.split;
  const std::int32_t first = d <= 0 ? node.left : node.right;
  const std::int32_t second = d <= 0 ? node.right : node.left;
  KNear(first, q, k, heap);
  if (heap->size() < k || d * d <= heap->front().first) KNear(second, q, k, heap);
}

}  // namespace seatwin::slam
