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

// a Gaussian deposit: `electrons` spread as a discretely normalised Gaussian of σ around (u, v)
struct Blob {
  double u = 0.0, v = 0.0, sigma = 0.5, electrons = 0.0;
};

// the blob's separable weights on its ⌈3σ⌉ support: pixel (u0 − r + i, v0 − r + j) gets scale·gu[i]·gv[j]
struct BlobWeights {
  int u0 = 0, v0 = 0, r = 0, n = 0;
  double scale = 0.0;
  double gu[64], gv[64];
};

// @return false when the support misses the image
bool WeighBlob(const Blob& b, int w, int h, BlobWeights* g) {
  g->r = static_cast<int>(std::ceil(3.0 * b.sigma));
  g->u0 = static_cast<int>(std::lround(b.u));
  g->v0 = static_cast<int>(std::lround(b.v));
  const int r = g->r, u0 = g->u0, v0 = g->v0;
  if (u0 + r < 0 || v0 + r < 0 || u0 - r >= w || v0 - r >= h) return false;
  const double k = -0.5 / (b.sigma * b.sigma);
  g->n = std::min(2 * r + 1, 64);
  double su = 0.0, sv = 0.0;
  for (int i = 0; i < g->n; ++i) {
    g->gu[i] = std::exp(k * std::pow(u0 - r + i - b.u, 2));
    g->gv[i] = std::exp(k * std::pow(v0 - r + i - b.v, 2));
    su += g->gu[i];
    sv += g->gv[i];
  }
  g->scale = b.electrons / (su * sv);
  return true;
}

// the deposits into the full image, in order
std::vector<double> DepositFull(const std::vector<Blob>& blobs, int w, int h) {
  std::vector<double> img(static_cast<size_t>(w) * h, 0.0);
  BlobWeights g;
  for (const Blob& b : blobs) {
    if (!WeighBlob(b, w, h, &g)) continue;
    for (int j = 0; j < g.n; ++j) {
      const int y = g.v0 - g.r + j;
      if (y < 0 || y >= h) continue;
      for (int i = 0; i < g.n; ++i) {
        const int x = g.u0 - g.r + i;
        if (x < 0 || x >= w) continue;
        img[static_cast<size_t>(y) * w + x] += g.scale * g.gu[i] * g.gv[j];
      }
    }
  }
  return img;
}

// whether the blob's ⌈3σ⌉ support holds a formed pixel (most curtain deposits fall outside the band)
bool TouchesBand(const Blob& b, const BandImage& band) {
  const int r = static_cast<int>(std::ceil(3.0 * b.sigma));
  const int u0 = static_cast<int>(std::lround(b.u)), v0 = static_cast<int>(std::lround(b.v));
  for (int y = std::max(0, v0 - r); y <= std::min(band.height - 1, v0 + r); ++y)
    for (size_t s = band.row_first[y]; s < band.row_first[y + 1]; ++s) {
      const BandImage::Segment& seg = band.segments[s];
      if (seg.begin > u0 + r) break;
      if (seg.end > u0 - r) return true;
    }
  return false;
}

// the same deposits into the band's formed pixels only (each formed pixel gets the same sum in the same order)
std::vector<double> DepositBand(const std::vector<Blob>& blobs, const BandImage& band) {
  std::vector<double> acc(band.formed_pixels(), 0.0);
  BlobWeights g;
  for (const Blob& b : blobs) {
    if (!TouchesBand(b, band) || !WeighBlob(b, band.width, band.height, &g)) continue;
    const int x_lo = g.u0 - g.r, x_hi = g.u0 - g.r + g.n;  // [x_lo, x_hi)
    for (int j = 0; j < g.n; ++j) {
      const int y = g.v0 - g.r + j;
      if (y < 0 || y >= band.height) continue;
      for (size_t s = band.row_first[y]; s < band.row_first[y + 1]; ++s) {
        const BandImage::Segment& seg = band.segments[s];
        if (seg.begin >= x_hi) break;
        for (int x = std::max(seg.begin, x_lo); x < std::min(seg.end, x_hi); ++x)
          acc[seg.offset + (x - seg.begin)] += g.scale * g.gu[x - x_lo] * g.gv[j];
      }
    }
  }
  return acc;
}

