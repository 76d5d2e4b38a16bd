// The laser chain, the sheet surfaces and the three triangulation models against closed forms and the
// exact ray model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "optics/laser_scanner_config.h"
#include "optics/sheet_surfaces.h"
#include "optics/triangulation.h"

namespace seatwin::optics {
namespace {

constexpr double kDeg = M_PI / 180.0;

// the step at which the central fan ray leaves along the laser-port normal (perpendicular incidence)
double PerpendicularStep(const LaserScannerConfig& c) {
  const Eigen::Vector3d n = c.laser_port.normal.normalized();
  const double target = std::atan2(n.x(), n.z());  // in the x–z plane
  const double at0 = std::atan2(-std::sin(14.0 * kDeg), std::cos(14.0 * kDeg));
  return (target - at0) / (2.0 * c.mirror.step_deg * kDeg);
}

TEST(LaserProjector, MirrorReflectionLawAndDoubleAngle) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  const LaserRay r0 = o.projector.Trace(0.0, 0.0);
  ASSERT_TRUE(r0.valid);
  // at step 0 the central ray leaves 14° off the optical axis, towards the camera
  EXPECT_NEAR(std::atan2(-r0.air.dir.x(), r0.air.dir.z()), 14.0 * kDeg, 1e-12);
  for (double s : {-900.0, 250.0, 1300.0}) {
    const MirrorAtStep m = o.projector.Mirror(s);
    const LaserRay r = o.projector.Trace(0.0, m);
    ASSERT_TRUE(r.valid);
    // reflection law at the mirror, and the optical deflection is twice the mechanical rotation
    const Eigen::Vector3d in = o.projector.X_CL().linear() * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(r.air.dir.dot(m.plane.normal), -in.dot(m.plane.normal), 1e-14);
    EXPECT_NEAR(std::acos(std::clamp(r.air.dir.dot(r0.air.dir), -1.0, 1.0)),
                2.0 * std::abs(s) * c.mirror.step_deg * kDeg, 1e-9);
    EXPECT_NEAR(m.plane.SignedDistance(r.mirror_point), 0.0, 1e-15);
  }
}

TEST(Sheet, PerpendicularIncidenceGivesAPlanarSheet) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  const SheetSamples s = SampleSheet(o.projector, PerpendicularStep(c), SheetSampling{});
  ASSERT_EQ(s.invalid_rays, 0);
  const SheetFit fit = FitSheet(s.points, s.rays);
  EXPECT_LT(fit.plane_max_m, 1e-9);  // < 1e-6 mm
}

TEST(Sheet, ObliqueIncidenceIsNotPlanarButConical) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  const double step = PerpendicularStep(c) + 20.0 / (2.0 * c.mirror.step_deg);  // 20° incidence
  const StepSheet sheet = CalibrateStep(o.projector, step, SheetSampling{});
  ASSERT_TRUE(sheet.fit.cone_valid) << sheet.fit.message;
  // achieved: plane 4.71 mm, cone 0.143 mm (3.0 % of it); bounds at 2× (½×) what the fit achieves
  EXPECT_GT(sheet.fit.plane_max_m, 2.35e-3);
  EXPECT_LT(sheet.fit.cone_max_m, 0.29e-3);
  EXPECT_LT(sheet.fit.cone_max_m, 0.06 * sheet.fit.plane_max_m);
}

TEST(Sheet, InAirThePlaneIsExact) {
  // in air with an index-matched window nothing refracts: the sheet is the mirror-reflected fan plane
  LaserScannerConfig c;
  c.in_air = true;
  c.laser_port.glass_index = c.air_index;
  const SheetSamples s = SampleSheet(BuildOptics(c).projector, 900.0, SheetSampling{});
  EXPECT_LT(FitSheet(s.points, s.rays).plane_max_m, 1e-9);
  // a real window in air only shifts each ray along the normal (a slab): much less than in water
  c.laser_port.glass_index = 1.49;
  const SheetSamples slab = SampleSheet(BuildOptics(c).projector, 900.0, SheetSampling{});
  c.in_air = false;
  const SheetSamples water = SampleSheet(BuildOptics(c).projector, 900.0, SheetSampling{});
  EXPECT_LT(FitSheet(slab.points, slab.rays).plane_max_m, 0.2 * FitSheet(water.points, water.rays).plane_max_m);
}

