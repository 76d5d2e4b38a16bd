#pragma once
/// @file
/// The scenario's `sensors:` section: which instruments the vehicle carries and how they are mounted.
///
///     sensors:
///       dvl:   {rate_hz: 5, X_BS: {...}, ...}        # sensors::nav::DvlConfig
///       ahrs:  {...}                                   # sensors::nav::AhrsConfig
///       depth: {...}                                   # sensors::nav::DepthConfig
///       usbl:  {...}                                   # sensors::nav::UsblConfig
///       mbes:                                          # sensors::mbes::MbesConfig plus its mount:
///         X_BS: {translation_m: [0.6, 0, 0.3], rpy_deg: [0, 0, 0]}   # nominal mount (the belief)
///         X_BS_error: {rpy_deg: [0.5, 0, 0]}           # true mount = nominal ⊕ error (unknown to processing)
///         beam_count: 256
///         ...
///       gps:   {...}                                   # sensors::nav::GpsConfig (antenna on the mast)
///       laser_scanner:                                 # optics::LaserScannerConfig plus its mount:
///         X_BS: {...}                                  # camera optical frame C in B (nominal)
///         X_BS_error: {...}                            # true mount = nominal ⊕ error
///         latency_s: 0                                 # exposure to record stamp
///         column_sigma_px: 0.3, row_sigma_px: 0        # assumed detection noise (belief)
///         camera: {width_px: 480, ...}                 # the scanner's keys (defaults: VehicleScannerConfig)
///         images: {every_n_steps: 25, format: png}     # optional: the camera's full frames (LaserImagesConfig)
/// A sensor is present when its key is. The set of keys is the closed set of sensors/sensor.h. The nominal mounts,
/// assumed sound speed and noise figures of the present sensors go to `calib/nominal.json`; the true ones to `truth/`.

#include <optional>
#include <string>

#include "optics/laser_scanner_config.h"
#include "sensors/laser/laser_stripes.h"
#include "sensors/mbes/mbes_config.h"
#include "sensors/nav/ahrs.h"
#include "sensors/nav/depth.h"
#include "sensors/nav/dvl.h"
#include "sensors/nav/gps.h"
#include "sensors/nav/usbl.h"
#include "sim/config.h"

namespace seatwin::scenarios {

/// The multibeam with its mount.
struct MbesSensorConfig {
  sim::PoseConfig X_BS{.translation_m = {0.6, 0.0, 0.35}, .rpy_deg = {0.0, 0.0, 0.0}};  ///< nominal mount
  sim::PoseConfig X_BS_error;  ///< true mount = X_BS ⊕ X_BS_error (a misalignment; zero by default)
  sensors::mbes::MbesConfig model;

  template <class A>
  void Serialize(A* a) {
    a->Visit("X_BS", &X_BS);
    a->Visit("X_BS_error", &X_BS_error);
    model.Serialize(a);  // the model's keys sit beside the mount's
  }
  bool operator==(const MbesSensorConfig&) const = default;
};

/// `sensors.laser_scanner.images`: the camera's stripe images written into the run (docs/dataset.md, "laser
/// images"), absent by default. Image k (its image_index) is written when k mod every_n_steps = 0, as the full
/// frame rendered again after the run from the true camera pose of the record (not the band the detector ran
/// on: the band's formed pixels are the full frame's values there, laser_band.h), 16-bit PNG, the PNG value
/// the pixel's DN; the camera's `imaging.adc_bits` must then be ≤ 16.
struct LaserImagesConfig {
  int every_n_steps = 1;
  std::string format = "png";

  template <class A>
  void Serialize(A* a) {
    a->Visit("every_n_steps", &every_n_steps, sim::Range{1.0, 1e9});
    a->Visit("format", &format, sim::OneOf{{"png"}});
  }
  bool operator==(const LaserImagesConfig&) const = default;
};

/// The laser-line scanner with its mount. Its sensor frame is the camera's optical frame C (x right, y down,
/// z forward); the default mount looks straight down from under the bow, image columns to starboard.
struct LaserScannerSensorConfig {
  sim::PoseConfig X_BS{.translation_m = {0.5, 0.0, 0.3}, .rpy_deg = {0.0, 0.0, 90.0}};  ///< nominal mount
  sim::PoseConfig X_BS_error;  ///< true mount = X_BS ⊕ X_BS_error (unknown to processing)
  double latency_s = 0.0;      ///< from the exposure to the record's time stamp
  /// The 1σ of a detection's column and row the vehicle assumes (calib/nominal.json; the scan clouds'
  /// covariances): the row of a detection is exact (its image row), the column the detector's sub-pixel
  /// estimate (its error on the tank scenario's images: docs/laser.md, "The scanner in the twin").
  double column_sigma_px = 0.3;
  double row_sigma_px = 0.0;
  optics::LaserScannerConfig model = sensors::laser::VehicleScannerConfig();
  std::optional<LaserImagesConfig> images;  ///< absent: no images written (the default)
  /// `description: FILE`: the scanner's belief, a description as `seatwin laser-calibrate` writes it
  /// (calib/laser_scanner.json, or the YAML of calib/laser_scanner.yaml; relative to the scenario's folder).
  /// The loader reads it into `belief` (a bad file: sim::InputError at its file:line:col); absent: the
  /// belief is `model`, the truth. The truth (`model`) forms the images and their pixels; the belief
  /// triangulates them (calib/laser_scanner.yaml, the scan clouds: scenarios/laser_records.h). It must have
  /// the truth's image size and mirror steps (else a refusal at this key).
  std::optional<std::string> description;
  std::optional<optics::LaserScannerConfig> belief;  ///< not a key: the loaded description

  template <class A>
  void Serialize(A* a) {
    a->Visit("X_BS", &X_BS);
    a->Visit("X_BS_error", &X_BS_error);
    a->Visit("latency_s", &latency_s, sim::Range{0.0, 100.0});
    a->Visit("column_sigma_px", &column_sigma_px, sim::Range{0.0, 100.0});
    a->Visit("row_sigma_px", &row_sigma_px, sim::Range{0.0, 100.0});
    a->Visit("images", &images);
    a->Visit("description", &description, sim::FileRef{});
    model.Serialize(a);  // the scanner's keys sit beside the mount's
  }
  bool operator==(const LaserScannerSensorConfig&) const = default;
};

struct SensorsConfig {
  std::optional<sensors::nav::DvlConfig> dvl;
  std::optional<sensors::nav::AhrsConfig> ahrs;
  std::optional<sensors::nav::DepthConfig> depth;
  std::optional<sensors::nav::UsblConfig> usbl;
  std::optional<MbesSensorConfig> mbes;
  std::optional<sensors::nav::GpsConfig> gps;
  std::optional<LaserScannerSensorConfig> laser_scanner;

  template <class A>
  void Serialize(A* a) {
    a->Visit("dvl", &dvl);
    a->Visit("ahrs", &ahrs);
    a->Visit("depth", &depth);
    a->Visit("usbl", &usbl);
    a->Visit("mbes", &mbes);
    a->Visit("gps", &gps);
    a->Visit("laser_scanner", &laser_scanner);
  }
  /// @throws sim::InputError naming sensors.<name>.<key>.
  void Validate() const;
  bool operator==(const SensorsConfig&) const = default;
};

}  // namespace seatwin::scenarios
