#include "vehicle/guidance.h"

#include <algorithm>
#include <cmath>

namespace seatwin::vehicle {

namespace {

Eigen::Vector2d SatNorm(const Eigen::Vector2d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector2d(v * (limit / n)) : v;
}

double HeadingFor(const Leg& leg, const Eigen::Vector2d& p, double path_heading) {
  switch (leg.heading_mode) {
    case HeadingMode::kAlongPath: return path_heading;
    case HeadingMode::kTowardsPoint: {
      const Eigen::Vector2d d = leg.heading_point_W - p;
      return d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : path_heading;
    }
    case HeadingMode::kFixed: return leg.heading_rad;
  }
  return path_heading;
}

}  // namespace

Guidance::Guidance(MissionPlan plan, const ControllerConfig& controller)
    : plan_(std::move(plan)),
      kp_(controller.position_kp_per_s),
      v_max_(controller.max_cross_speed_mps),
      los_(controller.line_following == "los"),
      lookahead_m_(controller.los_lookahead_m) {}

GuidanceOutput Guidance::Evaluate(const Leg& leg, const RigidBodyState& x, std::optional<double> altitude_m,
                                  double leg_elapsed_s, bool* done) const {
  GuidanceOutput out;
  const Eigen::Vector2d p = x.X_WB.head<2>();
  double vertical_target = leg.vertical_a_m;
  if (leg.type == Leg::Type::kLine) {
    // along/cross-track decomposition of the line a → b
    const Eigen::Vector2d ab = leg.b_W - leg.a_W;
    const double L = ab.norm();
    const Eigen::Vector2d t = ab / L;
    const Eigen::Vector2d n(-t.y(), t.x());
    const double s = (p - leg.a_W).dot(t);
    const double e = (p - leg.a_W).dot(n);
    const double to_end = (leg.b_W - p).norm();
    *done = to_end < plan_.acceptance_radius_m || s >= L;
    const double u = std::min(leg.speed_mps, 0.1 + kp_ * to_end);
    const double chi_line = std::atan2(t.y(), t.x());
    if (los_) {
      // line of sight: steer the ground course towards a point Δ ahead on the line
      const double chi_d = chi_line - std::atan(e / lookahead_m_);
      out.reference.v_W_mps = u * Eigen::Vector2d(std::cos(chi_d), std::sin(chi_d));
      out.reference.heading_rad = HeadingFor(leg, p, chi_d);
    } else {
      // cross-track velocity with the heading along the line
      out.reference.v_W_mps = u * t - std::clamp(kp_ * e, -v_max_, v_max_) * n;
      out.reference.heading_rad = HeadingFor(leg, p, chi_line);
    }
    out.on_line = leg.surveyed;
    out.cross_track_m = e;
    const double a = std::clamp(s / L, 0.0, 1.0);
    vertical_target = (1.0 - a) * leg.vertical_a_m + a * leg.vertical_b_m;
  } else {
    // station keeping at a
    *done = leg_elapsed_s >= leg.duration_s;
    out.reference.v_W_mps = SatNorm(kp_ * (leg.a_W - p), v_max_);
    out.reference.heading_rad = HeadingFor(leg, p, x.X_WB[5]);
  }
  // vertical error: depth, or measured altitude
  if (plan_.altitude_mode) {
    out.vertical_valid = altitude_m.has_value();
    out.vertical_error_m = out.vertical_valid ? *altitude_m - vertical_target : 0.0;
    out.reference.vertical_error_m = out.vertical_error_m;
  } else {
    out.vertical_error_m = x.X_WB[2] - vertical_target;
    out.reference.vertical_error_m = -out.vertical_error_m;
  }
  // a settling hold also waits for the vertical target (bounded by its timeout)
  if (leg.type == Leg::Type::kHold && leg.settle_tolerance_m > 0.0 && *done && leg_elapsed_s < leg.settle_timeout_s)
    *done = out.vertical_valid && std::abs(out.vertical_error_m) < leg.settle_tolerance_m;
  return out;
}

GuidanceOutput Guidance::Update(const RigidBodyState& x, std::optional<double> altitude_m, double dt_s,
                                GuidanceState* state) const {
  // past the last leg: keep station at the final target
  if (plan_.legs.empty() || state->complete) {
    Leg hold;
    hold.type = Leg::Type::kHold;
    hold.heading_mode = HeadingMode::kFixed;
    if (!plan_.legs.empty()) {
      const Leg& last = plan_.legs.back();
      hold.a_W = hold.b_W = last.b_W;
      hold.vertical_a_m = hold.vertical_b_m = last.vertical_b_m;
      const Eigen::Vector2d d = last.b_W - last.a_W;
      hold.heading_rad = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : last.heading_rad;
    } else {
      hold.a_W = hold.b_W = x.X_WB.head<2>();
      hold.vertical_a_m = hold.vertical_b_m = plan_.altitude_mode ? altitude_m.value_or(0.0) : x.X_WB[2];
      hold.heading_rad = x.X_WB[5];
    }
    hold.duration_s = 1e300;
    bool done = false;
    state->complete = true;
    GuidanceOutput out = Evaluate(hold, x, altitude_m, 0.0, &done);
    return out;
  }
  // advance through finished legs (at most a few per step)
  state->leg_elapsed_s += dt_s;
  for (int guard = 0; guard < 16; ++guard) {
    bool done = false;
    GuidanceOutput out = Evaluate(plan_.legs[state->leg], x, altitude_m, state->leg_elapsed_s, &done);
    if (!done) return out;
    ++state->leg;
    state->leg_elapsed_s = 0.0;
    if (state->leg >= plan_.legs.size()) {
      state->complete = true;
      state->leg = plan_.legs.size() - 1;
      return Update(x, altitude_m, 0.0, state);
    }
  }
  bool done = false;
  return Evaluate(plan_.legs[state->leg], x, altitude_m, state->leg_elapsed_s, &done);
}

}  // namespace seatwin::vehicle
