#include "slam/octree.h"

#include <gtest/gtest.h>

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