TEST(Cone, ClosedFormIntersectionFindsTheRightNappe) {
  EllipticalCone cone;
  cone.X_CQ = Eigen::Isometry3d::Identity();
  cone.X_CQ.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  cone.X_CQ.translation() = Eigen::Vector3d(0.1, -0.2, 0.05);
  cone.a = 1.2;
  cone.b = 0.15;
  const ConeKernel k = MakeConeKernel(cone);
  for (double beta = -3.0; beta < 3.1; beta += 0.37) {
    const double h = 0.7;
    const Eigen::Vector3d p = cone.X_CQ * Eigen::Vector3d(cone.a * h * std::cos(beta), cone.b * h * std::sin(beta), h);
    // a ray from the mirrored nappe's side through p: it first crosses h < 0, which must be skipped
    const Eigen::Vector3d from = cone.X_CQ * Eigen::Vector3d(0.05, 0.02, -2.0);
    const Ray3 ray{from, (p - from).normalized()};
    const SurfaceHit hit = IntersectCone(k, ray);
    ASSERT_TRUE(hit.valid);
    const Eigen::Vector3d q = cone.X_CQ.inverse() * hit.point;
    EXPECT_GT(q.z(), 0.0);
    EXPECT_NEAR(q.x() * q.x() / (cone.a * cone.a) + q.y() * q.y() / (cone.b * cone.b), q.z() * q.z(), 1e-12);
    EXPECT_NEAR(ConeDistance(cone, hit.point), 0.0, 1e-12);
  }
  // a restricted fan extent rejects points outside it
  EllipticalCone narrow = cone;
  narrow.beta_begin_rad = 1.0;
  narrow.beta_end_rad = 2.0;
  const ConeKernel kn = MakeConeKernel(narrow);
  const Eigen::Vector3d outside = cone.X_CQ * Eigen::Vector3d(cone.a * 0.5, 0.0, 0.5);  // β = 0
  const Eigen::Vector3d inside = cone.X_CQ *
                                 Eigen::Vector3d(cone.a * 0.5 * std::cos(1.5), cone.b * 0.5 * std::sin(1.5), 0.5);
  const Eigen::Vector3d from = cone.X_CQ * Eigen::Vector3d(0.0, 0.0, 0.25);
  EXPECT_FALSE(IntersectCone(kn, {from, (outside - from).normalized()}).valid);
  EXPECT_TRUE(IntersectCone(kn, {from, (inside - from).normalized()}).valid);
}

// pixels lit on a wall z = z_wall at a step, with their true points
struct LitPixel {
  Ray3 camera_ray;
  Eigen::Vector3d truth;
};

std::vector<LitPixel> LightWall(const LaserScannerOptics& o, double step, double z_wall, int rays) {
  std::vector<LitPixel> out;
  const MirrorAtStep m = o.projector.Mirror(step);
  for (int i = 0; i < rays; ++i) {
    const double alpha = o.projector.alpha_begin_rad() +
                         (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad()) * (i + 0.5) / rays;
    const LaserRay r = o.projector.Trace(alpha, m);
    if (!r.valid) continue;
    double t = 0.0;
    if (!IntersectPlane(r.water, {Eigen::Vector3d::UnitZ(), z_wall}, &t)) continue;
    const Eigen::Vector3d p = r.water.At(t);
    const CameraProjection pr = o.camera.Project(p);
    if (!pr.in_image) continue;
    const CameraRay cr = o.camera.PixelToWaterRay(pr.uv_px);
    if (cr.valid) out.push_back({cr.water, p});
  }
  return out;
}

