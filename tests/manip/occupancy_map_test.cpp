// manip/occupancy_map: a synthetic scan of a known obstacle occupies exactly the obstacle's voxels and carves the
// rays' free space; unknown space stays unknown unless a snapshot reads it as occupied (issue 21).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include <octomap/OcTree.h>

#include "manip/occupancy_map.h"

namespace seatwin::manip {
namespace {

using VoxelIndex = std::tuple<long, long, long>;

VoxelIndex IndexOf(const Eigen::Vector3d& p, double res) {
  return {std::lround(std::floor(p.x() / res)), std::lround(std::floor(p.y() / res)),
          std::lround(std::floor(p.z() / res))};
}

/// A plate one voxel thick facing a sensor on the −x side: voxels ix = plate_ix, iy, iz ∈ [−half, half).
struct Plate {
  long ix;
  long half;
  std::set<VoxelIndex> Voxels() const {
    std::set<VoxelIndex> out;
    for (long iy = -half; iy < half; ++iy) {
      for (long iz = -half; iz < half; ++iz) out.insert({ix, iy, iz});
    }
    return out;
  }
};

/// Hits on the plate's front face (a quarter voxel behind it), 3 × 3 per voxel face, so every plate voxel is hit.
std::vector<Eigen::Vector3d> ScanOfPlate(const Plate& plate, double res) {
  std::vector<Eigen::Vector3d> hits;
  const double x = (plate.ix + 0.25) * res;
  for (long iy = -plate.half; iy < plate.half; ++iy) {
    for (long iz = -plate.half; iz < plate.half; ++iz) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) hits.emplace_back(x, (iy + (a + 0.5) / 3.0) * res, (iz + (b + 0.5) / 3.0) * res);
      }
    }
  }
  return hits;
}

void ExpectPlateMapped(double res) {
  const Plate plate{static_cast<long>(std::lround(1.0 / res)), static_cast<long>(std::lround(0.1 / res))};
  OccupancyMap map(res);
  const Eigen::Vector3d origin(0.5 * res, 0.5 * res, 0.5 * res);  // a voxel centre, 1 m in front of the plate
  const std::vector<Eigen::Vector3d> hits = ScanOfPlate(plate, res);
  map.InsertScan(origin, hits, -1.0);

  std::set<VoxelIndex> occupied;
  for (const Eigen::Vector3d& c : map.OccupiedVoxelCentres()) occupied.insert(IndexOf(c, res));
  EXPECT_EQ(occupied, plate.Voxels()) << "res " << res;
  EXPECT_EQ(map.OccupiedVoxelCount(), plate.Voxels().size());

  // the carved space: every point of every ray short of the voxel before the plate is free
  int free_checked = 0;
  for (std::size_t i = 0; i < hits.size(); i += 7) {
    const Eigen::Vector3d d = hits[i] - origin;
    const double t_end = ((plate.ix - 1) * res - origin.x()) / d.x();  // where the ray enters voxel ix − 1
    for (double t = 0.0; t < t_end; t += 0.013) {
      EXPECT_EQ(map.Query(origin + t * d), Occupancy::kFree) << "t " << t;
      ++free_checked;
    }
    // behind the plate the ray never went: unknown
    EXPECT_EQ(map.Query(origin + d * ((plate.ix + 2) * res - origin.x()) / d.x()), Occupancy::kUnknown);
  }
  EXPECT_GT(free_checked, 1000);
  // off the cone of rays: unknown
  EXPECT_EQ(map.Query(Eigen::Vector3d(0.5, 0.6, 0.0)), Occupancy::kUnknown);
  EXPECT_EQ(map.Query(Eigen::Vector3d(-0.3, 0.0, 0.0)), Occupancy::kUnknown);
}

TEST(ManipOccupancyMap, SyntheticScanOccupiesExactlyThePlateAndCarvesTheRays2cm) { ExpectPlateMapped(0.02); }
TEST(ManipOccupancyMap, SyntheticScanOccupiesExactlyThePlateAndCarvesTheRays5cm) { ExpectPlateMapped(0.05); }

TEST(ManipOccupancyMap, HitsBeyondTheMaximumRangeOnlyCarve) {
  OccupancyMap map(0.02);
  const Eigen::Vector3d origin(0.01, 0.01, 0.01);
  map.InsertScan(origin, {Eigen::Vector3d(2.01, 0.01, 0.01)}, 1.0);
  EXPECT_EQ(map.OccupiedVoxelCount(), 0u);
  EXPECT_EQ(map.Query(Eigen::Vector3d(0.51, 0.01, 0.01)), Occupancy::kFree);
  EXPECT_EQ(map.Query(Eigen::Vector3d(2.01, 0.01, 0.01)), Occupancy::kUnknown);
  // 1 m at 2 cm: the 50 voxels from the origin's to the range's (the last one reached by the ray end)
  EXPECT_NEAR(static_cast<double>(map.FreeVoxelCount()), 50.0, 1.0);
}