// ln Γ(a), through lgamma_r: std::lgamma writes the global signgam, a data race when two threads call it
// (the SLAM thread and the laser's sensing: found by TSan, tests/fuzz/tsan_full.sh, docs/reliability.md)
double LogGamma(double a) {
  int sign = 0;
  return ::lgamma_r(a, &sign);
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
    if (std::log(V) + std::log(inv_alpha) - std::log(a / (us * us) + b) <= -mean + k * lmu - LogGamma(k + 1.0))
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

namespace {

// what every stage of one step's image needs: the scanner, the camera pose and the radiometric constants
struct StepContext {
  const optics::LaserScannerConfig& config;
  const optics::LaserScannerOptics& optics;
  const render::RayScene& scene;
  const Eigen::Isometry3d& X_WC;
  Eigen::Isometry3d X_CW;
  int W = 0, H = 0, N = 0;
  double c = 0.0;      // beam attenuation, 1/m
  double p_ray = 0.0;  // P/N, W
  double k_e = 0.0;    // electrons per (W/sr of intensity)·(1/m² of range), docs/laser.md (5.3)
  double a0 = 0.0, a1 = 0.0;
  optics::MirrorAtStep mirror;
};

StepContext MakeStepContext(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                            const render::RayScene& scene, const Eigen::Isometry3d& X_WC, double step) {
  StepContext x{config, optics, scene, X_WC, X_WC.inverse(), 0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, {}};
  const optics::PinholeIntrinsics& K = optics.camera.pinhole().intrinsics();
  const optics::ImagingConfig& im = config.imaging;
  x.W = K.width_px;
  x.H = K.height_px;
  x.N = config.laser.rays_per_line;
  x.c = config.water.attenuation_c_per_m;
  x.p_ray = config.laser.power_w / x.N;
  // étendue, focal length, exposure, QE, photon energy
  const double photon_j = kPlanck * kLight / (im.wavelength_nm * 1e-9);
  x.k_e = im.pixel_etendue_m2_sr * K.fx_px * K.fy_px * im.exposure_s * im.quantum_efficiency / photon_j;
  x.mirror = optics.projector.Mirror(step);
  x.a0 = optics.projector.alpha_begin_rad();
  x.a1 = optics.projector.alpha_end_rad();
  return x;
}

// the fan's water rays (cell centres of [α0, α1]) and their scene hits
struct FanTrace {
  std::vector<optics::Ray3> water;
  std::vector<bool> traced;
  std::vector<render::Hit> hits;
  bool HitAt(int i) const { return traced[i] && hits[i].valid; }
};

// docs/physics.md §2.2 step 1: the fan through the mirror and the laser port, then into the scene
FanTrace TraceFan(const StepContext& x, StepImageStats* stats) {
  FanTrace f;
  f.water.resize(x.N);
  f.traced.assign(x.N, false);
  std::vector<render::Ray> rays_W(x.N);
  for (int i = 0; i < x.N; ++i) {
    const optics::LaserRay r = x.optics.projector.Trace(x.a0 + (x.a1 - x.a0) * (i + 0.5) / x.N, x.mirror);
    if (!r.valid) {
      ++stats->lost_in_port;
      rays_W[i].t_max_m = 0.0;
      continue;
    }
    f.traced[i] = true;
    f.water[i] = r.water;
    rays_W[i].origin_W = x.X_WC * r.water.origin;
    rays_W[i].dir_W = x.X_WC.linear() * r.water.dir;
    rays_W[i].t_max_m = 100.0;
  }
  f.hits.resize(x.N);
  x.scene.IntersectBatch(rays_W, f.hits);
  return f;
}

// docs/physics.md §2.2 steps 2–3: each hit projected into the camera (forward solve, which gives the port
// point Q), visible when the straight water leg from Q to the hit is free
std::vector<HitRecord> ProjectVisibleHits(const StepContext& x, const FanTrace& f, StepImageStats* stats) {
  std::vector<HitRecord> rec(x.N);
  for (int i = 0; i < x.N; ++i) {
    if (!f.HitAt(i)) continue;
    ++stats->hits;
    HitRecord& h = rec[i];
    h.p_W = f.hits[i].point_W;
    h.p_C = x.X_CW * h.p_W;
    h.n_C = x.X_CW.linear() * f.hits[i].normal_W;
    h.dir_C = f.water[i].dir;
    h.R_L = f.hits[i].distance_m;
    h.object = f.hits[i].object_id;
    h.material = f.hits[i].material_id;
    const optics::CameraProjection pr = x.optics.camera.Project(h.p_C);
    if (!pr.in_image) continue;
    ++stats->in_image;
    h.uv = pr.uv_px;
    h.Q_C = pr.outer_point;
    h.R_c = (h.p_C - h.Q_C).norm();
    render::Ray back;
    back.origin_W = x.X_WC * h.Q_C;
    back.dir_W = (h.p_W - back.origin_W).normalized();
    back.t_min_m = 1e-6;
    back.t_max_m = h.R_c - 1e-5;
    if (back.t_max_m > back.t_min_m && x.scene.Occluded(back)) {
      ++stats->occluded;
      continue;
    }
    h.visible = true;
  }
  return rec;
}

// the ray tube of hit i on its surface: its length ℓ along the stripe (half the distance to both
// neighbouring hits on the same object) and the sheet thickness w_s across it (docs/laser.md (5.1))
struct RayTube {
  double ell_m = 0.0, ws_m = 0.0;
  Eigen::Vector3d sheet_normal_C = Eigen::Vector3d::UnitX();
};

RayTube RayTubeOf(const StepContext& x, const FanTrace& f, int i, const HitRecord& h) {
  RayTube t;
  auto neighbour = [&](int j) { return j >= 0 && j < x.N && f.HitAt(j) && f.hits[j].object_id == h.object; };
  const bool lo = neighbour(i - 1), hi = neighbour(i + 1);
  const Eigen::Vector3d pl = lo ? Eigen::Vector3d(x.X_CW * f.hits[i - 1].point_W) : h.p_C;
  const Eigen::Vector3d ph = hi ? Eigen::Vector3d(x.X_CW * f.hits[i + 1].point_W) : h.p_C;
  t.ell_m = 0.5 * ((ph - h.p_C).norm() + (h.p_C - pl).norm());
  if (!lo || !hi) t.ell_m *= 2.0;
  if (!(t.ell_m > 0.0)) t.ell_m = h.R_L * (x.a1 - x.a0) / x.N;
  // sheet normal from the ray and the stripe tangent; thickness w(R_L) on the surface: w / sin∠(n_s, n)
  Eigen::Vector3d ns = h.dir_C.cross(ph - pl);
  if (ns.norm() < 1e-15) ns = x.mirror.plane.normal.cross(h.dir_C);
  t.sheet_normal_C = ns.normalized();
  const double w = x.config.laser.sheet_thickness_m + h.R_L * x.config.laser.sheet_divergence_mrad * 1e-3;
  const double sin_a = std::max(0.05, std::sqrt(std::max(0.0, 1.0 - std::pow(h.n_C.dot(t.sheet_normal_C), 2))));
  t.ws_m = w / sin_a;
  return t;
}

// docs/laser.md (5.2)–(5.3): E = (P/N)e^{−c R_L}/(ℓ w_s), L = ρE/π, electrons = L ℓ w_s cos θ_v · k_e/R_c² · e^{−c R_c}
void HitElectrons(const StepContext& x, const RayTube& t, HitRecord* h) {
  const std::vector<scenes::Material>& materials = x.scene.scene().materials;
  const double rho = h->material >= 0 && h->material < static_cast<int>(materials.size())
                         ? materials[h->material].reflectance
                         : 0.5;
  h->irradiance = x.p_ray * std::exp(-x.c * h->R_L) / (t.ell_m * t.ws_m);
  const double radiance = rho * h->irradiance / kPi;
  const double cos_v = std::abs(h->n_C.dot((h->Q_C - h->p_C).normalized()));
  const double intensity = radiance * t.ell_m * t.ws_m * cos_v;
  h->electrons = intensity * x.k_e / (h->R_c * h->R_c) * std::exp(-x.c * h->R_c);
}

// docs/laser.md (5.4): the stripe's cross profile, σ² = (w_s projected / 4)² + σ_blur² (1/e² full width = 4σ)
double StripeSigmaPx(const StepContext& x, const RayTube& t, const HitRecord& h) {
  double sigma_px = h.sigma_px;
  Eigen::Vector3d across = t.sheet_normal_C - t.sheet_normal_C.dot(h.n_C) * h.n_C;
  if (across.norm() > 1e-12) {
    across.normalize();
    const optics::CameraProjection a = x.optics.camera.Project(h.p_C + 0.5 * t.ws_m * across);
    const optics::CameraProjection b = x.optics.camera.Project(h.p_C - 0.5 * t.ws_m * across);
    if (a.valid && b.valid) sigma_px = (a.uv_px - b.uv_px).norm() / 4.0;
  }
  const double blur = x.config.imaging.optics_blur_px;
  return std::sqrt(sigma_px * sigma_px + blur * blur);
}

// energy-conserving deposit of the segment between the visible hits h and g (docs/laser.md (5.5))
void SplatSegment(const HitRecord& h, const HitRecord& g, std::vector<Blob>* blobs) {
  const double len = (g.uv - h.uv).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
  double wsum = 0.0;
  for (int k = 0; k < n; ++k) wsum += (1.0 - (k + 0.5) / n) * h.electrons + (k + 0.5) / n * g.electrons;
  const double seg = 0.5 * (h.electrons + g.electrons);
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) / n;
    const double e = ((1.0 - s) * h.electrons + s * g.electrons) / std::max(1e-300, wsum) * seg;
    const Eigen::Vector2d uv = (1.0 - s) * h.uv + s * g.uv;
    blobs->push_back({uv.x(), uv.y(), (1.0 - s) * h.sigma_px + s * g.sigma_px, e});
  }
}

