#pragma once
/// @file
/// Progress display for long commands: a redrawn bar on a terminal, plain occasional lines otherwise,
/// nothing with --quiet.

#include <chrono>
#include <string>

namespace seatwin::tools {

class Progress {
 public:
  /// `quiet` silences everything; a terminal on stderr gets a bar, a pipe or file gets lines.
  explicit Progress(bool quiet);
  ~Progress();

  /// Reports progress in [0, 1] of the named stage.
  void Update(double fraction, const std::string& stage);

  /// Ends the bar (newline on a terminal).
  void Finish();

 private:
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  int last_percent_ = -1;
  std::string last_stage_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace seatwin::tools