TEST(ManipOccupancyMap, SnapshotReadsUnknownAsOccupiedOnlyInsideTheWorkspace) {
  OccupancyMap map(0.05);
  const Eigen::Vector3d origin(0.025, 0.025, 0.025);
  map.InsertScan(origin, {Eigen::Vector3d(0.525, 0.025, 0.025)}, -1.0);  // 10 free voxels, then a hit
  // bounds inside voxels (not on their faces): x covers voxels −4 … 15, y and z −4 … 3
  const Eigen::AlignedBox3d workspace(Eigen::Vector3d(-0.19, -0.19, -0.19), Eigen::Vector3d(0.79, 0.19, 0.19));
  auto read = [](const octomap::OcTree& tree, const Eigen::Vector3d& p) {
    const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
    return node == nullptr ? Occupancy::kUnknown : tree.isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
  };
  const auto as_free = map.Snapshot(UnknownSpace::kFree, workspace);
  const auto as_occupied = map.Snapshot(UnknownSpace::kOccupied, workspace);
  const Eigen::Vector3d seen_free(0.275, 0.025, 0.025), hit(0.525, 0.025, 0.025), unseen_inside(0.3, 0.1, 0.1),
      unseen_outside(1.5, 0.0, 0.0);
  EXPECT_EQ(read(*as_free, seen_free), Occupancy::kFree);
  EXPECT_EQ(read(*as_free, unseen_inside), Occupancy::kUnknown);
  EXPECT_EQ(read(*as_occupied, seen_free), Occupancy::kFree);
  EXPECT_EQ(read(*as_occupied, hit), Occupancy::kOccupied);
  EXPECT_EQ(read(*as_occupied, unseen_inside), Occupancy::kOccupied);
  EXPECT_EQ(read(*as_occupied, unseen_outside), Occupancy::kUnknown);
  // every voxel of the workspace box is known in the occupied snapshot: 20 × 8 × 8 at 5 cm
  std::size_t known = 0;
  for (auto it = as_occupied->begin_leafs(); it != as_occupied->end_leafs(); ++it) {
    const long n = std::lround(it.getSize() / 0.05);
    known += static_cast<std::size_t>(n * n * n);
  }
  EXPECT_EQ(known, 20u * 8u * 8u);
  // the map itself is unchanged by the snapshots
  EXPECT_EQ(map.Query(unseen_inside), Occupancy::kUnknown);
}

// Presumed-occupied voxels (guarded motion): an unknown one becomes occupied in the snapshot, an observed free one
// stays free; UnknownVoxelsWhere lists exactly the unknown voxels of a box; the map itself is unchanged.
TEST(ManipOccupancyMap, PresumedVoxelsAreOccupiedInTheSnapshotOnlyWhereUnknown) {
  OccupancyMap map(0.05);
  map.InsertScan(Eigen::Vector3d(0.025, 0.025, 0.025), {Eigen::Vector3d(0.525, 0.025, 0.025)}, -1.0);
  const Eigen::Vector3d seen_free(0.275, 0.025, 0.025), unseen(0.275, 0.125, 0.025);
  const auto snapshot = map.Snapshot(UnknownSpace::kFree, {}, {seen_free, unseen});
  const octomap::OcTreeNode* a = snapshot->search(seen_free.x(), seen_free.y(), seen_free.z());
  const octomap::OcTreeNode* b = snapshot->search(unseen.x(), unseen.y(), unseen.z());
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_FALSE(snapshot->isNodeOccupied(a));
  EXPECT_TRUE(snapshot->isNodeOccupied(b));
  EXPECT_EQ(map.Query(unseen), Occupancy::kUnknown);
  // the row y, z ∈ voxel 0, x ∈ voxels 0 … 11: voxels 0 … 9 carved, 10 hit, 11 unknown
  const Eigen::AlignedBox3d row(Eigen::Vector3d(0.01, 0.01, 0.01), Eigen::Vector3d(0.59, 0.04, 0.04));
  const std::vector<Eigen::Vector3d> unknown = map.UnknownVoxelsWhere(row, [](const Eigen::Vector3d&) { return true; });
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_LT((unknown[0] - Eigen::Vector3d(0.575, 0.025, 0.025)).norm(), 1e-6);
  EXPECT_TRUE(map.UnknownVoxelsWhere(row, [](const Eigen::Vector3d& c) { return c.x() < 0.55; }).empty());
}

}  // namespace
}  // namespace seatwin::manip
