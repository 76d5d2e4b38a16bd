#pragma once
/// @file
/// Image formation of one mirror step (docs/physics.md §2.2, §3): the fan is traced through the mirror and the
/// laser port into the scene (`render::RayScene`), each hit is projected into the camera through its port
/// (Snell-invariant solve) and, if the straight water segment from the hit to the camera port is free
/// (occlusion query), splatted into the image as a Gaussian stripe; plus the single-scatter light curtain
/// of the sheet, ambient light, speckle and sensor noise (EMVA-1288 style: shot, read, full well, ADC).
///
/// Radiometry (monochromatic laser, so Beer–Lambert with the beam attenuation c on both legs is exact for
/// the direct signal):
///  - each of the N rays carries P/N; the surface irradiance is E = (P/N)·e^{−c R_L} / (ℓ·w_s), ℓ the
///    ray-tube length along the stripe (half the distance to both neighbouring hits: fan spreading and slant
///    along the fan) and w_s = w(R_L)/sin∠(sheet normal, surface) the sheet thickness on the surface (slant
///    across the fan); Lambertian radiance L = ρE/π;
///  - the patch's intensity L·ℓ·w_s·cos θ_v reaches the pixel grid as
///    electrons = I·G·f_px²/R_c²·e^{−c R_c}·t_exp·QE·λ/(hc), with G the pixel étendue (paraxial flat port);
///  - the stripe's cross profile is a Gaussian of σ² = (w_s projected)²/16 + σ_blur² (1/e² full width).
/// Frames: camera optical frame C; the scene in W; the camera pose X_WC.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "render/ray_scene.h"
#include "sensors/laser/laser_band.h"
#include "sim/rng.h"

namespace seatwin::sensors::laser {

/// A single-channel image in DN (row-major, `width·height` values).
struct LaserImage {
  int width = 0, height = 0;
  std::vector<float> dn;
  float At(int u, int v) const { return dn[static_cast<size_t>(v) * width + u]; }
};

/// The true stripe centre per image row (NaN column where the row has no stripe).
struct StripeTruth {
  std::vector<double> column_px;         ///< per row
  std::vector<Eigen::Vector3d> point_W;  ///< the lit surface point seen at that centre
  std::vector<int> object_id;            ///< -1 when none
  std::vector<double> irradiance_w_m2;   ///< E at that point
};

/// Counters of one step.
struct StepImageStats {
  int rays = 0, hits = 0, in_image = 0, occluded = 0, lost_in_port = 0;
};

/// One rendered step: the full image, or (RenderOptions::band) only its band.
struct StepImage {
  bool banded = false;
  LaserImage image;  ///< the full image (empty when banded)
  BandImage band;    ///< the formed band (when banded)
  StripeTruth truth;
  StepImageStats stats;
  int height() const { return banded ? band.height : image.height; }
};

/// How much of the image to form.
struct RenderOptions {
  /// Form only the band (laser_band.h; docs/laser.md §5.1): per row ± K px about the predicted stripe,
  /// K = ⌈3σ⌉ + kDetectorReachPx with σ the stripe deposit's Gaussian σ (blur and the sheet's width through
  /// the port at the hit's depth), the two 16-px row ends, and the cells where the light curtain's upper
  /// bound plus 6 noise σ reaches the detection threshold (all pixels when even the bare background can).
  bool band = false;
  int band_margin_px = -1;  ///< ≥ 0: K instead of the rule (tests of the rule)
};

/// How far from its maximum pixel the row-peak detector reads (Blais–Rioux: −4 … +3).
inline constexpr int kDetectorReachPx = 4;

/// The stream of the pixel noise of image `image_index`: pixel (u, v) draws from
/// Rng(seed, PixelStream(image_index), v·W + u), so a pixel's value does not depend on which others are formed.
std::uint64_t PixelStream(std::uint64_t image_index);

/// docs/laser.md (5.7): one pixel's readout in DN from its laser and curtain electrons (the expected values):
/// e = laser_e·G + curtain_e + ambient_e with speckle G ~ Gamma(M, 1/M) (M = `speckle_looks`), then Poisson
/// shot noise, Gaussian read noise, the full well and the ADC (DN = round(e·(2^bits − 1)/full_well)); without
/// `noise` the expected e in DN, unrounded. So E[e] = laser_e + curtain_e + ambient_e and, below the full
/// well, Var[e] = laser_e²/M + E[e] + read_noise_e². Draws from `rng` only (the pixel's own stream).
double ReadoutDn(const optics::ImagingConfig& imaging, double laser_e, double curtain_e, sim::Rng rng);

/// Renders the image of mirror step `step` for camera pose X_WC; randomness from the pixels' streams only.
StepImage RenderStep(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                     const render::RayScene& scene, const Eigen::Isometry3d& X_WC, double step, std::uint64_t seed,
                     std::uint64_t image_index, const RenderOptions& options = {});

/// Sub-pixel stripe peak detectors, per image row (docs/physics.md §3.4).
enum class PeakDetector { kCentreOfMass, kGaussian3, kBlaisRioux };

/// The stripe peak found on one row.
struct RowPeak {
  bool valid = false;
  double column_px = 0.0;
  float peak_dn = 0.0f;
};

/// Detects the stripe on row `row`: the maximum pixel, if it exceeds the row's background (median of the
/// row's 16-px end segments) by `threshold_dn`, refined by the chosen detector:
///  - centre of mass over ±3 px of the background-subtracted signal;
///  - Gaussian 3-point δ = ½(ln I₋ − ln I₊)/(ln I₋ − 2 ln I₀ + ln I₊);
///  - Blais–Rioux: the zero crossing of g_i = (I_{i−2} + I_{i−1}) − (I_{i+1} + I_{i+2}) (the FIR
///    (1+z⁻¹)(1−z⁻³)), linearly interpolated.
RowPeak DetectRowPeak(const LaserImage& image, int row, PeakDetector detector, double threshold_dn);

/// The same detector on a band row: the background from the (formed) ends, the maximum over the formed
/// pixels, unformed pixels read as `unformed_dn`. Equal to the full image's result unless a background-only
/// pixel outside the band is the row's maximum (the K rule makes that a > 6σ event).
RowPeak DetectRowPeak(const BandImage& band, int row, PeakDetector detector, double threshold_dn);

/// DetectRowPeak on whichever the step formed.
RowPeak DetectRowPeak(const StepImage& step, int row, PeakDetector detector, double threshold_dn);

/// Parses "com", "gaussian", "blais_rioux".
PeakDetector PeakDetectorFromName(const std::string& name);

}  // namespace seatwin::sensors::laser
