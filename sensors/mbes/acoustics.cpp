#include "sensors/mbes/acoustics.h"

#include <cmath>
#include <numbers>

#include "sim/assert.h"

namespace seatwin::sensors::mbes {

double MackenzieSoundSpeed(double T, double S, double D) {
  // Mackenzie (1981), nine-term fit
  const double s = S - 35.0;
  return 1448.96 + 4.591 * T - 5.304e-2 * T * T + 2.374e-4 * T * T * T + 1.340 * s + 1.630e-2 * D + 1.675e-7 * D * D -
         1.025e-2 * T * s - 7.139e-13 * T * D * D * D;
}

double AinslieMcColmAbsorptionDbPerM(double frequency_hz, double T, double S, double depth_m, double ph) {
  // units of the published fit: f in kHz, D in km, result in dB/km
  const double f = frequency_hz * 1e-3;
  const double d_km = depth_m * 1e-3;
  const double f2 = f * f;
  // boric acid relaxation
  const double f1 = 0.78 * std::sqrt(S / 35.0) * std::exp(T / 26.0);
  const double boric = 0.106 * std::exp((ph - 8.0) / 0.56) * f1 * f2 / (f2 + f1 * f1);
  // magnesium sulphate relaxation
  const double fm = 42.0 * std::exp(T / 17.0);
  const double mgso4 = 0.52 * (S / 35.0) * (1.0 + T / 43.0) * std::exp(-d_km / 6.0) * fm * f2 / (f2 + fm * fm);
  // pure water viscosity
  const double water = 0.00049 * std::exp(-(T / 27.0 + d_km / 17.0)) * f2;
  return (boric + mgso4 + water) * 1e-3;
}

double LambertBackscatterDb(double mu_db, double cos_incidence) {
  return mu_db + 10.0 * std::log10(cos_incidence * cos_incidence);
}

BeamPattern BeamPatternFromName(std::string_view name) {
  SEATWIN_DEMAND(name == "sinc2" || name == "gaussian");
  return name == "sinc2" ? BeamPattern::kSinc2 : BeamPattern::kGaussian;
}

double BeamPowerPattern(BeamPattern pattern, double offset_rad, double width_3db_rad) {
  const double x = offset_rad / width_3db_rad;
  if (pattern == BeamPattern::kGaussian) return std::exp(-4.0 * std::numbers::ln2 * x * x);
  // sinc² with its −3 dB points at x = ±1/2 (0.886 = 2·0.443, the half-power argument of sinc² over π)
  const double a = 0.88589 * std::numbers::pi * x;
  if (std::abs(a) < 1e-8) return 1.0;
  const double s = std::sin(a) / a;
  return s * s;
}

double IntegratedBeamPattern(BeamPattern pattern, double width_3db_rad, double half_window_rad) {
  // composite Simpson rule on an even number of intervals
  const int n = 4000;
  const double h = 2.0 * half_window_rad / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += w * BeamPowerPattern(pattern, -half_window_rad + i * h, width_3db_rad);
  }
  return sum * h / 3.0;
}

}  // namespace seatwin::sensors::mbes