// the rows the segment h → g crosses: the true centre where this segment is the brightest on the row
void SegmentRowTruth(const StepContext& x, const HitRecord& h, const HitRecord& g, std::vector<double>* weight,
                     StripeTruth* truth) {
  const double v0 = std::min(h.uv.y(), g.uv.y()), v1 = std::max(h.uv.y(), g.uv.y());
  for (int r = static_cast<int>(std::ceil(v0)); r <= static_cast<int>(std::floor(v1)) && r < x.H; ++r) {
    if (r < 0 || v1 == v0) continue;
    const double s = (r - h.uv.y()) / (g.uv.y() - h.uv.y());
    const double w = (1.0 - s) * h.electrons + s * g.electrons;
    if (w <= (*weight)[r]) continue;
    (*weight)[r] = w;
    truth->column_px[r] = h.uv.x() + s * (g.uv.x() - h.uv.x());
    truth->point_W[r] = (1.0 - s) * h.p_W + s * g.p_W;
    truth->object_id[r] = h.object;
    truth->irradiance_w_m2[r] = (1.0 - s) * h.irradiance + s * g.irradiance;
  }
}

// docs/physics.md §2.2 step 4: the stripe's deposits along consecutive visible hits; isolated halves on the hit
std::vector<Blob> SplatStripe(const StepContext& x, const std::vector<HitRecord>& rec, StripeTruth* truth) {
  std::vector<Blob> blobs;
  truth->column_px.assign(x.H, std::numeric_limits<double>::quiet_NaN());
  truth->point_W.assign(x.H, Eigen::Vector3d::Zero());
  truth->object_id.assign(x.H, -1);
  truth->irradiance_w_m2.assign(x.H, 0.0);
  std::vector<double> truth_weight(x.H, -1.0);
  auto linked = [&](int i) {
    return i + 1 < x.N && rec[i].visible && rec[i + 1].visible && rec[i].object == rec[i + 1].object &&
           (rec[i].uv - rec[i + 1].uv).norm() < 8.0;
  };
  for (int i = 0; i < x.N; ++i) {
    const HitRecord& h = rec[i];
    if (!h.visible) continue;
    const bool left = i > 0 && linked(i - 1), right = linked(i);
    double own = 0.0;
    if (!left) own += 0.5 * h.electrons;
    if (!right) own += 0.5 * h.electrons;
    if (own > 0.0) blobs.push_back({h.uv.x(), h.uv.y(), h.sigma_px, own});
    if (!right) continue;
    SplatSegment(h, rec[i + 1], &blobs);
    SegmentRowTruth(x, h, rec[i + 1], &truth_weight, truth);
  }
  return blobs;
}

