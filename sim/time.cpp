#include "sim/time.h"

#include <cmath>

#include "sim/assert.h"

namespace seatwin::sim {

TimeNs SecondsToNs(double t_s) { return static_cast<TimeNs>(std::llround(t_s * 1e9)); }

Schedule::Schedule(double rate_hz, TimeNs t0_ns) : rate_hz_(rate_hz), t0_ns_(t0_ns) {
  SEATWIN_DEMAND(rate_hz > 0.0 && std::isfinite(rate_hz));
}

TimeNs Schedule::TickTime(std::int64_t k) const {
  // long double keeps k·1e9/rate exact to the nanosecond for any run length we simulate
  const long double t = static_cast<long double>(k) * 1e9L / static_cast<long double>(rate_hz_);
  return t0_ns_ + static_cast<TimeNs>(std::llround(t));
}

std::int64_t Schedule::FirstTickAtOrAfter(TimeNs t_ns) const {
  if (t_ns <= t0_ns_) return 0;
  // estimate, then correct by at most a step either way
  const long double dt = static_cast<long double>(t_ns - t0_ns_);
  auto k = static_cast<std::int64_t>(std::floor(dt * rate_hz_ / 1e9L));
  while (k > 0 && TickTime(k - 1) >= t_ns) --k;
  while (TickTime(k) < t_ns) ++k;
  return k;
}

std::int64_t Schedule::TickCount(TimeNs t_end_ns) const {
  if (t_end_ns < t0_ns_) return 0;
  return FirstTickAtOrAfter(t_end_ns + 1);
}

}  // namespace seatwin::sim
