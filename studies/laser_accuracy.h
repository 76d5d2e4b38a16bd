#pragma once
/// @file
/// The laser scanner's accuracy experiments (Palomer Ch.6 §5.1, Ch.7 §7.2.1; docs/laser.md, "Accuracy
/// experiments and miscalibration") and the miscalibration study, run by `seatwin laser-calibrate`:
///  - the prism (scenes/tank.h: 58°/58°/64°, 200 mm base edge) standing on a flat base at 10 poses, its edge
///    and apex angle measured by laser_accuracy_geometry.h's (P1)–(P3);
///  - a flat wall at several ranges, in water and in air: distances of its points to their best-fit plane.
/// The world is rendered by the TRUE scanner (stripe images of the mirror steps, band rendering, the row-peak
/// detector of the description); the same detections are then triangulated by any description and model
/// (a `DescriptionModel`), so the true calibration, the estimated one and the estimated one with planes
/// differ only in the description: noise, calibration error and model error come apart.
/// Segmentation: a point's object (prism or base) is the rendered truth's object id of its row (the thesis
/// selects the prism's areas by hand); nothing else of the truth is used by a measurement.
/// Frames: the camera optical frame C = the world of these scenes (X_WC = identity), metres.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/triangulation.h"
#include "render/ray_scene.h"
#include "studies/laser_accuracy_geometry.h"

namespace seatwin::studies {

/// One detected stripe pixel of a rendered scan.
struct StripeDetection {
  int step = 0;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  int object_id = -1;  ///< the rendered truth's object at that row (segmentation only)
};

/// The mirror steps of an experiment: begin..end every `stride` (all the experiments share one grid, so a
/// description's sheets are fitted once).
struct StepGrid {
  int begin = -1375, end = 1375, stride = 16;
  std::vector<int> Steps() const;
};

/// Renders the stripe image of every step of `steps` as `truth` sees `scene` (X_WC = identity; band
/// images, image i's noise from (seed, image_index0 + i)) and detects every `row_stride`-th row with
/// truth's detector and threshold. In step order, then row order; the same at any thread count.
std::vector<StripeDetection> ScanDetections(const optics::LaserScannerConfig& truth, const render::RayScene& scene,
                                            const std::vector<int>& steps, int row_stride, std::uint64_t seed,
                                            std::uint64_t image_index0, int threads);

/// A description's measurement model over a step grid: its optics and the sheets of the grid's steps
/// (from its cone family when it has one and the method is not "plane"; else fitted per step).
class DescriptionModel {
 public:
  /// @param method "cone", "plane" or "ray". @pre description.Validate() passed
  DescriptionModel(const optics::LaserScannerConfig& description, const std::string& method, const StepGrid& grid);
  /// The point in C of one detection; nullopt when its step is not on the grid or it does not triangulate.
  std::optional<Eigen::Vector3d> Triangulate(const StripeDetection& d) const;