// docs/laser.md (5.6): single-scatter light curtain β·(P/N)e^{−ct}Δt along each ray's water leg, to the camera
std::vector<Blob> LightCurtain(const StepContext& x, const FanTrace& f) {
  std::vector<Blob> blobs;
  const int M = x.config.water.backscatter_samples;
  const double beta = x.config.water.backscatter_per_m_sr;
  if (M <= 0 || beta <= 0.0) return blobs;
  const double sigma = std::max(0.5, x.config.imaging.optics_blur_px);
  for (int i = 0; i < x.N; ++i) {
    if (!f.traced[i]) continue;
    const double t_end = f.hits[i].valid ? f.hits[i].distance_m : 5.0;
    const double dt = t_end / M;
    for (int k = 0; k < M; ++k) {
      const double t = (k + 0.5) * dt;
      const Eigen::Vector3d p = f.water[i].At(t);
      const optics::CameraProjection pr = x.optics.camera.Project(p);
      if (!pr.in_image) continue;
      const double rc = (p - pr.outer_point).norm();
      const double e = beta * x.p_ray * std::exp(-x.c * t) * dt * x.k_e / (rc * rc) * std::exp(-x.c * rc);
      blobs.push_back({pr.uv_px.x(), pr.uv_px.y(), sigma, e});
    }
  }
  return blobs;
}

