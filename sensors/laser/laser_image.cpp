#include "sensors/laser/laser_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sim/error.h"

namespace seatwin::sensors::laser {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kPlanck = 6.62607015e-34, kLight = 299792458.0;

struct HitRecord {
  bool visible = false;
  Eigen::Vector3d p_C, p_W, n_C, dir_C, Q_C;
  Eigen::Vector2d uv;
  double R_L = 0.0, R_c = 0.0, electrons = 0.0, sigma_px = 0.5, irradiance = 0.0;
  int object = -1, material = 0;
};

// adds `energy` electrons as a discretely normalised Gaussian of σ at (u, v)
void Deposit(std::vector<double>* img, int w, int h, double u, double v, double sigma, double energy) {
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  const int u0 = static_cast<int>(std::lround(u)), v0 = static_cast<int>(std::lround(v));
  if (u0 + r < 0 || v0 + r < 0 || u0 - r >= w || v0 - r >= h) return;
  const double k = -0.5 / (sigma * sigma);
  double gu[64], gv[64];
  const int n = std::min(2 * r + 1, 64);
  double su = 0.0, sv = 0.0;
  for (int i = 0; i < n; ++i) {
    gu[i] = std::exp(k * std::pow(u0 - r + i - u, 2));
    gv[i] = std::exp(k * std::pow(v0 - r + i - v, 2));
    su += gu[i];
    sv += gv[i];
  }
  const double scale = energy / (su * sv);
  for (int j = 0; j < n; ++j) {
    const int y = v0 - r + j;
    if (y < 0 || y >= h) continue;
    for (int i = 0; i < n; ++i) {
      const int x = u0 - r + i;
      if (x < 0 || x >= w) continue;
      (*img)[static_cast<size_t>(y) * w + x] += scale * gu[i] * gv[j];
    }
  }
}

// exact poisson sample: multiplication method below 10, Hörmann's PTRS transformed rejection above
double Poisson(sim::Rng& rng, double mean) {
  if (mean <= 0.0) return 0.0;
  if (mean < 10.0) {
    const double L = std::exp(-mean);
    double p = 1.0;
    int k = 0;
    do {
      ++k;
      p *= rng.Uniform();
    } while (p > L);
    return k - 1;
  }
  const double smu = std::sqrt(mean), lmu = std::log(mean);
  const double b = 0.931 + 2.53 * smu, a = -0.059 + 0.02483 * b;
  const double inv_alpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2.0);
  for (;;) {
    const double U = rng.Uniform() - 0.5, V = rng.Uniform();
    const double us = 0.5 - std::abs(U);
    const double k = std::floor((2.0 * a / us + b) * U + mean + 0.43);
    if (us >= 0.07 && V <= vr) return k;
    if (k < 0.0 || (us < 0.013 && V > us)) continue;
    if (std::log(V) + std::log(inv_alpha) - std::log(a / (us * us) + b) <= -mean + k * lmu - std::lgamma(k + 1.0))
      return k;
  }
}

}  // namespace

PeakDetector PeakDetectorFromName(const std::string& name) {
  if (name == "com") return PeakDetector::kCentreOfMass;
  if (name == "gaussian") return PeakDetector::kGaussian3;
  if (name == "blais_rioux") return PeakDetector::kBlaisRioux;
  throw sim::InputError({}, "triangulation.detector", "com, gaussian or blais_rioux", name);
}

