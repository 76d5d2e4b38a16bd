#pragma once
/// @file
/// Bottom detection of one beam from its scatterers: the echo envelope over time, amplitude detection
/// (energy centroid), phase detection (split-aperture zero crossing) and their blend, each with a predicted
/// 1σ (docs/physics.md §4.6).
///
/// A beam's sub-rays become scatterers: patches of the seabed at acoustic range r_j (assumed speed × one-way
/// travel time), spread over ±h_j in range (the patch's own range extent), seen at across-track offset u_j
/// from the beam axis, with mean echo intensity I_j (sonar equation, linear) and a speckle factor X_j
/// with mean 1: fully developed speckle (a Rayleigh amplitude with a random phase) averaged over the patch's
/// N_j = 1 + 2h_j/δ independent range cells, i.e. Gamma(N_j, 1/N_j) (exponential for N_j = 1).
///
/// Envelope: bins of the range resolution δ = c/(2B) (the matched-filter width), each holding Σ_j X_j I_j ×
/// (fraction of patch j inside the bin), smoothed by the triangle [¼ ½ ¼] of the compressed pulse. The echo
/// is the run of bins around the peak above the detection threshold (gaps of up to max(8 bins, 5 % of the envelope)
/// bridged); a beam whose peak stays below the threshold is a dropout. Scatterers whose centre lies in the echo are
/// used:
///  - amplitude: r_a = Σ X I r / Σ X I (the envelope's centroid in the fine-bin limit);
///  - phase: the split-aperture phase of the echo at range r is ∝ its arrival offset ū(r); a weighted
///    least-squares quadratic u = θ₀ + θ₁x + θ₂x² (x the range about the centroid, scaled) through the
///    scatterers with |u| ≤ the phase window gives the zero crossing r_p nearest the centroid (the echo from
///    the beam axis); the quadratic term absorbs the curvature of u(r) that would bias a straight-line fit.
/// Predicted σ (delta method over the speckle factors, Var X_j = 1/N_j): for an estimator r̂(w), w_j = X_j I_j,
/// Var r̂ ≈ Σ_j (∂r̂/∂w_j)² I_j² / N_j, evaluated at w = I. Amplitude: ∂r_a/∂w_j = (r_j − r̄)/W. Phase:
/// ∂r_p/∂w_j = −[1 x* x*²]·H⁻¹·b_j·e_j / (θ₁ + 2θ₂x*), with H = Σ w b bᵀ, b_j = [1 x_j x_j²], e_j the
/// fit residual and x* the root. Blend: weights w_a = (V_p − C)/(V_a + V_p − 2C) (minimum variance for two
/// correlated estimators, C their covariance), clamped to [0, 1]; the phase estimate is used only when its
/// root lies inside the echo and within two range spreads of the centroid.

#include <cstdint>
#include <span>
#include <vector>

namespace seatwin::sensors::mbes {

/// One scatterer (sub-ray patch) of a beam.
struct Scatterer {
  double range_m = 0.0;           ///< acoustic range r_j (m)
  double halfwidth_m = 0.0;       ///< half the patch's range extent h_j (m), ≥ 0
  double u_rad = 0.0;             ///< across-track arrival offset from the beam axis (rad)
  double intensity = 0.0;         ///< mean echo intensity I_j (linear, re 1 µPa²·s-equivalent)
  double speckle = 1.0;           ///< speckle factor X_j (1 when speckle is off)
  double speckle_variance = 1.0;  ///< Var X_j = 1/N_j, N_j the independent range cells of the patch
};

/// Which estimator the beam reports.
enum class DetectionKind { kAmplitude, kPhase, kBlend };

/// Envelope and detector settings of a beam.
struct DetectionParams {
  double bin_m = 0.01;            ///< envelope bin δ (m): c/(2B)
  double noise_power = 1.0;       ///< noise per bin (linear, same units as intensity)
  double threshold_power = 10.0;  ///< a detection needs a bin above this
  DetectionKind kind = DetectionKind::kBlend;
  double phase_window_rad = 0.02;  ///< |u| limit of the scatterers in the phase fit
  int max_bins = 256;              ///< envelope length cap: longer echoes get wider bins, with the
                                   ///< noise and threshold per bin scaled by the widening
  bool speckle_variance = true;    ///< include the speckle terms in the reported σ
};

/// Result of one beam's detection; `valid == false` means no return (other fields then 0).
struct Detection {
  bool valid = false;
  double range_m = 0.0;           ///< detected acoustic range (before jitter and quantisation)
  double angle_offset_rad = 0.0;  ///< offset of the detected echo's direction from the axis (truth side)
  double sigma_range_m = 0.0;     ///< predicted 1σ of range from speckle (0 when speckle_variance off)
  double sigma_angle_rad = 0.0;   ///< predicted 1σ of the echo direction
  double echo_energy = 0.0;       ///< Σ X I over the echo (linear)
  double mean_energy = 0.0;       ///< Σ I over the echo (linear)
  double snr = 0.0;               ///< mean per-bin echo-to-noise ratio over the echo (linear)
  double weight_amplitude = 1.0;  ///< blend weight of the amplitude estimate
  bool phase_valid = false;       ///< the phase fit was usable
  int echo_bins = 0;              ///< length of the echo in bins
};

/// One envelope bin before smoothing: the patches' partial edge contributions and the step of the
/// covered-bin density starting at this bin.
struct EnvelopeCell {
  double partial = 0.0;
  double step = 0.0;
};

/// Scratch buffers reused between beams (no allocation in steady state).
struct DetectionScratch {
  std::vector<EnvelopeCell> cells;
  std::vector<std::uint32_t> used, phase_used;  ///< scatterers in the echo / in its phase window
};

/// Detects the bottom in one beam. @pre every scatterer has intensity ≥ 0 and halfwidth ≥ 0.
Detection DetectBottom(std::span<const Scatterer> scatterers, const DetectionParams& params, DetectionScratch* scratch);

}  // namespace seatwin::sensors::mbes
