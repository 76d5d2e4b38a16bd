#pragma once
/// @file
/// `seatwin laser-calibrate` (issue 20; Palomer Ch.6 §4.1, docs/laser.md §9.6): the laser scanner's
/// calibration from images alone.
///  - RenderCalibrationSet: a truth scanner (TruthScanner: the nominal off by a realistic amount) renders
///    the calibration set into `images/` (16-bit PNGs holding the ADC's DN, manifest.json, the nominal
///    description nominal.json); the truth goes apart (written by the command to `truth/`).
///  - CalibrateFromImages: reads `images/` only (what a lab has: its images, the commanded mirror steps,
///    the boards' sizes and the nominal design) and runs, from the nominal,
///      step 1 in-air intrinsics (OpenCV corners, calibrateCamera) from the in-air boards;
///      step 3 camera viewport Ω_C from the underwater boards and the boards beside the laser area of the
///             underwater projection planes (their poses come out of the same fit: the planes of step 4);
///      step 2 in-air laser and mirror Π, C_t_L from the in-air planes' stripes (each plane located by its
///             board seen through the calibrated Ω_C in air, EstimateBoardPoseThroughPort);
///      step 4 laser viewport Ω_L from the underwater planes' stripes (camera rays through Ω_C ∩ plane);
///      step 5 the cone family of the estimated scanner (optics/cone_family.h).
///    Step 3 runs before step 2 so the in-air stripe rays cross the calibrated camera port, not the nominal.
/// Frames: the camera optical frame C (metres, radians); the boards' frames T (scenes/calib_target.h).

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "optics/laser_scanner_config.h"

