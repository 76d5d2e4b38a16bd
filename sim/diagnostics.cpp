#include "sim/diagnostics.h"

namespace seatwin::sim {

void Diagnostics::Warn(const std::string& kind, const std::string& message) {
  std::lock_guard lock(mutex_);
  ++counts_[kind];
  auto& kept = messages_[kind];
  if (static_cast<int>(kept.size()) < max_messages_) kept.push_back(message);
}

std::int64_t Diagnostics::Count(const std::string& kind) const {
  std::lock_guard lock(mutex_);
  auto it = counts_.find(kind);
  return it == counts_.end() ? 0 : it->second;
}

std::map<std::string, std::int64_t> Diagnostics::Counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

std::vector<std::string> Diagnostics::Messages(const std::string& kind) const {
  std::lock_guard lock(mutex_);
  auto it = messages_.find(kind);
  return it == messages_.end() ? std::vector<std::string>{} : it->second;
}

}  // namespace seatwin::sim
