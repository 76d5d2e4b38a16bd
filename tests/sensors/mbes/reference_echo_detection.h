#pragma once
/// @file
/// The echo detector as it was before the one-pass envelope rewrite, kept as the reference of the
/// differential test (a rewritten algorithm is compared with the one it replaced): the rewrite must give
/// bit-identical detections.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sensors/mbes/echo_detection.h"

namespace seatwin::sensors::mbes::reference {
namespace detail {

constexpr int kGapBins = 8;

// weighted least-squares quadratic u = θ0 + θ1 x + θ2 x², x = (r − r_ref)/scale, and its root nearest x = 0
struct PhaseFit {
  bool ok = false;
  Eigen::Matrix3d H_inv = Eigen::Matrix3d::Zero();
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
  double root_x = 0.0, slope = 0.0;
};

// the fit from its moments: H_ik = Σ w x^(i+k) (m[0..4]), rhs_i = Σ w u x^i (g[0..2])
inline PhaseFit SolvePhase(const double m[5], const double g[3]) {
  PhaseFit f;
  Eigen::Matrix3d H;
  H << m[0], m[1], m[2], m[1], m[2], m[3], m[2], m[3], m[4];
  const Eigen::Vector3d rhs(g[0], g[1], g[2]);
  bool invertible = false;
  H.computeInverseWithCheck(f.H_inv, invertible, 1e-300);
  if (!invertible || !(std::abs(H.determinant()) > 1e-12 * std::pow(H(0, 0), 3))) return f;
  f.theta = f.H_inv * rhs;
  const double a = f.theta(0), b = f.theta(1), c = f.theta(2);
  // the root nearest the centroid (stable form of the quadratic formula)
  if (std::abs(c) < 1e-9 * std::abs(b)) {
    f.root_x = -a / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) {
      // no real root (speckle bent the parabola away): the line through the centroid decides
      f.root_x = -a / b;
      f.slope = b;
      f.ok = std::isfinite(f.root_x) && std::abs(f.slope) > 0.0;
      return f;
    }
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    const double x1 = q / c, x2 = q != 0.0 ? a / q : x1;
    f.root_x = std::abs(x1) < std::abs(x2) ? x1 : x2;
  }
  f.slope = b + 2.0 * c * f.root_x;
  f.ok = std::isfinite(f.root_x) && std::abs(f.slope) > 0.0;
  return f;
}

}  // namespace detail