// docs/laser.md (5.7) EMVA-1288 readout of one pixel: speckle Gamma(M, 1/M) on the laser signal, ambient,
// Poisson shot noise, read noise, full well, ADC; the draws from the pixel's own Rng
double ReadPixel(const optics::ImagingConfig& im, double gain, double laser_e, double curtain_e, sim::Rng rng) {
  double e = laser_e;
  if (im.noise && im.speckle_looks > 0 && e > 0.0) {
    // Gamma(M, 1) = Σ −ln u_k = −ln Π u_k: one logarithm for M looks (Π u_k ≥ 2^(−53·M) stays a normal double
    // for M ≤ 19; more looks are summed in groups of 16)
    double g = 0.0;
    for (int k = 0; k < im.speckle_looks; k += 16) {
      double product = 1.0;
      for (int j = k; j < std::min(k + 16, im.speckle_looks); ++j) product *= rng.UniformOpen0();
      g -= std::log(product);
    }
    e *= g / im.speckle_looks;
  }
  e += curtain_e + im.ambient_e;
  if (im.noise) e = Poisson(rng, e) + rng.Normal(0.0, im.read_noise_e);
  e = std::clamp(e, 0.0, im.full_well_e);
  const double dn = e * gain;
  return im.noise ? std::round(dn) : dn;
}

double AdcGain(const optics::ImagingConfig& im) { return (std::pow(2.0, im.adc_bits) - 1.0) / im.full_well_e; }