StepImage RenderStep(const LaserScannerConfig& config, const LaserScannerOptics& optics, const render::RayScene& scene,
                     const Eigen::Isometry3d& X_WC, double step, std::uint64_t seed, std::uint64_t image_index) {
  StepImage out;
  const PinholeIntrinsics& K = optics.camera.pinhole().intrinsics();
  const int W = K.width_px, H = K.height_px;
  const int N = config.laser.rays_per_line;
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  const double c = config.water.attenuation_c_per_m;
  const double p_ray = config.laser.power_w / N;
  const ImagingConfig& im = config.imaging;
  // electrons per (W/sr of intensity)·(1/m² of range): étendue, focal length, exposure, QE, photon energy
  const double photon_j = kPlanck * kLight / (im.wavelength_nm * 1e-9);
  const double k_e = im.pixel_etendue_m2_sr * K.fx_px * K.fy_px * im.exposure_s * im.quantum_efficiency / photon_j;
  out.stats.rays = N;

  // trace the fan through mirror and port, then into the scene
  const MirrorAtStep mirror = optics.projector.Mirror(step);
  const double a0 = optics.projector.alpha_begin_rad(), a1 = optics.projector.alpha_end_rad();
  std::vector<Ray3> water(N);
  std::vector<bool> traced(N, false);
  std::vector<render::Ray> rays_W(N);
  for (int i = 0; i < N; ++i) {
    const LaserRay r = optics.projector.Trace(a0 + (a1 - a0) * (i + 0.5) / N, mirror);
    if (!r.valid) {
      ++out.stats.lost_in_port;
      rays_W[i].t_max_m = 0.0;
      continue;
    }
    traced[i] = true;
    water[i] = r.water;
    rays_W[i].origin_W = X_WC * r.water.origin;
    rays_W[i].dir_W = X_WC.linear() * r.water.dir;
    rays_W[i].t_max_m = 100.0;
  }
  std::vector<render::Hit> hits(N);
  scene.IntersectBatch(rays_W, hits);

  // project the hits into the camera; occlusion along the water leg to the camera port
  std::vector<HitRecord> rec(N);
  for (int i = 0; i < N; ++i) {
    if (!traced[i] || !hits[i].valid) continue;
    ++out.stats.hits;
    HitRecord& h = rec[i];
    h.p_W = hits[i].point_W;
    h.p_C = X_CW * h.p_W;
    h.n_C = X_CW.linear() * hits[i].normal_W;
    h.dir_C = water[i].dir;
    h.R_L = hits[i].distance_m;
    h.object = hits[i].object_id;
    h.material = hits[i].material_id;
    const CameraProjection pr = optics.camera.Project(h.p_C);
    if (!pr.in_image) continue;
    ++out.stats.in_image;
    h.uv = pr.uv_px;
    h.Q_C = pr.outer_point;
    h.R_c = (h.p_C - h.Q_C).norm();
    render::Ray back;
    back.origin_W = X_WC * h.Q_C;
    back.dir_W = (h.p_W - back.origin_W).normalized();
    back.t_min_m = 1e-6;
    back.t_max_m = h.R_c - 1e-5;
    if (back.t_max_m > back.t_min_m && scene.Occluded(back)) {
      ++out.stats.occluded;
      continue;
    }
    h.visible = true;
  }

  // radiometry per visible hit: ray-tube footprint, Lambertian radiance, both Beer–Lambert legs
  const std::vector<scenes::Material>& materials = scene.scene().materials;
  for (int i = 0; i < N; ++i) {
    HitRecord& h = rec[i];
    if (!h.visible) continue;
    auto neighbour = [&](int j) {
      return j >= 0 && j < N && traced[j] && hits[j].valid && hits[j].object_id == h.object;
    };
    const bool lo = neighbour(i - 1), hi = neighbour(i + 1);
    const Eigen::Vector3d pl = lo ? Eigen::Vector3d(X_CW * hits[i - 1].point_W) : h.p_C;
    const Eigen::Vector3d ph = hi ? Eigen::Vector3d(X_CW * hits[i + 1].point_W) : h.p_C;
    double ell = 0.5 * ((ph - h.p_C).norm() + (h.p_C - pl).norm());
    if (!lo || !hi) ell *= 2.0;
    if (!(ell > 0.0)) ell = h.R_L * (a1 - a0) / N;
    // sheet normal from the ray and the stripe tangent; thickness on the surface
    Eigen::Vector3d tangent = ph - pl;
    Eigen::Vector3d ns = h.dir_C.cross(tangent);
    if (ns.norm() < 1e-15) ns = mirror.plane.normal.cross(h.dir_C);
    ns.normalize();
    const double w = config.laser.sheet_thickness_m + h.R_L * config.laser.sheet_divergence_mrad * 1e-3;
    const double sin_a = std::max(0.05, std::sqrt(std::max(0.0, 1.0 - std::pow(h.n_C.dot(ns), 2))));
    const double ws = w / sin_a;
    const double rho = h.material >= 0 && h.material < static_cast<int>(materials.size())
                           ? materials[h.material].reflectance
                           : 0.5;
    h.irradiance = p_ray * std::exp(-c * h.R_L) / (ell * ws);
    const double radiance = rho * h.irradiance / kPi;
    const double cos_v = std::abs(h.n_C.dot((h.Q_C - h.p_C).normalized()));
    const double intensity = radiance * ell * ws * cos_v;
    h.electrons = intensity * k_e / (h.R_c * h.R_c) * std::exp(-c * h.R_c);
    // projected stripe width (1/e² full width = 4σ)
    Eigen::Vector3d across = ns - ns.dot(h.n_C) * h.n_C;
    if (across.norm() > 1e-12) {
      across.normalize();
      const CameraProjection a = optics.camera.Project(h.p_C + 0.5 * ws * across);
      const CameraProjection b = optics.camera.Project(h.p_C - 0.5 * ws * across);
      if (a.valid && b.valid) h.sigma_px = (a.uv_px - b.uv_px).norm() / 4.0;
    }
    h.sigma_px = std::sqrt(h.sigma_px * h.sigma_px + im.optics_blur_px * im.optics_blur_px);
  }

  // splat the stripe: segments between consecutive visible hits, energy conserving; and the row truth
  std::vector<double> laser(static_cast<size_t>(W) * H, 0.0);
  out.truth.column_px.assign(H, std::numeric_limits<double>::quiet_NaN());
  out.truth.point_W.assign(H, Eigen::Vector3d::Zero());
  out.truth.object_id.assign(H, -1);
  out.truth.irradiance_w_m2.assign(H, 0.0);
  std::vector<double> truth_weight(H, -1.0);
  auto linked = [&](int i) {
    return i + 1 < N && rec[i].visible && rec[i + 1].visible && rec[i].object == rec[i + 1].object &&
           (rec[i].uv - rec[i + 1].uv).norm() < 8.0;
  };
  for (int i = 0; i < N; ++i) {
    const HitRecord& h = rec[i];
    if (!h.visible) continue;
    const bool left = i > 0 && linked(i - 1), right = linked(i);
    // an isolated half goes to the hit itself
    double own = 0.0;
    if (!left) own += 0.5 * h.electrons;
    if (!right) own += 0.5 * h.electrons;
    if (own > 0.0) Deposit(&laser, W, H, h.uv.x(), h.uv.y(), h.sigma_px, own);
    if (!right) continue;
    const HitRecord& g = rec[i + 1];
    const double len = (g.uv - h.uv).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
    double wsum = 0.0;
    for (int k = 0; k < n; ++k) wsum += (1.0 - (k + 0.5) / n) * h.electrons + (k + 0.5) / n * g.electrons;
    const double seg = 0.5 * (h.electrons + g.electrons);
    for (int k = 0; k < n; ++k) {
      const double s = (k + 0.5) / n;
      const double e = ((1.0 - s) * h.electrons + s * g.electrons) / std::max(1e-300, wsum) * seg;
      const Eigen::Vector2d uv = (1.0 - s) * h.uv + s * g.uv;
      Deposit(&laser, W, H, uv.x(), uv.y(), (1.0 - s) * h.sigma_px + s * g.sigma_px, e);
    }
    // rows crossed by this segment
    const double v0 = std::min(h.uv.y(), g.uv.y()), v1 = std::max(h.uv.y(), g.uv.y());
    for (int r = static_cast<int>(std::ceil(v0)); r <= static_cast<int>(std::floor(v1)) && r < H; ++r) {
      if (r < 0 || v1 == v0) continue;
      const double s = (r - h.uv.y()) / (g.uv.y() - h.uv.y());
      const double weight = (1.0 - s) * h.electrons + s * g.electrons;
      if (weight <= truth_weight[r]) continue;
      truth_weight[r] = weight;
      out.truth.column_px[r] = h.uv.x() + s * (g.uv.x() - h.uv.x());
      out.truth.point_W[r] = (1.0 - s) * h.p_W + s * g.p_W;
      out.truth.object_id[r] = h.object;
      out.truth.irradiance_w_m2[r] = (1.0 - s) * h.irradiance + s * g.irradiance;
    }
  }

  // single-scatter light curtain along the water leg of each ray
  std::vector<double> curtain(static_cast<size_t>(W) * H, 0.0);
  const int M = config.water.backscatter_samples;
  if (M > 0 && config.water.backscatter_per_m_sr > 0.0) {
    for (int i = 0; i < N; ++i) {
      if (!traced[i]) continue;
      const double t_end = hits[i].valid ? hits[i].distance_m : 5.0;
      const double dt = t_end / M;
      for (int k = 0; k < M; ++k) {
        const double t = (k + 0.5) * dt;
        const Eigen::Vector3d p = water[i].At(t);
        const CameraProjection pr = optics.camera.Project(p);
        if (!pr.in_image) continue;
        const double rc = (p - pr.outer_point).norm();
        const double e = config.water.backscatter_per_m_sr * p_ray * std::exp(-c * t) * dt * k_e / (rc * rc) *
                         std::exp(-c * rc);
        Deposit(&curtain, W, H, pr.uv_px.x(), pr.uv_px.y(), std::max(0.5, im.optics_blur_px), e);
      }
    }
  }

  // sensor: speckle on the laser signal, ambient, shot and read noise, full well, ADC
  out.image.width = W;
  out.image.height = H;
  out.image.dn.resize(static_cast<size_t>(W) * H);
  const double gain = (std::pow(2.0, im.adc_bits) - 1.0) / im.full_well_e;
  sim::Rng rng(seed, sim::StreamId("laser.image"), image_index);
  for (size_t p = 0; p < laser.size(); ++p) {
    double e = laser[p];
    if (im.noise && im.speckle_looks > 0 && e > 0.0) {
      double g = 0.0;
      for (int k = 0; k < im.speckle_looks; ++k) g -= std::log(rng.UniformOpen0());
      e *= g / im.speckle_looks;
    }
    e += curtain[p] + im.ambient_e;
    if (im.noise) e = Poisson(rng, e) + rng.Normal(0.0, im.read_noise_e);
    e = std::clamp(e, 0.0, im.full_well_e);
    const double dn = e * gain;
    out.image.dn[p] = static_cast<float>(im.noise ? std::round(dn) : dn);
  }
  return out;
}

