#pragma once
/// @file
/// The scenario schema: one plain struct describing a run, loaded strictly from YAML (see docs/scenarios.md).
///
///     schema_version: 1          # mandatory
///     random_seed: 42            # mandatory: the only source of entropy of the run
///     name: pockmarks_survey
///     duration_s: 600
///     world:    {...}            # scenes::WorldConfig
///     vehicle:  {...}            # vehicle model, controllers, mission, current
///     sensors:  {dvl: {...}, ahrs: {...}, depth: {...}, usbl: {...}, mbes: {...}}
///     slam:     {...}
///     expect:   [{metric: slam.ate_rmse_m, below_ratio_of: dr.ate_rmse_m, ratio: 0.6}, ...]
///     manipulator: {...}         # optional: a manipulator episode instead of the mission (manip_config.h)
///
/// Load → save → load gives an equal Scenario; the saved form (`scenario.resolved.yaml`) spells out every
/// default so an old run stays reproducible when defaults change.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/manip_config.h"
#include "scenarios/sensors_config.h"
#include "scenes/world_config.h"
#include "sim/config.h"
#include "sim/error.h"
#include "vehicle/current.h"
#include "vehicle/mission.h"
#include "vehicle/vehicle_config.h"

namespace seatwin::scenarios {

/// The schema version this build reads and writes.
inline constexpr int kSchemaVersion = 1;

/// A pass/fail condition on a metric of metrics.json, checked at the end of a run.
/// Passes when metric < below (if set), metric > above (if set), and
/// metric < ratio · metrics[below_ratio_of] (if below_ratio_of is set).
struct Expectation {
  std::string metric;           ///< key of metrics.json, e.g. "slam.ate_rmse_m"
  std::optional<double> below;  ///< metric must be strictly below this
  std::optional<double> above;  ///< metric must be strictly above this
  std::string below_ratio_of;   ///< another metric key ("" = unused)
  double ratio = 1.0;           ///< with below_ratio_of: metric < ratio · other

  template <class A>
  void Serialize(A* a) {
    a->Visit("metric", &metric);
    a->Visit("below", &below);
    a->Visit("above", &above);
    a->Visit("below_ratio_of", &below_ratio_of);
    a->Visit("ratio", &ratio, sim::Range{0.0, 1e9});
  }
  bool operator==(const Expectation&) const = default;
};

/// The scenario's `slam: picp:` subsection: overrides of slam::PicpConfig (slam/picp.h), unset = its default.
struct PicpSection {
  std::optional<double> degeneracy_ratio;            ///< scaled-Hessian eigenvalue ratio flagged degenerate
  std::optional<int> max_iterations;                 ///< over both stages
  std::optional<double> point_to_point_min_sigma_m;  ///< the point-to-point stage runs when σ_g exceeds this
  std::optional<double> robust_scale_m;              ///< Geman–McClure scale of the point-to-plane residuals (0: off)
  std::optional<bool> estimate_rotation;             ///< false: translation only, the navigation's rotation kept
  std::optional<bool> residual_variance_factor;      ///< true: pICP's covariance × max(1, σ̂₀²) (slam/picp.h)

