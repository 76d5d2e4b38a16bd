// The episode's cost cuts give the answers of the plain code (issue 21, docs/manipulation.md §7.3): the voxel loops
// over a posed link scan its tight box (ShapeScanBox) instead of the loose cube and accept the same voxels in the
// same order; SetFreeWhere updates only the inner nodes above what it set and leaves the tree node for node as
// OctoMap's whole-tree update does; a scanner loop sharing a prebuilt triangulator maps what one building its own does.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <vector>

#include <octomap/OcTree.h>

#include "manip/arm_scene.h"
#include "manip/episode.h"
#include "manip/occupancy_map.h"
#include "manip/scanner_loop.h"
#include "scenes/mesh_builders.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/rng.h"
#include "tests/manip/tank_rig.h"

namespace seatwin::manip {
namespace {

struct Rig : TankRig {
  std::vector<WorldShape> world;
  Rig() {
    world = TankShapes(Eigen::Vector3d(4.5, 3.5, 2.0), 0.1);
    WorldShape box;
    box.kind = ShapeKind::kBox;
    box.size = Eigen::Vector3d(0.3, 0.3, 0.7);
    box.X_LS = Eigen::Isometry3d(Eigen::Translation3d(2.1, 1.1, 0.35));
    WorldShape cup = box;
    cup.kind = ShapeKind::kCylinder;
    cup.size = Eigen::Vector3d(0.1, 0.1, 0.7);
    cup.X_LS = Eigen::Isometry3d(Eigen::Translation3d(2.65, 1.9, 0.35));
    WorldShape sphere = box;
    sphere.kind = ShapeKind::kSphere;
    sphere.size = Eigen::Vector3d::Constant(0.3);
    sphere.X_LS = Eigen::Isometry3d(Eigen::Translation3d(1.55, 1.8, 0.3));
    world.insert(world.end(), {box, cup, sphere});
  }
  JointVector RandomQ(sim::Rng* rng) const {
    JointVector q(8);
    const JointVector lo = arm.LowerLimits(), hi = arm.UpperLimits();
    for (int i = 0; i < 8; ++i) q(i) = rng->Uniform(lo(i), hi(i));
    return q;
  }
};

// a map partly observed: scans of the true world from a few scanner poses (the stand-in pattern)
OccupancyMap ScannedMap(const Rig& rig, double resolution_m) {
  ArmScene scene(WorldScene(rig.world, 5, 16), rig.arm, BaseInTank());
  OccupancyMap map(resolution_m);
  ScanPattern pattern;
  pattern.rows = pattern.cols = 24;
  for (int i = 0; i < 4; ++i) {
    JointVector q = JointVector::Zero(8);
    q(0) = 0.8 + 0.7 * i;
    q(1) = 0.6 + 0.3 * i;
    scene.SetJoints(q);
    const Eigen::Isometry3d X_WO = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), q,
                                               Eigen::Vector2d(0.5 * i, -0.4 + 0.25 * i));
    MapScan(map, scene.scene(), X_WO, pattern, rig.arm, BaseInTank(), q, 0.03);
  }
  return map;
}

// the cube the voxel loops scanned before ShapeScanBox
Eigen::AlignedBox3d OldCube(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m) {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(shape.size.norm() + margin_m);
  return Eigen::AlignedBox3d(X_WS.translation() - r, X_WS.translation() + r);
}

TEST(ManipEpisodeCost, TheTightScanBoxAcceptsTheSameVoxelsInTheSameOrder) {
  const Rig rig;
  const OccupancyMap map = ScannedMap(rig, 0.04);
  // the guard's clip box: below the scanner, as the episode's unknown box
  const Eigen::AlignedBox3d clip(Eigen::Vector3d(0.0, 0.0, -0.04), Eigen::Vector3d(4.5, 3.5, 0.82));
  sim::Rng rng(3, sim::StreamId("manip.episode_cost"), 0);
  std::size_t accepted = 0, tested_old = 0, tested_new = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const JointVector q = rig.RandomQ(&rng);
    const std::vector<Eigen::Isometry3d> X_BL = rig.arm.SegmentPoses(q);
    for (const LinkShape& shape : rig.arm.model().shapes) {
      const Eigen::Isometry3d X_WS = BaseInTank() * X_BL[shape.segment] * shape.X_LS;
      for (const double margin_m : {0.0, 0.0348, 0.09}) {
        std::size_t n_old = 0, n_new = 0;
        const auto old_inside = [&](const Eigen::Vector3d& c) {
          ++n_old;
          return InsideShape(shape, X_WS, c, margin_m);
        };
        const ShapeTest test(shape, X_WS, margin_m);
        const auto new_inside = [&](const Eigen::Vector3d& c) {
          ++n_new;
          return test(c);
        };
        const std::vector<Eigen::Vector3d> a = map.UnknownVoxelsWhere(OldCube(shape, X_WS, margin_m), old_inside);
        const std::vector<Eigen::Vector3d> b = map.UnknownVoxelsWhere(ShapeScanBox(shape, X_WS, margin_m), new_inside);
        ASSERT_EQ(a, b) << trial << " " << shape.link << " " << margin_m;
        const std::vector<Eigen::Vector3d> c = map.UnknownVoxelsWhere(OldCube(shape, X_WS, margin_m).intersection(clip),
                                                                      old_inside);
        const std::vector<Eigen::Vector3d> d = map.UnknownVoxelsWhere(ShapeScanBox(shape, X_WS, margin_m, clip),
                                                                      new_inside);
        ASSERT_EQ(c, d) << trial << " " << shape.link << " " << margin_m << " clipped";
        accepted += a.size() + c.size();
        tested_old += n_old;
        tested_new += n_new;
      }
    }
  }
  EXPECT_GT(accepted, 1000u);  // the comparison is not vacuous
  EXPECT_LT(3 * tested_new, tested_old);
  std::printf("figure: %zu voxels accepted; centres tested %zu (cube) vs %zu (tight box)\n", accepted, tested_old,
              tested_new);
}

