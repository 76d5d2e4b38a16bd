// manip/collision + manip/planner + manip/trajectory: FCL checks of the gantry arm against an OctoMap wall and
// itself, RRT-Connect detours around a blocked corridor, byte-identical plans, abort-and-replan on a scripted
// discovery, and the velocity-limited time parametrisation (issue 21).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include <ompl/util/RandomNumbers.h>

#include "manip/collision.h"
#include "manip/kinematics.h"
#include "manip/occupancy_map.h"
#include "manip/planner.h"
#include "manip/trajectory.h"

namespace seatwin::manip {
namespace {

constexpr double kRes = 0.05;  // the planning tests' map resolution (m)

ArmKinematics GantryArm() {
  return ArmKinematics(LoadUrdfChain(ModelDirectory() + "/gantry_arm.urdf", "world", "tool_link"));
}

/// The gantry base 2 m above the tank floor (W z up, floor z = 0): the arm hanging straight reaches z = 0.75.
Eigen::Isometry3d BaseInTank() { return Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 2.0)); }

/// The wall across the direct route: x 1.6–1.8 m, y −0.5–2.0 m, floor to 1.85 m (above the shoulder's lowest point
/// when the arm folds up, below the gantry head), so the only way past is round its end at y > 2 m.
Eigen::AlignedBox3d Wall() { return {Eigen::Vector3d(1.6, -0.5, 0.0), Eigen::Vector3d(1.8, 2.0, 1.85)}; }

/// A scan whose hits fill every map voxel of `box` (one scan: a voxel both hit and crossed counts as a hit).
void InsertSolid(OccupancyMap& map, const Eigen::AlignedBox3d& box, const Eigen::Vector3d& origin) {
  std::vector<Eigen::Vector3d> hits;
  for (double x = box.min().x() + kRes / 2; x < box.max().x(); x += kRes) {
    for (double y = box.min().y() + kRes / 2; y < box.max().y(); y += kRes) {
      for (double z = box.min().z() + kRes / 2; z < box.max().z(); z += kRes) hits.emplace_back(x, y, z);
    }
  }
  map.InsertScan(origin, hits, -1.0);
}

/// Independent of FCL: points filling every link shape (a 5 × 5 × 5 lattice over each primitive, kept inside it);
/// true when none lies in `box`.
bool ClearOf(const ArmCollisionChecker& checker, const ArmKinematics& arm, const JointVector& q,
             const Eigen::AlignedBox3d& box) {
  const std::vector<Eigen::Isometry3d> X_WS = checker.ShapePoses(q);
  for (std::size_t s = 0; s < X_WS.size(); ++s) {
    const LinkShape& shape = arm.model().shapes[s];
    const Eigen::Vector3d half = shape.kind == ShapeKind::kBox ? Eigen::Vector3d(shape.size / 2)
                                 : shape.kind == ShapeKind::kCylinder
                                     ? Eigen::Vector3d(shape.size.x(), shape.size.y(), shape.size.z() / 2)
                                     : Eigen::Vector3d(shape.size);
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 5; ++j) {
        for (int k = 0; k < 5; ++k) {
          const Eigen::Vector3d u(-1 + i * 0.5, -1 + j * 0.5, -1 + k * 0.5);
          if (shape.kind == ShapeKind::kCylinder && u.head<2>().norm() > 1) continue;
          if (shape.kind == ShapeKind::kSphere && u.norm() > 1) continue;
          if (box.contains(X_WS[s] * Eigen::Vector3d(u.cwiseProduct(half)))) return false;
        }
      }
    }
  }
  return true;
}

JointVector Pose(double x, double y) {
  JointVector q = JointVector::Zero(8);
  q(0) = x;
  q(1) = y;
  return q;
}

struct World {
  ArmKinematics arm = GantryArm();
  OccupancyMap map{kRes};
  ArmCollisionChecker checker{arm, BaseInTank()};
  void Refresh() { checker.SetObstacles(map.Snapshot(UnknownSpace::kFree, {})); }
  StateValidity Validity() const {
    return [this](const JointVector& q) { return !checker.InCollision(q); };
  }
};

PlannerOptions TestOptions(std::uint64_t seed) {
  PlannerOptions options;
  options.seed = seed;
  options.range = 1.0;
  options.motion_step = 0.05;
  options.max_iterations = 5000;
  return options;
}

