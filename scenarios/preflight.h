#pragma once
/// @file
/// Pre-flight: everything `seatwin run` would refuse, checked before a run directory is created or
/// anything large is allocated, so that `seatwin validate` accepts exactly what `seatwin run` accepts (short
/// of running it). In order:
///   1 the scenario's cross-field checks (Scenario::Validate; also done by the loaders);
///   2 the vehicle (configs, mission plan, altitude mode without a world), the sensor models and the online
///     estimators' set-up (the same constructors `Run` calls);
///   3 the world, cheaply: every seabed's parameters and cell limit (SeabedConfig::Validate), every glTF
///     asset imported (a truncated or malformed file, or a file that is no glTF at all, is refused) after
///     its file size was checked against the memory limit;
///   4 the memory estimate of the run (EstimateRunMemory below), refused past the limit;
///   5 the harbour, pipes and tank generators run once (their own checks), now that memory is known to fit.
/// Seabeds are never generated here (their checks are all in step 3; generating one costs seconds).
///
/// Errors are `sim::InputError`s at the scenario's file:line:col with the full key path, e.g.
///     s.yaml:9:23: key 'world.objects[0].seabed.resolution_m': expected at most 20000 cells per side, ...
///     s.yaml:14:13: key 'world.objects[1].gltf': expected a readable glTF 2.0 file (.gltf or .glb), found ...
/// (positions come from `Scenario::source`; a scenario built in code has none and gets the key path only).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "scenarios/scenario.h"
#include "sim/diagnostics.h"

namespace seatwin::scenarios {

/// What a run is estimated to hold in memory at its peak (bytes; GB below = 1e9 bytes).
struct MemoryEstimate {
  std::uint64_t world_vertices = 0;  ///< all objects of the world
  std::uint64_t world_triangles = 0;
  double sensing_duration_s = 0.0;  ///< simulated time the sensors record (duration or mission end)
  std::uint64_t mbes_beams = 0;     ///< pings × beams over that time
  std::uint64_t nav_records = 0;    ///< DVL, AHRS, depth, USBL, GPS and laser-image records
  std::uint64_t truth_samples = 0;  ///< dynamics steps kept in memory
  double world_bytes = 0.0;         ///< the mesh, the ray scene's copy and BVH, the collision index
  double sensing_bytes = 0.0;       ///< records, their truth, the estimators' maps and the evaluation
  double base_bytes = 0.0;          ///< the process without world or records
  std::string largest_key;          ///< key path of the largest contributor ("world.objects[0].seabed...")

  double total_bytes() const { return world_bytes + sensing_bytes + base_bytes; }
  /// "3.2 GB (world 2.9 GB: 16.0 M triangles; sensing 0.2 GB: 1.1 M beams over 600 s; base 0.1 GB)".
  std::string ToString() const;
};

struct PreflightOptions {
  /// Refuse a run whose estimate exceeds this many GB (1e9 bytes); unset: DefaultMaxMemoryGb().
  /// A value ≤ 0 or +inf disables the check.
  std::optional<double> max_memory_gb;
  /// How the user raises the limit, quoted in the error (the CLI's option by default).
  std::string override_hint = "--max-memory-gb";
  /// Warnings of the checks (e.g. skipped glTF primitives); may be null. `Run` should not pass its own
  /// sink: BuildWorld warns again and would count every warning twice.
  sim::Diagnostics* diagnostics = nullptr;
};

struct PreflightReport {
  MemoryEstimate memory;
  double max_memory_gb = 0.0;  ///< the limit applied (0 = none)
};

/// Runs every check of the file comment. Reads the glTF assets; writes nothing.
/// @throws sim::InputError (located; see the file comment) for anything `Run` would refuse at set-up,
/// and when the memory estimate exceeds the limit (naming the estimate, the limit and `override_hint`).
PreflightReport Preflight(const Scenario& scenario, const PreflightOptions& options);

/// The memory estimate of a run of `scenario` whose world has `world_vertices` / `world_triangles`
/// (calibrated against measured peak RSS: see preflight.cpp). Pure.
MemoryEstimate EstimateRunMemory(const Scenario& scenario, std::uint64_t world_vertices, std::uint64_t world_triangles);

/// The default memory limit: 80 % of the machine's memory, the smaller of MemTotal in `meminfo`
/// (/proc/meminfo) and the cgroup v2 limit in `cgroup_memory_max` (/sys/fs/cgroup/memory.max, when
/// present and not "max"), in GB (1e9 bytes); 0 (= no limit) when neither can be read.
double DefaultMaxMemoryGb(const std::filesystem::path& meminfo = "/proc/meminfo",
                          const std::filesystem::path& cgroup_memory_max = "/sys/fs/cgroup/memory.max");

}  // namespace seatwin::scenarios
