#pragma once
/// @file
/// The received echo of one beam and its bottom detection (docs/mbes.md §5–6, "Envelope, speckle and noise"):
/// the mean envelope from the beam's scatterers, the received envelope (speckle per resolution cell, receiver
/// noise, split-aperture phase noise), amplitude detection (energy centroid), phase detection (zero crossing of
/// the arrival angle) and their blend, each with a predicted 1σ.
///
/// Scatterers: a beam's sub-rays are patches of the seabed at acoustic range r_j (assumed speed × one-way time),
/// spread over ±h_j in range, seen at across-track offset u_j from the beam axis, with mean echo intensity I_j
/// (sonar equation, linear). Sub-rays discretise the footprint; they are not independent scatterers.
///
/// Mean envelope (`MeanEnvelope`): bins of the range resolution δ = c/(2B) (widened by M = bin/δ when the echo
/// would exceed `max_bins`), E_m = Σ_j I_j × (fraction of patch j in bin m); the matched-filter output has mean
/// Ē_k = Σ_i h_i² E_{k−i} with the compressed-pulse kernel h = [½, 1/√2, ½] (Σh² = 1). Per bin also the
/// intensity-weighted arrival angle ū_k and its spread s²_k.
///
/// Received envelope (`ReceiveEnvelope`), native bins (M < 1.5): the scattered field of resolution cell m plus
/// the receiver noise is one circular complex Gaussian x_m ~ CN(0, E_m + N) (fully developed speckle: the cell
/// is one coherent sum, whatever the sub-ray grid), and the sample is y_k = Σ_i h_i x_{k−i}, so |y_k|² is
/// exponential with mean Ē_k + N and adjacent samples have intensity correlation ½ (the pulse overlaps two
/// cells). Without speckle y_k = √Ē_k + Σ_i h_i ν_{k−i}, ν ~ CN(0, N): |y_k|² is non-central χ² (Rician
/// amplitude). Widened bins (M ≥ 1.5 cells each, independent): w_k = (Ē_k + M·N)·G_k, G_k ~ Gamma(M, 1/M)
/// (Wilson–Hilferty); without speckle Ē_k + M·N·G_k. Split-aperture angle: u_k = ū_k + σ_u,k ξ_k with the
/// phase-difference Cramér–Rao σ_Δφ² = (1 − γ²)/(2Mγ²) (Rodriguez & Martin 1992; Lurton 2010 §8.6), coherence
/// γ = γ_snr·γ_fp, γ_snr = Ē/(Ē + MN), footprint (baseline) decorrelation γ_fp = exp(−κ²s²/2) (van Cittert–
/// Zernike for a Gaussian angular spread), σ_Δφ capped at π/√3 (uniform phase), σ_u = σ_Δφ/κ, κ = 2πa/λ.
///
/// Detection (`DetectBottom`) on w_k: the echo is the run of bins around the peak with w_k ≥ T (gaps of up to
/// max(8 bins, 5 % of the envelope) bridged); a beam whose peak stays below T is a dropout, and noise alone
/// exceeds T in a bin with probability exp(−T/N).
///  - amplitude: r_a = Σ w_k r_k / Σ w_k over the echo (r_k the bin centres);
///  - phase: a least-squares quadratic u = θ₀ + θ₁x + θ₂x² (x the scaled range about the phase bins' centroid,
///    weights 1/σ_u²) through the echo bins above T with |u_k| ≤ the phase window gives the zero crossing r_p
///    nearest the centroid.
/// Predicted σ: amplitude by the delta method over the received intensities at their means μ_k = Ē_k + MN,
/// Var r_a ≈ Σ_kl d_k d_l Cov(w_k, w_l)/W², d_k = r_k − r̄, with Cov(w_k, w_l) = |C_kl|² (+ 2 s_k s_l C_kl
/// without speckle), C_kl = E[y_k y_l*], plus the squared grid bias (r̄ − Σ I r / Σ I) of the bin centroid;
/// phase: Var r_p = scale²·b*ᵀH⁻¹b*/slope² (H = Σ b bᵀ/σ_u², b* = [1 x* x*²]); blend w_a = V_p/(V_a + V_p)
/// (the two are independent to first order: amplitudes and phase noise), the phase estimate used only when
/// its root lies inside the echo and within two range spreads of the centroid.

#include <cstdint>
#include <span>
#include <vector>

#include "sim/rng.h"