TEST(ManipCollision, TheArmHitsTheWallOnlyWhereItStands) {
  World world;
  InsertSolid(world.map, Wall(), Eigen::Vector3d(1.0, 1.0, 2.5));
  world.Refresh();
  EXPECT_TRUE(world.checker.Check(Pose(1.7, 1.0)).map);     // hanging through the wall
  EXPECT_FALSE(world.checker.Check(Pose(1.0, 1.0)).any());  // 0.6 m before it
  EXPECT_FALSE(world.checker.Check(Pose(1.7, 2.3)).any());  // past its end
  JointVector folded = Pose(1.7, 1.0);
  folded(3) = 1.5;  // shoulder pitch up: the upper arm over the wall top would still hit (shoulder at 1.82 m)
  EXPECT_TRUE(world.checker.Check(folded).map);
  // the FCL-free check used below agrees on the same poses
  EXPECT_FALSE(ClearOf(world.checker, world.arm, Pose(1.7, 1.0), Wall()));
  EXPECT_TRUE(ClearOf(world.checker, world.arm, Pose(1.0, 1.0), Wall()));
}

TEST(ManipCollision, UnknownSpaceReadAsOccupiedUntilTheScannerCarvesIt) {
  World world;
  const Eigen::AlignedBox3d workspace(Eigen::Vector3d(0.51, 0.51, 0.01), Eigen::Vector3d(1.49, 1.49, 2.19));
  world.checker.SetObstacles(world.map.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_TRUE(world.checker.Check(Pose(1.0, 1.0)).map);  // nothing seen yet: everything is an obstacle
  world.checker.SetObstacles(world.map.Snapshot(UnknownSpace::kFree, workspace));
  EXPECT_FALSE(world.checker.Check(Pose(1.0, 1.0)).map);  // the thesis's reading: nothing seen, nothing there
  // vertical rays from 2.5 m down to the floor over x, y in 0.75–1.25 m carve the column the arm stands in
  std::vector<Eigen::Vector3d> floor_hits;
  for (double x = 0.775; x < 1.25; x += kRes) {
    for (double y = 0.775; y < 1.25; y += kRes) floor_hits.emplace_back(x, y, 0.025);
  }
  for (const Eigen::Vector3d& hit : floor_hits) world.map.InsertScan(Eigen::Vector3d(hit.x(), hit.y(), 2.5), {hit}, -1);
  world.checker.SetObstacles(world.map.Snapshot(UnknownSpace::kOccupied, workspace));
  EXPECT_FALSE(world.checker.Check(Pose(1.0, 1.0)).map);
  EXPECT_TRUE(world.checker.Check(Pose(0.8, 1.0)).map);  // the head box (±0.15 m) reaches the unseen x < 0.75 m
  world.checker.SetObstacles(world.map.Snapshot(UnknownSpace::kFree, workspace));
  EXPECT_FALSE(world.checker.Check(Pose(0.8, 1.0)).map);
}

TEST(ManipCollision, PaddingGrowsTheShapesAgainstTheMap) {
  ArmKinematics arm = GantryArm();
  OccupancyMap map(0.02);
  // a slab 4 cm beside the tool cylinder (radius 3 cm) of the arm hanging at x = 1, y = 1
  InsertSolid(map, {Eigen::Vector3d(1.07, 0.9, 0.7), Eigen::Vector3d(1.2, 1.1, 0.9)}, Eigen::Vector3d(1, 1, 2.5));
  ArmCollisionChecker tight(arm, BaseInTank()), padded(arm, BaseInTank(), CollisionOptions{0.06, 2});
  tight.SetObstacles(map.Snapshot(UnknownSpace::kFree, {}));
  padded.SetObstacles(map.Snapshot(UnknownSpace::kFree, {}));
  EXPECT_FALSE(tight.InCollision(Pose(1.0, 1.0)));
  EXPECT_TRUE(padded.InCollision(Pose(1.0, 1.0)));
}

TEST(ManipCollision, SelfCollisionOfAFoldedArm) {
  ArmKinematics arm = GantryArm();
  ArmCollisionChecker checker(arm, BaseInTank());
  EXPECT_FALSE(checker.Check(Pose(1, 1)).self);
  JointVector q = Pose(1, 1);
  q(3) = M_PI / 2;  // upper arm horizontal
  EXPECT_FALSE(checker.Check(q).self);
  q(4) = 2.6;  // elbow folded back: the wrist (0.45 m from the elbow) ends inside the head box
  EXPECT_TRUE(checker.Check(q).self);
}

TEST(ManipPlanner, BlockedCorridorIsRejectedAndADetourFound) {
  World world;
  InsertSolid(world.map, Wall(), Eigen::Vector3d(1.0, 1.0, 2.5));
  world.Refresh();
  const StateValidity valid = world.Validity();
  const JointVector start = Pose(0.8, 1.0), goal = Pose(2.6, 1.0);
  ASSERT_FALSE(MotionValid(start, goal, valid, 0.05));  // the direct route is blocked
  const JointSpacePlanner planner(world.arm.LowerLimits(), world.arm.UpperLimits(), TestOptions(7));
  const PlanResult plan = planner.Plan(start, goal, valid, 0);
  ASSERT_TRUE(plan.solved());
  EXPECT_EQ((plan.path.front() - start).norm(), 0.0);
  EXPECT_EQ((plan.path.back() - goal).norm(), 0.0);
  EXPECT_EQ(FirstInvalidSegment(plan.path, valid, 0.01), -1);
  double y_max = 0.0;
  for (std::size_t i = 0; i + 1 < plan.path.size(); ++i) {
    for (int k = 0; k <= 50; ++k) {
      const JointVector q = plan.path[i] + (plan.path[i + 1] - plan.path[i]) * (k / 50.0);
      ASSERT_TRUE(ClearOf(world.checker, world.arm, q, Wall())) << "segment " << i << " step " << k;
      if (q(0) > 1.5 && q(0) < 1.9) y_max = std::max(y_max, q(1));
    }
  }
  EXPECT_GT(y_max, 2.0);  // it went round the wall's end
}

TEST(ManipPlanner, PlansAreBytewiseIdenticalAndDependOnTheSeedOnly) {
  World world;
  InsertSolid(world.map, Wall(), Eigen::Vector3d(1.0, 1.0, 2.5));
  world.Refresh();
  const JointVector start = Pose(0.8, 1.0), goal = Pose(2.6, 1.0);
  auto plan = [&](std::uint64_t seed) {
    return JointSpacePlanner(world.arm.LowerLimits(), world.arm.UpperLimits(), TestOptions(seed))
        .Plan(start, goal, world.Validity(), 3);
  };
  const PlanResult a = plan(11);
  ompl::RNG global_draws;  // OMPL's process-wide seed generator moves on: the plans must not notice
  for (int i = 0; i < 100; ++i) global_draws.uniform01();
  const PlanResult b = plan(11);
  ASSERT_TRUE(a.solved());
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(std::memcmp(a.path[i].data(), b.path[i].data(), sizeof(double) * 8), 0) << i;
  }
  const PlanResult c = plan(12);
  ASSERT_TRUE(c.solved());
  bool differs = c.path.size() != a.path.size();
  for (std::size_t i = 0; !differs && i < a.path.size(); ++i) differs = (a.path[i] - c.path[i]).norm() > 0;
  EXPECT_TRUE(differs);
}

