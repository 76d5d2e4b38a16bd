#include "manip/episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "manip/arm_scene.h"
#include "manip/observation_guard.h"
#include "manip/trajectory.h"
#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::manip {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
/// how far the optical centre moves with the pan-and-tilt (its 0.08 + 0.10 m tilt lever, manip/models/pan_tilt.urdf)
constexpr double kOpticalCentreTravel_m = 0.2;

/// The pan-and-tilt angles whose optical axis points from the optical centre at aim_W (Gauss–Newton on
/// e = z_O(q) − d̂, d̂ the unit direction from the optical centre to the aim point, central-difference Jacobian).
JointVector AimPanTilt(const ArmKinematics& arm, const ArmKinematics& pan_tilt, const Eigen::Isometry3d& X_WB,
                       const JointVector& q_arm, JointVector q_pt, const Eigen::Vector3d& aim_W) {
  const auto error = [&](const JointVector& q) {
    const Eigen::Isometry3d X_WO = ScannerPose(arm, pan_tilt, X_WB, q_arm, q);
    return Eigen::Vector3d(X_WO.linear().col(2) - (aim_W - X_WO.translation()).normalized());
  };
  for (int it = 0; it < 8; ++it) {
    const Eigen::Vector3d e = error(q_pt);
    Eigen::Matrix<double, 3, 2> J;
    for (int j = 0; j < 2; ++j) {
      JointVector a = q_pt, b = q_pt;
      a[j] += 1e-6;
      b[j] -= 1e-6;
      J.col(j) = (error(a) - error(b)) / 2e-6;
    }
    const Eigen::Vector2d dq =
        -(J.transpose() * J + 1e-6 * Eigen::Matrix2d::Identity()).ldlt().solve(J.transpose() * e);
    q_pt = pan_tilt.ClampToLimits(q_pt + dq);
    if (dq.norm() < 1e-9) break;
  }
  return q_pt;
}

/// The pan-and-tilt's aim point (file header of episode.h): look_ahead_m ahead of the tool along the bisector of
/// its motion p_prev → p (where the plan takes it) and the direction to the goal; never past the goal.
Eigen::Vector3d AimPoint(const Eigen::Vector3d& p_prev_W, const Eigen::Vector3d& p_W, const Eigen::Vector3d& goal_W,
                         double look_ahead_m) {
  const Eigen::Vector3d v = p_W - p_prev_W, to_goal = goal_W - p_W;
  const double d = to_goal.norm();
  if (d < 1e-9) return p_W;
  const Eigen::Vector3d towards = to_goal / d;
  const Eigen::Vector3d blend = v.norm() > 1e-6 ? Eigen::Vector3d(v.normalized() + towards) : towards;
  const Eigen::Vector3d dir = blend.norm() > 1e-6 ? Eigen::Vector3d(blend.normalized()) : towards;
  return p_W + std::min(look_ahead_m, d) * dir;
}

/// q moved towards target by at most v_max · dt per joint.
JointVector StepTowards(const JointVector& q, const JointVector& target, const JointVector& v_max, double dt) {
  const JointVector limit = v_max * dt;
  return q + (target - q).cwiseMax(-limit).cwiseMin(limit);
}

void CountFailure(PlanStatus status, TransitResult* r) {
  switch (status) {
    case PlanStatus::kInvalidStart: ++r->invalid_start; break;
    case PlanStatus::kInvalidGoal: ++r->invalid_goal; break;
    case PlanStatus::kNoPathWithinIterations: ++r->no_path; break;
    case PlanStatus::kSolved: ++r->replans_exhausted; break;
  }
}

double RotationDeg(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(R_a.transpose() * R_b).angle() * kRadToDeg;
}

