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
std::string FormatKeyBody(const std::string& key_path, const std::string& expected, const std::string& found) {
  std::string s;
  if (!key_path.empty()) s += "key '" + key_path + "': ";
  s += "expected " + expected + ", found " + found;
  return s;
}
}  // namespace

InputError::InputError(FileLocation where, std::string key_path, std::string body, int /*tag*/)
    : std::runtime_error(where.ToString() + ": " + body),
      where_(std::move(where)),
      key_path_(std::move(key_path)),
      body_(std::move(body)) {}

InputError::InputError(FileLocation where, std::string key_path, std::string expected, std::string found)
    : InputError(std::move(where), key_path, FormatKeyBody(key_path, expected, found), 0) {}

InputError::InputError(FileLocation where, const std::string& message)
    : InputError(std::move(where), std::string(), message, 0) {}

InputError InputError::Relocated(FileLocation where) const { return InputError(std::move(where), key_path_, body_, 0); }

}  // namespace seatwin::sim
