// The per-point covariance of the cone triangulation (optics/triangulation_covariance.h) against a Monte Carlo
// of the pixel noise: pixels of the stripe on a wall, perturbed by N(0, Σ_uv), triangulated by the exact chain.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "optics/laser_scanner_config.h"
#include "optics/triangulation_covariance.h"
#include "sim/rng.h"

namespace seatwin::optics {
namespace {

// the two-sided 95 % interval of χ²_k / k (Wilson–Hilferty)
std::pair<double, double> MeanChi2Interval(double k) {
  const double a = 2.0 / (9.0 * k), z = 1.959963984540054;
  return {std::pow(1.0 - a - z * std::sqrt(a), 3), std::pow(1.0 - a + z * std::sqrt(a), 3)};
}

struct NeesResult {
  double sample_fraction = 0.0;  ///< per-sample NEES inside [χ²₂(0.025), χ²₂(0.975)]
  double pixel_fraction = 0.0;   ///< per-pixel mean NEES inside the two-sided 95 % interval of χ²_{2S}/(2S)·2
  double worst_off_plane = 0.0;  ///< |Δp − J J⁺ Δp| / |Δp|: the noise stays in the covariance's range
  int pixels = 0;
};

// stripe pixels (40 fan rays) of 8 steps on a wall at 2 m; S samples of N(0, Σ_uv) each; the covariance scaled by
// `scale`
NeesResult MonteCarloNees(double scale) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  const SheetSampling sampling{.rays = c.triangulation.fit_rays,
                               .points_per_ray = c.triangulation.fit_points_per_ray,
                               .first_m = c.triangulation.fit_first_m,
                               .spacing_m = c.triangulation.fit_spacing_m};
  const Eigen::Matrix2d cov_uv = Eigen::Vector2d(0.3 * 0.3, 0.2 * 0.2).asDiagonal();
  const Eigen::Matrix2d L = cov_uv.llt().matrixL();
  constexpr int kSamples = 300;
  const auto [lo, hi] = MeanChi2Interval(2.0 * kSamples);
  NeesResult r;
  int inside_samples = 0, inside_pixels = 0, samples = 0;
  for (int s = 0; s < 8; ++s) {
    const StepSheet sheet = CalibrateStep(o.projector, -1200.0 + 2400.0 * s / 7.0, sampling);
    for (int i = 0; i < 40; ++i) {
      const LaserProjector& pj = o.projector;
      const LaserRay ray = pj.Trace(pj.alpha_begin_rad() + (pj.alpha_end_rad() - pj.alpha_begin_rad()) * (i + 0.5) / 40,
                                    sheet.mirror);
      double t = 0.0;
      if (!ray.valid || !IntersectPlane(ray.water, {Eigen::Vector3d::UnitZ(), 2.0}, &t)) continue;
      const CameraProjection pr = o.camera.Project(ray.water.At(t));
      if (!pr.in_image) continue;
      const TriangulationWithCovariance tc = TriangulateConeWithCovariance(o.camera, sheet, pr.uv_px, cov_uv);
      if (!tc.valid) continue;
      const Eigen::Matrix3d info = (scale * tc.cov_C_m2).completeOrthogonalDecomposition().pseudoInverse();
      const Eigen::Matrix<double, 2, 3> J_pinv = tc.J_C_px.completeOrthogonalDecomposition().pseudoInverse();
      sim::Rng rng(7, sim::StreamId("covariance_mc"), static_cast<std::uint64_t>(s * 100 + i));
      double sum = 0.0;
      for (int k = 0; k < kSamples; ++k) {
        const Eigen::Vector2d uv = pr.uv_px + L * Eigen::Vector2d(rng.Normal(), rng.Normal());
        const CameraRay cr = o.camera.PixelToWaterRay(uv);
        const Triangulation p = TriangulateCone(sheet, cr.water);
        if (!cr.valid || !p.valid) continue;
        const Eigen::Vector3d d = p.p_C - tc.p_C;
        const double nees = d.dot(info * d);
        sum += nees;
        inside_samples += nees >= 0.0506356 && nees <= 7.3777589;
        ++samples;
        r.worst_off_plane = std::max(r.worst_off_plane, (d - tc.J_C_px * (J_pinv * d)).norm() / d.norm());
      }
      const double mean = sum / kSamples / 2.0;  // χ²_{2S}/(2S)
      inside_pixels += mean >= lo && mean <= hi;
      ++r.pixels;
    }
  }
  r.sample_fraction = static_cast<double>(inside_samples) / samples;
  r.pixel_fraction = static_cast<double>(inside_pixels) / r.pixels;
  return r;
}

TEST(TriangulationCovariance, MatchesMonteCarloOfThePixelNoise) {
  const NeesResult r = MonteCarloNees(1.0);
  ASSERT_GT(r.pixels, 120);
  EXPECT_GE(r.sample_fraction, 0.90);  // expected 0.95
  EXPECT_GE(r.pixel_fraction, 0.90);   // each point's covariance, to its scale
  EXPECT_LT(r.worst_off_plane, 1e-2);  // rank 2: the pixel noise moves the point within the cone's tangent plane
  RecordProperty("sample_fraction", std::to_string(r.sample_fraction));
  RecordProperty("pixel_fraction", std::to_string(r.pixel_fraction));
  // a covariance 1.3× too large (σ 14 % too large) fails the per-pixel test: it has the power to see that
  EXPECT_LT(MonteCarloNees(1.3).pixel_fraction, 0.5);
}

}  // namespace
}  // namespace seatwin::optics