 private:
  optics::LaserScannerOptics optics_;
  std::string method_;
  StepGrid grid_;
  std::vector<optics::StepSheet> sheets_;
};

/// The points of `detections` (object `object_id`, or every object when −1) triangulated by `model`.
std::vector<Eigen::Vector3d> TriangulateDetections(const DescriptionModel& model,
                                                   const std::vector<StripeDetection>& detections, int object_id,
                                                   int threads);

/// The prism pose k of the experiment (of `count`): in C, its base plane at range 0.6–1.2 m, turned about
/// the optical axis by 15–165°, rolled about its ridge by ≤ 15° and pitched ≤ 2°, its ridge's middle on the
/// plane y_C = 0 (so neither end face is in view): the apex towards the camera, both sloped faces and the
/// base beside them in view, as the thesis places it.
Eigen::Isometry3d PrismPose(int k, int count);

/// The scene of a prism pose: object 0 the prism (scenes::MakeTankPrism), object 1 its 1.6 m square base.
scenes::Scene PrismScene(const Eigen::Isometry3d& X_CP);

/// A 4 m square wall ⊥ z_C at range `range_m`: object 0.
scenes::Scene WallScene(double range_m);

/// The gauge blocks (scenes/tank.h: 35 × 9 mm, 20/50/100 mm long) lying on a base ⊥ z_C at `range_m`
/// (object 0), their lengths along x_C (across the stripes), 60 mm apart in y: objects 1, 2, 3.
scenes::Scene GaugeScene(double range_m);
inline constexpr double kGaugeLengthsM[3] = {0.02, 0.05, 0.1};

/// Sizes of the experiments.
struct AccuracyOptions {
  int prism_poses = 10;
  std::vector<double> wall_ranges_m{0.5, 0.75, 1.0, 1.25, 1.5};
  std::vector<double> gauge_ranges_m{0.5, 0.8, 1.1};
  int gauge_step_stride = 2;  ///< the gauges' own grid (about 0.3–0.6 mm between stripes)
  StepGrid grid;
  int row_stride = 4;
  std::uint64_t seed = 1;
  int threads = 1;
};
/// The default; `quick`: 4 prism poses, 3 wall ranges, 1 gauge range, every 32nd step and every 8th row.
AccuracyOptions DefaultAccuracyOptions(bool quick, std::uint64_t seed, int threads);

/// The detections of every experiment, rendered once by the truth (noise as truth.imaging says): the prism at
/// every grid step whose stripe can light it (a pre-pass every 4th grid step and row finds them), the walls
/// at every other grid step.
struct AccuracyScans {
  std::vector<std::vector<StripeDetection>> prism;                   ///< per pose
  std::vector<std::vector<StripeDetection>> wall_water;              ///< per range
  std::vector<std::vector<StripeDetection>> wall_air;                ///< per range (truth with in_air)
  std::vector<std::vector<StripeDetection>> gauge_water, gauge_air;  ///< per gauge range
  StepGrid gauge_grid;  ///< the steps that light a gauge at any range, every gauge_step_stride
};
AccuracyScans RenderAccuracyScans(const optics::LaserScannerConfig& truth, const AccuracyOptions& o);

/// One description's figures on the scans: per prism pose the measurement, per range the flatness.
struct AccuracyFigures {
  std::vector<PrismMeasurement> prism;
  std::vector<Flatness> wall_water, wall_air;
  std::vector<GaugeMeasurement> gauge_water, gauge_air;  ///< per gauge range, the 3 blocks
};
/// `description` triangulates the water scans; its in-air copy (in_air, no cone family) the air scans;
/// `full` false: the prism and the water wall only.
AccuracyFigures MeasureAccuracy(const optics::LaserScannerConfig& description, const std::string& method,
                                const AccuracyScans& scans, const AccuracyOptions& o, bool full = true);

/// Prism figures against the true geometry (200 mm, 64°): mean and std of |error| (mm, deg), and per pose.
nlohmann::json PrismSummary(const std::vector<PrismMeasurement>& prism);
/// Gauge figures against kGaugeLengthsM: mean and std of |error| (mm) and per block.
nlohmann::json GaugeSummary(const std::vector<GaugeMeasurement>& gauge);
/// Per range: {range_m, points, mean_abs_mm, rms_mm, max_abs_mm}.
nlohmann::json FlatnessSummary(const std::vector<Flatness>& wall, const std::vector<double>& ranges_m);

/// The experiments three ways (the truth with cones, the estimate with cones, the estimate with planes;
/// plus the truth with the exact ray model as the noise-only reference) and the report's keys:
/// `prism.edge_mean_mm`, `prism.angle_mean_deg` (the estimate with cones: mean |error|),
/// `ratio_estimated_over_true_wall` (the water wall's mean |d| summed over the ranges, estimate/truth, cones;
/// the mean, not the max: the max of a noisy cloud is its worst detection's),
/// `wall`, `accuracy` (everything). With `out_dir` non-empty, writes its CSVs there and draws
/// `plot_study.py laser-accuracy` (a failed plot is `accuracy.plot_warning`, not an error).
nlohmann::json RunAccuracyExperiments(const optics::LaserScannerConfig& estimate,
                                      const optics::LaserScannerConfig& truth, std::uint64_t seed, int threads,
                                      bool quick, const std::filesystem::path& out_dir = {});

/// The miscalibration study (`--sensitivity`): the truth perturbed one parameter (group) at a time, by 1σ
/// and 3σ of its estimate (σ from `calibration_report`'s parameters) and by fixed amounts, each perturbed
/// description triangulating the truth's noise-free scans with cones; per perturbation the prism's mean
/// |edge|, |angle| errors and the water wall's max |d| per range, ranked by the wall's worst range.
/// With `out_dir`: sensitivity.csv, sensitivity_wall.csv and `plot_study.py laser-sensitivity`.
nlohmann::json RunSensitivity(const optics::LaserScannerConfig& truth, const nlohmann::json& calibration_report,
                              std::uint64_t seed, int threads, bool quick, const std::filesystem::path& out_dir = {});

}  // namespace seatwin::studies
