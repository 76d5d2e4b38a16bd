#pragma once
/// @file
/// The timing helpers every benchmark of seatwin-bench uses: wall and CPU clocks, the least-of and median
/// statistics, the peak resident set and the load average. The machine is usually shared, so benchmarks
/// prefer the calling thread's CPU time (immune to other processes' load) and report wall time beside it.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace seatwin::bench {

using Clock = std::chrono::steady_clock;

/// Wall seconds from `t0` to now.
inline double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Wall seconds from `a` to `b`.
inline double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/// CPU seconds of the calling thread (CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// CPU seconds of the whole process, all threads (CLOCK_PROCESS_CPUTIME_ID).
inline double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The least thread-CPU time of `reps` (≥ 1) runs of f: the usual guard against interference.
template <class F>
double MinThreadCpu(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double c0 = ThreadCpuSeconds();
    f();
    best = std::min(best, ThreadCpuSeconds() - c0);
  }
  return best;
}

/// The median (the mean of the middle two for an even count); 0 for an empty vector.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

/// Peak resident set of this process (VmHWM), GB; 0 when unknown.
inline double PeakRssGb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);
  return 0.0;
}

/// The 1-minute load average (/proc/loadavg); 0 when unknown.
inline double LoadAverage() {
  double l = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = 0.0;
    std::fclose(f);
  }
  return l;
}

}  // namespace seatwin::bench
