#pragma once
/// @file
/// The laser scanner's per-scan clouds for the export (/laser/points; docs/mcap.md): the files
/// sensors/laser_scanner/scans/scan_NNNNNN.ply read against their layout (docs/dataset.md, "laser scan
/// clouds") and each made one sensor_msgs/PointCloud2 in the scanner's frame `laser_scanner` (C).
///
/// Every point of a scan file is in C of its own image (the mirror step whose pixel it was triangulated
/// from), and the images of a scan follow each other in time. The message keeps that, as lidar drivers do
/// for a sweep: the header stamp is the exposure time t_0 of the scan's first image (stripes.bin), and each
/// point carries `time` = t_image − t_0 (float32, s: the Velodyne driver's per-point field; a scan lasts
/// longer than the 4.3 s an Ouster-style uint32 ns offset holds), so a user places point i in W with the pose
/// at t_0 + time_i (tf: world_ned → base_link_frd → laser_scanner), which is the motion compensation of the
/// layout; its `image` gives the exact time (the stamp of that /laser/stripes message).

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mcap/run_readers.h"
#include "sim/ply.h"
#include "sim/time.h"

namespace seatwin::mcap {

/// One scan file as the layout fixes it: float32 x y z (m, in C of the point's image), u_px v_px (px),
/// intensity_dn (DN), cov_xx cov_xy cov_xz cov_yy cov_yz cov_zz (m²); int32 image (the image_index of
/// stripes.bin) and step (the mirror step).
struct LaserScanCloud {
  std::uint32_t scan_index = 0;
  sim::PlyTable table;
};

/// The float and int columns of the layout, in order.
const std::vector<std::string>& LaserScanFloatColumns();
const std::vector<std::string>& LaserScanIntColumns();

/// Reads `file`, whose name gives the scan index (scan_NNNNNN.ply).
/// @throws sim::InputError naming the file: a name not of that form, not a binary PLY, a column of the
/// layout missing or of another type (extra columns are allowed and ignored).
LaserScanCloud ReadLaserScanPly(const std::filesystem::path& file);

/// The scan files of `scans_dir` in scan order (other files are ignored); empty when the folder is missing.
std::vector<std::filesystem::path> LaserScanFiles(const std::filesystem::path& scans_dir);

/// /laser/points: the scan as one unorganised PointCloud2 in `laser_scanner` stamped `t0_ns`: per point the
/// layout's columns (float32: x y z u_px v_px intensity_dn cov_xx … cov_zz; int32: image, step) and time
/// (float32, s after t0: `image_time_ns` of its image − t0).
/// @throws sim::InputError when a point's image is not in `image_time_ns` or precedes t0.
std::string ScanCloud(const LaserScanCloud& scan, sim::TimeNs t0_ns,
                      const std::map<std::int64_t, sim::TimeNs>& image_time_ns, const std::string& file);

/// The run's scans one at a time, each with the times of its images taken from stripes.bin as it is read
/// alongside (both are in scan order): bounded memory (one scan and its image times).
class LaserScanStream {
 public:
  /// @pre `stripes` exists (the scans are made from it)
  LaserScanStream(const std::filesystem::path& scans_dir, const std::filesystem::path& stripes);
  /// Loads the next scan; false after the last.
  /// @throws sim::InputError for a malformed scan file, or a scan without a record in stripes.bin.
  bool Next();
  sim::TimeNs Time() const { return t0_ns_; }  ///< the exposure time of the scan's first image
  std::string Message() const;

 private:
  std::vector<std::filesystem::path> files_;
  std::size_t next_file_ = 0;
  StripeRecords stripes_;
  bool have_record_ = false, stripes_done_ = false;
  LaserScanCloud scan_;
  sim::TimeNs t0_ns_ = 0;
  std::map<std::int64_t, sim::TimeNs> image_time_ns_;
};

}  // namespace seatwin::mcap