  template <class A>
  void Serialize(A* a) {
    a->Visit("degeneracy_ratio", &degeneracy_ratio, sim::Range{1e-12, 0.5});
    a->Visit("max_iterations", &max_iterations, sim::Range{1, 100000});
    a->Visit("point_to_point_min_sigma_m", &point_to_point_min_sigma_m, sim::Range{0.0, 1e3});
    a->Visit("robust_scale_m", &robust_scale_m, sim::Range{0.0, 1e3});
    a->Visit("estimate_rotation", &estimate_rotation);
    a->Visit("residual_variance_factor", &residual_variance_factor);
  }
  bool operator==(const PicpSection&) const = default;
};

/// The scenario's `slam:` section: the estimator knobs a user tunes (everything else keeps the thesis's
/// Table 1 defaults of slam/submap.h and slam/pose_slam.h).
struct SlamSection {
  bool enabled = true;                                  ///< false: SLAM poses = dead-reckoning poses
  double submap_min_size_m = 30.0;                      ///< minimum distance travelled per submap
  double submap_max_size_m = 80.0;                      ///< maximum distance travelled per submap
  double overlap_fraction = 0.30;                       ///< boundary-volume overlap needed to register
  double gate_probability = 0.99;                       ///< χ² gate of registration innovations
  double drift_sigma_fraction = 0.0;                    ///< unmodelled DR drift per metre between submap centres
  std::optional<double> augmentation_noise_scale;       ///< inflation of the DR relative-pose covariance (default:
                                                        ///< slam/pose_slam.h Recommended*)
  std::optional<double> registration_covariance_scale;  ///< inflation of the pICP covariance (default: idem)
  std::string degenerate_policy = "subspace";           ///< subspace | skip
  bool chain_heading = true;         ///< chain submap headings with the AHRS random walk of calib/ (slam/pose_slam.h)
  std::optional<int> min_index_gap;  ///< register only with submaps at least this many older (default: idem)
  std::optional<bool> navigation_floor;   ///< add the submaps' navigation covariance to pICP's (default: idem)
  std::optional<bool> update_roll_pitch;  ///< registrations also update roll and pitch (default: idem Recommended*)
  std::optional<bool> frame_anchor;       ///< with navigation_floor, each frame's own z/roll/pitch covariance too
  std::optional<bool> direction_gate;     ///< also gate each eigendirection of the innovation (χ²₁)
  std::string backend = "ekf";      ///< ekf (thesis Ch.2 §4) | graph (pose graph, slam/pose_graph.h; docs/slam.md)
  bool estimate_roll_bias = false;  ///< graph: estimate the multibeam roll bias (slam/pose_graph.h)
  /// with estimate_roll_bias: at most this many re-registrations of the clouds turned back by b̂, alternated with
  /// the graph's solve (slam::SolveRollBiasAlternating); 0 = one solve on the EKF's registrations
  int roll_bias_rounds = 3;
  /// the per-ping SLAM trajectory: corrections of the two bracketing submaps blended (false: each submap's own)
  bool blend_corrections = true;
  PicpSection picp;  ///< pICP overrides (default: idem)

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("submap_min_size_m", &submap_min_size_m, sim::Range{0.1, 1e5});
    a->Visit("submap_max_size_m", &submap_max_size_m, sim::Range{0.1, 1e5});
    a->Visit("overlap_fraction", &overlap_fraction, sim::Range{0.0, 1.0});
    a->Visit("gate_probability", &gate_probability, sim::Range{0.5, 0.999999});
    a->Visit("drift_sigma_fraction", &drift_sigma_fraction, sim::Range{0.0, 1.0});
    a->Visit("augmentation_noise_scale", &augmentation_noise_scale, sim::Range{1.0, 1e6});
    a->Visit("registration_covariance_scale", &registration_covariance_scale, sim::Range{1e-3, 1e6});
    a->Visit("degenerate_policy", &degenerate_policy, sim::OneOf{{"subspace", "skip"}});
    a->Visit("chain_heading", &chain_heading);
    a->Visit("update_roll_pitch", &update_roll_pitch);
    a->Visit("navigation_floor", &navigation_floor);
    a->Visit("frame_anchor", &frame_anchor);
    a->Visit("direction_gate", &direction_gate);
    a->Visit("min_index_gap", &min_index_gap, sim::Range{1, 1000});
    a->Visit("backend", &backend, sim::OneOf{{"ekf", "graph"}});
    a->Visit("estimate_roll_bias", &estimate_roll_bias);
    a->Visit("roll_bias_rounds", &roll_bias_rounds, sim::Range{0, 20});
    a->Visit("blend_corrections", &blend_corrections);
    a->Visit("picp", &picp);
  }
  bool operator==(const SlamSection&) const = default;
};

/// Where the keys of a loaded scenario were read: key path ("world.objects[0].seabed.resolution_m") →
/// file:line:col of its value. Not part of the scenario's value: ignored by ==, never saved, empty for a
/// scenario built in code or loaded from elsewhere than a file. Cheap to copy (shared, immutable).
class ScenarioSource {
 public:
  ScenarioSource() = default;
  ScenarioSource(std::string file, std::map<std::string, sim::FileLocation> locations);

