#include "tools/seatwin/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>

namespace seatwin::tools {

Progress::Progress(bool quiet)
    : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(double fraction, const std::string& stage) {
  if (quiet_ || finished_) return;
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    // redraw at most 10 times a second, or when the stage changes
    if (stage == last_stage_ && percent == last_percent_) return;
    if (stage == last_stage_ && now - last_draw_ < std::chrono::milliseconds(100) && percent < 100) return;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%%  %-12s %6.1f s", filled, "##############################", kWidth - filled,
                 "", percent, stage.c_str(), elapsed_s);
    std::fflush(stderr);
  } else {
    // plain lines: one per stage and one per 25 %
    if (stage == last_stage_ && percent / 25 == last_percent_ / 25) return;
    // with the process's CPU time (all threads): on a shared machine the steadier figure of a stage
    timespec cpu{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    const double cpu_s = static_cast<double>(cpu.tv_sec) + 1e-9 * static_cast<double>(cpu.tv_nsec);
    std::fprintf(stderr, "seatwin: %-12s %3d%%  (%.1f s, cpu %.1f s)\n", stage.c_str(), percent, elapsed_s, cpu_s);
  }
  last_stage_ = stage;
  last_percent_ = percent;
  last_draw_ = now;
}

void Progress::Finish() {
  if (quiet_ || finished_) return;
  finished_ = true;
  if (tty_ && last_percent_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace seatwin::tools