// every node (leaf and inner, in the tree's order) has the same key, depth and log-odds
void ExpectSameTree(const octomap::OcTree& a, const octomap::OcTree& b) {
  ASSERT_EQ(a.size(), b.size());
  auto ia = a.begin_tree(), ib = b.begin_tree();
  std::size_t n = 0;
  for (; ia != a.end_tree() && ib != b.end_tree(); ++ia, ++ib, ++n) {
    ASSERT_EQ(ia.getKey(), ib.getKey()) << n;
    ASSERT_EQ(ia.getDepth(), ib.getDepth()) << n;
    ASSERT_EQ(ia->getLogOdds(), ib->getLogOdds()) << n;
  }
  EXPECT_TRUE(ia == a.end_tree() && ib == b.end_tree());
}

TEST(ManipEpisodeCost, ClearingTheArmUpdatesTheTreeAsAWholeTreeUpdateWould) {
  const Rig rig;
  OccupancyMap map = ScannedMap(rig, 0.04);
  sim::Rng rng(4, sim::StreamId("manip.episode_cost"), 0);
  std::size_t set = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const JointVector q = rig.RandomQ(&rng);
    set += ClearArmVolume(map, rig.arm, BaseInTank(), q);
    const std::shared_ptr<const octomap::OcTree> tree = map.Snapshot(UnknownSpace::kFree, Eigen::AlignedBox3d());
    octomap::OcTree whole(*tree);
    whole.updateInnerOccupancy();  // what SetFreeWhere did before
    ExpectSameTree(*tree, whole);
  }
  EXPECT_GT(set, 500u);
}

// The bench builds the scanner's triangulator (its sheets' calibration, a constant of the scanner) once and shares it
// between the episodes' scanner loops: a loop given a shared one (already used by another loop) maps exactly what a
// loop building its own does.
TEST(ManipEpisodeCost, ASharedTriangulatorMapsWhatAnOwnOneDoes) {
  const Rig rig;
  ArmScene scene(WorldScene(rig.world, 5, 16), rig.arm, BaseInTank());
  JointVector q(8);
  q << 1.2, 0.8184, 0.0395, 0.5586, -1.1264, 0.0025, 0.5937, 0.0096;  // before the box, looking at it
  const Eigen::Vector2d q_pt(0.4277, -0.1942);
  const auto state_at = [&](double) {
    ScannerState x;
    x.q_arm = q;
    x.X_WO_true = x.X_WO_belief = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), q, q_pt);
    return x;
  };
  ScannerLoopConfig config;
  config.laser = sensors::laser::BinnedScannerConfig(8, 128, 100, 50.0);  // the bench's --fast scanner
  config.min_range_m = 0.6;
  config.near_min_peak_dn = 230.0;
  const auto scan = [&](ScannerLoop& loop, OccupancyMap* map) {
    return loop.ScanUntil(0.3, state_at, &scene, map, rig.arm, BaseInTank());
  };
  const std::shared_ptr<const optics::StripeTriangulator> shared = ScannerLoop::MakeTriangulator(config,
                                                                                                 "test.scanner");
  OccupancyMap first(0.04), own_map(0.04), shared_map(0.04);
  ScannerLoop before(config, 2, "test.scanner", shared);
  scan(before, &first);
  ScannerLoop own(config, 1, "test.scanner"), with_shared(config, 1, "test.scanner", shared);
  const ScanBatchStats a = scan(own, &own_map), b = scan(with_shared, &shared_map);
  EXPECT_EQ(a.images, b.images);
  EXPECT_EQ(a.detections, b.detections);
  EXPECT_EQ(a.inserted, b.inserted);
  EXPECT_GT(a.inserted, 100u);
  EXPECT_EQ(own_map.OccupiedVoxelCentres(), shared_map.OccupiedVoxelCentres());
  EXPECT_EQ(own_map.FreeVoxelCount(), shared_map.FreeVoxelCount());
}

}  // namespace
}  // namespace seatwin::manip
