#include "sensors/laser/calib_images.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/parallel_for.h"
#include "sim/rng.h"

namespace seatwin::sensors::laser {
namespace {

// what one pixel-corner ray found: the board (index in `boards`) and p_T there, or an object's reflectance
struct CornerSample {
  int board = -1;
  int square = -1;  ///< ChessboardSquare at p_T
  Eigen::Vector2d p_T = Eigen::Vector2d::Zero();
  double albedo = 0.0;
  double range_m = 0.0;
};

// the pixel corners to trace: columns [u0, u1), rows [v0, v1) of the (W + 1) × (H + 1) corner grid
using CornerRoi = PassiveRegion;

// the outside ray of a (sub)pixel in C: the bare pinhole's, or through the port
bool PixelRay_C(const optics::LaserScannerOptics& optics, bool through_port, const Eigen::Vector2d& uv,
                optics::Ray3* ray) {
  if (through_port) {
    const optics::CameraRay r = optics.camera.PixelToWaterRay(uv);
    *ray = r.water;
    return r.valid;
  }
  bool ok = true;
  const Eigen::Vector2d xy = optics.camera.pinhole().FromPixel(uv, &ok);
  ray->origin.setZero();
  ray->dir = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  return ok;
}

// the pixel-corner samples of corner row v, columns [roi.u0, roi.u1), into `row` (W + 1 of them; the others
// stay misses)
void TraceCornerRow(const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                    std::span<const scenes::PlacedChessboard> boards, std::span<const Eigen::Isometry3d> X_TW,
                    const Eigen::Isometry3d& X_WC, bool through_port, const CornerRoi& roi, int v,
                    std::span<CornerSample> row) {
  const int n = roi.u1 - roi.u0;
  if (n <= 0) return;
  std::vector<render::Ray> rays(n);
  std::vector<render::Hit> hits(n);
  std::vector<char> ok(n);
  const auto& materials = scene.scene().materials;
  for (int i = 0; i < n; ++i) {
    optics::Ray3 r;
    ok[i] = PixelRay_C(optics, through_port, Eigen::Vector2d(roi.u0 + i - 0.5, v - 0.5), &r);
    rays[i].origin_W = X_WC * r.origin;
    rays[i].dir_W = X_WC.linear() * r.dir;
  }
  scene.IntersectBatch(rays, hits);
  for (int i = 0; i < n; ++i) {
    CornerSample& s = row[roi.u0 + i];
    const render::Hit& h = hits[i];
    if (!ok[i] || !h.valid) continue;
    s.range_m = h.distance_m;
    s.albedo = h.material_id >= 0 && h.material_id < static_cast<int>(materials.size())
                   ? materials[h.material_id].reflectance
                   : 0.0;
    for (size_t b = 0; b < boards.size(); ++b) {
      if (boards[b].object_id != h.object_id) continue;
      s.board = static_cast<int>(b);
      s.p_T = (X_TW[b] * h.point_W).head<2>();
      s.square = scenes::ChessboardSquare(boards[b].board, s.p_T);
      const double a = scenes::ChessboardAlbedo(boards[b].board, s.p_T);
      s.albedo = std::isnan(a) ? 0.0 : a;
    }
  }
}

// the (W+1)×(H+1) pixel-corner samples, those of `roi` traced (rows in parallel; no randomness: identical at
// any thread count), the others misses
std::vector<CornerSample> TraceCorners(const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                                       std::span<const scenes::PlacedChessboard> boards, const Eigen::Isometry3d& X_WC,
                                       bool through_port, const CornerRoi& roi, int threads) {
  const auto& k = optics.camera.pinhole().intrinsics();
  const int W = k.width_px + 1, H = k.height_px + 1;
  std::vector<CornerSample> out(static_cast<size_t>(W) * H);
  std::vector<Eigen::Isometry3d> X_TW;
  for (const scenes::PlacedChessboard& b : boards) X_TW.push_back(b.X_WT.inverse());
  const int rows = std::max(0, roi.v1 - roi.v0);
  sim::ParallelFor(threads, rows, 16, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      const std::size_t v = roi.v0 + r;
      TraceCornerRow(optics, scene, boards, X_TW, X_WC, through_port, roi, static_cast<int>(v),
                     std::span(out).subspan(v * W, W));
    }
  });
  return out;
}

