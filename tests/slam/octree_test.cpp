#include "slam/octree.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sim/rng.h"

namespace seatwin::slam {
namespace {

// a 40 × 40 m grid at 0.1 m with a 2 m bump (σ = 1 m) near (10, 10) on an otherwise flat plane
std::vector<Eigen::Vector3d> PlaneWithBump(double noise, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> p;
  sim::Rng rng(seed, sim::StreamId("octree"), 0);
  for (double x = 0; x < 40; x += 0.1)
    for (double y = 0; y < 40; y += 0.1) {
      const double r2 = (x - 10) * (x - 10) + (y - 10) * (y - 10);
      p.emplace_back(x, y, 20.0 - 2.0 * std::exp(-r2 / 2.0) + noise * rng.Normal());
    }
  return p;
}

TEST(Octree, FlatAreasKeepOnePointPerMaxLeaf) {
  std::vector<Eigen::Vector3d> p;
  for (double x = 0; x < 32; x += 0.1)
    for (double y = 0; y < 32; y += 0.1) p.emplace_back(x, y, 20.0);
  OctreeConfig c;
  c.max_leaf_m = 2.0;
  const OctreeSample s = OctreeSubsample(p, c);
  // the 32.0 m cube splits into 2 m cells (or slightly under, from the bounding-cube padding)
  EXPECT_GE(s.kept.size(), 16u * 16u);
  EXPECT_LE(s.kept.size(), 4u * 16u * 16u);
}

TEST(Octree, ReliefKeepsMorePointsThanFlat) {
  const auto p = PlaneWithBump(0.005, 1);
  OctreeConfig c;
  c.threshold_m = 0.02;
  const OctreeSample s = OctreeSubsample(p, c);
  int in_bump = 0, in_flat = 0;
  for (std::size_t i : s.kept) {
    const double dx = p[i].x() - 10, dy = p[i].y() - 10;
    if (dx * dx + dy * dy < 16.0) ++in_bump;
    const double fx = p[i].x() - 30, fy = p[i].y() - 30;
    if (fx * fx + fy * fy < 16.0) ++in_flat;
  }
  EXPECT_GT(in_bump, 4 * in_flat) << in_bump << " vs " << in_flat;
  EXPECT_LT(s.kept.size(), p.size() / 20);
  // a higher threshold keeps fewer points; results are indices in ascending order
  c.threshold_m = 0.2;
  const OctreeSample t = OctreeSubsample(p, c);
  EXPECT_LT(t.kept.size(), s.kept.size());
  EXPECT_TRUE(std::is_sorted(t.kept.begin(), t.kept.end()));
}

// the subsampling before the partition buffers and the exact skip of the plane fit (tests only): child
// vectors per cell and the PCA deviation of every candidate cell
namespace legacy {
struct Builder {
  const std::vector<Eigen::Vector3d>& p;
  const OctreeConfig& cfg;
  OctreeSample out;
  double PlaneDeviation(const std::vector<std::size_t>& idx, const Eigen::Vector3d& mean) const {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t i : idx) C += (p[i] - mean) * (p[i] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    const Eigen::Vector3d n = es.eigenvectors().col(0);
    double s = 0.0;
    for (std::size_t i : idx) s += std::abs(n.dot(p[i] - mean));
    return s / static_cast<double>(idx.size());
  }
  void Cell(const std::vector<std::size_t>& idx, const Eigen::Vector3d& lo, double size, int depth) {
    if (idx.empty()) return;
    out.max_depth = std::max(out.max_depth, depth);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i : idx) mean += p[i];
    mean /= static_cast<double>(idx.size());
    bool split = false;
    if (size > cfg.min_leaf_m && static_cast<int>(idx.size()) >= cfg.min_points)
      split = size > cfg.max_leaf_m || PlaneDeviation(idx, mean) > cfg.threshold_m;
    else if (size > cfg.max_leaf_m && idx.size() > 1)
      split = true;
    if (!split) {
      std::size_t best = idx.front();
      double best_d = (p[best] - mean).squaredNorm();
      for (std::size_t i : idx) {
        const double d = (p[i] - mean).squaredNorm();
        if (d < best_d || (d == best_d && i < best)) best = i, best_d = d;
      }
      out.kept.push_back(best);
      ++out.leaves;
      return;
    }
    const double h = 0.5 * size;
    std::vector<std::size_t> child[8];
    for (std::size_t i : idx) {
      const Eigen::Vector3d d = p[i] - lo;
      child[(d.x() >= h ? 1 : 0) | (d.y() >= h ? 2 : 0) | (d.z() >= h ? 4 : 0)].push_back(i);
    }
    for (int c = 0; c < 8; ++c)
      Cell(child[c], lo + Eigen::Vector3d((c & 1) ? h : 0, (c & 2) ? h : 0, (c & 4) ? h : 0), h, depth + 1);
  }
};
OctreeSample Subsample(const std::vector<Eigen::Vector3d>& points, const OctreeConfig& config) {
  Builder b{points, config, {}};
  if (points.empty()) return b.out;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& q : points) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const double size = std::max((hi - lo).maxCoeff(), config.min_leaf_m) * (1.0 + 1e-9);
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  b.Cell(all, lo, size, 0);
  std::sort(b.out.kept.begin(), b.out.kept.end());
  return b.out;
}
}  // namespace legacy

