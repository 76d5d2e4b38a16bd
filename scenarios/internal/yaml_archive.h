#pragma once
/// @file
/// PRIVATE to scenarios/ (includes yaml-cpp; never include it from a public header).
///
/// Two archives that drive the `Serialize(Archive*)` protocol of sim/config.h:
///  - `YamlReadArchive` reads a YAML node into a config strictly: unknown keys, wrong types, out-of-range
///    values and missing referenced files throw `sim::InputError` naming file:line:col, the key path, what
///    was expected and what was found. Absent keys keep the config's defaults.
///  - `YamlWriteArchive` emits every field (defaults included): the resolved scenario.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sim/config.h"
#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::scenarios::internal {

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T, class A>
concept Serializable = requires(T t, A* a) {
  t.Serialize(a);
};

/// Short description of what a YAML node is, for "found ..." in messages.
std::string DescribeNode(const YAML::Node& node);

class YamlReadArchive {
 public:
  /// `file` names the input in messages; `base_dir` resolves relative FileRef paths.
  YamlReadArchive(std::string file, std::filesystem::path base_dir)
      : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  /// Reads the whole mapping `node` into `config` (keys not visited are errors).
  template <class T>
  void ReadRoot(const YAML::Node& node, T* config) {
    ReadStruct(node, "", config);
  }

  // ---- the Serialize protocol ----
  template <class T>
  void Visit(const char* key, T* value) {
    VisitField(key, value, nullptr, nullptr, false);
  }
  template <class T>
  void Visit(const char* key, T* value, const sim::Range& range) {
    VisitField(key, value, &range, nullptr, false);
  }
  template <class T>
  void Visit(const char* key, T* value, const sim::OneOf& one_of) {
    VisitField(key, value, nullptr, &one_of, false);
  }
  template <class T>
  void Visit(const char* key, T* value, const sim::FileRef&) {
    VisitField(key, value, nullptr, nullptr, true);
  }

  /// Every key path read so far with its position (values' positions; list items as "path[i]").
  const std::map<std::string, sim::FileLocation>& locations() const { return locations_; }

  sim::FileLocation Where(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    return sim::FileLocation{file_, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
  }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::set<std::string> visited;
  };

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  template <class T>
  void VisitField(const char* key, T* value, const sim::Range* range, const sim::OneOf* one_of, bool file_ref) {
    Frame& f = stack_.back();
    f.visited.insert(key);
    const YAML::Node child = f.node[key];
    if (!child.IsDefined()) return;  // absent: keep the default
    const std::string path = Join(f.path, key);
    locations_[path] = Where(child);
    ReadValue(child, path, value, range, one_of, file_ref);
  }

  template <class T>
  void ReadStruct(const YAML::Node& node, const std::string& path, T* value) {
    if (node.IsNull()) return;  // "key:" with nothing keeps defaults
    if (!node.IsMap()) throw sim::InputError(Where(node), path, "a mapping", DescribeNode(node));
    stack_.push_back(Frame{node, path, {}});
    value->Serialize(this);
    // strict: every key of the mapping must have been visited
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    for (auto it = node.begin(); it != node.end(); ++it) {
      // a complex key (`? [a, b]`, `? {k: v}`) names no field
      if (!it->first.IsScalar())
        throw sim::InputError(Where(it->first), path, "a key that is a plain name", DescribeNode(it->first));
      const std::string k = it->first.Scalar();
      if (!f.visited.count(k)) {
        std::string known;
        for (const auto& v : f.visited) known += (known.empty() ? "" : ", ") + v;
        throw sim::InputError(Where(it->first), Join(path, k), "one of the known keys (" + known + ")",
                              "unknown key '" + k + "'");
      }
    }
  }