TEST(ManipPlanner, InvalidEndsAndExhaustedIterationsAreReported) {
  World world;
  InsertSolid(world.map, Wall(), Eigen::Vector3d(1.0, 1.0, 2.5));
  world.Refresh();
  PlannerOptions options = TestOptions(1);
  const JointSpacePlanner planner(world.arm.LowerLimits(), world.arm.UpperLimits(), options);
  EXPECT_EQ(planner.Plan(Pose(1.7, 1.0), Pose(2.6, 1), world.Validity(), 0).status, PlanStatus::kInvalidStart);
  EXPECT_EQ(planner.Plan(Pose(0.8, 1.0), Pose(1.7, 1), world.Validity(), 0).status, PlanStatus::kInvalidGoal);
  options.max_iterations = 1;
  const JointSpacePlanner starved(world.arm.LowerLimits(), world.arm.UpperLimits(), options);
  EXPECT_EQ(starved.Plan(Pose(0.8, 1.0), Pose(2.6, 1), world.Validity(), 0).status,
            PlanStatus::kNoPathWithinIterations);
}

/// Executes 0.8 → 2.6 m in X on an empty map; when the arm passes `x_discover` the scan of `obstacle` arrives.
ExecutionTrace RunWithDiscovery(World& world, const Eigen::AlignedBox3d& obstacle, double x_discover,
                                int* discovery_step) {
  const JointSpacePlanner planner(world.arm.LowerLimits(), world.arm.UpperLimits(), TestOptions(5));
  bool discovered = false;
  int step = 0;
  const StepObserver observe = [&](double, const JointVector& q) {
    ++step;
    if (discovered || q(0) < x_discover) return false;
    InsertSolid(world.map, obstacle, Eigen::Vector3d(q(0), q(1), 2.5));
    world.Refresh();
    discovered = true;
    *discovery_step = step;
    return true;
  };
  world.Refresh();
  return ExecuteWithReplanning(Pose(0.8, 1.0), Pose(2.6, 1.0), planner, world.Validity(), world.arm.VelocityLimits(),
                               observe, ExecutionOptions{0.1, 5});
}

