// The guard's time-out (issue 21, docs/manipulation.md §7.3: the four guard-on episodes that collided). A scripted
// case of the mechanism: the arm stands with the tool at a way-point's height at the edge of unseen space (a slab
// 0.6 m along +x, a stand-in for the sphere's unseen side in seeds 62, 76, 85, 91) and its next motion is a +x gantry
// move. The first state ahead counts unknown voxels that all lie next to the arm where it stands (hidden by the
// arm itself): a hold on them times out and presumes none. The guard must still count the unknown voxels 0.36 m on
// (the old rule rested the whole guard for observe_ahead_s of motion, so it held for nothing there and the tool drove
// in), must not count the waived voxels again until the waiver ends, and voxels in the goal configuration's
// neighbourhood must not be presumed occupied (presumed, they make the goal invalid for the padded planner).
// Fails with the old rule (OnTimeOut resting the guard when it presumes nothing, no goal exemption): the far state
// counts 0 voxels and the goal is invalid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "manip/arm_scene.h"
#include "manip/collision.h"
#include "manip/observation_guard.h"
#include "manip/occupancy_map.h"
#include "tests/manip/tank_rig.h"

namespace seatwin::manip {
namespace {

constexpr double kRes = 0.04, kPadding = 0.05;

// the arm with the tool pointing down at tool_W (the scenario's IK seed, the gantry above the tool)
JointVector ToolAt(const ArmKinematics& arm, const Eigen::Vector3d& tool_W) {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WT.translation() = tool_W;
  const Eigen::Isometry3d X_BT = BaseInTank().inverse() * X_WT;
  JointVector seed(8);
  seed << X_BT.translation().x(), X_BT.translation().y(), 0, 0.6, -1.2, 0, 0.6, 0;
  const IkResult ik = arm.InverseKinematics(X_BT, arm.ClampToLimits(seed));
  EXPECT_TRUE(ik.converged && arm.WithinLimits(ik.q));
  return ik.q;
}

ObservationGuardConfig Config() {  // the short scenario's guard (guard.margin_m 0, ahead 1 s, 0.6 m min range)
  return ObservationGuardConfig{
      .resolution_m = kRes,
      .margin_m = 0.0,
      .near_m = 0.6 + 0.2,
      .keep_clear_m = kPadding + kRes,
      .waive_s = 1.0,
      .box_W = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, -kRes), Eigen::Vector3d(4.5, 3.5, 1.35))};
}

struct GuardRig : TankRig {
  JointVector q0, q_near, q_far, q_goal;
  Eigen::Vector3d o_W;
  OccupancyMap map{kRes};
  GuardRig() {
    q0 = ToolAt(arm, Eigen::Vector3d(1.0, 1.0, 0.55));
    q_near = q0;
    q_near(0) += 0.08;  // the gantry's x: just past the arm's cleared volume (0.87 voxel), inside its neighbourhood
    q_far = q0;
    q_far(0) += 0.36;
    q_goal = ToolAt(arm, Eigen::Vector3d(3.2, 1.2, 0.55));
    o_W = ScannerPose(arm, pan_tilt, BaseInTank(), q0, Eigen::Vector2d::Zero()).translation();
    // observed free round the arm, except the slab ahead of the tool; then the arm's own volume cleared (the loop)
    const Eigen::Vector3d tool_W = (BaseInTank() * arm.ForwardKinematics(q0)).translation();
    const Eigen::AlignedBox3d slab(tool_W + Eigen::Vector3d(0.0, -0.2, -0.25), tool_W + Eigen::Vector3d(0.6, 0.2, 0.4));
    const Eigen::AlignedBox3d region(Eigen::Vector3d(0.4, 0.4, 0.0), Eigen::Vector3d(2.2, 1.6, 1.3));
    map.SetFreeWhere(region, [&](const Eigen::Vector3d& c) { return !slab.contains(c); });
    ClearArmVolume(map, arm, BaseInTank(), q0);
  }
};

bool Contains(const std::vector<Eigen::Vector3d>& set, const Eigen::Vector3d& v) {
  return std::any_of(set.begin(), set.end(), [&](const Eigen::Vector3d& u) { return (u - v).norm() < 1e-9; });
}