namespace seatwin::sensors::mbes {

/// One scatterer (sub-ray patch) of a beam.
struct Scatterer {
  double range_m = 0.0;      ///< acoustic range r_j (m)
  double halfwidth_m = 0.0;  ///< half the patch's range extent h_j (m), ≥ 0
  double u_rad = 0.0;        ///< across-track arrival offset from the beam axis (rad)
  double intensity = 0.0;    ///< mean echo intensity I_j (linear, µPa²-equivalent)
  double du_dr = 0.0;        ///< mean rate of the arrival angle along range inside the patch (rad/m)
};

/// Which estimator the beam reports.
enum class DetectionKind { kAmplitude, kPhase, kBlend };

/// Envelope and detector settings of a beam.
struct DetectionParams {
  double bin_m = 0.01;            ///< envelope bin δ (m): c/(2B)
  double noise_power = 1.0;       ///< receiver noise N per native bin (linear, same units as intensity)
  double threshold_power = 10.0;  ///< T: a detection needs a bin above this (per native bin)
  DetectionKind kind = DetectionKind::kBlend;
  double phase_window_rad = 0.02;  ///< |u| limit of the bins in the phase fit
  double phase_per_angle = 160.0;  ///< κ = 2πa/λ (rad of phase difference per rad of arrival angle)
  int max_bins = 256;              ///< envelope length cap: longer echoes get M-cell bins
  int guard_bins = 2;              ///< noise-only bins before and after the scatterers
  bool speckle = true;             ///< fully developed speckle per resolution cell (else the mean echo)
};

/// One beam's envelope: the range axis, the mean (noise-free) quantities and the received ones.
struct Envelope {
  double lo_m = 0.0;               ///< range of the first bin's leading edge (m)
  double bin_m = 0.0;              ///< bin width (m)
  double cells = 1.0;              ///< M: resolution cells per bin (1 unless widened)
  double centroid_m = 0.0;         ///< Σ I_j r_j / Σ I_j of the scatterers (the grid-free mean echo range)
  std::vector<double> raw;         ///< E_m: mean echo intensity in bin m before the pulse kernel
  std::vector<double> mean;        ///< Ē_k: mean matched-filter echo intensity (no noise)
  std::vector<double> u_mean;      ///< ū_k: intensity-weighted arrival angle in bin k (rad)
  std::vector<double> u_spread;    ///< s²_k: intensity-weighted variance of the arrival angle (rad²)
  std::vector<double> received;    ///< w_k: received intensity (echo with speckle, plus noise)
  std::vector<double> u_measured;  ///< split-aperture arrival angle (rad)
  std::vector<double> u_sigma;     ///< its 1σ (rad)
  int bins() const { return static_cast<int>(mean.size()); }
  double BinCentre(int k) const { return lo_m + (k + 0.5) * bin_m; }
  /// Empties the envelope and sizes it to `bins` zero bins starting at `lo_m`.
  void Reset(double lo_m, double bin_m, double cells, int bins);
};

/// Result of one beam's detection; `valid == false` means no return (other fields then 0).
struct Detection {
  bool valid = false;
  double range_m = 0.0;           ///< detected acoustic range (before quantisation)
  double angle_offset_rad = 0.0;  ///< energy-weighted measured arrival angle of the echo (rad)
  double sigma_range_m = 0.0;     ///< predicted 1σ of range
  double sigma_angle_rad = 0.0;   ///< predicted 1σ of the echo direction
  double echo_energy = 0.0;       ///< Σ w over the echo (linear, received)
  double mean_energy = 0.0;       ///< Σ Ē over the echo (linear, noise-free mean)
  double snr = 0.0;               ///< mean per-bin echo-to-noise ratio over the echo (linear)
  double weight_amplitude = 1.0;  ///< blend weight of the amplitude estimate
  bool phase_valid = false;       ///< the phase fit was usable
  int echo_bins = 0;              ///< length of the echo in bins
};

/// Scratch buffers reused between beams (no allocation in steady state).
struct DetectionScratch {
  std::vector<std::uint32_t> phase_bins;  ///< echo bins in the phase fit
  std::vector<double> pre;                ///< pre-kernel complex samples (re, im interleaved)
  std::vector<double> dev_r, dev_u;       ///< echo bins' range and angle offsets from their means
};

/// The mean envelope of the scatterers over their extent ± `guard_bins` (no bins when `scatterers` is empty).
/// @pre every scatterer has intensity ≥ 0 and halfwidth ≥ 0.
void MeanEnvelope(std::span<const Scatterer> scatterers, const DetectionParams& params, Envelope* envelope);

/// Draws the received intensities and measured angles of `envelope`'s bins from its mean (the draws: one
/// complex normal per bin and one per pulse overlap beyond either end, or one Gamma per widened bin; then one
/// normal per bin whose mean echo is above the threshold, for the phase, when `params.kind` uses it), in bin
/// order. Bins below the threshold keep u_measured = ū and the no-coherence σ (they enter no phase fit).
void ReceiveEnvelope(const DetectionParams& params, sim::Rng* rng, Envelope* envelope, DetectionScratch* scratch);

/// Detects the bottom in the received envelope.
Detection DetectBottom(const Envelope& envelope, const DetectionParams& params, DetectionScratch* scratch);

}  // namespace seatwin::sensors::mbes