/// The detector before the one-pass envelope (commit f90f9fc): separate envelope, peak and window scans.
inline Detection DetectBottom(std::span<const Scatterer> s, const DetectionParams& p) {
  struct {
    std::vector<double> envelope, partial, step;
    std::vector<std::uint8_t> used, phase_used;
  } buffers;
  auto* scratch = &buffers;
  Detection d;
  if (s.empty()) return d;
  // envelope extent and bin size
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Scatterer& x : s) {
    lo = std::min(lo, x.range_m - x.halfwidth_m);
    hi = std::max(hi, x.range_m + x.halfwidth_m);
  }
  double bin = p.bin_m;
  lo -= 2.0 * bin;
  hi += 2.0 * bin;
  int n = static_cast<int>(std::ceil((hi - lo) / bin)) + 1;
  if (n > p.max_bins) {
    bin = (hi - lo) / (p.max_bins - 1);
    n = p.max_bins;
  }
  const double inv_bin = 1.0 / bin;
  // splat each patch as a box: partial edge bins directly, covered bins through a step array
  auto& partial = scratch->partial;
  auto& step = scratch->step;
  auto& env = scratch->envelope;
  partial.assign(static_cast<std::size_t>(n) + 1, 0.0);
  step.assign(static_cast<std::size_t>(n) + 1, 0.0);
  for (const Scatterer& x : s) {
    const double e = x.speckle * x.intensity;
    const double a = (x.range_m - x.halfwidth_m - lo) * inv_bin;
    const double b = (x.range_m + x.halfwidth_m - lo) * inv_bin;
    const int ia = static_cast<int>(a), ib = static_cast<int>(b);
    if (ia == ib || b - a < 1e-12) {
      partial[static_cast<std::size_t>(ia)] += e;
      continue;
    }
    const double rho = e / (b - a);
    partial[static_cast<std::size_t>(ia)] += rho * (ia + 1 - a);
    partial[static_cast<std::size_t>(ib)] += rho * (b - ib);
    step[static_cast<std::size_t>(ia) + 1] += rho;
    step[static_cast<std::size_t>(ib)] -= rho;
  }
  // integrate the steps and apply the matched-filter triangle [1/4 1/2 1/4] in one pass, tracking the peak
  env.resize(static_cast<std::size_t>(n));
  double run = 0.0, prev = 0.0, cur = partial[0] + step[0];
  run = step[0];
  int peak = 0;
  for (int k = 0; k < n; ++k) {
    double next = 0.0;
    if (k + 1 < n) {
      run += step[static_cast<std::size_t>(k) + 1];
      next = partial[static_cast<std::size_t>(k) + 1] + run;
    }
    const double e = 0.25 * prev + 0.5 * cur + 0.25 * next;
    env[static_cast<std::size_t>(k)] = e;
    if (e > env[static_cast<std::size_t>(peak)]) peak = k;
    prev = cur;
    cur = next;
  }
  // threshold and noise per bin scale with the bin width when bins were widened
  const double widen = bin / p.bin_m;
  const double threshold = p.threshold_power * widen;
  if (env[static_cast<std::size_t>(peak)] < threshold) return d;
  // echo window: bins above threshold around the peak, bridging short gaps
  // (a speckle dip shorter than 8 bins or 5 % of the envelope does not end the echo)
  const int max_gap = std::max(detail::kGapBins, n / 20);
  int k_lo = peak, k_hi = peak;
  for (int k = peak - 1, gap = 0; k >= 0 && gap <= max_gap; --k) {
    if (env[static_cast<std::size_t>(k)] >= threshold) {
      k_lo = k;
      gap = 0;
    } else {
      ++gap;
    }
  }
  for (int k = peak + 1, gap = 0; k < n && gap <= max_gap; ++k) {
    if (env[static_cast<std::size_t>(k)] >= threshold) {
      k_hi = k;
      gap = 0;
    } else {
      ++gap;
    }
  }
  const double r_lo = lo + k_lo * bin, r_hi = lo + (k_hi + 1) * bin;
  d.echo_bins = k_hi - k_lo + 1;
  // scatterers of the echo
  auto& use = scratch->used;
  use.assign(s.size(), 0);
  double w_x = 0.0, w_m = 0.0, wr_x = 0.0, wr_m = 0.0, wu_x = 0.0, wu_m = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    if (s[j].range_m < r_lo || s[j].range_m >= r_hi) continue;
    use[j] = 1;
    const double ex = s[j].speckle * s[j].intensity, em = s[j].intensity;
    w_x += ex;
    w_m += em;
    wr_x += ex * s[j].range_m;
    wr_m += em * s[j].range_m;
    wu_x += ex * s[j].u_rad;
    wu_m += em * s[j].u_rad;
  }
  if (!(w_x > 0.0) || !(w_m > 0.0)) return d;
  // amplitude detection: energy centroid, and its delta-method variance
  const double r_a = wr_x / w_x;
  const double rbar_m = wr_m / w_m, ubar_m = wu_m / w_m;
  double va = 0.0, vu = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    if (!use[j]) continue;
    const double i2 = s[j].intensity * s[j].intensity * s[j].speckle_variance;
    va += i2 * (s[j].range_m - rbar_m) * (s[j].range_m - rbar_m);
    vu += i2 * (s[j].u_rad - ubar_m) * (s[j].u_rad - ubar_m);
  }
  va /= w_m * w_m;
  vu /= w_m * w_m;
  // phase detection: zero crossing of the arrival-angle line inside the phase window
  auto& phase_use = scratch->phase_used;
  phase_use.assign(use.begin(), use.end());
  for (std::size_t j = 0; j < s.size(); ++j)
    if (std::abs(s[j].u_rad) > p.phase_window_rad) phase_use[j] = 0;
  double p_w = 0.0, p_wr = 0.0, p_wrr = 0.0;
  int p_n = 0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    if (!phase_use[j]) continue;
    p_w += s[j].intensity;
    p_wr += s[j].intensity * s[j].range_m;
    p_wrr += s[j].intensity * s[j].range_m * s[j].range_m;
    ++p_n;
  }
  double vp = 0.0, cov = 0.0, r_p = 0.0;
  if (p_n >= 4 && p_w > 0.0) {
    const double r_ref = p_wr / p_w;
    const double scale = std::sqrt(std::max(p_wrr / p_w - r_ref * r_ref, 0.0));
    if (scale > 1e-9) {
      const double inv_scale = 1.0 / scale, inv_w_m = 1.0 / w_m;
      // moments of both weightings (speckled: the estimate; mean: its predicted variance) in one pass
      double mx[5] = {0, 0, 0, 0, 0}, mm[5] = {0, 0, 0, 0, 0}, gx[3] = {0, 0, 0}, gm[3] = {0, 0, 0};
      for (std::size_t j = 0; j < s.size(); ++j) {
        if (!phase_use[j]) continue;
        const double x = (s[j].range_m - r_ref) * inv_scale, x2 = x * x;
        const double pw[5] = {1.0, x, x2, x2 * x, x2 * x2};
        const double wm = s[j].intensity, wx = s[j].speckle * wm, u = s[j].u_rad;
        for (int q = 0; q < 5; ++q) {
          mx[q] += wx * pw[q];
          mm[q] += wm * pw[q];
        }
        for (int q = 0; q < 3; ++q) {
          gx[q] += wx * u * pw[q];
          gm[q] += wm * u * pw[q];
        }
      }
      const detail::PhaseFit fx = detail::SolvePhase(mx, gx);
      const detail::PhaseFit fm = detail::SolvePhase(mm, gm);
      r_p = r_ref + scale * fx.root_x;
      // the root must lie inside the phase scatterers' own range spread (else the fit has wrapped)
      d.phase_valid = fx.ok && fm.ok && r_p >= r_lo && r_p <= r_hi && std::abs(fx.root_x) <= 2.0;
      if (d.phase_valid) {
        // ∂r_p/∂w_j = −scale·[1 x* x*²]·H⁻¹·b_j·e_j / slope (delta method at the mean weights)
        const double xs = fm.root_x;
        const Eigen::RowVector3d g = -scale / fm.slope * Eigen::RowVector3d(1.0, xs, xs * xs) * fm.H_inv;
        // (scalar code: Eigen temporaries here stall on store forwarding)
        const double g0 = g(0), g1 = g(1), g2 = g(2);
        const double t0 = fm.theta(0), t1 = fm.theta(1), t2 = fm.theta(2);
        for (std::size_t j = 0; j < s.size(); ++j) {
          if (!phase_use[j]) continue;
          const double x = (s[j].range_m - r_ref) * inv_scale;
          const double e = s[j].u_rad - (t0 + x * (t1 + x * t2));
          const double dj = (g0 + x * (g1 + x * g2)) * e;
          const double i2 = s[j].intensity * s[j].intensity * s[j].speckle_variance;
          vp += i2 * dj * dj;
          cov += i2 * dj * (s[j].range_m - rbar_m) * inv_w_m;
        }
      }
    }
  }
  // blend (minimum variance for two correlated estimators)
  double wa = 1.0;
  if (p.kind == DetectionKind::kPhase && d.phase_valid) wa = 0.0;
  if (p.kind == DetectionKind::kBlend && d.phase_valid) {
    const double den = va + vp - 2.0 * cov;
    wa = den > 1e-30 ? std::clamp((vp - cov) / den, 0.0, 1.0) : 0.5;
  }
  const double wp = 1.0 - wa;
  d.valid = true;
  d.weight_amplitude = wa;
  d.range_m = wa * r_a + (wp > 0.0 ? wp * r_p : 0.0);
  d.angle_offset_rad = wa * (wu_x / w_x);
  if (p.speckle_variance) {
    d.sigma_range_m = std::sqrt(std::max(0.0, wa * wa * va + wp * wp * vp + 2.0 * wa * wp * cov));
    d.sigma_angle_rad = wa * std::sqrt(vu);
  }
  d.echo_energy = w_x;
  d.mean_energy = w_m;
  d.snr = w_m / (p.noise_power * widen * std::max(1, d.echo_bins));
  return d;
}

}  // namespace seatwin::sensors::mbes::reference