TEST(ManipObservationGuard, ATimeOutNextToTheArmWaivesOnlyItsVoxelsAndTheGuardLooksOn) {
  const GuardRig s;
  ObservationGuard guard(s.arm, BaseInTank(), Config());
  const std::vector<Eigen::Vector3d> near = guard.Unobserved(s.map, s.q_near, s.o_W, 0.0);
  const std::vector<Eigen::Vector3d> far = guard.Unobserved(s.map, s.q_far, s.o_W, 0.0);
  ASSERT_GE(near.size(), 4u);
  ASSERT_GE(far.size(), 8u);
  const ObservationGuard::TimeOut out = guard.OnTimeOut(near, s.q0, s.q_goal, 0.0);
  std::printf(
      "figure: guard time-out: %zu voxels ahead (all next to the arm: waived %zu, presumed %zu); %zu at 0.36 m, %zu "
      "after\n",
      near.size(), out.waived, out.presumed, far.size(), guard.Unobserved(s.map, s.q_far, s.o_W, 0.1).size());
  EXPECT_EQ(out.waived, near.size());  // every one next to the arm where it stands
  EXPECT_EQ(out.presumed, 0u);
  const std::vector<Eigen::Vector3d> near_after = guard.Unobserved(s.map, s.q_near, s.o_W, 0.1);
  for (const Eigen::Vector3d& v : near_after) EXPECT_FALSE(Contains(near, v));
  // the rest of the slab is still looked at: 0.36 m on the guard holds again (the old rule: 0 voxels, it drove in)
  const std::vector<Eigen::Vector3d> far_after = guard.Unobserved(s.map, s.q_far, s.o_W, 0.1);
  std::size_t far_not_waived = 0;
  for (const Eigen::Vector3d& v : far) far_not_waived += !Contains(near, v);
  EXPECT_EQ(far_after.size(), far_not_waived);
  EXPECT_GE(far_after.size(), 8u);
  // the waiver lasts waive_s of motion
  EXPECT_EQ(guard.Unobserved(s.map, s.q_near, s.o_W, 1.0 + 1e-9).size(), near.size());
}

TEST(ManipObservationGuard, TheGoalsOwnUnknownVoxelsAreNotPresumedOccupied) {
  const GuardRig s;
  const Eigen::AlignedBox3d box = Config().box_W;
  ArmCollisionChecker checker(s.arm, BaseInTank(), CollisionOptions{.padding_m = kPadding});
  // a time-out on the far state's voxels with the path ending there: waived, and the goal stays valid
  ObservationGuard to_it(s.arm, BaseInTank(), Config());
  const std::vector<Eigen::Vector3d> far = to_it.Unobserved(s.map, s.q_far, s.o_W, 0.0);
  ASSERT_GE(far.size(), 8u);
  const ObservationGuard::TimeOut at_goal = to_it.OnTimeOut(far, s.q0, s.q_far, 0.0);
  EXPECT_EQ(at_goal.presumed, 0u);
  EXPECT_EQ(at_goal.waived, far.size());
  checker.SetObstacles(s.map.Snapshot(UnknownSpace::kFree, box, to_it.presumed_W()));
  EXPECT_FALSE(checker.InCollision(s.q_far));
  // the same voxels on a path to another goal: those farther than keep_clear_m from the arm are presumed occupied and
  // the far state is blocked for the padded planner (what the goal exemption prevents when it is the goal)
  ObservationGuard past_it(s.arm, BaseInTank(), Config());
  const ObservationGuard::TimeOut passing = past_it.OnTimeOut(far, s.q0, s.q_goal, 0.0);
  std::printf("figure: goal exemption: %zu voxels at the goal waived; on the way to another goal %zu presumed\n",
              at_goal.waived, passing.presumed);
  EXPECT_GT(passing.presumed, 0u);
  checker.SetObstacles(s.map.Snapshot(UnknownSpace::kFree, box, past_it.presumed_W()));
  EXPECT_TRUE(checker.InCollision(s.q_far));
  EXPECT_FALSE(checker.InCollision(s.q0));  // where the arm stands stays valid (its neighbourhood is not presumed)
}

}  // namespace
}  // namespace seatwin::manip