namespace seatwin::studies {

/// The 12 free parameters of step 2 as the report names them (calib_laser_in_air.h's order).
inline constexpr const char* kInAirLaserParameterNames[12] = {
    "mirror.rho_rad",  "mirror.delta_m", "mirror.w_x_rad", "mirror.w_y_rad", "mirror.w_z_rad", "mirror.axis_a_m",
    "mirror.axis_b_m", "laser.t_x_m",    "laser.t_y_m",    "laser.t_z_m",    "laser.w_x_rad",  "laser.w_y_rad"};

/// How many targets of each kind the rendered set holds.
struct CalibrationSetSize {
  int in_air_boards = 48;   ///< step 1: the 12 base poses in their four mirror groups (InAirBoardPose)
  int in_air_planes = 10;   ///< step 2 (5 before 2026-12-21: docs/laser.md §11, "The prism angle's ratio")
  int water_boards = 8;     ///< step 3
  int water_planes = 10;    ///< step 4 (their boards also feed step 3)
  int steps_per_plane = 7;  ///< stripe images per plane, over the steps whose stripe is inside the image
  int row_stride = 10;      ///< the stripe detected on every n-th row
  bool cone_family = true;  ///< step 5
};

/// The pose X_CT of in-air board k of step 1 (any k ≥ 0; the set takes k < in_air_boards): 12 base poses at
/// 0.45–0.725 m tilted 15–35° about both board axes and shifted so the corners reach the image's edges, then
/// groups of 12 mirroring them (the board leaning the other way in each part of the image), 12.5 mm farther per
/// group. The quick set's 7 are k = 0…6, as before the default set grew from 12 to 48 views.
Eigen::Isometry3d InAirBoardPose(int k);

/// The small set of the CTest (`--quick`): 7 in-air boards, 4 + 4 planes of 4 steps, 5 underwater boards,
/// every 20th row, no cone family; with QuickNominalScanner (the default one with a 960 × 600 camera, f = 950
/// px: a quarter of the pixels to render).
CalibrationSetSize QuickCalibrationSet();
optics::LaserScannerConfig QuickNominalScanner();

/// The truth scanner of `seed`: `nominal` with both viewports tilted 1–3° in a random direction and their
/// offsets ±5 mm, the in-air camera's fx, fy ±0.5 %, cx, cy ±3 px, ρ ±0.5 %, δ ±0.5 mm, the mirror turned up
/// to 1° and moved up to 3 mm, the laser moved up to 3 mm (uniform draws of Rng(seed, "laser_calibrate.truth")).
optics::LaserScannerConfig TruthScanner(const optics::LaserScannerConfig& nominal, std::uint64_t seed);

/// Renders the set seen by `truth` into `images_dir` (created): PNGs, manifest.json, nominal.json.
/// Image noise from Rng streams of (seed, image index); the same at any thread count. Returns where the
/// render's time goes: {"passive_s", "stripe_s"} the summed per-image wall seconds by kind (render + PNG
/// write), {"passive_cpu_s", "stripe_cpu_s", "png_write_cpu_s"} the rendering's thread CPU seconds by kind
/// and the PNG writing's, and "images" their count.
nlohmann::json RenderCalibrationSet(const optics::LaserScannerConfig& nominal, const optics::LaserScannerConfig& truth,
                                    const CalibrationSetSize& size, std::uint64_t seed,
                                    const std::filesystem::path& images_dir, int threads);

/// The estimate and the report of CalibrateFromImages.
struct CalibrationFromImages {
  optics::LaserScannerConfig estimate;
  /// {"steps": {name: {rms, unit, points, iterations, converged}}, "parameters": [{name, step, estimate,
  /// sigma (unconditional), sigma_given_upstream (steps 3, 2, 4), unit}], "main_covariance": {names, matrix},
  /// with a cone family "cone_family_extra_mm" and "cone_family"}: no truth in it
  nlohmann::json report;
  /// seconds per stage (detection, each step's solve, covariance propagation): wall time, apart from the
  /// report (which is the same at any thread count)
  nlohmann::json timing = nlohmann::json::object();
};

/// Calibrates from the manifest and images of `images_dir` alone, starting from its nominal.json.
/// @throws sim::InputError on a missing/unreadable file or key, or when a step cannot run (too few boards found).
CalibrationFromImages CalibrateFromImages(const std::filesystem::path& images_dir, int threads);

/// The report's parameters with their true values (the same parametrisation: InAirLaserParameters, PortTilt)
/// and error/σ added (σ unconditional: the upstream steps' errors carried, docs/laser.md §9.6);
/// `main_within_3_sigma` over the data-determined ones; `main_nees`: {nees, dof 12, interval_95, inside_95}
/// of the 12 main parameters of report["main_covariance"].
nlohmann::json CompareWithTruth(const nlohmann::json& report, const optics::LaserScannerConfig& nominal,
                                const optics::LaserScannerConfig& truth);

/// A scanner description as JSON through its Serialize (every key; absent optionals omitted). JSON is YAML:
/// scenarios::LaserDescriptionFromYaml reads it back (DescriptionFromJson).
std::string DescriptionToJson(const optics::LaserScannerConfig& config);
optics::LaserScannerConfig DescriptionFromJson(const std::string& text, const std::string& file);
/// Writes `text` to `file` all or nothing: into `file`.tmp.<pid> in the same folder, flushed, closed and checked,
/// then renamed over `file` (rename(2) replaces it atomically within one file system). On a failed write (a full
/// disk, a file-size limit) or rename the temporary is removed and `file` keeps what it held: a report, a
/// description or a manifest is either complete or absent, never truncated.
/// @throws sim::InputError naming `file`.
void WriteFileAtomically(const std::filesystem::path& file, const std::string& text);

/// DescriptionFromJson of a file's text (`laser-calibrate --nominal FILE`).
/// @throws sim::InputError on an unreadable file or a bad description (at its file:line:col).
optics::LaserScannerConfig DescriptionFromFile(const std::filesystem::path& file);

/// The scanner a scenario carries (`laser-calibrate --scenario FILE`): the scanner keys of its
/// `sensors.laser_scanner` (`LaserScannerSensorConfig::model`, the one that forms its images), e.g.
/// tank_pipe_laser_slam_short's binned 480 × 300 camera and its scan. Used as the nominal of a calibration,
/// its estimate keeps that image size and those mirror steps, so it loads as the scenario's
/// `sensors.laser_scanner.description` and passes `scenarios::LaserBelief`'s check. Not the scenario's
/// `description` (a belief): the design is what the scanner was built to.
/// @throws sim::InputError from the scenario's loader, or at `sensors.laser_scanner` when it has none.
optics::LaserScannerConfig ScenarioScanner(const std::filesystem::path& scenario_file);

/// The scenario of `scenario_file` (resolved: every key, SaveScenario) with its scanner's truth replaced by
/// `truth` (e.g. a calibration run's TruthScanner) and its belief the description file `description` (an
/// absolute path; absent: no description, the belief is the truth). What `laser-calibrate --scenario` writes to
/// OUT/truth/scenario_truth.yaml and OUT/truth/scenario_estimate.yaml: the vehicle run of the scanner that
/// was calibrated, triangulated with its truth or with its estimate.
/// @throws sim::InputError as ScenarioScanner.
std::string ScenarioWithScanner(const std::filesystem::path& scenario_file, const optics::LaserScannerConfig& truth,
                                const std::optional<std::filesystem::path>& description);

}  // namespace seatwin::studies