class Episode {
 public:
  Episode(const EpisodeConfig& c, const ArmKinematics& arm, const ArmKinematics& pan_tilt)
      : c_(c),
        arm_(arm),
        pan_tilt_(pan_tilt),
        world_(WithObstacles(TankShapes(c.tank_size_m, c.tank_wall_m), c.obstacles)),
        scene_(WorldScene(world_, 5, 32), arm, c.X_WB),
        map_(c.map_resolution_m),
        scanner_(c.scanner, c.seed, "manipulator.scanner.laser", c.scanner_triangulator),
        checker_(arm, c.X_WB, CollisionOptions{.padding_m = c.padding_m}),
        truth_(arm, c.X_WB, world_),
        planner_(arm.LowerLimits(), arm.UpperLimits(), PlannerWithSeed(c.planner, c.seed)),
        sigma_arm_(EncoderSigmas(arm, c.encoder_sigma_m, c.encoder_sigma_rad)),
        sigma_pan_tilt_(EncoderSigmas(pan_tilt, c.encoder_sigma_m, c.encoder_sigma_rad)),
        workspace_W_(Eigen::Vector3d(0.0, 0.0, -c.map_resolution_m),
                     Eigen::Vector3d(c.tank_size_m.x(), c.tank_size_m.y(), ScannerHeightLimit())),
        unknown_box_W_(UnknownBox()),
        guard_(arm, c.X_WB, GuardConfig()) {
    result_.world = world_;
  }

  EpisodeResult Run();

