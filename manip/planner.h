#pragma once
/// @file
/// Joint-space path planning with OMPL's RRT-Connect (Kuffner & LaValle 2000), deterministic:
/// - the planner stops after `max_iterations` evaluations of its termination condition (one per RRT-Connect
///   iteration), never on wall time;
/// - every sample comes from a state sampler of ours drawing from `sim::Rng(seed, stream, plan_index)`, and the
///   base sampler's OMPL generator is seeded locally from the same Rng (never from OMPL's process-global seed);
///   the trees' nearest-neighbour structure is OMPL's linear scan (GNAT's k-centres draw from an RNG of their
///   own); RRT-Connect's own `rng_` member is not drawn from by its solve() (OMPL 1.5.2);
/// - the path is shortened by a greedy deterministic shortcut (OMPL's PathSimplifier draws random states).
/// So a plan is a pure function of (start, goal, validity, options, plan_index).
///
/// Motions are valid when every state at joint-space steps of at most `motion_step` (Euclidean in q; m and rad
/// mixed, as OMPL's RealVectorStateSpace) along the straight segment is valid.

#include <cstdint>
#include <functional>
#include <vector>

#include "manip/kinematics.h"

namespace seatwin::manip {

using JointPath = std::vector<JointVector>;
using StateValidity = std::function<bool(const JointVector&)>;

struct PlannerOptions {
  std::uint64_t seed = 1;
  std::uint64_t stream = 0;    ///< default: StreamId("manip.rrt_connect") (set by the constructor when 0)
  int max_iterations = 20000;  ///< RRT-Connect iterations before giving up
  double range = 0.5;          ///< longest tree edge (joint-space Euclidean)
  double motion_step = 0.02;   ///< validity checks along a motion (joint-space Euclidean)
  bool shortcut = true;        ///< greedy shortcut of the solution
};

enum class PlanStatus { kSolved, kInvalidStart, kInvalidGoal, kNoPathWithinIterations };

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPathWithinIterations;
  JointPath path;  ///< start … goal when solved
  bool solved() const { return status == PlanStatus::kSolved; }
};

class JointSpacePlanner {
 public:
  /// Joint bounds [lower, upper] of the state space. @pre lower.size() == upper.size(), lower <= upper
  JointSpacePlanner(JointVector lower, JointVector upper, PlannerOptions options = {});

  /// RRT-Connect from start to goal; `plan_index` selects the Rng index (one per plan of an episode).
  PlanResult Plan(const JointVector& start, const JointVector& goal, const StateValidity& valid,
                  std::uint64_t plan_index) const;

  const PlannerOptions& options() const { return options_; }

 private:
  JointVector lower_, upper_;
  PlannerOptions options_;
};

/// Whether the straight motion a → b is valid at steps of at most `step` (both ends included).
bool MotionValid(const JointVector& a, const JointVector& b, const StateValidity& valid, double step);

/// Index i of the first invalid segment path[i] → path[i+1], or -1 when the whole path is valid.
int FirstInvalidSegment(const JointPath& path, const StateValidity& valid, double step);

/// Greedy shortcut: from each kept waypoint, jump to the farthest later waypoint reachable by a valid motion.
JointPath Shortcut(const JointPath& path, const StateValidity& valid, double step);

/// Σ |q_{k+1} − q_k| (joint-space Euclidean).
double PathLength(const JointPath& path);

}  // namespace seatwin::manip