  // dispatch on the field type
  template <class T>
  void ReadValue(const YAML::Node& node, const std::string& path, T* value, const sim::Range* range,
                 const sim::OneOf* one_of, bool file_ref) {
    if constexpr (Serializable<T, YamlReadArchive>) {
      ReadStruct(node, path, value);
    } else if constexpr (std::is_same_v<T, bool>) {
      *value = ReadScalar<bool>(node, path, "true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!node.IsScalar()) throw sim::InputError(Where(node), path, "a string", DescribeNode(node));
      *value = node.Scalar();
      if (one_of && !one_of->Contains(*value)) {
        std::string allowed;
        for (const auto& a : one_of->allowed) allowed += (allowed.empty() ? "" : ", ") + a;
        throw sim::InputError(Where(node), path, "one of {" + allowed + "}", "'" + *value + "'");
      }
      if (file_ref) ResolveFile(node, path, value);
    } else if constexpr (std::is_integral_v<T>) {
      const long long v = ReadScalar<long long>(node, path, "an integer");
      if constexpr (std::is_unsigned_v<T>) {
        if (v < 0) throw sim::InputError(Where(node), path, "a non-negative integer", "'" + node.Scalar() + "'");
      }
      CheckRange(node, path, static_cast<double>(v), range);
      *value = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      const double v = ReadScalar<double>(node, path, "a number");
      CheckRange(node, path, v, range);
      *value = static_cast<T>(v);
    } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      constexpr int n = T::RowsAtCompileTime;
      if (!node.IsSequence() || static_cast<int>(node.size()) != n)
        throw sim::InputError(Where(node), path, "a list of " + std::to_string(n) + " numbers", DescribeNode(node));
      for (int i = 0; i < n; ++i) {
        (*value)[i] = ReadScalar<double>(node[i], path + "[" + std::to_string(i) + "]", "a number");
        CheckRange(node[i], path + "[" + std::to_string(i) + "]", (*value)[i], range);
      }
    } else if constexpr (IsVector<T>::value) {
      if (!node.IsSequence()) throw sim::InputError(Where(node), path, "a list", DescribeNode(node));
      value->clear();
      for (std::size_t i = 0; i < node.size(); ++i) {
        locations_[path + "[" + std::to_string(i) + "]"] = Where(node[i]);
        typename T::value_type item{};
        ReadValue(node[i], path + "[" + std::to_string(i) + "]", &item, range, one_of, file_ref);
        value->push_back(std::move(item));
      }
    } else if constexpr (IsOptional<T>::value) {
      // "key:" with nothing: an optional section is present with its defaults, an optional value is unset
      if (node.IsNull() && !Serializable<typename T::value_type, YamlReadArchive>) {
        value->reset();
        return;
      }
      typename T::value_type item{};
      ReadValue(node, path, &item, range, one_of, file_ref);
      *value = std::move(item);
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

  template <class S>
  S ReadScalar(const YAML::Node& node, const std::string& path, const char* expected) {
    if (!node.IsScalar()) throw sim::InputError(Where(node), path, expected, DescribeNode(node));
    try {
      return node.as<S>();
    } catch (const YAML::Exception&) {
      throw sim::InputError(Where(node), path, expected, "'" + node.Scalar() + "'");
    }
  }

  void CheckRange(const YAML::Node& node, const std::string& path, double v, const sim::Range* range) const;
  void ResolveFile(const YAML::Node& node, const std::string& path, std::string* value) const;

  std::string file_;
  std::filesystem::path base_dir_;
  std::vector<Frame> stack_;
  std::map<std::string, sim::FileLocation> locations_;
};

class YamlWriteArchive {
 public:
  YamlWriteArchive() = default;

  template <class T>
  void WriteRoot(T& config) {
    out_ << YAML::BeginMap;
    config.Serialize(this);
    out_ << YAML::EndMap;
  }
  std::string str() const { return std::string(out_.c_str()) + "\n"; }

  template <class T>
  void Visit(const char* key, T* value) {
    if constexpr (IsOptional<T>::value) {
      if (!value->has_value()) return;  // absent optional: omit
    }
    out_ << YAML::Key << key << YAML::Value;
    Write(*value);
  }
  template <class T, class Extra>
  void Visit(const char* key, T* value, const Extra&) {
    Visit(key, value);
  }

 private:
  template <class T>
  void Write(T& v) {
    if constexpr (Serializable<T, YamlWriteArchive>) {
      out_ << YAML::BeginMap;
      v.Serialize(this);
      out_ << YAML::EndMap;
    } else if constexpr (std::is_same_v<T, bool>) {
      out_ << (v ? "true" : "false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      out_ << YAML::DoubleQuoted << v;
    } else if constexpr (std::is_integral_v<T>) {
      out_ << std::to_string(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      out_ << FormatNumber(static_cast<double>(v));
    } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (int i = 0; i < v.size(); ++i) out_ << FormatNumber(v[i]);
      out_ << YAML::EndSeq;
    } else if constexpr (IsVector<T>::value) {
      const bool flow = std::is_arithmetic_v<typename T::value_type>;
      if (flow) out_ << YAML::Flow;
      out_ << YAML::BeginSeq;
      for (auto& item : v) Write(item);
      out_ << YAML::EndSeq;
    } else if constexpr (IsOptional<T>::value) {
      Write(*v);
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

  // numbers always read back as numbers (an integral double keeps a ".0")
  static std::string FormatNumber(double v) {
    std::string s = sim::FormatDouble(v);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    if (s == "inf") return ".inf";
    if (s == "-inf") return "-.inf";
    if (s == "nan") return ".nan";
    return s;
  }

  YAML::Emitter out_;
};

/// Parses YAML text, turning yaml-cpp's parser errors into "file:line:col: syntax error: ...". A key that
/// appears twice in one mapping, at any depth (yaml-cpp would keep both and `node[key]` see the first), is an
/// error too: "file:line:col: duplicate key 'sensors.mbes' (first at line 12:3)", at the second occurrence.
YAML::Node ParseYaml(const std::string& text, const std::string& file);

}  // namespace seatwin::scenarios::internal
