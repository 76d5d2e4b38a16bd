#pragma once
/// @file
/// The manipulation experiment as one headless episode (issue 21; thesis Ch.6 §3.2, §5.2, Ch.7 §7.2.3, Figs 13–14):
/// the 8-DoF gantry + arm cycles its tool through way-points in a tank holding obstacles it does not know; the
/// laser scanner on the pan-and-tilt scans while the arm moves (manip/scanner_loop.h) and fills an OctoMap; RRT-Connect
/// plans against the map (unknown space free, as the thesis, or occupied after a pan-and-tilt sweep); the
/// time-parametrised path is followed and, at every map update, the rest of it is re-checked, aborted and replanned on
/// a conflict (manip/trajectory.h). The arm is scored against the TRUE world (exact primitives, never the map).
///
/// Frames: W the tank, z up, its floor z = 0, its inner walls x ∈ [0, L_x], y ∈ [0, L_y]; B the gantry base
/// (X_WB, axes parallel to W's); T the tool; O the scanner's optical frame.
/// Sequence: the tool starts at way-point 0; transit k goes to way-point (k + 1) mod n, for cycles · n transits.
/// Pan-and-tilt: every control step it turns at its velocity limits towards the aim point
///   a = p_WT + min(look_ahead_m, |g − p_WT|) · û,  û ∝ v̂ + ĝ: the bisector of the tool's direction of motion
///   over the last step and the direction to g, the transit's goal tool position (ĝ alone while it stands still)
/// so the scanner looks where the plan takes the tool and where it must go.
/// Guarded motion (EpisodeConfig::observe_ahead_s > 0; what the thesis's optimistic unknown = free lacks): the
/// scanner on the head sees only part of the space the next motion sweeps (it sits 0.25 m +x of the head, the arm
/// hides what is behind it), so before every step the voxels inside the arm's shapes at the path's states
///   q(t + h), h = dt, 2 dt, …, observe_ahead_s
/// are looked up; unknown ones in the workspace box, farther from the optical centre than the scanner's minimum
/// range + 0.2 m (nearer it cannot observe: there the guard is as blind as the thesis's planner), mean the motion would
/// enter unobserved space: the arm holds (the clock, the scanner and the map updates run on) and the pan-and-tilt aims
/// at the centroid of the unknown voxels of the earliest such state, until they are observed (the rest of the path is
/// then re-checked and replanned on a conflict, before the arm moves) or the hold times out: then the voxels still
/// unknown (e.g. inside a solid whose surface the scanner saw, or behind it) are presumed occupied for the planner —
/// unless they lie next to the arm where it stands (hidden by the arm itself) or next to the goal configuration: those
/// are waived, not held for again for observe_ahead_s of motion, while the guard keeps looking at every other voxel
/// (manip/observation_guard.h) — so the rest of the path, if it enters them, is aborted and replanned around them.
/// Between control steps the arm and pan-and-tilt are interpolated linearly
/// (the scanner's images fall between steps). Recovery: a transit whose execution fails retreats and tries again
/// (EpisodeConfig::max_recoveries).
/// Exploration (unknown = occupied, EpisodeConfig::max_explorations > 0; what a user of a real arm does when the
/// goal lies in space the initial sweep never saw): when an execution ends on an invalid goal or with no path, the
/// arm moves to a next-best viewpoint towards the goal — the first of the tool positions
///   p_v = g + r (p_T − g) / |p_T − g| + (0, 0, explore_lift_m),  r = 0.6, 1.0, 1.4 m < |p_T − g|
/// (short of the goal: from above it the arm would hide the goal's own voxels; the tool's attitude R_WT, by IK)
/// whose configuration is valid in the map and reached by a plan (an execution like any other, guarded) — and
/// from there the pan-and-tilt looks, one scan each, at the unknown voxels of the arm's shapes at the states
///   q(σ) = q_v + σ (q_goal − q_v),  σ = 1/8, 2/8, …, 1
/// (the corridor to the goal, then the goal); then the transit plans again. Determinism: the scanner's images draw from
/// Rng(seed, "laser.image", k), the joint readings at image k from Rng(seed, "manip.encoders", k), plan p of the
/// episode from Rng(seed, "manip.rrt_connect", p); nothing depends on wall time or thread count.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "manip/collision.h"
#include "manip/kinematics.h"
#include "manip/occupancy_map.h"
#include "manip/planner.h"
#include "manip/scanner_loop.h"
#include "scenes/scene.h"

