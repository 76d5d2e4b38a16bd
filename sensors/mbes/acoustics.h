#pragma once
/// @file
/// Underwater-acoustics closed forms used by the multibeam model (docs/physics.md §4.1–§4.4): sound speed, absorption,
/// seabed backscatter and the transmit/receive beam power patterns.

#include <string_view>

namespace seatwin::sensors::mbes {

/// Sound speed in sea water, Mackenzie (1981), JASA 70(3):807–812:
/// c = 1448.96 + 4.591T − 5.304e-2T² + 2.374e-4T³ + 1.340(S−35) + 1.630e-2D + 1.675e-7D²
///     − 1.025e-2T(S−35) − 7.139e-13TD³.
/// @param temperature_degc T (°C), valid 2–30; @param salinity_ppt S (‰), valid 25–40;
/// @param depth_m D (m), valid 0–8000. Returns m/s (σ of the fit 0.07 m/s).
double MackenzieSoundSpeed(double temperature_degc, double salinity_ppt, double depth_m);

/// Absorption of sound in sea water, Ainslie & McColm (1998), JASA 103(3):1671–1672, in dB per metre
/// (one way): boric acid + MgSO₄ relaxation + pure water, within 10 % of Francois–Garrison 100 Hz–1 MHz.
/// @param frequency_hz f (Hz); @param temperature_degc T (°C); @param salinity_ppt S (‰);
/// @param depth_m D (m); @param ph acidity (8 for the open ocean). At 400 kHz, 10 °C, 35 ‰, 10 m: 0.101 dB/m.
double AinslieMcColmAbsorptionDbPerM(double frequency_hz, double temperature_degc, double salinity_ppt, double depth_m,
                                     double ph);

/// Lambert's law for seabed backscatter strength (dB): BS = μ + 10·log10(cos²θ_inc), θ_inc from the
/// surface normal. @param mu_db μ (dB, −27 by default in scenes::Material); @param cos_incidence cos θ_inc > 0.
double LambertBackscatterDb(double mu_db, double cos_incidence);

/// Shape of a one-way beam power pattern.
enum class BeamPattern {
  kSinc2,    ///< uniform line aperture: P(θ) = sinc²(0.886·π·θ/θ₃dB), sinc(x) = sin x / x
  kGaussian  ///< P(θ) = exp(−4 ln 2 · θ²/θ₃dB²)
};

/// "sinc2" or "gaussian" (the config spellings). @pre name is one of them.
BeamPattern BeamPatternFromName(std::string_view name);

/// One-way power pattern at angle offset θ (rad) from the axis of a beam whose full −3 dB width is
/// θ₃dB (rad): 1 on the axis, 0.5 at ±θ₃dB/2.
double BeamPowerPattern(BeamPattern pattern, double offset_rad, double width_3db_rad);

/// ∫ P(θ) dθ over [−half_window_rad, half_window_rad] (rad), by 4001-point Simpson quadrature: the
/// one-dimensional equivalent beam width that enters the beam-limited footprint A = R²·Ψ_tx·Ψ_rx/cos θ_inc.
double IntegratedBeamPattern(BeamPattern pattern, double width_3db_rad, double half_window_rad);

}  // namespace seatwin::sensors::mbes