 private:
  static std::vector<WorldShape> WithObstacles(std::vector<WorldShape> tank, const std::vector<WorldShape>& o) {
    tank.insert(tank.end(), o.begin(), o.end());
    return tank;
  }
  static PlannerOptions PlannerWithSeed(PlannerOptions o, std::uint64_t seed) {
    o.seed = seed;
    return o;
  }
  /// With unknown = occupied: the top of the workspace box, below the scanner (it cannot see above itself).
  double ScannerHeightLimit() const { return c_.X_WB.translation().z() - 0.3; }
  /// With unknown = occupied: the top of the space read as occupied while unknown, the optical centre's height at
  /// pan = tilt = 0 less the scanner's minimum range. Above it the gantry carries the upper arm through the scanner's
  /// blind sphere (nearer than min_range_m, the sphere moves with the head): space there that the arm's next gantry
  /// move enters has never been farther than min_range_m from the scanner, so read as occupied it would forbid every
  /// gantry move (measured: every transit away from the start failed).
  double BlindTop_m() const {
    const JointVector q0 = JointVector::Zero(arm_.dof()), pt0 = JointVector::Zero(pan_tilt_.dof());
    return ScannerPose(arm_, pan_tilt_, c_.X_WB, q0, pt0).translation().z() - c_.scanner.min_range_m;
  }
  /// The box in which unknown voxels are read as occupied (kOccupied) and looked at by the guard.
  Eigen::AlignedBox3d UnknownBox() const {
    Eigen::AlignedBox3d box = workspace_W_;
    if (c_.unknown == UnknownSpace::kOccupied) box.max().z() = std::min(ScannerHeightLimit(), BlindTop_m());
    return box;
  }
  /// The guard's bookkeeping (manip/observation_guard.h): nearer than its minimum range (+ the optical centre's travel
  /// with the pan-and-tilt) the scanner sees nothing; the arm's neighbourhood is the planner's padding + one voxel (as
  /// UnknownNearArm's); a waiver lasts observe_ahead_s of motion (the span the guard looks ahead).
  ObservationGuardConfig GuardConfig() const {
    return ObservationGuardConfig{.resolution_m = c_.map_resolution_m,
                                  .margin_m = c_.observe_margin_m,
                                  .near_m = c_.scanner.min_range_m + kOpticalCentreTravel_m,
                                  .keep_clear_m = c_.padding_m + c_.map_resolution_m,
                                  .waive_s = c_.observe_ahead_s,
                                  .box_W = unknown_box_W_};
  }
  bool Valid(const JointVector& q) const { return arm_.WithinLimits(q) && !checker_.InCollision(q); }
  std::vector<JointVector> WaypointConfigurations() const;
  /// With unknown = occupied the unknown shell round the arm where it stands (within padding + one voxel, as
  /// Presume's exception) stays free: the arm hides it (manip/arm_scene.h UnknownNearArm).
  void RefreshSnapshot() {
    const std::vector<Eigen::Vector3d> shell = c_.unknown == UnknownSpace::kOccupied && q_.size() > 0
                                                   ? UnknownNearArm(map_, arm_, c_.X_WB, q_,
                                                                    c_.padding_m + c_.map_resolution_m)
                                                   : std::vector<Eigen::Vector3d>{};
    checker_.SetObstacles(map_.Snapshot(c_.unknown, unknown_box_W_, guard_.presumed_W(), shell));
  }
  /// Advances the clock by dt with the arm moving q_prev → q (linearly), the pan-and-tilt towards aim_W; scans,
  /// checks the true contacts, records the step. Returns whether the planner's snapshot was refreshed.
  bool Step(double dt, const JointVector& q, const Eigen::Vector3d& aim_W);
  void InitialScan(const JointVector& q0);
  TransitResult Transit(int k, const JointVector& goal, const Eigen::Vector3d& goal_W);
  /// The unknown voxels the guard counts at q (ObservationGuard::Unobserved, the optical centre where it is now).
  std::vector<Eigen::Vector3d> UnobservedAt(const JointVector& q) const {
    return guard_.Unobserved(map_, q, ScannerPose(arm_, pan_tilt_, c_.X_WB, q_, q_pt_).translation(), motion_s_);
  }
  /// The unknown voxels of the earliest state q(t + h), h = dt … observe_ahead_s, with more than observe_max_unknown.
  std::vector<Eigen::Vector3d> UnobservedAhead(const TimedPath& path, double t) const;
  /// unknown = occupied: holds while the pan-and-tilt looks at the unknown voxels of the goal configuration
  /// (at most observe_max_hold_s), so that the goal can be planned to.
  void LookAtGoal(const JointVector& goal);
  /// The guarded-motion step guard (episode.h file header); returns whether it held.
  bool HoldUntilObserved(const TimedPath& path, double t);
  /// After a failed execution: back along the executed motion to the latest state valid in the current map.
  void Retreat(const Eigen::Vector3d& goal_W);
  /// The arm configuration putting the tool at p_W with the attitude R_WT (IK seeded from `seed` with the gantry
  /// under p_W); false when IK does not converge within the limits.
  bool ToolAt(const Eigen::Vector3d& p_W, const JointVector& seed, JointVector* q) const;
  /// unknown = occupied: the next-best view towards the goal (episode.h file header); returns whether it moved.
  bool Explore(const JointVector& goal, const Eigen::Vector3d& goal_W, TransitResult* r);
  /// One scan at each group of unknown voxels of the arm's shapes along the joint-space corridor q_ → goal.
  void LookAlongCorridor(const JointVector& goal);
  /// Executes a plan to `target` (guarded, replanning); returns whether it got there.
  bool Execute(const JointVector& target, const Eigen::Vector3d& goal_W, TransitResult* r);
  void Finish();

  const EpisodeConfig& c_;
  const ArmKinematics& arm_;
  const ArmKinematics& pan_tilt_;
  std::vector<WorldShape> world_;
  ArmScene scene_;
  OccupancyMap map_;
  ScannerLoop scanner_;
  ArmCollisionChecker checker_;
  TrueWorldChecker truth_;
  JointSpacePlanner planner_;
  JointVector sigma_arm_, sigma_pan_tilt_;  ///< encoder σ per joint
  Eigen::AlignedBox3d workspace_W_;         ///< the scored map box (below the scanner)
  Eigen::AlignedBox3d unknown_box_W_;       ///< unknown read as occupied (kOccupied) and looked at by the guard in it
  EpisodeResult result_;
  double t_s_ = 0.0, t_last_update_s_ = -1e9;
  int transit_ = -1;
  std::uint64_t next_plan_ = 0;
  ObservationGuard guard_;  ///< presumed and waived voxels (manip/observation_guard.h)
  double motion_s_ = 0.0;   ///< time in motion (control steps along a path)
  JointVector q_, q_pt_;
};