// the readout of the full image; pixel p = v·W + u draws from Rng(seed, PixelStream(image_index), p)
LaserImage SensorReadout(const StepContext& x, const std::vector<double>& laser, const std::vector<double>& curtain,
                         std::uint64_t seed, std::uint64_t image_index) {
  LaserImage out;
  out.width = x.W;
  out.height = x.H;
  out.dn.resize(static_cast<size_t>(x.W) * x.H);
  const double gain = AdcGain(x.config.imaging);
  const std::uint64_t stream = PixelStream(image_index);
  for (size_t p = 0; p < laser.size(); ++p)
    out.dn[p] = static_cast<float>(ReadPixel(x.config.imaging, gain, laser[p], curtain[p], sim::Rng(seed, stream, p)));
  return out;
}

// the same readout on the band's formed pixels, each with its full-image pixel's Rng
void BandReadout(const StepContext& x, const std::vector<double>& laser, const std::vector<double>& curtain,
                 std::uint64_t seed, std::uint64_t image_index, BandImage* band) {
  const optics::ImagingConfig& im = x.config.imaging;
  const double gain = AdcGain(im);
  const double unformed = im.ambient_e * gain;
  band->unformed_dn = static_cast<float>(im.noise ? std::round(unformed) : unformed);
  const std::uint64_t stream = PixelStream(image_index);
  for (int v = 0; v < x.H; ++v)
    for (size_t s = band->row_first[v]; s < band->row_first[v + 1]; ++s) {
      const BandImage::Segment& seg = band->segments[s];
      for (int u = seg.begin; u < seg.end; ++u) {
        const size_t q = seg.offset + (u - seg.begin);
        const sim::Rng rng(seed, stream, static_cast<std::uint64_t>(v) * x.W + u);
        band->dn[q] = static_cast<float>(ReadPixel(im, gain, laser[q], curtain[q], rng));
      }
    }
}

// docs/laser.md §5.1, the curtain's part of the band: an upper bound of the curtain on each 4 × 4 px cell, the sum
// over the deposits whose support touches the cell of their largest weight on it. A deposit of E electrons and
// σ ≥ 0.5 px puts on a pixel at distance (du, dv) from its centre at most E/(0.97·2πσ²)·e^{−(du² + dv²)/2σ²} (its
// discrete normaliser Σᵢ e^{−(i−d)²/2σ²} ≥ 0.985·√(2π)σ), so with (du, dv) the distance to the cell's nearest pixel.
// A cell is formed, widened along the row by the detector's reach, when that bound plus six standard deviations
// of its shot and read noise reaches the detection threshold over the background.
void AddSignificantCurtain(const StepContext& x, const std::vector<Blob>& curtain, BandLayoutBuilder* layout) {
  constexpr int kCell = 4;
  constexpr double kTwoPi = 2.0 * kPi;
  const int cw = (x.W + kCell - 1) / kCell, ch = (x.H + kCell - 1) / kCell;
  std::vector<double> bound(static_cast<size_t>(cw) * ch, 0.0);
  // the Gaussian factor of the distance from c to the pixels [lo, lo + kCell − 1]
  auto falloff = [](double c, int lo, double k) {
    const double d = std::max({0.0, lo - c, c - (lo + kCell - 1)});
    return std::exp(k * d * d);
  };
  for (const Blob& b : curtain) {
    const int r = static_cast<int>(std::ceil(3.0 * b.sigma));
    const int u0 = static_cast<int>(std::lround(b.u)), v0 = static_cast<int>(std::lround(b.v));
    const double peak = b.electrons / (0.97 * kTwoPi * b.sigma * b.sigma), k = -0.5 / (b.sigma * b.sigma);
    const int cx0 = std::max(0, (u0 - r) / kCell), cx1 = std::min(cw - 1, (u0 + r) / kCell);
    for (int cy = std::max(0, (v0 - r) / kCell); cy <= std::min(ch - 1, (v0 + r) / kCell); ++cy) {
      const double fv = peak * falloff(b.v, cy * kCell, k);
      for (int cx = cx0; cx <= cx1; ++cx) bound[static_cast<size_t>(cy) * cw + cx] += fv * falloff(b.u, cx * kCell, k);
    }
  }
  const optics::ImagingConfig& im = x.config.imaging;
  const double threshold_e = x.config.triangulation.detection_threshold_dn / AdcGain(im);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      const double c = bound[static_cast<size_t>(cy) * cw + cx];
      const double sd = std::sqrt(c + im.ambient_e + im.read_noise_e * im.read_noise_e);
      if (c + 6.0 * sd >= threshold_e)
        layout->AddSpan(cy * kCell, cy * kCell + kCell - 1, cx * kCell - kDetectorReachPx,
                        cx * kCell + kCell - 1 + kDetectorReachPx);
    }
}