TEST(ManipExecution, AScriptedDiscoveryAbortsThePlanAndTheReplanGoesRound) {
  World world;
  int discovery_step = -1;
  const ExecutionTrace trace = RunWithDiscovery(world, Wall(), 1.0, &discovery_step);
  ASSERT_TRUE(trace.reached);
  EXPECT_EQ(trace.replans, 1);
  ASSERT_EQ(trace.abort_steps.size(), 1u);
  EXPECT_EQ(trace.abort_steps[0], discovery_step);  // aborted on the very step the wall was mapped
  EXPECT_EQ((trace.q.back() - Pose(2.6, 1.0)).norm(), 0.0);
  for (const JointVector& q : trace.q) ASSERT_TRUE(ClearOf(world.checker, world.arm, q, Wall()));
  for (std::size_t k = 1; k < trace.q.size(); ++k) {  // the velocity limits hold on every executed step
    const double dt = trace.t_s[k] - trace.t_s[k - 1];
    if (dt <= 0) continue;
    const JointVector v = (trace.q[k] - trace.q[k - 1]).cwiseAbs() / dt;
    EXPECT_TRUE((v.array() <= world.arm.VelocityLimits().array() * (1 + 1e-9)).all()) << k;
  }
}

TEST(ManipExecution, TracesAreBytewiseIdenticalAcrossRuns) {
  World first, second;
  int step_a = -1, step_b = -1;
  const ExecutionTrace a = RunWithDiscovery(first, Wall(), 1.0, &step_a);
  const ExecutionTrace b = RunWithDiscovery(second, Wall(), 1.0, &step_b);
  ASSERT_EQ(a.q.size(), b.q.size());
  EXPECT_EQ(step_a, step_b);
  EXPECT_EQ(a.abort_steps, b.abort_steps);
  EXPECT_EQ(std::memcmp(a.t_s.data(), b.t_s.data(), sizeof(double) * a.t_s.size()), 0);
  for (std::size_t k = 0; k < a.q.size(); ++k) {
    ASSERT_EQ(std::memcmp(a.q[k].data(), b.q[k].data(), sizeof(double) * 8), 0) << k;
  }
}

TEST(ManipExecution, ADiscoveryOffThePathKeepsThePlan) {
  World world;
  int discovery_step = -1;
  const Eigen::AlignedBox3d aside(Eigen::Vector3d(1.6, 2.3, 0.0), Eigen::Vector3d(1.8, 2.7, 1.0));
  const ExecutionTrace trace = RunWithDiscovery(world, aside, 1.0, &discovery_step);
  ASSERT_TRUE(trace.reached);
  EXPECT_GT(discovery_step, 0);
  EXPECT_EQ(trace.replans, 0);
}