TEST(Triangulation, RayModelIsExactAndConeAgreesWithinPointZeroFiveMillimetres) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  double sum_cone = 0.0, sum_plane = 0.0, worst_ray = 0.0;
  int count = 0;
  // the fit samples span the working range (0.2–1.45 m)
  const SheetSampling sampling{.rays = 35, .points_per_ray = 6, .first_m = 0.2, .spacing_m = 0.25};
  for (double step : {-1300.0, -700.0, 0.0, 600.0, 1300.0}) {
    const StepSheet sheet = CalibrateStep(o.projector, step, sampling);
    for (const LitPixel& px : LightWall(o, step, 0.8, 60)) {
      const Triangulation ray = TriangulateRayModel(o.projector, sheet.mirror, px.camera_ray);
      const Triangulation cone = TriangulateCone(sheet, px.camera_ray);
      const Triangulation plane = TriangulatePlane(sheet, px.camera_ray);
      ASSERT_TRUE(ray.valid && cone.valid && plane.valid);
      worst_ray = std::max(worst_ray, (ray.p_C - px.truth).norm());
      sum_cone += (cone.p_C - ray.p_C).norm();
      sum_plane += (plane.p_C - ray.p_C).norm();
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  EXPECT_LT(worst_ray, 1e-7);
  EXPECT_LT(sum_cone / count, 0.05e-3);
  EXPECT_GT(sum_plane / count, sum_cone / count);
}

TEST(Triangulation, FanAngleThroughInvertsTheTrace) {
  // the generating process: a point on the traced ray at α must give α back (virtual source + port solve)
  const LaserScannerOptics o = BuildOptics(LaserScannerConfig{});
  double worst = 0.0;
  for (double step : {-1300.0, 0.0, 1300.0}) {
    const MirrorAtStep m = o.projector.Mirror(step);
    for (double f = 0.02; f < 1.0; f += 0.12) {
      const double alpha = o.projector.alpha_begin_rad() +
                           f * (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad());
      const LaserRay r = o.projector.Trace(alpha, m);
      ASSERT_TRUE(r.valid);
      for (double range : {0.1, 1.0, 3.0})
        worst = std::max(worst, std::abs(FanAngleThrough(o.projector, m, r.water.At(range)) - alpha));
    }
  }
  EXPECT_LT(worst, 1e-12);  // 2.8e-16 measured
}

TEST(LaserProjector, TraceDerivativeAndInverseAgainstTheTrace) {
  // the analytic d r_α,3/dα against central differences of Trace, and RayThrough (no trace) against Trace
  const LaserScannerOptics o = BuildOptics(LaserScannerConfig{});
  double worst_d = 0.0, worst_inv = 0.0;
  const double h = 1e-6;
  for (double step : {-1300.0, 0.0, 1300.0}) {
    const MirrorAtStep m = o.projector.Mirror(step);
    for (double f = 0.02; f < 1.0; f += 0.12) {
      const double alpha = o.projector.alpha_begin_rad() +
                           f * (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad());
      Ray3 d;
      const LaserRay r = o.projector.TraceWithDerivative(alpha, m, &d);
      const LaserRay rp = o.projector.Trace(alpha + h, m), rm = o.projector.Trace(alpha - h, m);
      ASSERT_TRUE(r.valid && rp.valid && rm.valid);
      worst_d = std::max(worst_d, (d.origin - (rp.water.origin - rm.water.origin) / (2.0 * h)).norm());
      worst_d = std::max(worst_d, (d.dir - (rp.water.dir - rm.water.dir) / (2.0 * h)).norm());
      Ray3 di;
      const LaserRay inv = o.projector.RayThrough(r.water.At(0.7), m, nullptr, &di);
      ASSERT_TRUE(inv.valid);
      worst_inv = std::max({worst_inv, (inv.water.origin - r.water.origin).norm(), (inv.water.dir - r.water.dir).norm(),
                            (di.origin - d.origin).norm(), (di.dir - d.dir).norm()});
    }
  }
  EXPECT_LT(worst_d, 1e-9);     // 1.3e-10 measured: central differences, O(h²) truncation and 1e-16/h rounding
  EXPECT_LT(worst_inv, 1e-14);  // 4.5e-16 measured
}

// the stripe pixels of the wall at z_wall, in the order of α along the stripe, at the benchmark's steps
struct StepPixels {
  StepSheet sheet;
  std::vector<LitPixel> pixels;
};

std::vector<StepPixels> BenchLikePixels(const LaserScannerOptics& o, double z_wall, int rays) {
  const SheetSampling sampling{.rays = 35, .points_per_ray = 6, .first_m = 0.2, .spacing_m = 0.25};
  std::vector<StepPixels> out;
  for (double step : {-1300.0, -700.0, 0.0, 600.0, 1300.0})
    out.push_back({CalibrateStep(o.projector, step, sampling), LightWall(o, step, z_wall, rays)});
  return out;
}

TEST(Triangulation, WarmStartedRayModelGivesTheColdAnswers) {
  // the benchmark's warm baseline: α from the previous pixel of the step, probe = its last increment, the
  // bracket ends cached per step. Same root as the cold search (both stop on a 1e-9 rad bracket), fewer traces
  const LaserScannerOptics o = BuildOptics(LaserScannerConfig{});
  double worst_alpha = 0.0, worst_p = 0.0;
  long cold_evals = 0, warm_evals = 0, count = 0;
  for (const StepPixels& sp : BenchLikePixels(o, 0.8, 400)) {
    const RayModelBracket bracket = MakeRayModelBracket(o.projector, sp.sheet.mirror);
    ASSERT_TRUE(bracket.valid);
    double prev = std::numeric_limits<double>::quiet_NaN(), probe = 1e-3;
    for (const LitPixel& px : sp.pixels) {
      const Triangulation cold = TriangulateRayModel(o.projector, sp.sheet.mirror, px.camera_ray);
      const Triangulation warm = TriangulateRayModelWarm(o.projector, bracket, px.camera_ray, prev, probe);
      ASSERT_TRUE(cold.valid && warm.valid);
      worst_alpha = std::max(worst_alpha, std::abs(warm.alpha_rad - cold.alpha_rad));
      worst_p = std::max(worst_p, (warm.p_C - cold.p_C).norm());
      cold_evals += cold.evaluations;
      warm_evals += warm.evaluations;
      ++count;
      if (std::isfinite(prev)) probe = warm.alpha_rad - prev;
      prev = warm.alpha_rad;
      // a guess on the wrong side with the probe pointing away still finds the same root
      const Triangulation lost = TriangulateRayModelWarm(o.projector, bracket, px.camera_ray,
                                                         o.projector.alpha_begin_rad() + 1e-3, -1e-3);
      ASSERT_TRUE(lost.valid);
      worst_alpha = std::max(worst_alpha, std::abs(lost.alpha_rad - cold.alpha_rad));
    }
  }
  ASSERT_GT(count, 1000);
  // measured: 6.3e-10 rad, 1.5e-10 m; 3.08 traces per pixel against 9.05 cold
  EXPECT_LT(worst_alpha, 1e-9);  // both within the 1e-9 rad bracket of one root
  EXPECT_LT(worst_p, 1e-8);
  EXPECT_LT(static_cast<double>(warm_evals) / count, 0.5 * static_cast<double>(cold_evals) / count);
}

TEST(Triangulation, ExactFastMatchesTheConvergedRayModel) {
  // the exact triangulation against the ray model converged to a 1e-13 rad bracket (an independent search:
  // Brent from the fan's ends), on walls across the working range, where the cone is off by up to ~0.1 mm
  const LaserScannerOptics o = BuildOptics(LaserScannerConfig{});
  double worst = 0.0, worst_cone = 0.0;
  long evals = 0, count = 0;
  for (double z_wall : {0.5, 0.8, 1.4})
    for (const StepPixels& sp : BenchLikePixels(o, z_wall, 200))
      for (const LitPixel& px : sp.pixels) {
        const Triangulation ray = TriangulateRayModel(o.projector, sp.sheet.mirror, px.camera_ray, 1e-13);
        const Triangulation fast = TriangulateExactFast(o.projector, sp.sheet, px.camera_ray);
        const Triangulation cone = TriangulateCone(sp.sheet, px.camera_ray);
        ASSERT_TRUE(ray.valid && fast.valid && cone.valid);
        worst = std::max(worst, (fast.p_C - ray.p_C).norm());
        worst_cone = std::max(worst_cone, (cone.p_C - ray.p_C).norm());
        evals += fast.evaluations;
        ++count;
      }
  ASSERT_GT(count, 1000);
  // measured: 1.8e-10 m with one traced ray per pixel; the cone 0.148 mm
  EXPECT_LT(worst, 1e-6);  // 1e-3 mm, the benchmark's bound
  EXPECT_LT(static_cast<double>(evals) / count, 1.5);
  EXPECT_GT(worst_cone, 100.0 * worst);
}

TEST(Triangulation, RayModelRejectsPixelsTheFanCannotLight) {
  const LaserScannerOptics o = BuildOptics(LaserScannerConfig{});
  const MirrorAtStep m = o.projector.Mirror(0.0);
  // a camera ray far above the fan's extent
  const Ray3 up{Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0.0, -0.9, 0.3).normalized()};
  EXPECT_FALSE(TriangulateRayModel(o.projector, m, up).valid);
}

TEST(Config, ValidateLocatesBadInput) {
  LaserScannerConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.laser.aperture_end_deg = -30.0;
  EXPECT_THROW(c.Validate("sensors.laser"), std::runtime_error);
}

}  // namespace
}  // namespace seatwin::optics
