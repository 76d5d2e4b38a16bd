#include "sensors/mbes/echo_detection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

namespace seatwin::sensors::mbes {
namespace {

constexpr int kGapBins = 8;
constexpr double kInvSqrt2 = 0.70710678118654752440;  // the centre tap of h = [½, 1/√2, ½]
// the lower tail of the normal quantile's rational approximation
constexpr double kQuantileTail = 0.02425;
// the phase-difference σ of a uniform phase (no coherence): π/√3
const double kMaxPhaseSigma = std::numbers::pi / std::sqrt(3.0);

// standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9): one uniform per
// normal. The lower half: the tail below 0.02425, else the central rational function
double NormalQuantileLower(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  if (p < kQuantileTail) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

// a standard normal from one uniform; the upper tail by symmetry, Q(p) = −Q(1 − p)
double StandardNormal(sim::Rng* rng) {
  const double p = rng->UniformOpen0();
  if (p > 1.0 - kQuantileTail) return -NormalQuantileLower(1.0 - p);
  return NormalQuantileLower(p);
}

// a circular complex normal CN(0, 1) (E|z|² = 1): two independent N(0, ½) parts
void ComplexNormal(sim::Rng* rng, double* re, double* im) {
  *re = kInvSqrt2 * StandardNormal(rng);
  *im = kInvSqrt2 * StandardNormal(rng);
}

// Gamma(M, 1/M) (mean 1, variance 1/M) by Wilson–Hilferty's cube of a normal
double GammaMeanOne(double cells, sim::Rng* rng) {
  const double k = 1.0 / (9.0 * cells);
  const double base = std::max(0.0, 1.0 - k + StandardNormal(rng) * std::sqrt(k));
  return base * base * base;
}

// weighted least-squares quadratic u = θ0 + θ1 x + θ2 x², x = (r − r_ref)/scale, and its root nearest x = 0
struct PhaseFit {
  bool ok = false;
  Eigen::Matrix3d H_inv = Eigen::Matrix3d::Zero();
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
  double root_x = 0.0, slope = 0.0;
};

// the fit from its moments: H_ik = Σ ω x^(i+k) (m[0..4]), rhs_i = Σ ω u x^i (g[0..2])
PhaseFit SolvePhase(const double m[5], const double g[3]) {
  PhaseFit f;
  Eigen::Matrix3d H;
  H << m[0], m[1], m[2], m[1], m[2], m[3], m[2], m[3], m[4];
  bool invertible = false;
  H.computeInverseWithCheck(f.H_inv, invertible, 1e-300);
  if (!invertible || !(std::abs(H.determinant()) > 1e-12 * H(0, 0) * H(0, 0) * H(0, 0))) return f;
  f.theta = f.H_inv * Eigen::Vector3d(g[0], g[1], g[2]);
  const double a = f.theta(0), b = f.theta(1), c = f.theta(2);
  // the root nearest the centroid (stable form of the quadratic formula); without a real root (noise bent
  // the parabola away) the line through the centroid decides
  const double disc = b * b - 4.0 * a * c;
  if (std::abs(c) < 1e-9 * std::abs(b) || disc < 0.0) {
    f.root_x = -a / b;
    f.slope = disc < 0.0 ? b : b + 2.0 * c * f.root_x;
  } else {
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    const double x1 = q / c, x2 = q != 0.0 ? a / q : x1;
    f.root_x = std::abs(x1) < std::abs(x2) ? x1 : x2;
    f.slope = b + 2.0 * c * f.root_x;
  }
  f.ok = std::isfinite(f.root_x) && std::abs(f.slope) > 0.0;
  return f;
}

// ∫_{−1}^{t} of the tent max(0, 1 − |τ|), and of τ × the tent
double TentIntegral(double t) {
  if (t <= -1.0) return 0.0;
  if (t <= 0.0) return 0.5 * (t + 1.0) * (t + 1.0);
  if (t < 1.0) return 1.0 - 0.5 * (1.0 - t) * (1.0 - t);
  return 1.0;
}
double TentMoment(double t) {
  if (t <= -1.0 || t >= 1.0) return 0.0;
  return t <= 0.0 ? t * t / 2.0 + t * t * t / 3.0 - 1.0 / 6.0 : t * t / 2.0 - t * t * t / 3.0 - 1.0 / 6.0;
}

// adds a patch over [a, b] (in bin units from the first bin's leading edge) to the bins by linear interpolation
// between bin centres (the tent): Σ_m c_m·weight_m reproduces the patch's own centroid, so the envelope keeps
// sub-bin range information as a band-limited sampled signal does. Three densities, each (p + q·(t − mid))/(b − a)
// (total p): intensity (p0, no slope), intensity × angle (p1, q1), intensity × angle² (p2, q2)
void SplatPatch(double a, double b, const double p[3], const double q[3], Envelope* env) {
  const int n = env->bins();
  const int m0 = std::max(0, static_cast<int>(std::floor(a - 0.5)) - 1);
  const int m1 = std::min(n - 1, static_cast<int>(std::ceil(b - 0.5)) + 1);
  const double mid = 0.5 * (a + b), len = b - a;
  for (int m = m0; m <= m1; ++m) {
    const double c = m + 0.5;
    const bool point = len < 1e-9;
    const double w0 = point ? std::max(0.0, 1.0 - std::abs(mid - c))
                            : (TentIntegral(b - c) - TentIntegral(a - c)) / len;
    const double w1 = point ? 0.0 : (TentMoment(b - c) - TentMoment(a - c)) / len;
    const std::size_t i = static_cast<std::size_t>(m);
    env->raw[i] += p[0] * w0;
    env->u_mean[i] += (p[1] + q[1] * (c - mid)) * w0 + q[1] * w1;
    env->u_spread[i] += (p[2] + q[2] * (c - mid)) * w0 + q[2] * w1;
  }
}

// the pulse kernel's intensity weights h² = [¼ ½ ¼] over x (zero beyond the ends)
double Kernel(const std::vector<double>& x, int k) {
  const int n = static_cast<int>(x.size());
  const double left = k > 0 ? x[static_cast<std::size_t>(k - 1)] : 0.0;
  const double right = k + 1 < n ? x[static_cast<std::size_t>(k + 1)] : 0.0;
  return 0.25 * left + 0.5 * x[static_cast<std::size_t>(k)] + 0.25 * right;
}

// the echo: the peak of the received envelope and the bins [lo, hi] above threshold linked to it through
// gaps of at most max(8 bins, 5 % of the envelope) (a speckle dip does not end the echo)
struct EchoWindow {
  double peak = -std::numeric_limits<double>::infinity();
  int lo = 0, hi = 0;
};

EchoWindow FindEchoWindow(const std::vector<double>& w, double threshold) {
  const int n = static_cast<int>(w.size());
  const int max_gap = std::max(kGapBins, n / 20);
  EchoWindow win;
  int run_lo = 0, last_above = std::numeric_limits<int>::min() / 2;  // the current run of linked bins
  bool peak_in_run = false;
  for (int k = 0; k < n; ++k) {
    const double e = w[static_cast<std::size_t>(k)];
    const bool above = e >= threshold;
    if (above) {
      if (k - last_above - 1 > max_gap) {
        run_lo = k;
        peak_in_run = false;
      }
      last_above = k;
      if (peak_in_run) win.hi = k;
    }
    if (e > win.peak) {
      win.peak = e;
      peak_in_run = above;
      win.lo = run_lo;
      win.hi = k;
    }
  }
  return win;
}

// Σ_kl d_k d_l Cov(w_k, w_l) over the echo bins [lo, hi] (docs: the delta method of a centroid), with the
// covariances of the received intensities at their means
double CentroidVariance(const Envelope& env, const DetectionParams& p, int lo, int hi, const double* d) {
  const double noise = p.noise_power * env.cells;
  double v = 0.0;
  for (int k = lo; k <= hi; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double dk = d[k - lo], mk = env.mean[i];
    if (env.cells >= 1.5) {  // independent M-cell bins
      const double var = p.speckle ? (mk + noise) * (mk + noise) : noise * noise + 2.0 * mk * noise;
      v += dk * dk * var / env.cells;
      continue;
    }
    // native bins: lags 0, 1, 2 of the kernel, C_kl = Σ_m h_{k−m} h_{l−m} P_m, P_m = E_m + N (speckle) or N
    auto pm = [&](int m) {
      const bool in = m >= 0 && m < env.bins();
      return (p.speckle && in ? env.raw[static_cast<std::size_t>(m)] : 0.0) + noise;
    };
    const double c0 = 0.25 * pm(k - 1) + 0.5 * pm(k) + 0.25 * pm(k + 1);
    const double sk = p.speckle ? 0.0 : std::sqrt(mk);
    v += dk * dk * (c0 * c0 + 2.0 * sk * sk * (p.speckle ? 0.0 : c0));
    for (int lag = 1; lag <= 2 && k + lag <= hi; ++lag) {
      const int l = k + lag;
      const double c = lag == 1 ? (pm(k) + pm(l)) * (0.5 * kInvSqrt2) : 0.25 * pm(k + 1);
      const double sl = p.speckle ? 0.0 : std::sqrt(env.mean[static_cast<std::size_t>(l)]);
      v += 2.0 * dk * d[l - lo] * (c * c + 2.0 * sk * sl * c);
    }
  }
  return v;
}

// phase detection: the zero crossing r_p of the measured arrival angle over the echo bins inside the phase
// window whose expected echo (the gate a tracking sonar keeps from ping to ping) is above the threshold,
// weighted by their phase noise, and its variance from the fit's covariance H⁻¹
struct PhaseEstimate {
  bool valid = false;
  double r_p = 0.0, vp = 0.0;
};

PhaseEstimate EstimatePhase(const Envelope& env, const DetectionParams& p, double threshold, int lo, int hi,
                            DetectionScratch* scratch) {
  PhaseEstimate pe;
  auto& use = scratch->phase_bins;
  use.clear();
  double sw = 0.0, swr = 0.0, swrr = 0.0;
  for (int k = lo; k <= hi; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (env.mean[i] < threshold || std::abs(env.u_measured[i]) > p.phase_window_rad) continue;
    use.push_back(static_cast<std::uint32_t>(k));
    const double omega = 1.0 / (env.u_sigma[i] * env.u_sigma[i]), r = env.BinCentre(k);
    sw += omega;
    swr += omega * r;
    swrr += omega * r * r;
  }
  if (use.size() < 4) return pe;
  const double r_ref = swr / sw, scale = std::sqrt(std::max(swrr / sw - r_ref * r_ref, 0.0));
  if (!(scale > 1e-9)) return pe;
  double m[5] = {}, g[3] = {};
  for (const std::uint32_t k : use) {
    const double x = (env.BinCentre(static_cast<int>(k)) - r_ref) / scale, sigma = env.u_sigma[k];
    const double omega = 1.0 / (sigma * sigma), pw[5] = {1.0, x, x * x, x * x * x, x * x * x * x};
    for (int q = 0; q < 5; ++q) m[q] += omega * pw[q];
    for (int q = 0; q < 3; ++q) g[q] += omega * env.u_measured[k] * pw[q];
  }
  const PhaseFit f = SolvePhase(m, g);
  pe.r_p = r_ref + scale * f.root_x;
  const double r_lo = env.lo_m + lo * env.bin_m, r_hi = env.lo_m + (hi + 1) * env.bin_m;
  // the root must lie inside the echo and the phase bins' own range spread (else the fit has wrapped)
  pe.valid = f.ok && pe.r_p >= r_lo && pe.r_p <= r_hi && std::abs(f.root_x) <= 2.0;
  if (!pe.valid) return pe;
  // r_p = r_ref + scale·x*(θ): Var = scale²·∇x*ᵀ H⁻¹ ∇x*, ∇x* = −[1 x* x*²]/slope (the phase noise)
  const Eigen::Vector3d b(1.0, f.root_x, f.root_x * f.root_x);
  pe.vp = scale * scale * b.dot(f.H_inv * b) / (f.slope * f.slope);
  return pe;
}

}  // namespace

void Envelope::Reset(double lo, double bin, double m_cells, int n) {
  lo_m = lo;
  bin_m = bin;
  cells = m_cells;
  centroid_m = 0.0;
  for (auto* v : {&raw, &mean, &u_mean, &u_spread, &received, &u_measured, &u_sigma})
    v->assign(static_cast<std::size_t>(n), 0.0);
}

void MeanEnvelope(std::span<const Scatterer> s, const DetectionParams& p, Envelope* env) {
  if (s.empty()) {
    env->Reset(0.0, p.bin_m, 1.0, 0);
    return;
  }
  // the range axis: the patches' extent ± the guard bins, widened to M-cell bins beyond max_bins
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, si = 0.0, sir = 0.0;
  for (const Scatterer& x : s) {
    lo = std::min(lo, x.range_m - x.halfwidth_m);
    hi = std::max(hi, x.range_m + x.halfwidth_m);
    si += x.intensity;
    sir += x.intensity * x.range_m;
  }
  double bin = p.bin_m;
  lo -= p.guard_bins * bin;
  hi += p.guard_bins * bin;
  int n = static_cast<int>(std::ceil((hi - lo) / bin)) + 1;
  if (n > p.max_bins) {
    bin = (hi - lo) / (p.max_bins - 1);
    n = p.max_bins;
  }
  env->Reset(lo, bin, bin / p.bin_m, n);
  env->centroid_m = si > 0.0 ? sir / si : 0.5 * (lo + hi);
  // the patches as boxes in range: intensity, and its first and second angle moments
  const std::vector<double>& e = env->raw;
  std::vector<double>& eu = env->u_mean;
  std::vector<double>& euu = env->u_spread;
  for (const Scatterer& x : s) {
    const double a = (x.range_m - x.halfwidth_m - lo) / bin, b = (x.range_m + x.halfwidth_m - lo) / bin;
    // the arrival angle varies along the patch's range extent at du_dr (rad/m): s rad per bin unit
    const double slope = x.du_dr * bin, spread = slope * (b - a);
    const double pp[3] = {x.intensity, x.intensity * x.u_rad,
                          x.intensity * (x.u_rad * x.u_rad + spread * spread / 12.0)};
    const double qq[3] = {0.0, x.intensity * slope, x.intensity * 2.0 * x.u_rad * slope};
    SplatPatch(a, b, pp, qq, env);
  }
  // the matched filter's mean output (native bins; an M-cell bin already integrates its cells), the angle
  // moments smoothed in place (keeping the previous bin's unsmoothed values)
  const bool native = env->cells < 1.5;
  double prev1 = 0.0, prev2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double c1 = eu[i], c2 = euu[i];
    const double next1 = k + 1 < n ? eu[i + 1] : 0.0, next2 = k + 1 < n ? euu[i + 1] : 0.0;
    const double mk = native ? Kernel(e, k) : e[i];
    const double a1 = native ? 0.25 * prev1 + 0.5 * c1 + 0.25 * next1 : c1;
    const double a2 = native ? 0.25 * prev2 + 0.5 * c2 + 0.25 * next2 : c2;
    prev1 = c1;
    prev2 = c2;
    env->mean[i] = mk;
    env->u_mean[i] = mk > 0.0 ? a1 / mk : 0.0;
    env->u_spread[i] = mk > 0.0 ? std::max(0.0, a2 / mk - env->u_mean[i] * env->u_mean[i]) : 0.0;
  }
}

void ReceiveEnvelope(const DetectionParams& p, sim::Rng* rng, Envelope* env, DetectionScratch* scratch) {
  const int n = env->bins();
  const double noise = p.noise_power * env->cells;
  if (env->cells < 1.5) {
    // x_m ~ CN(0, P_m) for m = −1 … n (the pulse reaches one cell beyond each end), y_k = Σ h_i x_{k−i}
    std::vector<double>& x = scratch->pre;
    x.assign(2 * static_cast<std::size_t>(n + 2), 0.0);
    for (int m = -1; m <= n; ++m) {
      const bool in = m >= 0 && m < n;
      const double power = (p.speckle && in ? env->raw[static_cast<std::size_t>(m)] : 0.0) + noise;
      double re = 0.0, im = 0.0;
      ComplexNormal(rng, &re, &im);
      const double amp = std::sqrt(power);
      x[2 * static_cast<std::size_t>(m + 1)] = amp * re;
      x[2 * static_cast<std::size_t>(m + 1) + 1] = amp * im;
    }
    for (int k = 0; k < n; ++k) {
      const std::size_t c = 2 * static_cast<std::size_t>(k + 1);
      double re = 0.5 * x[c - 2] + kInvSqrt2 * x[c] + 0.5 * x[c + 2];
      const double im = 0.5 * x[c - 1] + kInvSqrt2 * x[c + 1] + 0.5 * x[c + 3];
      if (!p.speckle) re += std::sqrt(env->mean[static_cast<std::size_t>(k)]);
      env->received[static_cast<std::size_t>(k)] = re * re + im * im;
    }
  } else {
    // M-cell bins: the sum of M cells' intensities, Gamma(M) about its mean
    for (int k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      const double g = GammaMeanOne(env->cells, rng);
      env->received[i] = p.speckle ? (env->mean[i] + noise) * g : env->mean[i] + noise * g;
    }
  }
  if (p.kind == DetectionKind::kAmplitude) return;
  // the split-aperture angle: coherence from SNR and footprint decorrelation, Cramér–Rao phase σ
  const double kappa = p.phase_per_angle;
  const double threshold = p.threshold_power * env->cells;
  for (int k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double s = env->mean[i];
    if (s < threshold) {  // outside every phase fit: no coherence worth drawing
      env->u_sigma[i] = kMaxPhaseSigma / kappa;
      env->u_measured[i] = env->u_mean[i];
      continue;
    }
    const double gamma = s / (s + noise) * std::exp(-0.5 * kappa * kappa * env->u_spread[i]);
    const double sigma_phase = gamma > 0.0 ? std::min(std::sqrt((1.0 - gamma * gamma) / (2.0 * env->cells)) / gamma,
                                                      kMaxPhaseSigma)
                                           : kMaxPhaseSigma;
    env->u_sigma[i] = std::max(sigma_phase, 1e-6) / kappa;
    env->u_measured[i] = env->u_mean[i] + env->u_sigma[i] * StandardNormal(rng);
  }
}

Detection DetectBottom(const Envelope& env, const DetectionParams& p, DetectionScratch* scratch) {
  Detection d;
  if (env.bins() == 0) return d;
  const double threshold = p.threshold_power * env.cells, noise = p.noise_power * env.cells;
  const EchoWindow win = FindEchoWindow(env.received, threshold);
  if (win.peak < threshold) return d;
  d.echo_bins = win.hi - win.lo + 1;
  // amplitude detection: the received energy's centroid; the means for its predicted variance
  double w = 0.0, wr = 0.0, wu = 0.0, mu = 0.0, mur = 0.0, muu = 0.0, me = 0.0;
  for (int k = win.lo; k <= win.hi; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    const double r = env.BinCentre(k), m = env.mean[i] + noise;
    w += env.received[i];
    wr += env.received[i] * r;
    wu += env.received[i] * env.u_measured[i];
    mu += m;
    mur += m * r;
    muu += env.mean[i] * env.u_mean[i];
    me += env.mean[i];
  }
  if (!(w > 0.0)) return d;
  const double r_a = wr / w, rbar = mur / mu, ubar = me > 0.0 ? muu / me : 0.0;
  std::vector<double>& dev_r = scratch->dev_r;
  std::vector<double>& dev_u = scratch->dev_u;
  dev_r.resize(static_cast<std::size_t>(d.echo_bins));
  dev_u.resize(dev_r.size());
  for (int k = win.lo; k <= win.hi; ++k) {
    dev_r[static_cast<std::size_t>(k - win.lo)] = env.BinCentre(k) - rbar;
    dev_u[static_cast<std::size_t>(k - win.lo)] = env.u_mean[static_cast<std::size_t>(k)] - ubar;
  }
  // the delta-method variance plus the squared bias of the mean bin centroid (grid and noise) from the echo
  const double va = CentroidVariance(env, p, win.lo, win.hi, dev_r.data()) / (mu * mu) +
                    (rbar - env.centroid_m) * (rbar - env.centroid_m);
  const double vu = CentroidVariance(env, p, win.lo, win.hi, dev_u.data()) / (mu * mu);
  PhaseEstimate ph;
  if (p.kind != DetectionKind::kAmplitude) ph = EstimatePhase(env, p, threshold, win.lo, win.hi, scratch);
  d.phase_valid = ph.valid;
  // blend: minimum variance for two independent estimators
  double wa = 1.0;
  if (p.kind == DetectionKind::kPhase && d.phase_valid) wa = 0.0;
  if (p.kind == DetectionKind::kBlend && d.phase_valid) wa = va + ph.vp > 1e-30 ? ph.vp / (va + ph.vp) : 0.5;
  const double wp = 1.0 - wa;
  d.valid = true;
  d.weight_amplitude = wa;
  d.range_m = wa * r_a + (wp > 0.0 ? wp * ph.r_p : 0.0);
  d.angle_offset_rad = wu / w;
  d.sigma_range_m = std::sqrt(wa * wa * va + wp * wp * ph.vp);
  d.sigma_angle_rad = wa * std::sqrt(vu);
  d.echo_energy = w;
  d.mean_energy = me;
  d.snr = me / (noise * d.echo_bins);
  return d;
}

}  // namespace seatwin::sensors::mbes