std::vector<JointVector> Episode::WaypointConfigurations() const {
  std::vector<JointVector> goals;
  for (std::size_t i = 0; i < c_.waypoints_W.size(); ++i) {
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = c_.R_WT;
    X_WT.translation() = c_.waypoints_W[i];
    const Eigen::Isometry3d X_BT = c_.X_WB.inverse() * X_WT;
    JointVector seed = c_.q_arm_seed;
    seed.head<2>() = arm_.ClampToLimits(seed).head<2>();
    seed[0] = X_BT.translation().x();
    seed[1] = X_BT.translation().y();
    const IkResult ik = arm_.InverseKinematics(X_BT, arm_.ClampToLimits(seed));
    if (!ik.converged || !arm_.WithinLimits(ik.q))
      throw sim::InputError(sim::FileLocation{}, "manipulator.waypoints_m[" + std::to_string(i) + "]",
                            "a tool pose the arm reaches within its joint limits",
                            "an IK residual of " + sim::FormatDouble(ik.position_error_m) + " m");
    goals.push_back(ik.q);
  }
  return goals;
}

bool Episode::Step(double dt, const JointVector& q, const Eigen::Vector3d& aim_W) {
  const JointVector q_prev = q_, q_pt_prev = q_pt_;
  const double t_prev = t_s_;
  const JointVector target = AimPanTilt(arm_, pan_tilt_, c_.X_WB, q, q_pt_, aim_W);
  q_pt_ = StepTowards(q_pt_, target, pan_tilt_.VelocityLimits(), dt);
  q_ = q;
  t_s_ += dt;
  const auto state_at = [&](double t) {
    const double s = dt > 0.0 ? std::clamp((t - t_prev) / dt, 0.0, 1.0) : 1.0;
    ScannerState x;
    x.q_arm = q_prev + s * (q_ - q_prev);
    const JointVector q_pt = q_pt_prev + s * (q_pt_ - q_pt_prev);
    x.X_WO_true = ScannerPose(arm_, pan_tilt_, c_.X_WB, x.q_arm, q_pt);
    x.X_WO_belief = x.X_WO_true;
    if (c_.encoder_sigma_m > 0.0 || c_.encoder_sigma_rad > 0.0) {  // the joints as read at t (its image index)
      const auto k = static_cast<std::uint64_t>(std::llround(std::max(0.0, t) * scanner_.camera_rate_hz()));
      sim::Rng rng(c_.seed, sim::StreamId("manip.encoders"), k);
      x.q_arm_belief = ReadJoints(x.q_arm, sigma_arm_, &rng);
      x.X_WO_belief = ScannerPose(arm_, pan_tilt_, c_.X_WB, x.q_arm_belief, ReadJoints(q_pt, sigma_pan_tilt_, &rng));
    }
    if (!c_.scanner_mount_error.matrix().isIdentity(0.0)) x.X_WO_belief = x.X_WO_belief * c_.scanner_mount_error;
    return x;
  };
  const ScanBatchStats scan = scanner_.ScanUntil(t_s_, state_at, &scene_, &map_, arm_, c_.X_WB);
  result_.points_inserted += scan.inserted;
  result_.arm_points_removed += scan.arm_points;
  result_.dim_near_points += scan.dim_near;
  // the exact contacts along the executed motion, at joint-space steps of at most true_check_step
  const int n = std::max(1, static_cast<int>(std::ceil((q_ - q_prev).norm() / c_.true_check_step)));
  bool touched = false;
  for (int i = 1; i <= n; ++i) {
    const int contacts = truth_.Check(q_prev + (static_cast<double>(i) / n) * (q_ - q_prev), false).contacts;
    result_.contacts += contacts;
    touched = touched || contacts > 0;
  }
  result_.collision_steps += touched;
  EpisodeSample sample{t_s_, transit_, q_, q_pt_, c_.X_WB * arm_.ForwardKinematics(q_), 0.0};
  sample.clearance_m = truth_.Check(q_, true).min_distance_m;
  if (!result_.samples.empty()) {
    result_.tool_path_length_m += (sample.X_WT.translation() - result_.samples.back().X_WT.translation()).norm();
    result_.joint_path_length += (q_ - q_prev).norm();
  }
  result_.samples.push_back(sample);
  if (t_s_ - t_last_update_s_ < c_.map_update_period_s - 1e-9) return false;
  RefreshSnapshot();
  t_last_update_s_ = t_s_;
  return true;
}