// whether the hull of the four corners' p_T (which holds every bilinear sample of PixelAlbedo: convex
// combinations of the corners) lies in the board's light margin: all four inside the board's outline (convex)
// and beyond one side of the squares' rectangle [−s, (n_x − 1)s) × [−s, (n_y − 1)s) (a half-plane, convex)
bool InMargin(const scenes::ChessboardTarget& t, const CornerSample* c[4]) {
  const double s = t.square_m, x0 = -s, x1 = (t.squares_x - 1) * s, y0 = -s, y1 = (t.squares_y - 1) * s;
  bool left = true, right = true, below = true, above = true;
  for (int i = 0; i < 4; ++i) {
    if (c[i]->square >= 0 || c[i]->albedo != t.albedo_light) return false;  // a square, or off the outline
    const Eigen::Vector2d& p = c[i]->p_T;
    left = left && p.x() < x0;
    right = right && p.x() > x1;
    below = below && p.y() < y0;
    above = above && p.y() > y1;
  }
  return left || right || below || above;
}

// mean albedo over the pixel whose corners are c00 (u−½, v−½), c10, c01, c11 (the box filter above)
double PixelAlbedo(std::span<const scenes::PlacedChessboard> boards, const CornerSample& c00, const CornerSample& c10,
                   const CornerSample& c01, const CornerSample& c11, int n, bool uniform_pixels) {
  const int b = c00.board;
  if (b < 0 || c10.board != b || c01.board != b || c11.board != b)
    return 0.25 * (c00.albedo + c10.albedo + c01.albedo + c11.albedo);
  if (uniform_pixels && c00.square >= 0 && c10.square == c00.square && c01.square == c00.square &&
      c11.square == c00.square)
    return c00.albedo;  // inside one (convex) square
  const CornerSample* corners[4] = {&c00, &c10, &c01, &c11};
  if (uniform_pixels && InMargin(boards[b].board, corners)) return c00.albedo;  // every sample in the uniform margin
  double sum = 0.0;
  for (int j = 0; j < n; ++j) {
    const double t = (j + 0.5) / n;
    for (int i = 0; i < n; ++i) {
      const double s = (i + 0.5) / n;
      const Eigen::Vector2d p = (1 - t) * ((1 - s) * c00.p_T + s * c10.p_T) + t * ((1 - s) * c01.p_T + s * c11.p_T);
      const double a = scenes::ChessboardAlbedo(boards[b].board, p);
      sum += std::isnan(a) ? 0.0 : a;
    }
  }
  return sum / (n * n);
}

// separable Gaussian blur of σ (discretely normalised, the edge clamped)
std::vector<double> Blur(const std::vector<double>& img, int W, int H, double sigma) {
  if (sigma <= 0.0) return img;
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> g(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) sum += g[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& x : g) x /= sum;
  std::vector<double> tmp(img.size()), out(img.size());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      double a = 0.0;
      for (int i = -r; i <= r; ++i) a += g[i + r] * img[static_cast<size_t>(v) * W + std::clamp(u + i, 0, W - 1)];
      tmp[static_cast<size_t>(v) * W + u] = a;
    }
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      double a = 0.0;
      for (int i = -r; i <= r; ++i) a += g[i + r] * tmp[static_cast<size_t>(std::clamp(v + i, 0, H - 1)) * W + u];
      out[static_cast<size_t>(v) * W + u] = a;
    }
  return out;
}

// the pixel of p_C: the bare pinhole's (in front of the camera) or the port's exact projection
bool ProjectPoint(const optics::LaserScannerOptics& optics, bool through_port, const Eigen::Vector3d& p_C,
                  Eigen::Vector2d* uv) {
  if (through_port) {
    const optics::CameraProjection pr = optics.camera.Project(p_C);
    *uv = pr.uv_px;
    return pr.valid;
  }
  if (!(p_C.z() > 0.0)) return false;
  *uv = optics.camera.pinhole().ToPixel(p_C.head<2>() / p_C.z());
  return true;
}

