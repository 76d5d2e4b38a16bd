#include "scenarios/internal/yaml_archive.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>

#include "sim/input_limits.h"

namespace seatwin::scenarios::internal {

namespace fs = std::filesystem;

std::string DescribeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list of " + std::to_string(node.size()) + " items";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

namespace {
std::string FormatBound(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return sim::FormatDouble(v);
}
}  // namespace

void YamlReadArchive::CheckRange(const YAML::Node& node, const std::string& path, double v,
                                 const sim::Range* range) const {
  if (!std::isfinite(v)) throw sim::InputError(Where(node), path, "a finite number", "'" + node.Scalar() + "'");
  if (range && !range->Contains(v))
    throw sim::InputError(Where(node), path,
                          "a value in [" + FormatBound(range->lo) + ", " + FormatBound(range->hi) + "]",
                          "'" + node.Scalar() + "'");
}

void YamlReadArchive::ResolveFile(const YAML::Node& node, const std::string& path, std::string* value) const {
  // relative paths are relative to the scenario's folder
  fs::path p(*value);
  if (p.is_relative()) p = base_dir_ / p;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw sim::InputError(Where(node), path, "an existing file", "'" + *value + "' (no such file: " + p.string() + ")");
  // absolute, as glTF paths are: the run re-reads its own scenario.resolved.yaml from the run folder
  *value = fs::absolute(p).lexically_normal().string();
}

namespace {

std::string LineCol(const YAML::Mark& m) { return std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1); }

// depth-first over the whole tree (known keys or not): the first key met twice in one mapping
void CheckDuplicateKeys(const YAML::Node& node, const std::string& path, const std::string& file) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      CheckDuplicateKeys(node[i], path + "[" + std::to_string(i) + "]", file);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, YAML::Mark> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    // a non-scalar (complex) key is named by its position; the strict reader refuses it later anyway
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "<key at " + LineCol(it->first.Mark()) + ">";
    const std::string key_path = path.empty() ? key : path + "." + key;
    const auto [first, inserted] = seen.emplace(key, it->first.Mark());
    if (!inserted) {
      const YAML::Mark m = it->first.Mark();
      throw sim::InputError(sim::FileLocation{file, m.line + 1, m.column + 1},
                            "duplicate key '" + key_path + "' (first at line " + LineCol(first->second) + ")");
    }
    CheckDuplicateKeys(it->second, key_path, file);
  }
}

// ---- the hostile-input limits (sim/input_limits.h): depth and node count, aliases expanded where used
class YamlLimitWalk {
 public:
  explicit YamlLimitWalk(const std::string& file) : file_(file) {}

  void Visit(const YAML::Node& node, int depth) {
    if (++nodes_ > sim::kMaxYamlNodes)
      Refuse(node, "more than the limit kMaxYamlNodes = " + std::to_string(sim::kMaxYamlNodes) +
                       " nodes (aliases counted where they are used)");
    if (depth > sim::kMaxYamlDepth)
      Refuse(node, "nested deeper than the limit kMaxYamlDepth = " + std::to_string(sim::kMaxYamlDepth));
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) Visit(item, depth + 1);
    } else if (node.IsMap()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        Visit(it->first, depth + 1);
        Visit(it->second, depth + 1);
      }
    }
  }

 private:
  [[noreturn]] void Refuse(const YAML::Node& node, const std::string& what) const {
    const YAML::Mark m = node.Mark();
    throw sim::InputError(sim::FileLocation{file_, m.line + 1, m.column + 1}, "YAML " + what);
  }
  const std::string& file_;
  std::uint64_t nodes_ = 0;
};

// The offset of the first character that YAML 1.2 does not allow in a stream (§5.1 c-printable: TAB, LF, CR,
// U+0020–U+007E, U+0085, U+00A0–U+D7FF, U+E000–U+FFFD, U+10000–U+10FFFF), or of the first byte that is not part of
// well-formed UTF-8 (RFC 3629: no overlongs, no surrogates), or npos. yaml-cpp passes such bytes through into
// strings and emits them otherwise (U+FFFD for bad UTF-8; a NUL ends a C string), so such a scenario would not save
// and load back to itself.
std::size_t FirstNonPrintable(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    std::size_t len = 1;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    char32_t cp = c;
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2, cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3, cp = c & 0x0F;
      if (c == 0xE0) lo = 0xA0;  // no overlong
      if (c == 0xED) hi = 0x9F;  // no surrogate
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4, cp = c & 0x07;
      if (c == 0xF0) lo = 0x90;  // no overlong
      if (c == 0xF4) hi = 0x8F;  // at most U+10FFFF
    } else if (c >= 0x80) {
      return i;  // a continuation byte first, or a byte no UTF-8 has
    }
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const unsigned lo_k = k == 1 ? lo : 0x80u, hi_k = k == 1 ? hi : 0xBFu;
      if (b[i + k] < lo_k || b[i + k] > hi_k) return i;
      cp = (cp << 6) | (b[i + k] & 0x3F);
    }
    const bool printable = cp == 0x09 || cp == 0x0A || cp == 0x0D || (cp >= 0x20 && cp <= 0x7E) || cp == 0x85 ||
                           (cp >= 0xA0 && cp <= 0xFFFD) || cp >= 0x10000;  // (surrogates were refused above)
    if (!printable) return i;
    i += len;
  }
  return std::string::npos;
}

}  // namespace

YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  if (text.size() > sim::kMaxScenarioFileBytes)
    throw sim::InputError(sim::FileLocation{file}, "YAML text of " + std::to_string(text.size()) +
                                                       " bytes exceeds the limit kMaxScenarioFileBytes = " +
                                                       std::to_string(sim::kMaxScenarioFileBytes) + " bytes");
  if (const std::size_t bad = FirstNonPrintable(text); bad != std::string::npos) {
    const auto at = text.begin() + static_cast<std::ptrdiff_t>(bad);
    const int line = 1 + static_cast<int>(std::count(text.begin(), at, '\n'));
    const std::size_t line_begin = bad == 0 ? 0 : text.rfind('\n', bad - 1) + 1;  // (npos + 1 = 0: the first line)
    const int col = 1 + static_cast<int>(bad - line_begin);
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[bad]));
    throw sim::InputError(sim::FileLocation{file, line, col},
                          "YAML text: expected printable UTF-8 (YAML 1.2 §5.1), found the byte " + std::string(byte) +
                              " that begins no printable character");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw sim::InputError(sim::FileLocation{file, e.mark.line + 1, e.mark.column + 1}, "syntax error: " + e.msg);
  }
  YamlLimitWalk(file).Visit(root, 0);
  CheckDuplicateKeys(root, "", file);
  return root;
}

}  // namespace seatwin::scenarios::internal
