// manip/episode, manip/posed_ray_scene, manip/collision (TrueWorldChecker): the pieces of the manipulator scenario
// (issue 21) with closed forms; the episode end to end is the CTest scenario.manipulator_unknown_obstacles_short.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "manip/arm_scene.h"
#include "manip/collision.h"
#include "manip/episode.h"
#include "manip/posed_ray_scene.h"
#include "manip/scanner_loop.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/rng.h"
#include "tests/manip/tank_rig.h"

namespace seatwin::manip {
namespace {

using Rig = TankRig;

WorldShape Sphere(const Eigen::Vector3d& centre_W, double radius_m) {
  WorldShape s;
  s.link = "sphere";
  s.kind = ShapeKind::kSphere;
  s.size = Eigen::Vector3d::Constant(radius_m);
  s.X_LS = Eigen::Isometry3d(Eigen::Translation3d(centre_W));
  return s;
}

JointVector Hanging(double x, double y) {
  JointVector q = JointVector::Zero(8);
  q(0) = x;
  q(1) = y;
  return q;
}

// The RayScene view answers every ray as the posed scene (ids, distance) and its materials are indexed as the
// posed scene numbers them: an arm hit's material is the arm's, a floor hit's the tank's.
TEST(ManipPosedRayScene, AnswersAsThePosedSceneWithItsMaterialsIndexed) {
  Rig rig;
  const std::vector<WorldShape> world = TankShapes(Eigen::Vector3d(4.5, 3.5, 2.0), 0.1);
  ArmScene scene(WorldScene(world, world.size(), 16), rig.arm, BaseInTank());
  sim::Rng rng(3, sim::StreamId("manip.episode_test"), 0);
  JointVector q = Hanging(1.0, 1.0);
  q(3) = 0.6;
  q(4) = -1.2;
  scene.SetJoints(q);
  const render::RayScene& view = scene.ray_scene();
  int arm_hits = 0, tank_hits = 0;
  for (int i = 0; i < 400; ++i) {
    render::Ray ray;
    ray.origin_W = Eigen::Vector3d(1.3 + rng.Uniform(-0.1, 0.1), 1.35 + rng.Uniform(-0.1, 0.1), 1.4);
    ray.dir_W = Eigen::Vector3d(rng.Uniform(-0.4, 0.4), rng.Uniform(-0.4, 0.4), -1.0).normalized();
    const render::Hit a = scene.scene().Intersect(ray), b = view.Intersect(ray);
    ASSERT_EQ(a.valid, b.valid);
    if (!a.valid) continue;
    EXPECT_EQ(a.object_id, b.object_id);
    EXPECT_EQ(a.distance_m, b.distance_m);
    const std::string& material = view.scene().materials.at(static_cast<std::size_t>(b.material_id)).name;
    if (b.object_id >= scene.first_arm_object()) {
      EXPECT_EQ(material, "arm");
      ++arm_hits;
    } else {
      EXPECT_EQ(material, "tank");
      ++tank_hits;
    }
  }
  EXPECT_GT(arm_hits, 10);
  EXPECT_GT(tank_hits, 10);
}

// The arm hanging straight (every joint 0) has its tool cylinder's axis vertical; a sphere right below it is at
// the gap between the cylinder's lower cap and the sphere (closed form), and in contact once they overlap.
TEST(ManipTrueWorld, DistanceAndContactAgainstAClosedForm) {
  Rig rig;
  const JointVector q = Hanging(1.0, 1.0);
  const ArmCollisionChecker poses(rig.arm, BaseInTank());
  const std::vector<Eigen::Isometry3d> X_WS = poses.ShapePoses(q);
  const LinkShape& tool = rig.arm.model().shapes.back();
  ASSERT_EQ(tool.kind, ShapeKind::kCylinder);
  const Eigen::Vector3d cap_W = X_WS.back() * Eigen::Vector3d(0, 0, tool.size.z() / 2);  // the lower cap (T's z down)
  const Eigen::Vector3d cap_low_W = X_WS.back() * Eigen::Vector3d(0, 0, -tool.size.z() / 2);
  const Eigen::Vector3d bottom_W = cap_W.z() < cap_low_W.z() ? cap_W : cap_low_W;
  for (const double gap : {0.2, 0.05, 0.01}) {
    const TrueWorldChecker truth(rig.arm, BaseInTank(), {Sphere(bottom_W - Eigen::Vector3d(0, 0, 0.1 + gap), 0.1)});
    const TrueContact c = truth.Check(q);
    EXPECT_EQ(c.contacts, 0) << gap;
    EXPECT_NEAR(c.min_distance_m, gap, 1e-6) << gap;
  }
  const TrueWorldChecker touching(rig.arm, BaseInTank(), {Sphere(bottom_W - Eigen::Vector3d(0, 0, 0.09), 0.1)});
  EXPECT_EQ(touching.Check(q).contacts, 1);
  EXPECT_EQ(touching.Check(q).min_distance_m, 0.0);
}

// ScoreMap against a hand count: a 1 m box volume at 0.1 m holds 1000 voxels; a scan straight down onto the floor
// marks its hit voxels (z ∈ [0, 0.1), meeting the floor's top face z = 0: truly solid) occupied and the voxels its rays
// cross free; one false return in the open is the one wrong voxel.
TEST(ManipEpisodeWorld, MapScoreCountsRightWrongAndUnknownVoxels) {
  OccupancyMap map(0.1);
  std::vector<Eigen::Vector3d> hits;
  for (int i = 1; i < 9; ++i) hits.emplace_back(0.05 + 0.1 * i, 0.55, 0.0);  // a row of the floor, z = 0
  hits.emplace_back(0.35, 0.75, 0.55);                                       // a false return in free space
  map.InsertScan(Eigen::Vector3d(0.55, 0.55, 0.95), hits, 0.0);
  const std::vector<WorldShape> world = TankShapes(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1);
  const MapScore s = ScoreMap(
      map, world, Eigen::AlignedBox3d(Eigen::Vector3d(0.01, 0.01, 0.01), Eigen::Vector3d(0.99, 0.99, 0.99)));
  EXPECT_EQ(s.right + s.wrong + s.unknown, 1000u);
  EXPECT_EQ(s.occupied_in_free, 1u);  // the false return
  EXPECT_EQ(s.free_in_solid, 0u);
  EXPECT_EQ(s.wrong, 1u);
  std::size_t floor_occupied = 0;
  for (int i = 1; i < 9; ++i) {
    floor_occupied += map.Query(Eigen::Vector3d(0.05 + 0.1 * i, 0.55, 0.05)) == Occupancy::kOccupied;
  }
  EXPECT_EQ(floor_occupied, 8u);
  EXPECT_EQ(map.OccupiedVoxelCount(), 9u);
  EXPECT_EQ(s.right + s.wrong, map.OccupiedVoxelCount() + map.FreeVoxelCount());  // every observed voxel is inside
  EXPECT_GT(s.right, 20u);  // the floor's eight and the carved ones above them
}

// The model-based filter keeps a point 10 cm off the arm and drops one on its forearm's surface.
TEST(ManipScannerLoop, RemoveArmPointsDropsTheArmsOwnPointsOnly) {
  Rig rig;
  const JointVector q = Hanging(1.0, 1.0);
  const ArmCollisionChecker poses(rig.arm, BaseInTank());
  const std::vector<Eigen::Isometry3d> X_WS = poses.ShapePoses(q);
  const LinkShape& forearm = rig.arm.model().shapes[3];
  ASSERT_EQ(forearm.kind, ShapeKind::kCylinder);
  const Eigen::Vector3d on_W = X_WS[3] * Eigen::Vector3d(forearm.size.x(), 0, 0);
  const Eigen::Vector3d off_W = X_WS[3] * Eigen::Vector3d(forearm.size.x() + 0.1, 0, 0);
  const std::vector<Eigen::Vector3d> kept = RemoveArmPoints({on_W, off_W}, rig.arm, BaseInTank(), q, 0.03);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0], off_W);
}

