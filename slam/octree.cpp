#include "slam/octree.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

using Eigen::Vector3d;

// rounding allowance of the exact skip below (relative), far above the rounding of the deviation itself
constexpr double kSkipMargin = 1e-6;

// an upper bound of λ_min of a symmetric positive semi-definite 3×3 matrix from its invariants (trace t,
// principal-minor sum m₂, determinant d): λ₀ ≤ 3d/m₂ (m₂ ≤ 3λ₁λ₂), then λ₁λ₂ ≥ m₂ − λ₀·t gives
// λ₀ = d/(λ₁λ₂) ≤ d/(m₂ − u·t); +∞ when no bound is found
double LambdaMinUpperBound(const Eigen::Matrix3d& C) {
  const double t = C.trace();
  const double m2 = C(0, 0) * C(1, 1) - C(0, 1) * C(1, 0) + C(0, 0) * C(2, 2) - C(0, 2) * C(2, 0) + C(1, 1) * C(2, 2) -
                    C(1, 2) * C(2, 1);
  const double d = std::max(C.determinant(), 0.0);
  if (!(m2 > 0.0) || !std::isfinite(d)) return std::numeric_limits<double>::infinity();
  double u = std::min(3.0 * d / m2, C.diagonal().minCoeff());
  const double rest = m2 - u * t;
  if (rest > 0.0) u = std::min(u, d / rest);
  return u;
}

struct Builder {
  const std::vector<Vector3d>& p;
  const OctreeConfig& cfg;
  OctreeSample out;
  std::vector<std::size_t> scratch;  // the partition buffer (same positions as the index buffer)
  std::vector<unsigned char> code;   // child of each point of the cell being split

  // mean |distance| of the points to their PCA plane
  double PlaneDeviation(const std::size_t* idx, std::size_t n, const Vector3d& mean) const {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) C += (p[idx[k]] - mean) * (p[idx[k]] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    const Vector3d nu = es.eigenvectors().col(0);
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) s += std::abs(nu.dot(p[idx[k]] - mean));
    return s / static_cast<double>(n);
  }

  // PlaneDeviation(idx) > threshold_m, skipping the eigen-decomposition when an exact bound decides it:
  // mean|νᵀ(p − p̄)| ≤ √(mean (νᵀ(p − p̄))²) = √(λ₀/n) (Cauchy–Schwarz, ν the eigenvector of λ₀)
  bool Rough(const std::size_t* idx, std::size_t n, const Vector3d& mean) const {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) C += (p[idx[k]] - mean) * (p[idx[k]] - mean).transpose();
    const double rms2 = LambdaMinUpperBound(C) / static_cast<double>(n);
    if (rms2 * (1.0 + kSkipMargin) < cfg.threshold_m * cfg.threshold_m * (1.0 - kSkipMargin)) return false;
    return PlaneDeviation(idx, n, mean) > cfg.threshold_m;
  }

  void Leaf(const std::size_t* idx, std::size_t n, const Vector3d& mean) {
    std::size_t best = idx[0];
    double best_d = (p[best] - mean).squaredNorm();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = idx[k];
      const double d = (p[i] - mean).squaredNorm();
      if (d < best_d || (d == best_d && i < best)) best = i, best_d = d;
    }
    out.kept.push_back(best);
    ++out.leaves;
  }

  // the cell of the points idx[0, n) (in ascending order of their first appearance, as the recursion keeps
  // it: each child holds its points in the parent's order), at index offset `at` of the buffers
  void Cell(std::size_t* idx, std::size_t at, std::size_t n, const Vector3d& lo, double size, int depth) {
    if (n == 0) return;
    out.max_depth = std::max(out.max_depth, depth);
    // split decision (cells larger than max_leaf_m split without their mean)
    const bool forced = size > cfg.max_leaf_m && (static_cast<int>(n) >= cfg.min_points || n > 1);
    if (!forced) {
      Vector3d mean = Vector3d::Zero();
      for (std::size_t k = 0; k < n; ++k) mean += p[idx[k]];
      mean /= static_cast<double>(n);
      const bool split = size > cfg.min_leaf_m && static_cast<int>(n) >= cfg.min_points && Rough(idx, n, mean);
      if (!split) {
        Leaf(idx, n, mean);
        return;
      }
    }
    // eight children, by a stable counting partition
    const double h = 0.5 * size;
    std::size_t count[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    unsigned char* c_of = code.data() + at;
    for (std::size_t k = 0; k < n; ++k) {
      const Vector3d d = p[idx[k]] - lo;
      const int c = (d.x() >= h ? 1 : 0) | (d.y() >= h ? 2 : 0) | (d.z() >= h ? 4 : 0);
      c_of[k] = static_cast<unsigned char>(c);
      ++count[c];
    }
    std::size_t begin[8], fill[8];
    for (std::size_t c = 0, b = 0; c < 8; ++c) begin[c] = fill[c] = b, b += count[c];
    std::size_t* tmp = scratch.data() + at;
    for (std::size_t k = 0; k < n; ++k) tmp[fill[c_of[k]]++] = idx[k];
    std::copy(tmp, tmp + n, idx);
    for (int c = 0; c < 8; ++c)
      Cell(idx + begin[c], at + begin[c], count[c], lo + Vector3d((c & 1) ? h : 0, (c & 2) ? h : 0, (c & 4) ? h : 0), h,
           depth + 1);
  }
};

}  // namespace

std::string OctreeConfig::Validate() const {
  std::ostringstream err;
  if (!(threshold_m >= 0.0)) err << "threshold_m must be >= 0; ";
  if (!(min_leaf_m > 0.0) || !(max_leaf_m >= min_leaf_m)) err << "need 0 < min_leaf_m <= max_leaf_m; ";
  if (min_points < 3) err << "min_points must be >= 3; ";
  return err.str();
}

OctreeSample OctreeSubsample(const std::vector<Vector3d>& points, const OctreeConfig& config) {
  SEATWIN_DEMAND(config.Validate().empty());
  Builder b{points, config, {}, {}, {}};
  if (points.empty()) return b.out;
  // bounding cube
  Vector3d lo = points.front(), hi = points.front();
  for (const auto& q : points) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const double size = std::max((hi - lo).maxCoeff(), config.min_leaf_m) * (1.0 + 1e-9);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  b.scratch.resize(points.size());
  b.code.resize(points.size());
  b.Cell(all.data(), 0, all.size(), lo, size, 0);
  std::sort(b.out.kept.begin(), b.out.kept.end());
  return b.out;
}

PointCloud OctreeSubsample(const PointCloud& cloud, const OctreeConfig& config) {
  const OctreeSample s = OctreeSubsample(cloud.points, config);
  PointCloud out;
  out.Reserve(s.kept.size());
  for (std::size_t i : s.kept) out.Add(cloud.points[i], cloud.covariances[i]);
  return out;
}

}  // namespace seatwin::slam