/// Executes 0.8 → 2.6 m in X on an empty map with a step guard that, when the path 0.5 s ahead of t reaches
/// x_look, "looks" there (the wall's scan arrives) and reports a change; `hold` makes it also report a change at
/// every other call without mapping anything.
ExecutionTrace RunWithGuard(World& world, double x_look, bool reveal, bool hold, int* look_step) {
  const JointSpacePlanner planner(world.arm.LowerLimits(), world.arm.UpperLimits(), TestOptions(5));
  int steps = 0;
  bool looked = false;
  const StepObserver observe = [&](double, const JointVector&) {
    ++steps;
    return false;
  };
  const StepGuard guard = [&](const TimedPath& path, double t) {
    if (looked || path.At(t + 0.5)(0) < x_look) return hold && steps % 2 == 0;
    looked = true;
    *look_step = steps;
    if (reveal) InsertSolid(world.map, Wall(), Eigen::Vector3d(path.At(t)(0), 1.0, 2.5));
    world.Refresh();
    return true;
  };
  world.Refresh();
  return ExecuteWithReplanning(Pose(0.8, 1.0), Pose(2.6, 1.0), planner, world.Validity(), world.arm.VelocityLimits(),
                               observe, ExecutionOptions{0.1, 5}, 0, guard);
}

// The guard's look reveals the wall before the next step: the executor aborts at the state the guard was called
// in (no step taken after the look), replans from it and goes round; nothing executed meets the wall.
TEST(ManipExecution, AGuardThatRevealsABlockReplansBeforeTheStep) {
  World world;
  int look_step = -1;
  const ExecutionTrace trace = RunWithGuard(world, 1.5, true, false, &look_step);
  ASSERT_TRUE(trace.reached);
  EXPECT_EQ(trace.replans, 1);
  ASSERT_EQ(trace.abort_steps.size(), 1u);
  EXPECT_EQ(trace.abort_steps[0], look_step);  // trace.q[look_step] is the state the guard looked from
  EXPECT_LT(trace.q[look_step](0), 1.5);
  EXPECT_GT(trace.q[look_step](0), 1.5 - 0.5 * world.arm.VelocityLimits()(0) - 0.03);
  for (const JointVector& q : trace.q) ASSERT_TRUE(ClearOf(world.checker, world.arm, q, Wall()));
}

// A guard that holds (reports a change) but reveals nothing leaves the plan and its execution bytewise as without
// a guard: holding never moves the arm, and an unchanged map is no conflict.
TEST(ManipExecution, AGuardThatRevealsNothingKeepsThePlan) {
  World guarded, plain;
  int look_step = -1;
  const ExecutionTrace a = RunWithGuard(guarded, 1.5, false, true, &look_step);
  const JointSpacePlanner planner(plain.arm.LowerLimits(), plain.arm.UpperLimits(), TestOptions(5));
  plain.Refresh();
  const ExecutionTrace b = ExecuteWithReplanning(Pose(0.8, 1.0), Pose(2.6, 1.0), planner, plain.Validity(),
                                                 plain.arm.VelocityLimits(),
                                                 [](double, const JointVector&) { return false; }, {0.1, 5});
  ASSERT_TRUE(a.reached);
  EXPECT_GT(look_step, 0);
  EXPECT_EQ(a.replans, 0);
  ASSERT_EQ(a.q.size(), b.q.size());
  for (std::size_t k = 0; k < a.q.size(); ++k) {
    ASSERT_EQ(std::memcmp(a.q[k].data(), b.q[k].data(), sizeof(double) * 8), 0) << k;
  }
}

TEST(ManipTrajectory, TimeParametrisationMeetsTheVelocityLimitsInClosedForm) {
  const JointPath path{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0.5), Eigen::Vector2d(1, 0.5), Eigen::Vector2d(1, 1)};
  const Eigen::Vector2d v_max(0.5, 1.0);
  const TimedPath timed = TimeParametrise(path, v_max);
  ASSERT_EQ(timed.q.size(), 3u);              // the repeated waypoint dropped
  EXPECT_DOUBLE_EQ(timed.t_s[1], 2.0);        // joint 0: 1 m at 0.5 m/s
  EXPECT_DOUBLE_EQ(timed.duration_s(), 2.5);  // then joint 1: 0.5 at 1.0
  EXPECT_LT((timed.At(1.0) - Eigen::Vector2d(0.5, 0.25)).norm(), 1e-15);
  EXPECT_LT((timed.At(2.25) - Eigen::Vector2d(1.0, 0.75)).norm(), 1e-15);
  EXPECT_EQ(timed.At(-1.0), path.front());
  EXPECT_EQ(timed.At(9.0), path.back());
}

}  // namespace
}  // namespace seatwin::manip