std::vector<Eigen::Vector3d> Episode::UnobservedAhead(const TimedPath& path, double t) const {
  const int n = static_cast<int>(std::ceil(c_.observe_ahead_s / c_.dt_s - 1e-9));
  for (int i = 1; i <= n; ++i) {
    const double t_i = std::min(t + i * c_.dt_s, path.duration_s());
    std::vector<Eigen::Vector3d> u = UnobservedAt(path.At(t_i));
    if (static_cast<int>(u.size()) > c_.observe_max_unknown) return u;
    if (t_i >= path.duration_s()) break;
  }
  return {};
}

void Episode::LookAtGoal(const JointVector& goal) {
  std::vector<Eigen::Vector3d> unknown = UnobservedAt(goal);
  const int max_steps = std::max(1, static_cast<int>(std::ceil(c_.observe_max_hold_s / c_.dt_s - 1e-9)));
  for (int s = 0; s < max_steps && !unknown.empty(); ++s) {
    Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : unknown) centroid_W += p;
    Step(c_.dt_s, q_, centroid_W / static_cast<double>(unknown.size()));
    unknown = UnobservedAt(goal);
  }
  RefreshSnapshot();
  t_last_update_s_ = t_s_;
}

bool Episode::HoldUntilObserved(const TimedPath& path, double t) {
  if (c_.observe_ahead_s <= 0.0) return false;
  std::vector<Eigen::Vector3d> unknown = UnobservedAhead(path, t);
  if (unknown.empty()) return false;
  ++result_.holds;
  const int max_steps = std::max(1, static_cast<int>(std::ceil(c_.observe_max_hold_s / c_.dt_s - 1e-9)));
  for (int s = 0; s < max_steps && !unknown.empty(); ++s) {
    Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : unknown) centroid_W += p;
    Step(c_.dt_s, q_, centroid_W / static_cast<double>(unknown.size()));
    result_.hold_s += c_.dt_s;
    unknown = UnobservedAhead(path, t);
  }
  if (!unknown.empty()) {
    ++result_.hold_timeouts;
    guard_.OnTimeOut(unknown, q_, path.q.back(), motion_s_);  // presumed occupied, or waived (observation_guard.h)
  }
  RefreshSnapshot();
  t_last_update_s_ = t_s_;
  return true;
}

void Episode::InitialScan(const JointVector& q0) {
  q_ = q0;
  const Eigen::Vector3d tool_W = (c_.X_WB * arm_.ForwardKinematics(q0)).translation();
  const int steps_per_scan = std::max(1, static_cast<int>(std::ceil(scanner_.scan_period_s() / c_.dt_s)));
  // one scan looking at the tool; with unknown = occupied, a sweep of the pan-and-tilt poses after it
  for (int s = 0; s < steps_per_scan; ++s) Step(s == 0 ? 0.0 : c_.dt_s, q0, tool_W);
  if (c_.unknown == UnknownSpace::kOccupied) {
    for (const Eigen::Vector2d& pt : c_.sweep_pan_tilt_rad) {
      const JointVector target = pan_tilt_.ClampToLimits(pt);
      const Eigen::Isometry3d X_WO = ScannerPose(arm_, pan_tilt_, c_.X_WB, q0, target);
      const Eigen::Vector3d aim_W = X_WO * Eigen::Vector3d(0.0, 0.0, 1.0);  // straight along that axis
      for (int s = 0; s < steps_per_scan * c_.sweep_scans_per_pose; ++s) Step(c_.dt_s, q0, aim_W);
    }
  }
  RefreshSnapshot();
  t_last_update_s_ = t_s_;
}