  /// Where `key_path` was read; for a key absent from the file (a default) its nearest ancestor read
  /// ("world.objects[0].seabed" for "world.objects[0].seabed.resolution_m"); the file alone otherwise.
  sim::FileLocation LocationOf(std::string key_path) const;

  /// `error` placed at its key path's position when it has no line yet (unchanged when it has one, or
  /// names no key but a file of its own).
  sim::InputError Locate(const sim::InputError& error) const;

  bool empty() const { return data_ == nullptr; }
  bool operator==(const ScenarioSource&) const { return true; }  // provenance is not part of the value

 private:
  struct Data {
    std::string file;
    std::map<std::string, sim::FileLocation> locations;
  };
  std::shared_ptr<const Data> data_;
};

struct Scenario {
  int schema_version = kSchemaVersion;
  std::uint64_t random_seed = 0;
  std::string name = "unnamed";
  std::string description;
  double duration_s = 60.0;         ///< simulated time limit (s); the run also ends when the mission does
  bool stop_at_mission_end = true;  ///< end the run when the mission is complete (before duration_s)
  int truth_decimation = 1;         ///< write every n-th dynamics step to truth/trajectory.tum
  scenes::WorldConfig world;        ///< the world (empty = open water)
  vehicle::VehicleConfig vehicle;   ///< vehicle model, thrusters, controllers (rate_hz = dynamics rate)
  vehicle::MissionConfig mission;
  vehicle::CurrentConfig current;
  SensorsConfig sensors;
  SlamSection slam;
  std::vector<Expectation> expect;
  /// A manipulator scenario (scenarios/manip_config.h): its episode runs instead of the vehicle's mission.
  std::optional<ManipulatorSection> manipulator;
  ScenarioSource source;  ///< where each key was read (set by the loaders; not serialized, ignored by ==)

  template <class A>
  void Serialize(A* a) {
    a->Visit("schema_version", &schema_version, sim::Range{kSchemaVersion, kSchemaVersion});
    a->Visit("random_seed", &random_seed);
    a->Visit("name", &name);
    a->Visit("description", &description);
    a->Visit("duration_s", &duration_s, sim::Range{0.0, 1e7});
    a->Visit("stop_at_mission_end", &stop_at_mission_end);
    a->Visit("truth_decimation", &truth_decimation, sim::Range{1, 1000000});
    a->Visit("world", &world);
    a->Visit("vehicle", &vehicle);
    a->Visit("mission", &mission);
    a->Visit("current", &current);
    a->Visit("sensors", &sensors);
    a->Visit("slam", &slam);
    a->Visit("expect", &expect);
    a->Visit("manipulator", &manipulator);
  }

  /// Cross-field checks of every section (the loader re-locates their errors at the offending key).
  /// @throws sim::InputError naming the key path.
  void Validate() const;
  /// @throws sim::InputError when a sensor rate exceeds vehicle.rate_hz (the steps it samples).
  void ValidateSensorRates() const;
  bool operator==(const Scenario&) const = default;
};

/// Loads and validates a scenario file. Referenced files resolve relative to its folder. The result's
/// `source` keeps where every key was read, so that later checks (Preflight, scenarios/preflight.h) can
/// place their errors at file:line:col.
/// @throws sim::InputError (syntax errors, duplicate or unknown keys, wrong types, out-of-range values,
///         missing mandatory keys or referenced files, invalid world objects), naming file:line:col and
///         the key path.
Scenario LoadScenarioFile(const std::filesystem::path& path);

/// The folder glTF paths of a loaded scenario resolve against (set by the loaders).
std::filesystem::path ScenarioBaseDir(const std::filesystem::path& scenario_file);

/// Loads a scenario from YAML text; `file_for_errors` names it in messages, `base_dir` resolves files.
Scenario LoadScenarioString(const std::string& yaml, const std::string& file_for_errors,
                            const std::filesystem::path& base_dir);

/// The resolved YAML of a scenario (every field, defaults included).
std::string SaveScenario(const Scenario& scenario);

/// The embedded default scenario (scenarios/default.yaml, compiled into the binary).
Scenario DefaultScenario();

/// The YAML text of the embedded default scenario.
const char* DefaultScenarioYaml();

}  // namespace seatwin::scenarios
