#pragma once
/// @file
/// `InputError`: the one exception type for bad user input (scenario files, assets, command-line values),
/// thrown at set-up time only. Its message names where (`file:line:col`), what key (`sensors.mbes.beam_count`),
/// what was expected and what was found. Tools map it to exit code 2.

#include <stdexcept>
#include <string>

namespace seatwin::sim {

/// Where in an input file something is; line and column are 1-based, 0 when unknown.
struct FileLocation {
  std::string file;
  int line = 0;
  int column = 0;

  /// "file:line:col" (or "file" / "<input>" when parts are unknown).
  std::string ToString() const;
};

class InputError : public std::runtime_error {
 public:
  /// Formats "file:line:col: key 'path': expected X, found Y".
  InputError(FileLocation where, std::string key_path, std::string expected, std::string found);

  /// A free-form message with a location ("file:line:col: message").
  InputError(FileLocation where, const std::string& message);

  const FileLocation& where() const { return where_; }
  const std::string& key_path() const { return key_path_; }

  /// The message without its location prefix.
  const std::string& body() const { return body_; }

  /// The same error located at `where` (for validators that know the key but not the file position).
  InputError Relocated(FileLocation where) const;

 private:
  InputError(FileLocation where, std::string key_path, std::string body, int /*tag*/);
  FileLocation where_;
  std::string key_path_;
  std::string body_;
};

}  // namespace seatwin::sim
