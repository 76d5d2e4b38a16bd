// manip/arm_scene: the arm's links posed in the rendered world from its joints, the scanner's pose through gantry
// and pan-and-tilt, and the arm's own returns removed before they reach the map (issue 21).
#include <gtest/gtest.h>

#include <vector>

#include "manip/arm_scene.h"
#include "manip/collision.h"
#include "manip/occupancy_map.h"
#include "scenes/mesh_builders.h"
#include "sim/rng.h"

namespace seatwin::manip {
namespace {

// a z-up tank frame W: the floor at z = 0, the gantry base 2 m above it
Eigen::Isometry3d BaseInTank() { return Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 2.0)); }
const Eigen::Vector3d kBoxCentre(1.6, 1.0, 0.15);  // a 0.3 m cube on the floor

scenes::Scene Tank() {
  scenes::Scene scene;
  scene.objects.push_back({"floor", 0, {}});
  scenes::AppendMesh(&scene.objects.back().mesh, scenes::MakeBox(Eigen::Vector3d(6, 4, 0.02)),
                     Eigen::Isometry3d(Eigen::Translation3d(2.0, 1.5, -0.01)));
  scene.objects.push_back({"box", 0, {}});
  scenes::AppendMesh(&scene.objects.back().mesh, scenes::MakeBox(Eigen::Vector3d::Constant(0.3)),
                     Eigen::Isometry3d(Eigen::Translation3d(kBoxCentre)));
  return scene;
}

struct Rig {
  ArmKinematics arm{LoadUrdfChain(ModelDirectory() + "/gantry_arm.urdf", "world", "tool_link")};
  ArmKinematics pan_tilt{LoadUrdfChain(ModelDirectory() + "/pan_tilt.urdf", "head", "scanner_optical")};
  ArmScene scene{Tank(), arm, BaseInTank()};
};

JointVector Hanging(double x, double y) {
  JointVector q = JointVector::Zero(8);
  q(0) = x;
  q(1) = y;
  return q;
}

TEST(ManipArmScene, TheToolInstanceSitsWhereTheKinematicsPutTheTool) {
  Rig rig;
  sim::Rng rng(6, sim::StreamId("manip.arm_scene"), 0);
  const int tool_object = rig.scene.first_arm_object() + 5;  // head, shoulder, upper arm, forearm, wrist, tool
  for (int trial = 0; trial < 10; ++trial) {
    JointVector q = Hanging(rng.Uniform(0.5, 3.0), rng.Uniform(0.5, 2.0));
    for (int i = 2; i < 8; ++i) q(i) = rng.Uniform(-0.3, 0.3);
    rig.scene.SetJoints(q);
    const Eigen::Isometry3d X_WT = BaseInTank() * rig.arm.ForwardKinematics(q);
    // from 0.3 m beyond the tip along the approach axis z_T, back towards the tool: the tool cylinder's cap is
    // 0.01 m behind the tip
    render::Ray ray;
    ray.origin_W = X_WT * Eigen::Vector3d(0, 0, 0.3);
    ray.dir_W = -X_WT.linear().col(2);
    const render::Hit hit = rig.scene.scene().Intersect(ray);
    ASSERT_TRUE(hit.valid) << trial;
    EXPECT_EQ(hit.object_id, tool_object) << trial;
    EXPECT_NEAR(hit.distance_m, 0.31, 1e-5) << trial;
  }
}

TEST(ManipArmScene, ScannerPoseComposesGantryHeadAndPanTilt) {
  Rig rig;
  const Eigen::Isometry3d X_WO = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), Hanging(1.0, 0.5),
                                             Eigen::Vector2d::Zero());
  EXPECT_LT((X_WO.translation() - Eigen::Vector3d(1.25, 0.5, 2.0 - 0.23)).norm(), 1e-12);
  EXPECT_LT((X_WO.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);  // looking down
}

TEST(ManipArmScene, TheScanMapsTheBoxAndTheArmsOwnReturnsAreRemoved) {
  Rig rig;
  const JointVector q = Hanging(1.0, 1.0);
  rig.scene.SetJoints(q);
  const Eigen::Isometry3d X_WO = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), q, Eigen::Vector2d(0.0, -0.212));
  ScanPattern pattern;
  pattern.rows = pattern.cols = 64;
  const std::vector<render::Hit> hits = Scan(rig.scene.scene(), X_WO, pattern);
  int arm_hits = 0;
  for (const render::Hit& h : hits) arm_hits += h.object_id >= rig.scene.first_arm_object();
  ASSERT_GT(arm_hits, 10);  // the scanner sees the arm hanging beside it
  const std::vector<Eigen::Vector3d> kept = RemoveArmPoints(hits, rig.arm, BaseInTank(), q, 0.005);
  EXPECT_EQ(kept.size(), hits.size() - arm_hits);  // exactly the arm's returns go (the tessellation is inside)

  OccupancyMap filtered(0.02), raw(0.02);
  filtered.InsertScan(X_WO.translation(), kept, pattern.max_range_m);
  std::vector<Eigen::Vector3d> all;
  for (const render::Hit& h : hits) all.push_back(h.point_W);
  raw.InsertScan(X_WO.translation(), all, pattern.max_range_m);
  // the box's top and near side are mapped: occupied voxels within one voxel of the box
  const Eigen::AlignedBox3d box_grown(kBoxCentre - Eigen::Vector3d::Constant(0.17),
                                      kBoxCentre + Eigen::Vector3d::Constant(0.17));
  int box_voxels = 0;
  for (const Eigen::Vector3d& c : filtered.OccupiedVoxelCentres()) box_voxels += box_grown.contains(c);
  EXPECT_GT(box_voxels, 50);
  auto arm_voxels = [&](const OccupancyMap& map) {
    const std::vector<Eigen::Isometry3d> X_BL = rig.arm.SegmentPoses(q);
    int n = 0;
    for (const Eigen::Vector3d& c : map.OccupiedVoxelCentres()) {
      for (const LinkShape& shape : rig.arm.model().shapes) {
        n += InsideShape(shape, BaseInTank() * X_BL[shape.segment] * shape.X_LS, c, 0.02);
      }
    }
    return n;
  };
  EXPECT_GT(arm_voxels(raw), 0);  // unfiltered, the arm would map itself as an obstacle
  EXPECT_EQ(arm_voxels(filtered), 0);
}

