#include "scenarios/internal/yaml_archive.h"

#include <cmath>

namespace seatwin::scenarios::internal {

namespace fs = std::filesystem;

std::string DescribeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + " items";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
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
  *value = p.lexically_normal().string();
}

YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw sim::InputError(sim::FileLocation{file, e.mark.line + 1, e.mark.column + 1}, "syntax error: " + e.msg);
  }
}

}  // namespace seatwin::scenarios::internal