// docs/laser.md §5.1, the K rule: per stripe deposit its ⌈3σ⌉ support (σ² = (w_s projected through the port at the
// hit's depth)²/16 + σ_blur²) widened along the row by the detector's reach (4 px), so K = ⌈3σ⌉ + 4 px about the
// predicted stripe; `margin_px` ≥ 0 replaces K (tests); the row ends; the curtain where it can matter
BandImage BandLayout(const StepContext& x, const std::vector<Blob>& stripe, const std::vector<Blob>& curtain,
                     int margin_px) {
  BandLayoutBuilder layout(x.W, x.H);
  const int m = std::min(16, x.W / 4);
  layout.AddSpan(0, x.H - 1, 0, m - 1);
  layout.AddSpan(0, x.H - 1, x.W - m, x.W - 1);
  for (const Blob& b : stripe) {
    const int r = static_cast<int>(std::ceil(3.0 * b.sigma));
    const int k = margin_px >= 0 ? margin_px : r + kDetectorReachPx;
    const int u0 = static_cast<int>(std::lround(b.u)), v0 = static_cast<int>(std::lround(b.v));
    layout.AddSpan(v0 - r, v0 + r, u0 - k, u0 + k);
  }
  AddSignificantCurtain(x, curtain, &layout);
  return layout.Build();
}

}  // namespace

double ReadoutDn(const optics::ImagingConfig& imaging, double laser_e, double curtain_e, sim::Rng rng) {
  return ReadPixel(imaging, AdcGain(imaging), laser_e, curtain_e, rng);
}

std::uint64_t PixelStream(std::uint64_t image_index) {
  return sim::StreamId("laser.image") ^ sim::Mix64(image_index + 1);
}

StepImage RenderStep(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                     const render::RayScene& scene, const Eigen::Isometry3d& X_WC, double step, std::uint64_t seed,
                     std::uint64_t image_index, const RenderOptions& options) {
  StepImage out;
  const StepContext x = MakeStepContext(config, optics, scene, X_WC, step);
  out.stats.rays = x.N;
  const FanTrace fan = TraceFan(x, &out.stats);
  std::vector<HitRecord> rec = ProjectVisibleHits(x, fan, &out.stats);
  for (int i = 0; i < x.N; ++i) {
    HitRecord& h = rec[i];
    if (!h.visible) continue;
    const RayTube tube = RayTubeOf(x, fan, i, h);
    HitElectrons(x, tube, &h);
    h.sigma_px = StripeSigmaPx(x, tube, h);
  }
  const std::vector<Blob> stripe = SplatStripe(x, rec, &out.truth);
  const std::vector<Blob> curtain = LightCurtain(x, fan);
  if (!options.band) {
    out.image = SensorReadout(x, DepositFull(stripe, x.W, x.H), DepositFull(curtain, x.W, x.H), seed, image_index);
    return out;
  }
  out.banded = true;
  out.band = BandLayout(x, stripe, curtain, options.band_margin_px);
  BandReadout(x, DepositBand(stripe, out.band), DepositBand(curtain, out.band), seed, image_index, &out.band);
  return out;
}

}  // namespace seatwin::sensors::laser
