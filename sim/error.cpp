#include "sim/error.h"

namespace seatwin::sim {

std::string FileLocation::ToString() const {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s.push_back(':');
    s.append(std::to_string(line));
    if (column > 0) {
      s.push_back(':');
      s.append(std::to_string(column));
    }
  }
  return s;
}

namespace {
std::string FormatKeyError(const FileLocation& where, const std::string& key_path,
                           const std::string& expected, const std::string& found) {
  std::string s = where.ToString() + ": ";
  if (!key_path.empty()) s += "key '" + key_path + "': ";
  s += "expected " + expected + ", found " + found;
  return s;
}
}  // namespace

InputError::InputError(FileLocation where, std::string key_path, std::string expected, std::string found)
    : std::runtime_error(FormatKeyError(where, key_path, expected, found)),
      where_(std::move(where)),
      key_path_(std::move(key_path)) {}

InputError::InputError(FileLocation where, const std::string& message)
    : std::runtime_error(where.ToString() + ": " + message), where_(std::move(where)) {}

}  // namespace seatwin::sim