TransitResult Episode::Transit(int k, const JointVector& goal, const Eigen::Vector3d& goal_W) {
  transit_ = k;
  const double t0 = t_s_;
  TransitResult r;
  int recoveries = 0, explorations = 0;
  for (bool first = true; !r.reached; first = false) {
    if (!first) {
      const bool unseen_goal = r.last_status == PlanStatus::kInvalidGoal ||
                               r.last_status == PlanStatus::kNoPathWithinIterations;
      if (c_.unknown == UnknownSpace::kOccupied && unseen_goal && explorations < c_.max_explorations) {
        ++explorations;
        ++result_.explorations;
        Explore(goal, goal_W, &r);
      } else if (recoveries < c_.max_recoveries) {
        ++recoveries;
        ++r.replans;
        Retreat(goal_W);
      } else {
        break;
      }
    }
    if (c_.unknown == UnknownSpace::kOccupied) LookAtGoal(goal);
    r.reached = Execute(goal, goal_W, &r);
    if (!r.reached) CountFailure(r.last_status, &r);
  }
  r.waypoint = static_cast<int>((k + 1) % c_.waypoints_W.size());
  const Eigen::Isometry3d X_WT = c_.X_WB * arm_.ForwardKinematics(q_);
  r.error_m = (X_WT.translation() - goal_W).norm();
  r.error_deg = RotationDeg(X_WT.linear(), c_.R_WT);
  r.duration_s = t_s_ - t0;
  return r;
}

bool Episode::Execute(const JointVector& target, const Eigen::Vector3d& goal_W, TransitResult* r) {
  const StepObserver observe = [&](double /*t_local*/, const JointVector& q) {
    const Eigen::Vector3d p_prev_W = (c_.X_WB * arm_.ForwardKinematics(q_)).translation();
    const Eigen::Vector3d p_W = (c_.X_WB * arm_.ForwardKinematics(q)).translation();
    motion_s_ += c_.dt_s;
    return Step(c_.dt_s, q, AimPoint(p_prev_W, p_W, goal_W, c_.look_ahead_m));
  };
  const StepGuard guard = [&](const TimedPath& path, double t) { return HoldUntilObserved(path, t); };
  const StateValidity valid = [&](const JointVector& q) { return Valid(q); };
  const ExecutionTrace trace = ExecuteWithReplanning(q_, target, planner_, valid, arm_.VelocityLimits(), observe,
                                                     ExecutionOptions{c_.dt_s, c_.max_replans}, next_plan_, guard);
  next_plan_ += static_cast<std::uint64_t>(trace.replans) + 1;
  result_.plan_wall_s.insert(result_.plan_wall_s.end(), trace.plan_wall_s.begin(), trace.plan_wall_s.end());
  result_.plans += trace.replans + 1;
  r->replans += trace.replans;
  r->last_status = trace.last_status;
  return trace.reached;
}

bool Episode::ToolAt(const Eigen::Vector3d& p_W, const JointVector& seed, JointVector* q) const {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = c_.R_WT;
  X_WT.translation() = p_W;
  const Eigen::Isometry3d X_BT = c_.X_WB.inverse() * X_WT;
  JointVector s = seed;
  s[0] = X_BT.translation().x();
  s[1] = X_BT.translation().y();
  const IkResult ik = arm_.InverseKinematics(X_BT, arm_.ClampToLimits(s));
  *q = ik.q;
  return ik.converged && arm_.WithinLimits(ik.q);
}

