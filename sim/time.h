#pragma once
/// @file
/// Simulation time as integer nanoseconds, and drift-free sensor schedules.
///
/// All timestamps in seatwin are `sim::TimeNs` (int64 nanoseconds since the start of the run, t = 0).
/// Floating-point seconds appear only at the edges (file formats, configs with `_s` suffix).

#include <cstdint>

namespace seatwin::sim {

/// Time in integer nanoseconds since run start.
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerSecond = 1'000'000'000;

/// Seconds (double) to nanoseconds, rounded to the nearest nanosecond.
TimeNs SecondsToNs(double t_s);

/// Nanoseconds to seconds (double).
constexpr double NsToSeconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }

/// A periodic schedule t_k = t0 + round(k · 1e9 / rate_hz) ns, computed from k directly each time so that
/// it never accumulates rounding drift (t_k for k = 10^9 is exact to the nanosecond).
class Schedule {
 public:
  /// @pre rate_hz > 0
  Schedule(double rate_hz, TimeNs t0_ns = 0);

  /// Time of tick k (k ≥ 0).
  TimeNs TickTime(std::int64_t k) const;

  /// The first tick index whose time is ≥ t_ns.
  std::int64_t FirstTickAtOrAfter(TimeNs t_ns) const;

  /// Number of ticks with time in [t0, t_end_ns].
  std::int64_t TickCount(TimeNs t_end_ns) const;

  double rate_hz() const { return rate_hz_; }
  TimeNs t0_ns() const { return t0_ns_; }

 private:
  double rate_hz_;
  TimeNs t0_ns_;
};

}  // namespace seatwin::sim
