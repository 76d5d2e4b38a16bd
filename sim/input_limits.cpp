#include "sim/input_limits.h"

#include <fstream>
#include <system_error>

namespace seatwin::sim {

namespace fs = std::filesystem;

std::string ReadFileCapped(const fs::path& path, std::uint64_t max_bytes, const std::string& limit_name) {
  const FileLocation where{path.string()};
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(where, "cannot open file for reading");
  if (!fs::is_regular_file(st)) throw InputError(where, "not a regular file (a folder, device or pipe)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(where, "cannot read the file size: " + ec.message());
  if (size > max_bytes)
    throw InputError(where, "file of " + std::to_string(size) + " bytes exceeds the limit " + limit_name + " = " +
                                std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where, "cannot open file for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  bytes.resize(static_cast<std::size_t>(in.gcount()));  // (a file that shrank meanwhile)
  return bytes;
}

void CheckJsonDepth(std::string_view text, int max_depth, const std::string& file) {
  int depth = 0, line = 1, column = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
    }
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw InputError(FileLocation{file, line, column},
                         "JSON nested deeper than the limit kMaxJsonDepth = " + std::to_string(max_depth));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace seatwin::sim
