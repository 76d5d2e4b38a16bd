#include "slam/kdtree.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seatwin::slam {

KdTree3::KdTree3(const std::vector<Eigen::Vector3d>& points) : points_(points) {
  index_.resize(points.size());
  for (std::uint32_t i = 0; i < index_.size(); ++i) index_[i] = i;
  nodes_.reserve(2 * points.size() / 4 + 2);
  if (!points.empty()) Build(0, static_cast<std::uint32_t>(points.size()));
  // the points in leaf order
  pts_.reserve(points.size());
  for (std::uint32_t i : index_) pts_.push_back(points[i]);
}

std::int32_t KdTree3::Build(std::uint32_t begin, std::uint32_t end) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({begin, end});
  if (end - begin <= 8) return id;
  // widest axis, median split
  Eigen::Vector3d lo = points_[index_[begin]], hi = lo;
  for (std::uint32_t i = begin; i < end; ++i)
    lo = lo.cwiseMin(points_[index_[i]]), hi = hi.cwiseMax(points_[index_[i]]);
  int axis;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return points_[a](axis) < points_[b](axis); });
  const double split = points_[index_[mid]](axis);
  Build(begin, mid);  // the left child is node id + 1
  const std::int32_t r = Build(mid, end);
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
  if (node.right < 0) {
    for (std::uint32_t i = node.begin; i < node.end; ++i)
      if ((pts_[i] - q).squaredNorm() <= r2) out->push_back(index_[i]);
    return;
  }
  // points left of the split have coordinate ≤ split, right ones ≥ split
  const double d = q(node.axis) - node.split;
  if (d <= 0 || d * d <= r2) Radius(n + 1, q, r2, out);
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
  if (node.right < 0) {
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const double d2 = (pts_[i] - q).squaredNorm();
      if (d2 < *best_d2 || (d2 == *best_d2 && index_[i] < *best)) *best_d2 = d2, *best = index_[i];
    }
    return;
  }
  const double d = q(node.axis) - node.split;
  const std::int32_t first = d <= 0 ? n + 1 : node.right;
  const std::int32_t second = d <= 0 ? node.right : n + 1;
  Near(first, q, best_d2, best);
  if (d * d <= *best_d2) Near(second, q, best_d2, best);
}

inline void KdTree3::Best::Insert(double d2, std::uint32_t j) {
  const std::pair<double, std::uint32_t> c{d2, j};
  if (n == k && !(c < v[n - 1])) return;
  // insertion into the sorted list (the last one drops out when full)
  std::size_t s = n < k ? n++ : n - 1;
  while (s > 0 && c < v[s - 1]) v[s] = v[s - 1], --s;
  v[s] = c;
}

void KdTree3::KNearest(const Eigen::Vector3d& q, std::size_t k,
                       std::vector<std::pair<double, std::uint32_t>>* out) const {
  out->clear();
  if (nodes_.empty() || k == 0) return;
  k = std::min(k, pts_.size());
  out->resize(k);
  Best best{out->data(), 0, k};
  Eigen::Vector3d off = Eigen::Vector3d::Zero();
  KNear(0, q, &off, 0.0, &best);
}

void KdTree3::KNear(std::int32_t n, const Eigen::Vector3d& q, Eigen::Vector3d* off, double box_d2, Best* best) const {
  const Node& node = nodes_[n];
  if (node.right < 0) {
    for (std::uint32_t i = node.begin; i < node.end; ++i) {
      const double d2 = (pts_[i] - q).squaredNorm();
      if (best->n < best->k || d2 <= best->Worst()) best->Insert(d2, index_[i]);
    }
    return;
  }
  const double d = q(node.axis) - node.split;
  const std::int32_t first = d <= 0 ? n + 1 : node.right;
  const std::int32_t second = d <= 0 ? node.right : n + 1;
  KNear(first, q, off, box_d2, best);
  // the far cell lies at least |d| away along the axis (replacing the ancestors' offset on that axis);
  // the bound is loosened by a relative 1e-9 so that rounding never prunes a point that ties
  const double old = (*off)(node.axis);
  const double far_d2 = box_d2 - old * old + d * d;
  if (best->n < best->k || far_d2 <= best->Worst() * (1.0 + 1e-9) + 1e-9 * (box_d2 + old * old)) {
    (*off)(node.axis) = d;
    KNear(second, q, off, far_d2, best);
    (*off)(node.axis) = old;
  }
}