// the initial pan-and-tilt sweep of both tests: 8 pans × tilt −0.6 … 0.6 rad (±0.6 rad of view: the sweep sees
// 1.2 rad off vertical), each scan inserted with the arm's own points removed; returns the points inserted
std::size_t PanTiltSweep(Rig& rig, const JointVector& q, const ScanPattern& pattern, OccupancyMap* map) {
  std::size_t inserted = 0;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector2d q_pt(-2.8 + 0.8 * i, -0.6 + 0.6 * j);
      const Eigen::Isometry3d X_WO = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), q, q_pt);
      inserted += MapScan(*map, rig.scene.scene(), X_WO, pattern, rig.arm, BaseInTank(), q, 0.005);
    }
  }
  return inserted;
}

// With unknown = occupied the run begins with a pan-and-tilt sweep: after it, the arm's own volume (cleared by
// its model: the scanner never sees inside or behind the arm) and the swept space around it are known free, so
// the arm where it stands is collision-free, while the unseen rest of the workspace still blocks it.
TEST(ManipArmScene, APanTiltSweepMakesTheArmsSurroundingsKnown) {
  Rig rig;
  const JointVector q = Hanging(1.0, 1.0);
  rig.scene.SetJoints(q);
  OccupancyMap map(0.05);
  ScanPattern pattern;
  pattern.rows = pattern.cols = 24;
  EXPECT_GT(PanTiltSweep(rig, q, pattern, &map), 10000u);
  // the tank below the scanner (z 1.77 m: the shoulder and head above it are never seen and are left out)
  const Eigen::AlignedBox3d workspace(Eigen::Vector3d(0.01, 0.01, 0.06), Eigen::Vector3d(3.49, 1.99, 1.69));
  ArmCollisionChecker checker(rig.arm, BaseInTank());
  checker.SetObstacles(map.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_FALSE(checker.Check(q).any());
  // without clearing the arm's volume its own unseen inside would be an obstacle
  OccupancyMap uncleared(0.05);
  for (int j = 0; j < 5; ++j) {
    const Eigen::Isometry3d X_WO = ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), q,
                                               Eigen::Vector2d(0.0, -1.2 + 0.6 * j));
    uncleared.InsertScan(X_WO.translation(),
                         RemoveArmPoints(Scan(rig.scene.scene(), X_WO, pattern), rig.arm, BaseInTank(), q, 0.005),
                         pattern.max_range_m);
  }
  checker.SetObstacles(uncleared.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_TRUE(checker.Check(q).map);
  // 0.3 m along x the arm stands in swept space (below the scanner): free; 2.2 m along x its upper arm would
  // stand more than 1.2 rad off the scanner's vertical, never seen: blocked when unknown is occupied only
  checker.SetObstacles(map.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_FALSE(checker.Check(Hanging(1.3, 1.0)).map);
  EXPECT_TRUE(checker.Check(Hanging(3.2, 1.0)).map);
  checker.SetObstacles(map.Snapshot(UnknownSpace::kFree, workspace));
  EXPECT_FALSE(checker.Check(Hanging(3.2, 1.0)).map);
  EXPECT_FALSE(checker.Check(q).map);
}

// The planner's arm is padded against the map; with unknown = occupied the unknown shell the arm hides round
// itself (behind it from the scanner) then blocks the arm where it stands, so no plan can start: the episode's
// snapshot leaves that shell (UnknownNearArm, padding + one voxel) free, and only it: the unseen workspace 2.2 m on
// still blocks, and a pose 0.3 m on (swept space) stays free.
TEST(ManipArmScene, TheUnknownShellTheArmHidesIsFreeForThePaddedArmWhereItStands) {
  Rig rig;
  const JointVector q = Hanging(1.0, 1.0);
  rig.scene.SetJoints(q);
  OccupancyMap map(0.05);
  ScanPattern pattern;
  pattern.rows = pattern.cols = 24;
  PanTiltSweep(rig, q, pattern, &map);
  const Eigen::AlignedBox3d workspace(Eigen::Vector3d(0.01, 0.01, 0.06), Eigen::Vector3d(3.49, 1.99, 1.69));
  const double padding_m = 0.05;
  ArmCollisionChecker padded(rig.arm, BaseInTank(), CollisionOptions{.padding_m = padding_m});
  padded.SetObstacles(map.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_TRUE(padded.Check(q).map);  // the hidden shell, read as occupied, meets the padded arm
  const std::vector<Eigen::Vector3d> shell = UnknownNearArm(map, rig.arm, BaseInTank(), q, padding_m + 0.05);
  EXPECT_GT(shell.size(), 0u);
  for (const Eigen::Vector3d& c : shell) EXPECT_EQ(map.Query(c), Occupancy::kUnknown);
  padded.SetObstacles(map.Snapshot(UnknownSpace::kOccupied, workspace, {}, shell));
  EXPECT_FALSE(padded.Check(q).any());
  EXPECT_FALSE(padded.Check(Hanging(1.3, 1.0)).map);
  EXPECT_TRUE(padded.Check(Hanging(3.2, 1.0)).map);
}

}  // namespace
}  // namespace seatwin::manip
