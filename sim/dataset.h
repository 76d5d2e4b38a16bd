#pragma once
/// @file
/// Reading and writing a seatwin run directory (layout and every column documented in docs/dataset.md).
///
///     <run>/manifest.json            seatwin version, source revision, seed, streams, "complete": true
///     <run>/scenario.resolved.yaml   the scenario with every default spelled out (written by scenarios/)
///     <run>/truth/trajectory.tum     true X_WB at the dynamics rate, TUM "t x y z qx qy qz qw"
///     <run>/truth/velocity.csv       true body velocities
///     <run>/truth/<sensor>.*         per-sensor truth (true mount poses, hit points, noise-free values)
///     <run>/calib/nominal.json       what the vehicle believes (nominal mounts, assumed sound speed, σ's)
///     <run>/sensors/<name>/...       measurements: CSV for scalar sensors, binary pings and PLY for bulk
///     <run>/est/                     estimator outputs (TUM trajectories, maps)
///     <run>/metrics.json, report/    evaluation
///
/// Atomicity: a run writes into `<run>.partial/` and `Commit()` renames it to `<run>/` with the manifest's
/// completion flag set; an interrupted run never looks complete. Numbers are printed with the shortest
/// round-trip representation, so files are byte-identical for identical values.
///
/// Every reader throws `sim::InputError` on an unreadable or malformed input, and on any record that could
/// poison an estimate (NaN/Inf where a finite value is required, time stamps that do not increase, a
/// truncated stream, a count larger than the file): located (`file:line:col` and the column for text, byte
/// offset, record and field for binary), never skipped or repaired. The rules: docs/dataset.md, "Rejected
/// records". Counts read from a file are checked against the file's size before anything is allocated.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sim/byte_sink.h"
#include "sim/records.h"
#include "sim/run_directory.h"

namespace seatwin::sim {

/// Shortest decimal text that reads back to exactly `v` ("nan"/"inf" for non-finite values).
std::string FormatDouble(double v);

/// t_ns as seconds with exactly 9 decimals ("12.000000500").
std::string FormatSeconds(TimeNs t_ns);

/// Parses FormatSeconds' text (or any decimal seconds) back to nanoseconds, exactly.
/// @throws InputError (unlocated) for anything else, or a time beyond TimeNs (±292 years).
TimeNs ParseSeconds(const std::string& text);

/// The manifest of a run.
struct Manifest {
  std::string seatwin_version;
  std::string source_revision;  ///< git revision, empty if unknown
  std::uint64_t random_seed = 0;
  std::string scenario_name;
  std::vector<std::string> streams;              ///< e.g. "truth/trajectory.tum", "sensors/dvl/dvl.csv"
  std::map<std::string, std::int64_t> warnings;  ///< diagnostics counts by kind
  bool complete = false;
  std::string created_utc;  ///< ISO 8601 timestamp (the one field that differs between identical runs)
};

std::string ManifestToJson(const Manifest& m);
Manifest ManifestFromJson(const std::string& json, const std::string& file_for_errors);

// ---- trajectories (TUM: "t x y z qx qy qz qw", t in seconds, world frame W, quaternion of R_WB) ----
std::string TrajectoryToTum(const std::vector<TrajectorySample>& traj);
/// @throws InputError for a row with fewer than 8 fields or a non-finite number, time stamps that do not
/// increase, a quaternion of norm outside 1 ± 0.1 (it is normalised).
std::vector<TrajectorySample> TrajectoryFromTum(const std::string& text, const std::string& file_for_errors);
/// Body velocities: "t_s,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps".
std::string VelocitiesToCsv(const std::vector<TrajectorySample>& traj);

// ---- scalar navigation sensors (CSV with a header line; columns in docs/dataset.md) ----
std::string DvlToCsv(const std::vector<DvlSample>& samples);
std::vector<DvlSample> DvlFromCsv(const std::string& text, const std::string& file_for_errors);
std::string AhrsToCsv(const std::vector<AhrsSample>& samples);
std::vector<AhrsSample> AhrsFromCsv(const std::string& text, const std::string& file_for_errors);
std::string DepthToCsv(const std::vector<DepthSample>& samples);
std::vector<DepthSample> DepthFromCsv(const std::string& text, const std::string& file_for_errors);
std::string UsblToCsv(const std::vector<UsblFix>& fixes);
std::vector<UsblFix> UsblFromCsv(const std::string& text, const std::string& file_for_errors);

// ---- multibeam pings (little-endian binary streams, format in docs/dataset.md) ----
std::string PingsToBinary(const std::vector<MbesPing>& pings);
/// The same bytes as PingsToBinary, into a sink (a FileSink writes a whole survey without holding it).
void WritePingsBinary(const std::vector<MbesPing>& pings, ByteSink* sink);
std::vector<MbesPing> PingsFromBinary(const std::string& bytes, const std::string& file_for_errors);
std::string PingTruthsToBinary(const std::vector<MbesPingTruth>& truths);
/// The same bytes as PingTruthsToBinary, into a sink.
void WritePingTruthsBinary(const std::vector<MbesPingTruth>& truths, ByteSink* sink);
std::vector<MbesPingTruth> PingTruthsFromBinary(const std::string& bytes, const std::string& file_for_errors);

// ---- beliefs ----
std::string NominalCalibrationToJson(const NominalCalibration& calib);
NominalCalibration NominalCalibrationFromJson(const std::string& json, const std::string& file_for_errors);

// ---- files ----
/// Reads a whole file (binary-safe). @throws InputError naming the file when it cannot be read.
std::string ReadFile(const std::filesystem::path& path);
/// Writes a whole file via a temporary and a rename. @throws InputError when it cannot be written.
void WriteFile(const std::filesystem::path& path, const std::string& content);

/// A dataset loaded for an estimator: measurements and beliefs only (nothing from truth/).
struct Dataset {
  NominalCalibration calib;
  std::vector<DvlSample> dvl;
  std::vector<AhrsSample> ahrs;
  std::vector<DepthSample> depth;
  std::vector<UsblFix> usbl;
  std::vector<MbesPing> pings;
};

/// Loads measurements and `calib/nominal.json` from a run directory; a stream the run does not have (neither
/// listed in the manifest nor present) stays empty.
/// @throws InputError when the directory is not a complete run (no manifest, `complete` not true, a stream
/// read here that the manifest lists missing; truth/ and other listed files may be absent) or a file is
/// malformed or holds a rejected record.
Dataset LoadDataset(const std::filesystem::path& run_dir);

}  // namespace seatwin::sim
