#pragma once
/// @file
/// The laser camera's images for the export (/laser/image; docs/mcap.md): the files a run writes when
/// `sensors.laser_scanner.images` asks for them (docs/dataset.md, "laser images") —
/// `sensors/laser_scanner/images/index.csv` (t_s,image_index,scan_index,step,file) and one 16-bit grey PNG a
/// row, its value the pixel's DN — each made one sensor_msgs/Image `mono16` (little-endian, step 2·width) in
/// the camera frame `laser_scanner` (C), stamped with the record's time (the stamp of the /laser/stripes
/// message of the same image). Pixel (u, v) = (column, row) is data[2·(v·width + u)].

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/time.h"

namespace seatwin::mcap {

/// A single-channel 16-bit image, row-major.
struct Mono16Image {
  int width = 0, height = 0;
  std::vector<std::uint16_t> value;
};

/// Reads a one-channel PNG (8 or 16 bit: 8-bit values are not rescaled).
/// @throws sim::InputError naming the file when it cannot be read or has more than one channel.
Mono16Image ReadMono16Png(const std::filesystem::path& file);

/// One row of the images' index.
struct LaserImageEntry {
  sim::TimeNs t_ns = 0;
  std::uint64_t image_index = 0;
  std::uint32_t scan_index = 0;
  std::int32_t step = 0;
  std::string file;  ///< relative to the index's folder
};

/// The index (times strictly increasing).
/// @throws sim::InputError at the file:line:col of a malformed row.
std::vector<LaserImageEntry> ReadLaserImageIndex(const std::filesystem::path& index_csv);

/// sensor_msgs/Image mono16 of `image` with header (t_ns, `frame`).
std::string ImageMessage(const Mono16Image& image, sim::TimeNs t_ns, const std::string& frame);

}  // namespace seatwin::mcap
