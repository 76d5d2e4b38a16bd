#pragma once
/// @file
/// The dataset files of the GPS and the laser scanner (docs/dataset.md: sensors/gps/, sensors/laser_scanner/).
///
///     sensors/gps/gps.csv                    t_s,valid,x_W_m,y_W_m
///     sensors/laser_scanner/stripes.bin      magic "SWLSTR1\0", then per mirror step (little-endian):
///         t_ns int64, image_index uint64, scan_index uint32, step int32, n uint32,
///         u_px n × float32, v_px n × float32, intensity_dn n × float32
///
/// Numbers and times are written as the other dataset files write them (sim/csv.h), so equal records give
/// byte-identical files. The readers throw `sim::InputError` naming the file (and row) on malformed input.

#include <string>
#include <vector>

#include "sim/byte_sink.h"
#include "sim/dataset.h"
#include "sim/records.h"

namespace seatwin::sim {

std::string GpsToCsv(const std::vector<GpsFix>& fixes);
std::vector<GpsFix> GpsFromCsv(const std::string& text, const std::string& file_for_errors);

void WriteLaserStripesBinary(const std::vector<LaserStripes>& records, ByteSink* sink);
std::string LaserStripesToBinary(const std::vector<LaserStripes>& records);
std::vector<LaserStripes> LaserStripesFromBinary(const std::string& bytes, const std::string& file_for_errors);

}  // namespace seatwin::sim
