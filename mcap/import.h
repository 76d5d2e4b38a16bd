#pragma once
/// @file
/// A ROS 2 MCAP bag into a seatwin dataset (`seatwin import mcap`): the topics a topic map names are decoded
/// (CDR, mcap/cdr.h) into sim/ records and written as a dataset directory that `seatwin slam` reads
/// unchanged. The map (docs/mcap.md, "Import"): seatwin's own (`TopicsYaml()`, written beside every export)
/// or a TOPICS.yaml of the same keys for a foreign bag:
///
///     dvl:   {topic, beams?, frame?}      geometry_msgs/TwistWithCovarianceStamped (+ std_msgs/Float64MultiArray)
///     ahrs:  {topic, rpy?, frame?}        sensor_msgs/Imu (+ geometry_msgs/Vector3Stamped roll, pitch, yaw)
///     depth: {topic, depth_m?, frame?}    sensor_msgs/FluidPressure (+ geometry_msgs/PointStamped z = depth)
///     usbl:  {topic, polar?, frame?}      geometry_msgs/PointStamped in W (+ Vector3Stamped range, bearing, elev.)
///     mbes:  {topic, frame?}              sensor_msgs/PointCloud2 in the sensor frame
///     gps:   {topic, frame?, geodetic_origin?: [LAT, LON, ALT?]}   sensor_msgs/NavSatFix (back to x, y of W)
///     laser: {topic, frame?, description?} sensor_msgs/PointCloud2, a point per stripe pixel: u_px, v_px
///                                         (+ intensity_dn, image_index, scan_index, step); the description
///                                         is the attachment holding calib/laser_scanner.yaml
///     tf:    {dynamic?, static?, base?}   tf2_msgs/TFMessage: sensor mounts (base → sensor frame)
///     calib: {attachment?}                the bag's attachment holding calib/nominal.json
///
/// Without the optional topics the values are derived (rpy from the quaternion, depth from pressure with
/// ρ = 1025 kg/m³, g = 9.80665 m/s², 101325 Pa at the surface; a ping's range and beam angle from x, y, z).
/// Without the calib attachment `calib/nominal.json` is built from /tf_static (mounts) with default noise.
/// A laser message of width 0 (an image without detection) has no point to carry its counters: its image_index
/// is the previous record's + 1 and its scan and step follow from the description's scan (image k: scan
/// ⌊k / n⌋, step steps[k mod n], sensors/laser/laser_stripes.h), else they are the previous record's.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mcap/export_topics.h"
#include "sim/dataset.h"

namespace seatwin::mcap {

struct ImportSummary {
  std::size_t dvl = 0, ahrs = 0, depth = 0, usbl = 0, pings = 0, gps = 0, laser = 0;
};

/// A topic map (the keys above), parsed.
struct TopicMap {
  std::string dvl, dvl_beams, ahrs, ahrs_rpy, depth, depth_m, usbl, usbl_polar, mbes, gps, laser,
      tf = "/tf", tf_static = "/tf_static";
  std::string laser_description = "calib/laser_scanner.yaml";  ///< the attachment (laser.description)
  GeodeticOrigin origin;                                       ///< where W's origin is on WGS-84 (gps.geodetic_origin)
  std::string base = "base_link_frd", calib_attachment = "calib/nominal.json";
  std::map<std::string, std::string> frame_to_sensor;  ///< sensor frame name → sensor name (dvl, ahrs, …)
};

/// Parses a topic map's YAML `text` (named `file` in errors).
/// @throws sim::InputError for YAML that does not parse or a section that is not a map.
TopicMap LoadTopicMap(const std::string& text, const std::string& file);

/// The records of a bag held in `bytes` (named `file` in errors), decoded with the topic map `topic_map_yaml`
/// (named `map_file`), sorted by time: what ImportMcap writes. Pure: no file is touched. `origin`, when given,
/// replaces the map's gps.geodetic_origin (default 0° N, 0° E, as the export's).
/// @throws sim::InputError as ImportMcap.
struct ImportedDataset {
  std::vector<sim::DvlSample> dvl;
  std::vector<sim::AhrsSample> ahrs;
  std::vector<sim::DepthSample> depth;
  std::vector<sim::UsblFix> usbl;
  std::vector<sim::MbesPing> pings;
  std::vector<sim::GpsFix> gps;                       ///< x, y of W about the geodetic origin (NedFromGeodetic)
  std::vector<sim::LaserStripes> laser;               ///< sensors/laser_scanner/stripes.bin
  std::optional<std::string> laser_description_yaml;  ///< the bag's calib/laser_scanner.yaml attachment, if any
  sim::NominalCalibration calib;
  std::optional<std::string> scenario_yaml;  ///< the bag's scenario.resolved.yaml attachment, if any
};
ImportedDataset DecodeMcap(std::string bytes, const std::string& topic_map_yaml, const std::string& map_file,
                           const std::string& file, const std::optional<GeodeticOrigin>& origin = std::nullopt);
/// The same with the map parsed (LoadTopicMap; its origin is the one used): the fuzz target parses seatwin's once.
ImportedDataset DecodeMcap(std::string bytes, const TopicMap& map, const std::string& file);

/// Reads `bag` whole, decodes the mapped topics, then writes the dataset at `out` through sim::RunDirectory
/// (its output rule; the bag is an input): nothing is written when anything fails.
/// @throws sim::InputError naming the bag, the record's byte offset and the topic for a malformed or
/// unknown record, or the config file for a bad map.
ImportSummary ImportMcap(const std::filesystem::path& bag, const std::filesystem::path& config,
                         const std::filesystem::path& out, bool overwrite, const std::string& seatwin_version,
                         const std::optional<GeodeticOrigin>& origin = std::nullopt);

}  // namespace seatwin::mcap
