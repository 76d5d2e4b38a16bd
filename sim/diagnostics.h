#pragma once
/// @file
/// The diagnostics sink: library code never prints; it reports warnings here, counted by kind, and the
/// tools decide what to show (a summary table at the end of a run, `manifest.json`).

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace seatwin::sim {

/// Thread-safe warning counter. Keeps the first `max_messages_per_kind` messages of each kind.
class Diagnostics {
 public:
  explicit Diagnostics(int max_messages_per_kind = 5) : max_messages_(max_messages_per_kind) {}

  /// Counts one warning of `kind` (a short stable key such as "mbes.no_return") with a message.
  void Warn(const std::string& kind, const std::string& message);

  /// Total warnings of one kind (0 if none).
  std::int64_t Count(const std::string& kind) const;

  /// All counts, sorted by kind.
  std::map<std::string, std::int64_t> Counts() const;

  /// The kept messages of one kind.
  std::vector<std::string> Messages(const std::string& kind) const;

 private:
  mutable std::mutex mutex_;
  int max_messages_;
  std::map<std::string, std::int64_t> counts_;
  std::map<std::string, std::vector<std::string>> messages_;
};

}  // namespace seatwin::sim
