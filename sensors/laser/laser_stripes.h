#pragma once
/// @file
/// The laser-line scanner as a vehicle sensor: one image per mirror step, formed by the scanner's image
/// model (sensors/laser/laser_image.h, `RenderStep`) from the camera's true pose, and the stripe pixels
/// found on it by the scanner's peak detector (`DetectRowPeak`, one per row at most). The record is the raw
/// measurement (sim::LaserStripes: u, v, step, time, intensity); the points are triangulated from it
/// later with the scanner's description. Never true hits projected to pixels: the detections are what the
/// detector makes of a formed, noisy image. Their truth (true stripe column, lit point, object) is kept
/// apart in `LaserStripesTruth`.
///
/// Frames: the scanner's frame S is the camera's optical frame C (x right, y down, z forward); its mount
/// is X_BC (the scenario's `X_BS`). The true camera pose at image k is X_WC = X_WB(t_k) ⊕ X_BC_true.
/// Scan pattern: images at `scan.camera_rate_hz`, back to back; image k shows mirror step
/// steps[k mod n] of scan ⌊k / n⌋, steps = step_begin, step_begin + stride, … ≤ step_end (n of them).
/// Randomness: image k draws from Rng(seed, StreamId("laser.image"), k) only (RenderStep), so the record of
/// an image does not depend on thread count or on which images were taken before.
///
/// Cost: `VehicleScannerConfig` (the default of `sensors.laser_scanner`) bins the default 1920 × 1200
/// camera 4 × 4 and traces 512 fan rays; each image is formed as its band only (RenderOptions::band,
/// docs/laser.md §5.1: the same detections as the full image), which keeps it to a few milliseconds of CPU.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "render/ray_scene.h"
#include "sensors/laser/laser_image.h"
#include "sim/pose.h"
#include "sim/records.h"
#include "sim/time.h"

namespace seatwin::sensors::laser {

/// The default scanner with its camera binned `factor` × `factor` (the same field of view and optics:
/// intrinsics divided by the factor; pixel étendue and ambient light × factor², read noise × factor, as
/// summing the pixels' charge gives; the same full well and ADC, so the stripe's peak DN rises above the
/// detector's threshold at the 2–3 m working range), `rays` fan rays and every `step_stride`-th mirror step.
/// @pre factor ≥ 1, rays ≥ 2, step_stride ≥ 1
optics::LaserScannerConfig BinnedScannerConfig(int factor, int rays, int step_stride, double camera_rate_hz);

/// What `sensors.laser_scanner` starts from: BinnedScannerConfig(4, 512, 25, 25 Hz): 480 × 300 px
/// images, 111 steps a scan, 4.4 s a scan.
optics::LaserScannerConfig VehicleScannerConfig();

/// Where the scanner sits on the vehicle: the truth and what the vehicle believes (calib/nominal.json).
struct LaserStripeMount {
  sim::PoseVec X_BC_true = sim::PoseVec::Zero();
  sim::PoseVec X_BC_nominal = sim::PoseVec::Zero();
};

/// The scanner has no evolving internals (the image index fixes step and scan).
struct LaserStripeState {
  bool operator==(const LaserStripeState&) const = default;
};

/// What really happened at one image (truth/): the true camera pose and, per detection of the record
/// (index-aligned), the true stripe centre on its row and the surface point lit there.
struct LaserStripesTruth {
  sim::TimeNs t_ns = 0;  ///< exposure time (the record is stamped t_ns + latency)
  std::uint64_t image_index = 0;
  sim::PoseVec X_WC = sim::PoseVec::Zero();  ///< true camera pose
  std::vector<float> true_u_px;              ///< true stripe column on the detection's row (0: none there)
  std::vector<Eigen::Vector3f> point_W;      ///< lit point at the true centre (0: none)
  std::vector<std::int32_t> object_id;       ///< the lit object; −1: no true stripe on the row (a false peak)
  int rows_with_stripe = 0;                  ///< rows crossed by the true stripe
  int rows_missed = 0;                       ///< of those, rows without a detection
  StepImageStats stats;                      ///< the image's ray counters
};

/// One image's record and its truth.
struct LaserStripesOutput {
  sim::LaserStripes stripes;
  LaserStripesTruth truth;
};

class LaserStripeModel {
 public:
  /// `sigma_uv_px`: the 1σ of a detection's column and row the vehicle assumes (its belief, calib/nominal.json;
  /// the per-point covariance of the scan clouds). @pre sigma_uv_px ≥ 0
  /// @throws sim::InputError when `config.Validate(key_prefix)` fails (or the detector is unknown).
  LaserStripeModel(const optics::LaserScannerConfig& config, const LaserStripeMount& mount, double latency_s,
                   std::string name = "laser_scanner", const std::string& key_prefix = "sensors.laser_scanner",
                   const Eigen::Vector2d& sigma_uv_px = Eigen::Vector2d(0.3, 0.0));

  LaserStripeState InitialState(std::uint64_t /*seed*/) const { return {}; }

  /// Forms image `index` from the true vehicle state and detects its stripe.
  LaserStripesOutput Sample(const sim::TrajectorySample& truth, const render::RayScene& scene,
                            const LaserStripeState& state, std::uint64_t seed, std::uint64_t index) const;

  /// One image per tick.
  sim::Schedule schedule() const { return sim::Schedule(config_.scan.camera_rate_hz); }
  const optics::LaserScannerConfig& config() const { return config_; }
  const LaserStripeMount& mount() const { return mount_; }
  double latency_s() const { return latency_s_; }
  /// The assumed 1σ of a detection's (column, row), px.
  const Eigen::Vector2d& sigma_uv_px() const { return sigma_uv_px_; }
  const std::string& name() const { return name_; }
  /// Mirror steps of one scan, in order.
  const std::vector<int>& steps() const { return steps_; }

 private:
  optics::LaserScannerConfig config_;
  optics::LaserScannerOptics optics_;
  LaserStripeMount mount_;
  double latency_s_ = 0.0;
  std::string name_;
  Eigen::Vector2d sigma_uv_px_;
  std::vector<int> steps_;
  PeakDetector detector_;
};

}  // namespace seatwin::sensors::laser
