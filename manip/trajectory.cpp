#include "manip/trajectory.h"

#include <algorithm>
#include <chrono>

namespace seatwin::manip {

JointVector TimedPath::At(double t) const {
  if (q.empty()) return {};
  if (t <= 0.0 || q.size() == 1) return q.front();
  if (t >= duration_s()) return q.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(t_s.begin(), t_s.end(), t) - t_s.begin()) - 1;
  const double T = t_s[k + 1] - t_s[k];
  return q[k] + (q[k + 1] - q[k]) * ((t - t_s[k]) / T);  // TP-2
}

TimedPath TimeParametrise(const JointPath& path, const JointVector& v_max) {
  TimedPath timed;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k == 0) {
      timed.t_s.push_back(0.0);
      timed.q.push_back(path[0]);
      continue;
    }
    const double T = (path[k] - path[k - 1]).cwiseAbs().cwiseQuotient(v_max).maxCoeff();  // TP-1
    if (T <= 0.0) continue;                                                               // a repeated waypoint
    timed.t_s.push_back(timed.t_s.back() + T);
    timed.q.push_back(path[k]);
  }
  return timed;
}

namespace {

/// The remaining motion from the current state: q_now, then the knots after time t.
JointPath Remaining(const TimedPath& timed, double t, const JointVector& q_now) {
  JointPath rest{q_now};
  for (std::size_t k = 0; k < timed.q.size(); ++k) {
    if (timed.t_s[k] > t) rest.push_back(timed.q[k]);
  }
  return rest;
}

}  // namespace

ExecutionTrace ExecuteWithReplanning(const JointVector& start, const JointVector& goal,
                                     const JointSpacePlanner& planner, const StateValidity& valid,
                                     const JointVector& v_max, const StepObserver& observe,
                                     const ExecutionOptions& options, std::uint64_t first_plan_index,
                                     const StepGuard& guard) {
  ExecutionTrace trace;
  trace.t_s.push_back(0.0);
  trace.q.push_back(start);
  const auto timed_plan = [&](const JointVector& from, std::uint64_t index) {
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult p = planner.Plan(from, goal, valid, index);
    trace.last_status = p.status;
    trace.plan_wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return p;
  };
  PlanResult plan = timed_plan(start, first_plan_index);
  double t_episode = 0.0;
  const auto conflict = [&](const TimedPath& timed, double t, const JointVector& q) {
    return FirstInvalidSegment(Remaining(timed, t, q), valid, planner.options().motion_step) >= 0;
  };
  while (plan.solved()) {
    const TimedPath timed = TimeParametrise(plan.path, v_max);
    bool aborted = false;
    for (double t = options.dt_s; !aborted; t += options.dt_s) {
      const double t_before = std::min(t - options.dt_s, timed.duration_s());
      if (guard && guard(timed, t_before) && conflict(timed, t_before, trace.q.back())) {
        aborted = true;  // what the guard's look revealed blocks the rest: replan from here, before moving
        t_episode += t_before;
        break;
      }
      const double t_clamped = std::min(t, timed.duration_s());
      const JointVector q = timed.At(t_clamped);
      trace.t_s.push_back(t_episode + t_clamped);
      trace.q.push_back(q);
      const bool world_changed = observe(t_episode + t_clamped, q);
      if (t_clamped >= timed.duration_s()) {
        trace.reached = true;
        return trace;
      }
      if (world_changed && conflict(timed, t_clamped, q)) {
        aborted = true;
        t_episode += t_clamped;
      }
    }
    trace.abort_steps.push_back(static_cast<int>(trace.q.size()) - 1);
    if (trace.replans == options.max_replans) break;
    ++trace.replans;
    plan = timed_plan(trace.q.back(), first_plan_index + trace.replans);
  }
  return trace;
}

}  // namespace seatwin::manip