// The corners whose rays can hit a board (the region of interest): when the scene holds the boards and nothing
// else, every ray that hits lands inside a board's outline, whose image is bounded by the image of the outline's
// four edges (the camera's map is continuous and one-to-one on the board's plane). Each edge is sampled at
// kSamples points, projected exactly, and the box of all samples widened by kMarginPx (> the worst distance of
// the image curve from its chords, which are checked to be ≤ 1 px). Any sample not projectable, or a chord
// longer than 1 px, or other objects in the scene: the whole grid.
}  // namespace

PassiveRegion PassiveRegionOfInterest(const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                                      std::span<const scenes::PlacedChessboard> boards, const Eigen::Isometry3d& X_WC,
                                      bool through_port) {
  const auto& k = optics.camera.pinhole().intrinsics();
  const CornerRoi full{0, k.width_px + 1, 0, k.height_px + 1};
  if (scene.scene().objects.size() != boards.size()) return full;
  constexpr int kSamples = 4096;
  constexpr double kMarginPx = 2.0;
  Eigen::AlignedBox2d box;
  for (const scenes::PlacedChessboard& b : boards) {
    const scenes::ChessboardTarget& t = b.board;
    const double s = t.square_m;
    const double x0 = -s - t.margin_m, x1 = (t.squares_x - 1) * s + t.margin_m;
    const double y0 = -s - t.margin_m, y1 = (t.squares_y - 1) * s + t.margin_m;
    const Eigen::Vector2d q[5] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
    const Eigen::Isometry3d X_CT = X_WC.inverse() * b.X_WT;
    for (int e = 0; e < 4; ++e) {
      Eigen::Vector2d last;
      for (int i = 0; i <= kSamples; ++i) {
        const Eigen::Vector2d p_T = q[e] + (q[e + 1] - q[e]) * (static_cast<double>(i) / kSamples);
        Eigen::Vector2d uv;
        if (!ProjectPoint(optics, through_port, X_CT * Eigen::Vector3d(p_T.x(), p_T.y(), 0.0), &uv) ||
            !uv.allFinite() || (i > 0 && (uv - last).norm() > 1.0))
          return full;
        box.extend(uv);
        last = uv;
      }
    }
  }
  if (box.isEmpty()) return full;
  // corner i at i − ½: i from ⌊min + ½ − margin⌋ to ⌈max + ½ + margin⌉
  const auto lo = [](double x) { return static_cast<int>(std::floor(std::max(x, -1e6))); };
  const auto hi = [](double x) { return static_cast<int>(std::ceil(std::min(x, 1e6))) + 1; };
  return CornerRoi{std::clamp(lo(box.min().x() + 0.5 - kMarginPx), 0, full.u1),
                   std::clamp(hi(box.max().x() + 0.5 + kMarginPx), 0, full.u1),
                   std::clamp(lo(box.min().y() + 0.5 - kMarginPx), 0, full.v1),
                   std::clamp(hi(box.max().y() + 0.5 + kMarginPx), 0, full.v1)};
}

namespace {

// the readout (the conventions of laser_image.h's SensorReadout, docs/laser.md (5.7), without speckle): shot
// and read noise as one draw N(e, e + read_noise_e²) (the sum of the independent N(e, e) and N(0, σ_r²)),
// clipping, ADC
LaserImage Readout(const optics::ImagingConfig& im, const std::vector<double>& e, int W, int H, std::uint64_t seed,
                   std::uint64_t image_index) {
  const double gain = (std::pow(2.0, im.adc_bits) - 1.0) / im.full_well_e;
  const double read_var = im.read_noise_e * im.read_noise_e;
  sim::Rng rng(seed, sim::StreamId("laser.calib_image"), image_index);
  LaserImage out{W, H, std::vector<float>(e.size())};
  for (size_t p = 0; p < e.size(); ++p) {
    double x = e[p];
    if (im.noise) x = rng.Normal(x, std::sqrt(std::max(x, 0.0) + read_var));
    x = std::clamp(x, 0.0, im.full_well_e);
    out.dn[p] = static_cast<float>(im.noise ? std::round(x * gain) : x * gain);
  }
  return out;
}

}  // namespace

