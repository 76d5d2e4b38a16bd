#include "sensors/mbes/pan_tilt.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/error.h"

namespace seatwin::sensors::mbes {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct AxisState {
  double angle_deg;
  int direction;
  std::uint64_t passes;
};

// triangle wave between lo and hi starting at `start` moving up
AxisState Axis(double lo, double hi, double start, double speed_deg_s, double t_s) {
  if (speed_deg_s <= 0.0 || hi <= lo) return {start, +1, 0};
  const double span = hi - lo;
  const double travelled = (start - lo) + speed_deg_s * t_s;
  const double k = std::floor(travelled / span);
  const double frac = travelled - k * span;
  const bool even = static_cast<std::int64_t>(k) % 2 == 0;
  return {even ? lo + frac : hi - frac, even ? +1 : -1, static_cast<std::uint64_t>(std::max(0.0, k))};
}

double Quantise(double v, double step) { return step > 0.0 ? std::round(v / step) * step : v; }

}  // namespace

void PanTiltConfig::Validate(const std::string& p) const {
  if (tilt_max_deg < tilt_min_deg)
    throw sim::InputError({}, p + ".tilt_max_deg", ">= tilt_min_deg", std::to_string(tilt_max_deg));
  if (pan_max_deg < pan_min_deg)
    throw sim::InputError({}, p + ".pan_max_deg", ">= pan_min_deg", std::to_string(pan_max_deg));
  if (tilt_speed_deg_s > 0.0 && (tilt_start_deg < tilt_min_deg || tilt_start_deg > tilt_max_deg))
    throw sim::InputError({}, p + ".tilt_start_deg", "within [tilt_min_deg, tilt_max_deg]",
                          std::to_string(tilt_start_deg));
  if (pan_speed_deg_s > 0.0 && (pan_start_deg < pan_min_deg || pan_start_deg > pan_max_deg))
    throw sim::InputError({}, p + ".pan_start_deg", "within [pan_min_deg, pan_max_deg]", std::to_string(pan_start_deg));
}

PanTiltState PanTiltAt(const PanTiltConfig& c, sim::TimeNs t_ns) {
  PanTiltState s;
  s.t_ns = t_ns;
  if (!c.enabled) return s;
  const double t = sim::NsToSeconds(t_ns);
  const AxisState tilt = Axis(c.tilt_min_deg, c.tilt_max_deg, c.tilt_start_deg, c.tilt_speed_deg_s, t);
  const AxisState pan = Axis(c.pan_min_deg, c.pan_max_deg, c.pan_start_deg, c.pan_speed_deg_s, t);
  s.tilt_rad = tilt.angle_deg * kDegToRad;
  s.pan_rad = pan.angle_deg * kDegToRad;
  // the sweeping axis counts: tilt if it moves, otherwise pan
  const bool tilt_moves = c.tilt_speed_deg_s > 0.0 && c.tilt_max_deg > c.tilt_min_deg;
  s.direction = tilt_moves ? tilt.direction : pan.direction;
  s.sweep_index = static_cast<std::uint32_t>(tilt_moves ? tilt.passes : pan.passes);
  s.measured_tilt_rad = s.tilt_rad;
  s.measured_pan_rad = s.pan_rad;
  return s;
}

void AdvancePanTilt(const PanTiltConfig& c, sim::TimeNs t_ns, sim::Rng& rng, PanTiltState* state) {
  const double n_tilt = rng.Normal();
  const double n_pan = rng.Normal();
  *state = PanTiltAt(c, t_ns);
  if (!c.enabled) return;
  // encoder readings: angles at t + offset, plus white noise, quantised
  const PanTiltState read = PanTiltAt(c, t_ns + sim::SecondsToNs(c.time_offset_s));
  const double sigma = c.encoder_noise_deg * kDegToRad;
  const double step = c.encoder_resolution_deg * kDegToRad;
  state->measured_tilt_rad = Quantise(read.tilt_rad + sigma * n_tilt, step);
  state->measured_pan_rad = Quantise(read.pan_rad + sigma * n_pan, step);
}

Eigen::Matrix3d PanTiltRotation(double pan_rad, double tilt_rad) {
  return (Eigen::AngleAxisd(pan_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

}  // namespace seatwin::sensors::mbes
