#pragma once
/// @file
/// The config protocol shared by every module (Drake's `Serialize` pattern, no YAML types here).
///
/// A config is a plain aggregate with defaults and a member template
///
///     template <class Archive> void Serialize(Archive* a) {
///       a->Visit("beam_count", &beam_count, sim::Range{1, 4096});   // bounds are optional
///       a->Visit("pattern", &pattern, sim::OneOf{{"sinc2", "gaussian"}});
///       a->Visit("mount", &mount);                                    // a nested config
///     }
///
/// The scenario loader (scenarios/, yaml-cpp) drives the same function to read (strict: unknown keys, wrong
/// types, out-of-range values are located errors) and to write `scenario.resolved.yaml`. Supported field
/// types: bool, int, std::int64_t, std::uint64_t, double, std::string, Eigen::Vector2d/3d, std::vector of any
/// of these or of nested configs, std::optional of any of these (absent key = nullopt), and nested configs.
/// Keys carry their unit where one could misread it: `_m`, `_s`, `_deg`, `_hz`, `_db`.

#include <Eigen/Core>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "sim/pose.h"

namespace seatwin::sim {

/// Closed numeric interval [lo, hi] a value must lie in.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool Contains(double v) const { return v >= lo && v <= hi; }
};

/// A string that must be one of a fixed set.
struct OneOf {
  std::vector<std::string> allowed;
  bool Contains(const std::string& s) const {
    for (const auto& a : allowed)
      if (a == s) return true;
    return false;
  }
};

/// A pose in a config file: `{translation_m: [x, y, z], rpy_deg: [roll, pitch, yaw]}` (Z-Y-X Euler).
struct PoseConfig {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("translation_m", &translation_m);
    a->Visit("rpy_deg", &rpy_deg, Range{-360.0, 360.0});
  }

  /// As a pose vector [x y z φ θ ψ] (radians).
  PoseVec ToPoseVec() const;
  bool operator==(const PoseConfig&) const = default;
};

}  // namespace seatwin::sim

namespace seatwin::sim {

/// Marks a string field as a path to an input file: the loader resolves it relative to the scenario
/// file's folder (absolute paths stay) and reports a missing file as a located error.
struct FileRef {};

}  // namespace seatwin::sim