LaserImage RenderPassiveImage(const optics::LaserScannerConfig& config, const optics::LaserScannerOptics& optics,
                              const render::RayScene& scene, std::span<const scenes::PlacedChessboard> boards,
                              const Eigen::Isometry3d& X_WC, const PassiveImaging& imaging, std::uint64_t seed,
                              std::uint64_t image_index) {
  const auto& k = optics.camera.pinhole().intrinsics();
  const int W = k.width_px, H = k.height_px;
  const CornerRoi roi = imaging.region_of_interest
                            ? PassiveRegionOfInterest(optics, scene, boards, X_WC, imaging.through_port)
                            : CornerRoi{0, W + 1, 0, H + 1};
  const std::vector<CornerSample> c = TraceCorners(optics, scene, boards, X_WC, imaging.through_port, roi,
                                                   imaging.threads);
  const bool water = imaging.through_port && !config.in_air;
  const double att = water ? config.water.attenuation_c_per_m : 0.0;
  std::vector<double> e(static_cast<size_t>(W) * H, 0.0);
  // outside the region every corner is a miss: e = 0 there
  for (int v = std::max(0, roi.v0 - 1); v < std::min(H, roi.v1); ++v)
    for (int u = std::max(0, roi.u0 - 1); u < std::min(W, roi.u1); ++u) {
      const auto at = [&](int du, int dv) -> const CornerSample& {
        return c[static_cast<size_t>(v + dv) * (W + 1) + u + du];
      };
      const double rho = PixelAlbedo(boards, at(0, 0), at(1, 0), at(0, 1), at(1, 1), imaging.supersample,
                                     imaging.uniform_pixels);
      const double R = 0.25 * (at(0, 0).range_m + at(1, 0).range_m + at(0, 1).range_m + at(1, 1).range_m);
      e[static_cast<size_t>(v) * W + u] = imaging.white_e * rho * std::exp(-att * R);
    }
  return Readout(config.imaging, Blur(e, W, H, config.imaging.optics_blur_px), W, H, seed, image_index);
}

ProjectedCorners ProjectChessboardCorners(const optics::LaserScannerOptics& optics,
                                          const scenes::PlacedChessboard& board, const Eigen::Isometry3d& X_WC,
                                          bool through_port) {
  ProjectedCorners out;
  out.all_in_image = true;
  const Eigen::Isometry3d X_CT = X_WC.inverse() * board.X_WT;
  const optics::Pinhole& pin = optics.camera.pinhole();
  for (const Eigen::Vector3d& p_T : scenes::ChessboardCorners_T(board.board)) {
    const Eigen::Vector3d p_C = X_CT * p_T;
    Eigen::Vector2d uv = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    bool in = false;
    if (through_port) {
      const optics::CameraProjection pr = optics.camera.Project(p_C);
      uv = pr.uv_px;
      in = pr.in_image;
    } else if (p_C.z() > 0.0) {
      uv = pin.ToPixel(p_C.head<2>() / p_C.z());
      in = pin.InImage(uv);
    }
    out.uv_px.push_back(uv);
    out.in_image.push_back(in);
    out.all_in_image = out.all_in_image && in;
  }
  return out;
}

std::vector<StripePoint> StripePointsOnPlane(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics, const render::RayScene& scene,
                                             const Eigen::Isometry3d& X_WC, const optics::Plane3& plane_C,
                                             std::span<const double> steps, std::uint64_t seed,
                                             std::uint64_t first_image_index, int row_stride) {
  const PeakDetector detector = PeakDetectorFromName(config.triangulation.detector);
  std::vector<StripePoint> out;
  for (size_t k = 0; k < steps.size(); ++k) {
    const StepImage img = RenderStep(config, optics, scene, X_WC, steps[k], seed, first_image_index + k,
                                     RenderOptions{.band = true});
    for (int row = 0; row < img.height(); row += std::max(1, row_stride)) {
      const RowPeak peak = DetectRowPeak(img, row, detector, config.triangulation.detection_threshold_dn);
      if (!peak.valid) continue;
      const Eigen::Vector2d uv(peak.column_px, row);
      const optics::CameraRay ray = optics.camera.PixelToWaterRay(uv);
      double t = 0.0;
      if (!ray.valid || !optics::IntersectPlane(ray.water, plane_C, &t)) continue;
      out.push_back({steps[k], uv, ray.water.At(t)});
    }
  }
  return out;
}

}  // namespace seatwin::sensors::laser