KNearestCache::KNearestCache(const KdTree3& tree, std::size_t queries, std::size_t k, std::size_t cached)
    : tree_(tree), k_(k), cached_(std::max(k + 1, cached)) {
  state_.assign(queries, State{});
  idx_.assign(queries * cached_, 0);
  scratch_.reserve(cached_);
}

void KNearestCache::Order(std::size_t i, const Eigen::Vector3d& m) {
  State& st = state_[i];
  const std::vector<Eigen::Vector3d>& p = tree_.points();
  std::uint32_t* slot = idx_.data() + i * cached_;
  // insertion sort: the slots are in the order of the last evaluation, nearly sorted at m
  scratch_.resize(st.count);
  for (std::uint32_t s = 0; s < st.count; ++s) {
    const std::pair<double, std::uint32_t> c{(p[slot[s]] - m).squaredNorm(), slot[s]};
    std::uint32_t t = s;
    while (t > 0 && c < scratch_[t - 1]) scratch_[t] = scratch_[t - 1], --t;
    scratch_[t] = c;
  }
  const std::size_t kk = std::min(k_ + 1, scratch_.size());
  for (std::size_t s = 0; s < scratch_.size(); ++s) slot[s] = scratch_[s].second;
  // gaps between consecutive distances of the k + 1 nearest (the (k+1)-th bounds every later one)
  st.at = m;
  st.gap = std::numeric_limits<double>::infinity();
  double prev = kk > 0 ? std::sqrt(scratch_[0].first) : 0.0;
  for (std::size_t s = 1; s < kk; ++s) {
    const double d = std::sqrt(scratch_[s].first);
    st.gap = std::min(st.gap, d - prev);
    prev = d;
  }
  st.dk = std::sqrt(scratch_[std::min(k_, scratch_.size()) - 1].first);
}

std::span<const std::uint32_t> KNearestCache::Query(std::size_t i, const Eigen::Vector3d& m) {
  State& st = state_[i];
  const std::uint32_t* slot = idx_.data() + i * cached_;
  if (st.radius >= 0.0 && st.count > 0) {
    // a complete cache (the whole set) needs no bound; otherwise no outside point may come closer than d_k
    const bool complete = st.count < cached_;
    const double d_a = (m - st.anchor).norm(), d_o = (m - st.at).norm();
    const double margin = 1e-9 * (1.0 + st.radius + m.norm());
    const std::size_t k = std::min<std::size_t>(k_, st.count);
    if (2.0 * d_o + margin < st.gap && (complete || st.dk + d_o + d_a + margin < st.radius)) {
      ++unchanged_;
      return {slot, k};
    }
    Order(i, m);
    if (complete || st.dk + d_a + margin < st.radius) {
      ++reordered_;
      return {slot, k};
    }
  }
  // search the tree for the cached set and anchor it at m
  tree_.KNearest(m, cached_, &scratch_);
  ++tree_searches_;
  st.anchor = m;
  st.count = static_cast<std::uint32_t>(scratch_.size());
  st.radius = scratch_.empty() ? 0.0 : std::sqrt(scratch_.back().first);
  std::uint32_t* w = idx_.data() + i * cached_;
  for (std::size_t s = 0; s < scratch_.size(); ++s) w[s] = scratch_[s].second;
  if (st.count > 0) Order(i, m);
  return {slot, std::min<std::size_t>(k_, st.count)};
}

}  // namespace seatwin::slam