// Joint readings (ReadJoints with EncoderSigmas): a scanned point r = 1.2 m along the optical axis placed from
// the joints as read scatters with the first-order covariance  Σ_p = J Σ_q Jᵀ  (J = ∂p/∂(q_arm, q_pan_tilt),
// central differences; Σ_q = diag σ², σ = 1e-4 m on the two gantry joints, 2e-4 rad on the revolute ones):
// the Monte Carlo of the readings (4000 draws) against trace(Σ_p) within 6 % (the sample trace's relative
// 1σ is ≈ √(2/N_eff) ≈ 3 %), and the mean within 4σ of the true point.
TEST(ManipScannerLoop, JointReadingNoisePlacesPointsWithTheFirstOrderCovariance) {
  Rig rig;
  const JointVector s_arm = EncoderSigmas(rig.arm, 1e-4, 2e-4), s_pt = EncoderSigmas(rig.pan_tilt, 1e-4, 2e-4);
  ASSERT_EQ(s_arm.size(), 8);
  EXPECT_EQ(s_arm(0), 1e-4);  // gantry x, y: prismatic
  EXPECT_EQ(s_arm(1), 1e-4);
  for (int j = 2; j < 8; ++j) EXPECT_EQ(s_arm(j), 2e-4) << j;
  EXPECT_EQ(s_pt, Eigen::Vector2d(2e-4, 2e-4));
  JointVector q = Hanging(1.2, 1.1);
  q.tail<6>() << 0.3, 0.6, -1.2, 0.1, 0.6, -0.2;
  const Eigen::Vector2d q_pt(0.4, 0.7);
  const auto point = [&](const JointVector& qa, const JointVector& qp) {
    return Eigen::Vector3d(ScannerPose(rig.arm, rig.pan_tilt, BaseInTank(), qa, qp) * Eigen::Vector3d(0, 0, 1.2));
  };
  Eigen::Matrix<double, 3, 10> J;
  for (int j = 0; j < 10; ++j) {
    JointVector a = q, b = q;
    Eigen::Vector2d pa = q_pt, pb = q_pt;
    if (j < 8)
      a(j) += 1e-6, b(j) -= 1e-6;
    else
      pa(j - 8) += 1e-6, pb(j - 8) -= 1e-6;
    J.col(j) = (point(a, pa) - point(b, pb)) / 2e-6;
  }
  Eigen::Matrix<double, 10, 1> var;
  var << s_arm.array().square(), s_pt.array().square();
  const double trace_predicted = (J * var.asDiagonal() * J.transpose()).trace();
  const Eigen::Vector3d p_true = point(q, q_pt);
  const int n = 4000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    sim::Rng rng(7, sim::StreamId("manip.encoders"), static_cast<std::uint64_t>(k));
    const JointVector qa = ReadJoints(q, s_arm, &rng), qp = ReadJoints(q_pt, s_pt, &rng);
    const Eigen::Vector3d d = point(qa, qp) - p_true;
    sum += d;
    sum_sq += d.squaredNorm();
  }
  const Eigen::Vector3d mean = sum / n;
  const double trace_sample = sum_sq / n - mean.squaredNorm();
  EXPECT_NEAR(trace_sample / trace_predicted, 1.0, 0.06) << trace_sample << " vs " << trace_predicted;
  EXPECT_LT(mean.norm(), 4.0 * std::sqrt(trace_predicted / n));
  EXPECT_GT(std::sqrt(trace_predicted), 2e-4);  // the lever arms make it more than one reading's σ
}

