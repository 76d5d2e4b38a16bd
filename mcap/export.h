#pragma once
/// @file
/// A seatwin run directory as a ROS 2 MCAP bag (profile "ros2", CDR messages, ros2msg schemas). Every topic,
/// type, frame and unit: docs/mcap.md. Frames keep seatwin's conventions (REP 105 suffixes): `world_ned`
/// (W, NED), `base_link_frd` (B, true pose), `dr/base_link_frd`, `slam/base_link_frd` (estimates), the sensor
/// frames by sensor name, and `map` (ENU) above `world_ned` so ROS tools that assume z up see the scene upright.
/// Log time = publish time = header stamp = simulation time (ns since the run's start).

#include <filesystem>
#include <string>

#include "mcap/export_topics.h"
#include "mcap/writer.h"
#include "sim/byte_sink.h"

namespace seatwin::mcap {

struct ExportSummary {
  std::uint64_t messages = 0;
  std::size_t channels = 0;
};

/// Writes the run's streams that exist (measurements, truth, estimates, maps, diagnostics) into `sink` as one
/// MCAP file, messages in time order. The run may be a finished one or a partial folder being committed (it
/// is read file by file with sim/'s readers, not through sim::LoadDataset's completeness check).
/// Streamed: every file is read record by record (mcap/run_readers.h) and merged by time, so the memory
/// held is one block per open file, one chunk of the writer and its indexes, and, at the end, one map
/// (/map/dr, /map/slam are single messages): bounded whatever the run's length. GPS positions become
/// latitude and longitude about `origin` (export_topics.h).
/// @throws sim::InputError for an unreadable or malformed file of the run (named).
ExportSummary ExportRun(const std::filesystem::path& run_dir, sim::ByteSink* sink, const WriterOptions& options,
                        const GeodeticOrigin& origin = {});

/// seatwin's topic map (the `topics.yaml` written beside every export): which topic holds which stream, and
/// the geodetic origin the export placed W at (`gps.geodetic_origin`: what the import turns /gps back with).
std::string TopicsYaml(const GeodeticOrigin& origin = {});

/// `seatwin export mcap`: refuses an existing `out` unless `overwrite` (never a folder, never the run or a
/// file inside it); writes `<out>.tmp` and renames it, so a failed export leaves nothing; writes the topic
/// map to `TopicsPathFor(out)` the same way.
/// @throws sim::InputError when refused or the run is unreadable.
ExportSummary ExportRunToFile(const std::filesystem::path& run_dir, const std::filesystem::path& out,
                              const WriterOptions& options, bool overwrite, const GeodeticOrigin& origin = {});

/// `run.mcap` → `run.topics.yaml` beside it.
std::filesystem::path TopicsPathFor(const std::filesystem::path& mcap_path);

}  // namespace seatwin::mcap