RowPeak DetectRowPeak(const LaserImage& image, int row, PeakDetector detector, double threshold_dn) {
  RowPeak out;
  const int W = image.width;
  const float* I = &image.dn[static_cast<size_t>(row) * W];
  // background: median of the row's two 16-px ends
  float ends[32];
  const int m = std::min(16, W / 4);
  for (int k = 0; k < m; ++k) {
    ends[k] = I[k];
    ends[m + k] = I[W - 1 - k];
  }
  std::nth_element(ends, ends + m, ends + 2 * m);
  const double bg = ends[m];
  const int ip = static_cast<int>(std::max_element(I, I + W) - I);
  out.peak_dn = I[ip];
  if (I[ip] - bg < threshold_dn || ip < 5 || ip > W - 6) return out;
  auto s = [&](int x) { return std::max(0.0, static_cast<double>(I[x]) - bg); };
  switch (detector) {
    case PeakDetector::kCentreOfMass: {
      double sw = 0.0, sx = 0.0;
      for (int x = ip - 3; x <= ip + 3; ++x) {
        sw += s(x);
        sx += s(x) * x;
      }
      if (sw <= 0.0) return out;
      out.column_px = sx / sw;
      break;
    }
    case PeakDetector::kGaussian3: {
      const double lm = std::log(std::max(s(ip - 1), 1e-6)), l0 = std::log(std::max(s(ip), 1e-6)),
                   lp = std::log(std::max(s(ip + 1), 1e-6));
      const double den = lm - 2.0 * l0 + lp;
      if (!(den < 0.0)) return out;
      out.column_px = ip + 0.5 * (lm - lp) / den;
      break;
    }
    case PeakDetector::kBlaisRioux: {
      auto g = [&](int k) { return (s(k - 2) + s(k - 1)) - (s(k + 1) + s(k + 2)); };
      bool found = false;
      for (int k = ip - 2; k <= ip + 1 && !found; ++k) {
        const double gk = g(k), g1 = g(k + 1);
        if (gk <= 0.0 && g1 > 0.0) {
          out.column_px = k + (-gk) / (g1 - gk);
          found = true;
        }
      }
      if (!found) return out;
      break;
    }
  }
  out.valid = true;
  return out;
}

}  // namespace seatwin::sensors::laser
