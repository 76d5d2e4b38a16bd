#pragma once
/// @file
/// The laser scanner's run files beside its stripes (docs/dataset.md): the belief `calib/laser_scanner.yaml`,
/// one cloud per scan `sensors/laser_scanner/scans/scan_NNNNNN.ply` triangulated from the recorded pixels
/// with that belief (optics/stripe_cloud.h; `seatwin slam` makes the same bytes from the files,
/// scenarios/laser_offline.h), and its truth `truth/laser_scanner_scans/scan_NNNNNN.ply`, row for row: the
/// lit point in the true camera frame of the detection's image, and the object.

#include <string>
#include <vector>

#include "sensors/laser/laser_stripes.h"
#include "sim/records.h"
#include "sim/run_directory.h"

namespace seatwin::scenarios {

inline constexpr const char* kLaserScansTruthDir = "truth/laser_scanner_scans/";

/// Writes the description, the clouds and their truth into `run` (listed in `streams`), the points
/// triangulated on `threads` threads (the bytes do not depend on it). @pre truths index-aligned with records
void WriteLaserScanFiles(const sensors::laser::LaserStripeModel& model, const std::vector<sim::LaserStripes>& records,
                         const std::vector<sensors::laser::LaserStripesTruth>& truths, const sim::RunDirectory& run,
                         std::vector<std::string>* streams, int threads);

}  // namespace seatwin::scenarios
