#pragma once
/// @file
/// The laser scanner's run files beside its stripes (docs/dataset.md): the belief `calib/laser_scanner.yaml`,
/// one cloud per scan `sensors/laser_scanner/scans/scan_NNNNNN.ply` triangulated from the recorded pixels
/// with that belief (optics/stripe_cloud.h; `seatwin slam` makes the same bytes from the files,
/// scenarios/laser_offline.h), and its truth `truth/laser_scanner_scans/scan_NNNNNN.ply`, row for row: the
/// lit point in the true camera frame of the detection's image, and the object.
///
/// Truth and belief (the digital twin's point): the images, hence the pixels of stripes.bin, are formed by the
/// true scanner (`sensors.laser_scanner`'s own keys, the model's config); the clouds are triangulated with the
/// belief, the description `sensors.laser_scanner.description` when the scenario names one (e.g. the output
/// of `seatwin laser-calibrate`), else the true scanner itself. A miscalibrated belief thus gives clouds off
/// their truth by the triangulation's error for that miscalibration; without a description nothing changes.

#include <cstdint>
#include <string>
#include <vector>

#include "render/ray_scene.h"
#include "scenarios/sensors_config.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/records.h"
#include "sim/run_directory.h"

namespace seatwin::scenarios {

inline constexpr const char* kLaserScansTruthDir = "truth/laser_scanner_scans/";
inline constexpr const char* kLaserImagesDir = "sensors/laser_scanner/images/";
inline constexpr const char* kLaserImagesIndex = "sensors/laser_scanner/images/index.csv";
inline constexpr const char* kLaserImagesIndexHeader = "t_s,image_index,scan_index,step,file";

/// The scanner's belief: its description (`config.belief`, loaded from `description: FILE`), or the true
/// scanner `config.model` without one. The description must describe the scanner that took the pixels: the
/// camera's image size and the scan's mirror steps (step_begin, step_end, step_stride) are the truth's (they
/// are the records' format, not calibrated quantities; a description of another camera or scan would
/// triangulate nothing or garbage).
/// @throws sim::InputError at `sensors.laser_scanner.description` (expected the truth's size and steps, found
/// the description's) when they differ.
optics::LaserScannerConfig LaserBelief(const LaserScannerSensorConfig& config);

/// Writes the belief's description, the clouds triangulated with `belief` and the model's assumed pixel noise,
/// and their truth into `run` (listed in `streams`), the points triangulated on `threads` threads (the bytes do
/// not depend on it). @pre truths index-aligned with records; belief validated (LaserBelief)
void WriteLaserScanFiles(const sensors::laser::LaserStripeModel& model, const optics::LaserScannerConfig& belief,
                         const std::vector<sim::LaserStripes>& records,
                         const std::vector<sensors::laser::LaserStripesTruth>& truths, const sim::RunDirectory& run,
                         std::vector<std::string>* streams, int threads);

}  // namespace seatwin::scenarios

namespace seatwin::scenarios {

/// The file of image `image_index` inside kLaserImagesDir: image_NNNNNN.png.
std::string LaserImageFileName(std::uint64_t image_index);

/// Writes the camera images `images` selects (record k when its image_index mod every_n_steps = 0) into `run`
/// (listed in `streams`): each the full frame of its mirror step rendered again from the true camera pose of
/// its truth with the run's `seed` (sensors/laser/laser_image.h: the pixels' noise streams make every pixel the
/// value the run's band formed there), as a 16-bit grey PNG whose value is the pixel's DN, and the index
/// kLaserImagesIndex: `t_s,image_index,scan_index,step,file` (t_s the record's stamp, as stripes.bin's; file
/// relative to the folder). Rendered on `threads` threads in batches (the bytes do not depend on it).
/// @pre truths index-aligned with records; the camera's adc_bits ≤ 16 (SensorsConfig::Validate)
void WriteLaserImages(const sensors::laser::LaserStripeModel& model, const LaserImagesConfig& images,
                      const std::vector<sim::LaserStripes>& records,
                      const std::vector<sensors::laser::LaserStripesTruth>& truths, const render::RayScene& scene,
                      std::uint64_t seed, const sim::RunDirectory& run, std::vector<std::string>* streams, int threads);

}  // namespace seatwin::scenarios
