#pragma once
/// @file
/// Time parametrisation of a joint-space path under velocity limits, and a replanning executor.
///
/// Parametrisation (each segment a straight joint-space line at constant velocity, all joints synchronised):
///   T_k = max_i |q_{k+1,i} − q_{k,i}| / v_max,i                       (TP-1: the slowest joint at its limit)
///   q(t) = q_k + (t − t_k)/T_k · (q_{k+1} − q_k),  t ∈ [t_k, t_k + T_k] (TP-2)
/// so |q̇_i| ≤ v_max,i everywhere, with equality for the limiting joint of each segment.
///
/// Execution with replanning (thesis Ch.6 §5.2): the arm follows the timed path at steps of dt; after every step
/// the world may change (a scan inserted, the map snapshot swapped in the validity); when it did, the rest of the
/// path from the current state is re-checked and, on a conflict, the motion is aborted and a new plan from the
/// current state to the goal replaces it.

#include <cstdint>
#include <functional>
#include <vector>

#include "manip/planner.h"

namespace seatwin::manip {

struct TimedPath {
  std::vector<double> t_s;  ///< knot times, t_s[0] = 0
  JointPath q;              ///< knot configurations
  double duration_s() const { return t_s.empty() ? 0.0 : t_s.back(); }
  /// q(t) by TP-2, clamped to [0, duration].
  JointVector At(double t) const;
};

/// TP-1 over a path. @pre v_max > 0 elementwise, every q the size of v_max
TimedPath TimeParametrise(const JointPath& path, const JointVector& v_max);

struct ExecutionOptions {
  double dt_s = 0.1;     ///< control step
  int max_replans = 20;  ///< give up after this many replans
};

struct ExecutionTrace {
  bool reached = false;
  int replans = 0;
  std::vector<double> t_s;       ///< time of every executed step
  JointPath q;                   ///< configuration at every executed step (start first)
  std::vector<int> abort_steps;  ///< indices into q where a plan was aborted
  /// the last plan's status: kSolved when reached, or when the replans ran out (max_replans) with a plan in hand
  PlanStatus last_status = PlanStatus::kSolved;
  /// wall time of every Plan call (s): for benches only, never an output (not deterministic)
  std::vector<double> plan_wall_s;
};

/// Called after every executed step with (time, configuration); returns true when the world changed since the
/// last call (so the rest of the path must be re-checked).
using StepObserver = std::function<bool(double t_s, const JointVector& q)>;

/// Called before every step with the timed path being followed and the time t along it (the arm at path.At(t)):
/// it may hold the arm there (the caller's clock and scanner run on: e.g. to look at the space the next motion
/// enters before entering it) and returns true when the world changed while it held, so that the rest of the path
/// is re-checked (and aborted and replanned on a conflict) before the step is taken. Empty: never holds.
using StepGuard = std::function<bool(const TimedPath& path, double t_s)>;

/// Plans start → goal and follows it, replanning on conflicts (file header); before each step the guard (if any)
/// may hold. Plan k of the episode uses plan_index = first_plan_index + k.
ExecutionTrace ExecuteWithReplanning(const JointVector& start, const JointVector& goal,
                                     const JointSpacePlanner& planner, const StateValidity& valid,
                                     const JointVector& v_max, const StepObserver& observe,
                                     const ExecutionOptions& options = {}, std::uint64_t first_plan_index = 0,
                                     const StepGuard& guard = {});

}  // namespace seatwin::manip