namespace seatwin::manip {

struct EpisodeConfig {
  std::uint64_t seed = 1;
  Eigen::Vector3d tank_size_m{4.5, 3.5, 2.0};  ///< inner length, width, depth (W's extent)
  double tank_wall_m = 0.1;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  std::vector<WorldShape> obstacles;                   ///< the true obstacles (X_LS = X_WS)
  std::vector<Eigen::Vector3d> waypoints_W;            ///< tool positions
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();  ///< the tool's attitude at every way-point (constant)
  JointVector q_arm_seed;        ///< IK seed of the arm joints (gantry joints set under the way-point)
  JointVector q_pan_tilt_start;  ///< (pan, tilt), rad
  int cycles = 3;
  double dt_s = 0.1;  ///< control step
  double map_resolution_m = 0.02;
  UnknownSpace unknown = UnknownSpace::kFree;
  double map_update_period_s = 0.5;  ///< the planner's snapshot is refreshed (and the path re-checked) this often
  double padding_m = 0.03;           ///< the arm's shapes grown by this against the map
  double look_ahead_m = 0.6;
  /// joint readings (manip/scanner_loop.h ReadJoints): σ of a prismatic (m) and a revolute (rad) joint's reading,
  /// arm and pan-and-tilt; the scans are placed (and the arm's own points removed) at the joints as read
  double encoder_sigma_m = 0.0, encoder_sigma_rad = 0.0;
  /// the believed optical frame in the true one (a scanner–arm miscalibration): X_WO_belief = X_WO(q_read) · E
  Eigen::Isometry3d scanner_mount_error = Eigen::Isometry3d::Identity();
  double true_check_step = 0.01;  ///< joint-space step of the exact contact checks along executed motion
  std::vector<Eigen::Vector2d> sweep_pan_tilt_rad;  ///< unknown = occupied: pan-and-tilt poses of the initial sweep
  int sweep_scans_per_pose = 1;
  int max_replans = 20;  ///< per execution
  /// a transit whose execution ends short of its goal (no plan from where the arm stands: its padded shapes
  /// meet newly mapped voxels, or the iterations ran out) retreats along its executed motion to the latest state
  /// the map allows and executes again, at most this many times
  int max_recoveries = 3;
  /// unknown = occupied: after an execution that ends on an invalid goal or with no path (the goal or the way to it
  /// unseen), the next-best view towards the goal (Episode::Explore, file header), at most this many per transit
  /// (not counted as recoveries); 0: off. explore_lift_m: the viewpoints' tool height above the straight tool line.
  int max_explorations = 0;
  double explore_lift_m = 0.3;
  /// Guarded motion ("look before you move", manip/episode.h file header): before every control step, the arm's
  /// link shapes grown by observe_margin_m at the path's states over the next observe_ahead_s must lie in observed
  /// space (at most observe_max_unknown unknown voxels inside the workspace box); else the arm holds and the
  /// pan-and-tilt looks at the unknown voxels, for at most observe_max_hold_s (then the voxels still unknown are
  /// presumed occupied, or waived for observe_ahead_s of motion next to the arm or the goal:
  /// manip/observation_guard.h). observe_ahead_s = 0: off (the thesis).
  double observe_ahead_s = 0.0;
  double observe_margin_m = 0.0;
  int observe_max_unknown = 0;
  double observe_max_hold_s = 3.0;
  PlannerOptions planner;
  ScannerLoopConfig scanner;
  /// null, or ScannerLoop::MakeTriangulator(scanner, …) built once for many episodes with this `scanner`
  /// (a bench's cache of a constant: the same points as building it per episode)
  std::shared_ptr<const optics::StripeTriangulator> scanner_triangulator;
};

/// One executed control step.
struct EpisodeSample {
  double t_s = 0.0;
  int transit = -1;  ///< -1: the initial scan / sweep
  JointVector q_arm, q_pan_tilt;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  double clearance_m = 0.0;  ///< the arm's distance to the true world at this step
};

struct TransitResult {
  int waypoint = 0;
  bool reached = false;
  int replans = 0;
  double error_m = 0.0, error_deg = 0.0;  ///< tool pose at the end against the way-point (true FK)
  double duration_s = 0.0;
  /// how its executions ended short (one count per failed execution, by the last plan's status): the start
  /// invalid in the map, the goal invalid, no path within the planner's iterations, the replans used up
  int invalid_start = 0, invalid_goal = 0, no_path = 0, replans_exhausted = 0;
  PlanStatus last_status = PlanStatus::kSolved;  ///< how the latest execution's last plan ended
};

/// Voxels of the scored box against the true world: a voxel (half-open, [k·res, (k+1)·res) per axis) is truly
/// occupied when it meets a true solid (exact for axis-aligned boxes; for spheres and cylinders: its centre within
/// half a voxel edge of the solid).
struct MapScore {
  std::size_t right = 0, wrong = 0, unknown = 0;
  std::size_t free_in_solid = 0;     ///< of the wrong: mapped free, truly occupied
  std::size_t occupied_in_free = 0;  ///< of the wrong: mapped occupied, truly free
};

struct EpisodeResult {
  std::vector<EpisodeSample> samples;
  std::vector<TransitResult> transits;
  int collision_steps = 0;       ///< executed motions (control steps) along which the arm touched the true world
  int contacts = 0;              ///< (arm shape, world shape) contacts summed over the checked sub-steps
  double min_clearance_m = 0.0;  ///< over the executed steps
  double tool_path_length_m = 0.0;
  double joint_path_length = 0.0;  ///< joint-space (m and rad mixed)
  int plans = 0;
  int recoveries = 0;     ///< retreat-and-retry attempts
  int explorations = 0;   ///< next-best-view moves and looks (unknown = occupied)
  int holds = 0;          ///< guarded-motion holds (the next motion entered unobserved space)
  int hold_timeouts = 0;  ///< of them, ended by observe_max_hold_s with the space still unobserved
  double hold_s = 0.0;    ///< time spent holding
  std::size_t presumed_voxels = 0;
  std::vector<double> plan_wall_s;  ///< wall time of every plan (s): benches only, never an output  ///< unknown voxels
                                    ///< presumed occupied after holds that timed out
  std::uint64_t images = 0;
  std::size_t points_inserted = 0, arm_points_removed = 0;
  std::size_t dim_near_points = 0;  ///< dropped as the light curtain (ScannerLoopConfig::near_min_peak_dn)
  MapScore map_score;
  std::vector<Eigen::Vector3d> occupied_voxels_W;  ///< the final map's occupied voxel centres (the belief)
  std::vector<WorldShape> world;                   ///< the true world (tank slabs, obstacles)
};

/// The tank's floor and four walls as boxes (the inner faces at z = 0, x = 0, L_x, y = 0, L_y).
std::vector<WorldShape> TankShapes(const Eigen::Vector3d& size_m, double wall_m);

/// The true world as a scene (one object per shape, `segments` facets around curved ones): the tank's material
/// "tank", the obstacles' "obstacle".
scenes::Scene WorldScene(const std::vector<WorldShape>& world, std::size_t tank_shapes, int segments);

/// Scores `map` over the voxels of box_W (file header of MapScore).
MapScore ScoreMap(const OccupancyMap& map, const std::vector<WorldShape>& world, const Eigen::AlignedBox3d& box_W);

/// Runs the episode. @pre arm: the 8-DoF gantry_arm chain, pan_tilt: the pan_tilt chain whose base link is on `arm`
/// @throws sim::InputError when a way-point has no IK solution within the limits (key "manipulator.waypoints_m[i]")
EpisodeResult RunEpisode(const EpisodeConfig& config, const ArmKinematics& arm, const ArmKinematics& pan_tilt);

}  // namespace seatwin::manip