// The light curtain (the laser sheet's single scatter in the water in front of the camera, laser_image.h) is the
// detector's peak in the rows where no brighter surface stripe lies, and triangulates to a point on the laser
// plane in open water near the scanner. One scan at a state of the short scenario (seed 1, guard on, t = 4.2 s: the
// arm holding 0.5 m −x of the box, the pan-and-tilt looking past the tool at the box) maps occupied voxels farther
// than 8 cm from every true solid and the arm (phantoms) unless the near points with a dim peak are dropped
// (ScannerLoopConfig::near_min_peak_dn); with the filter no phantom is left and the box's voxels stay (≥ 90 %).
struct CurtainCounts {
  int phantoms = 0;  ///< occupied voxels farther than 8 cm from every true solid and the arm
  int on_box = 0;    ///< occupied voxels within 4 cm of the box
  std::size_t dim_near = 0;
};

/// One scan at the curtain state above with `laser` and the threshold near_min_peak_dn (0: off), mapped at 2 cm.
CurtainCounts ScanAtTheCurtainState(const optics::LaserScannerConfig& laser, double near_min_peak_dn) {
  Rig rig;
  const Eigen::Isometry3d X_WB = BaseInTank();
  WorldShape box;
  box.link = "box";
  box.kind = ShapeKind::kBox;
  box.size = Eigen::Vector3d(0.3, 0.3, 0.7);
  box.X_LS = Eigen::Isometry3d(Eigen::Translation3d(2.1, 1.1, 0.35));
  std::vector<WorldShape> world = TankShapes(Eigen::Vector3d(4.5, 3.5, 2.0), 0.1);
  world.push_back(box);
  world.push_back(Sphere(Eigen::Vector3d(1.55, 1.8, 0.3), 0.3));
  JointVector q(8);
  q << 1.2, 0.8184, 0.0395, 0.5586, -1.1264, 0.0025, 0.5937, 0.0096;
  const Eigen::Vector2d q_pt(0.4277, -0.1942);
  ArmScene scene(WorldScene(world, 5, 32), rig.arm, X_WB);
  ScannerLoopConfig config;
  config.laser = laser;
  config.arm_margin_m = 0.06;
  config.min_range_m = 0.6;
  config.near_min_peak_dn = near_min_peak_dn;
  ScannerLoop loop(config, 1, "test.scanner");
  const auto state_at = [&](double) {
    ScannerState x;
    x.q_arm = q;
    x.X_WO_true = x.X_WO_belief = ScannerPose(rig.arm, rig.pan_tilt, X_WB, q, q_pt);
    return x;
  };
  OccupancyMap map(0.02);
  CurtainCounts n;
  n.dim_near = loop.ScanUntil(loop.scan_period_s() - 1e-6, state_at, &scene, &map, rig.arm, X_WB).dim_near;
  const ArmCollisionChecker poses(rig.arm, X_WB);
  const std::vector<Eigen::Isometry3d> X_WS = poses.ShapePoses(q);
  for (const Eigen::Vector3d& c : map.OccupiedVoxelCentres()) {
    bool near_solid = false;
    for (const WorldShape& w : world) near_solid = near_solid || InsideShape(w, w.X_LS, c, 0.08);
    for (std::size_t s = 0; s < X_WS.size(); ++s) {
      near_solid = near_solid || InsideShape(rig.arm.model().shapes[s], X_WS[s], c, 0.08);
    }
    n.phantoms += !near_solid;
    n.on_box += InsideShape(box, box.X_LS, c, 0.04);
  }
  return n;
}