TEST(Octree, EqualsTheLegacySubsamplingOnEverySeabed) {
  // noise around the threshold (the skipped plane fits are those clearly below it), exact planes (λ₀ = 0),
  // lines and repeated points (degenerate scatter), several thresholds and leaf bounds
  std::vector<std::vector<Eigen::Vector3d>> clouds;
  for (double noise : {0.0, 0.005, 0.03, 0.05, 0.08}) {
    // the 12 × 12 m corner with the bump
    std::vector<Eigen::Vector3d> p;
    for (const Eigen::Vector3d& q : PlaneWithBump(noise, 2))
      if (q.x() < 12.0 && q.y() < 12.0) p.push_back(q);
    clouds.push_back(p);
  }
  std::vector<Eigen::Vector3d> odd;
  sim::Rng rng(4, sim::StreamId("octree_odd"), 0);
  for (int k = 0; k < 3000; ++k) odd.emplace_back(0.01 * k, 0.02 * k, 5.0);  // a line
  for (int k = 0; k < 2000; ++k) odd.emplace_back(3.0, 3.0, 5.0);            // one point, repeated
  for (int k = 0; k < 4000; ++k) odd.emplace_back(rng.Uniform(0, 8), rng.Uniform(0, 8), 5.0 + 0.04 * rng.Normal());
  clouds.push_back(odd);
  int configs = 0;
  for (const auto& p : clouds)
    for (double threshold : {0.0, 0.02, 0.05})
      for (double max_leaf : {1.0, 2.0}) {
        OctreeConfig c;
        c.threshold_m = threshold;
        c.max_leaf_m = max_leaf;
        const OctreeSample want = legacy::Subsample(p, c), got = OctreeSubsample(p, c);
        EXPECT_EQ(got.kept, want.kept) << "config " << configs;
        EXPECT_EQ(got.leaves, want.leaves);
        EXPECT_EQ(got.max_depth, want.max_depth);
        ++configs;
      }
}

TEST(Octree, CloudOverloadKeepsCovariances) {
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) cloud.Add(Eigen::Vector3d(i, 0, 0), Eigen::Matrix3d::Identity() * i);
  OctreeConfig c;
  c.max_leaf_m = c.min_leaf_m = 100.0;
  const PointCloud out = OctreeSubsample(cloud, c);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.covariances[0](0, 0), out.points[0].x());
  const OctreeConfig bad{.threshold_m = 0.1, .max_leaf_m = 1, .min_leaf_m = 2, .min_points = 4};
  EXPECT_FALSE(bad.Validate().empty());
}

}  // namespace
}  // namespace seatwin::slam