bool Episode::Explore(const JointVector& goal, const Eigen::Vector3d& goal_W, TransitResult* r) {
  const Eigen::Vector3d p_W = (c_.X_WB * arm_.ForwardKinematics(q_)).translation();
  const double d = (goal_W - p_W).norm();
  bool moved = false;
  for (const double back_m : {0.6, 1.0, 1.4}) {  // short of the goal: above it, the arm hides the goal's voxels
    if (back_m >= d) break;
    JointVector view;
    const Eigen::Vector3d p_view_W = goal_W + (back_m / d) * (p_W - goal_W) +
                                     Eigen::Vector3d(0.0, 0.0, c_.explore_lift_m);
    if (!ToolAt(p_view_W, goal, &view) || !Valid(view) || (view - q_).norm() < 1e-6) continue;
    moved = Execute(view, goal_W, r);
    if (moved) break;
  }
  LookAlongCorridor(goal);
  return moved;
}

void Episode::LookAlongCorridor(const JointVector& goal) {
  const int steps_per_scan = std::max(1, static_cast<int>(std::ceil(scanner_.scan_period_s() / c_.dt_s)));
  const JointVector from = q_;
  constexpr int kStates = 8;
  for (int i = 1; i <= kStates; ++i) {
    const std::vector<Eigen::Vector3d> unknown = UnobservedAt(from +
                                                              (static_cast<double>(i) / kStates) * (goal - from));
    if (unknown.empty()) continue;
    Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : unknown) centroid_W += p;
    centroid_W /= static_cast<double>(unknown.size());
    for (int s = 0; s < steps_per_scan; ++s) Step(c_.dt_s, q_, centroid_W);
  }
  RefreshSnapshot();
  t_last_update_s_ = t_s_;
}

void Episode::Retreat(const Eigen::Vector3d& goal_W) {
  ++result_.recoveries;
  if (Valid(q_)) return;  // a plan failed from a valid start: the next attempt draws other samples
  // back along the executed motion (truly free: the arm went through it) to the latest state the map allows
  const int last = static_cast<int>(result_.samples.size()) - 1;
  int j = last;
  while (j >= 0 && !Valid(result_.samples[j].q_arm)) --j;
  if (j < 0) return;
  std::vector<JointVector> back;
  for (int i = last - 1; i >= j; --i) back.push_back(result_.samples[i].q_arm);
  for (const JointVector& q : back) {
    const Eigen::Vector3d p_W = (c_.X_WB * arm_.ForwardKinematics(q)).translation();
    Step(c_.dt_s, q, AimPoint(p_W, p_W, goal_W, c_.look_ahead_m));
  }
}

void Episode::Finish() {
  double clearance = std::numeric_limits<double>::infinity();
  for (const EpisodeSample& s : result_.samples) clearance = std::min(clearance, s.clearance_m);
  result_.min_clearance_m = clearance;
  result_.images = scanner_.images_taken();
  result_.presumed_voxels = guard_.presumed_W().size();
  result_.map_score = ScoreMap(map_, world_, workspace_W_);
  result_.occupied_voxels_W = map_.OccupiedVoxelCentres();
}

EpisodeResult Episode::Run() {
  const std::vector<JointVector> goals = WaypointConfigurations();
  q_pt_ = c_.q_pan_tilt_start;
  InitialScan(goals.front());
  const int n = static_cast<int>(goals.size());
  for (int k = 0; k < c_.cycles * n; ++k) {
    const int w = (k + 1) % n;
    result_.transits.push_back(Transit(k, goals[w], c_.waypoints_W[w]));
  }
  Finish();
  return std::move(result_);
}

}  // namespace

EpisodeResult RunEpisode(const EpisodeConfig& config, const ArmKinematics& arm, const ArmKinematics& pan_tilt) {
  return Episode(config, arm, pan_tilt).Run();
}

}  // namespace seatwin::manip