TEST(ManipScannerLoop, TheLightCurtainsDimNearPeaksAreDroppedAndTheSurfacesKept) {
  const CurtainCounts raw = ScanAtTheCurtainState(ManipulatorScannerConfig(), 0.0);
  const CurtainCounts filtered = ScanAtTheCurtainState(ManipulatorScannerConfig(), 230.0);
  std::printf(
      "figure: curtain: %d phantom voxels unfiltered, %d filtered (%zu dim near points dropped); box voxels "
      "%d / %d\n",
      raw.phantoms, filtered.phantoms, filtered.dim_near, filtered.on_box, raw.on_box);
  EXPECT_EQ(raw.dim_near, 0u);
  EXPECT_GE(raw.phantoms, 5);  // the curtain is there: without the filter it maps open water
  EXPECT_EQ(filtered.phantoms, 0);
  EXPECT_GT(raw.on_box, 20);
  EXPECT_GE(filtered.on_box, 0.9 * raw.on_box);
}

// The bench's --fast scanner bins the camera 8 x 8: a binned pixel sums 64 pixels' light instead of 16, so the
// curtain's and the surfaces' peaks (below saturation) rise 4 x together and the threshold stated for 4 x 4 must rise
// with them (NearMinPeakDn: x e_px / e_px,ref = 4). The same state as above, scanned 8 x 8: 230 DN unscaled (the old
// code's comparison; here a configured 57.5 DN, which the loop scales to 230) leaves the curtain's phantoms; 230
// scaled (920 DN at that pixel) removes them and keeps the box.
TEST(ManipScannerLoop, TheCurtainThresholdScalesWithTheBinning) {
  const optics::LaserScannerConfig fast = sensors::laser::BinnedScannerConfig(8, 128, 100, 50.0);
  ScannerLoopConfig c;
  c.laser = fast;
  c.near_min_peak_dn = 230.0;
  EXPECT_NEAR(NearMinPeakDn(c), 920.0, 1e-9);
  c.laser = ManipulatorScannerConfig();
  EXPECT_NEAR(NearMinPeakDn(c), 230.0, 1e-12);
  const CurtainCounts raw = ScanAtTheCurtainState(fast, 0.0);
  const CurtainCounts unscaled = ScanAtTheCurtainState(fast, 230.0 / 4.0);
  const CurtainCounts scaled = ScanAtTheCurtainState(fast, 230.0);
  std::printf("figure: 8 x 8 curtain: %d phantom voxels unfiltered, %d at 230 DN unscaled, %d scaled; box %d / %d\n",
              raw.phantoms, unscaled.phantoms, scaled.phantoms, scaled.on_box, raw.on_box);
  EXPECT_GE(unscaled.phantoms, 3);  // the unscaled threshold lets the curtain through at 8 x 8
  EXPECT_EQ(scaled.phantoms, 0);
  EXPECT_GT(raw.on_box, 10);
  EXPECT_GE(scaled.on_box, 0.9 * raw.on_box);
}

}  // namespace
}  // namespace seatwin::manip
