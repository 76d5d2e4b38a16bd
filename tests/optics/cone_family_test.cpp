// Cones across mirror steps (optics/cone_family.h): one fit of smooth cone parameters over a whole scan
// triangulates as well as a cone fitted per step, measured against the exact light path (points traced on
// the true laser rays), and builds a full scan's model without a per-step fit.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "optics/cone_family.h"
#include "optics/laser_scanner_config.h"
#include "sim/error.h"

namespace seatwin::optics {
namespace {

struct ErrorSums {
  double family_mm = 0.0, per_step_mm = 0.0, family_worst_mm = 0.0;
  int points = 0, family_lost = 0;
};

// points on the exact laser rays of `step` (fan angles away from the ends, 0.3–1.2 m into the water), seen
// along rays from the camera centre, triangulated by the family's cone and by the step's own fitted cone
void AccumulateStep(const LaserProjector& projector, const ConeFamily& family, double step, const SheetSampling& sa,
                    ErrorSums* e) {
  const StepSheet own = CalibrateStep(projector, step, sa);
  const StepSheet fam = ConeFamilySheet(family, projector, step);
  const MirrorAtStep m = projector.Mirror(step);
  const double a0 = projector.alpha_begin_rad(), a1 = projector.alpha_end_rad();
  for (int i = 0; i < 13; ++i) {
    const LaserRay r = projector.Trace(a0 + (a1 - a0) * (0.03 + 0.94 * i / 12.0), m);
    ASSERT_TRUE(r.valid);
    for (double t : {0.3, 0.6, 0.9, 1.2}) {
      const Eigen::Vector3d p = r.water.At(t);
      const Eigen::Vector3d u = p.normalized();
      const Ray3 camera{p - 0.4 * u, u};
      const Triangulation f = TriangulateCone(fam, camera), s = TriangulateCone(own, camera);
      ASSERT_TRUE(s.valid) << step;
      if (!f.valid) {
        ++e->family_lost;
        continue;
      }
      const double ef = (f.p_C - p).norm() * 1e3;
      e->family_mm += ef;
      e->family_worst_mm = std::max(e->family_worst_mm, ef);
      e->per_step_mm += (s.p_C - p).norm() * 1e3;
      ++e->points;
    }
  }
}

// the family of scanner c against per-step cones over a full scan: the fit converges, loses no point, and adds
// ≤ 0.01 mm mean (the bound) and < 0.5 mm worst
void ExpectFamilyAsGoodAsPerStepCones(const LaserScannerConfig& c) {
  const LaserScannerOptics o = BuildOptics(c);
  const SheetSampling sa{.rays = c.triangulation.fit_rays,
                         .points_per_ray = c.triangulation.fit_points_per_ray,
                         .first_m = c.triangulation.fit_first_m,
                         .spacing_m = c.triangulation.fit_spacing_m};
  ConeFamilyOptions fo;
  fo.sampling = sa;
  const ConeFamily family = FitConeFamily(o.projector, c.scan.step_begin, c.scan.step_end, fo);
  std::printf("family fit: %d iterations, Sampson rms %.3g m, max %.3g m; %s\n", family.iterations, family.rms_m,
              family.max_m, family.message.c_str());
  EXPECT_TRUE(family.converged);
  ErrorSums e;
  // steps between the knots, the scan's ends and both sides of the planar step (γ = 0 near step 0)
  for (double s :
       {-1375.0, -1290.0, -1003.0, -611.0, -250.0, -37.0, -2.0, 1.0, 9.0, 133.0, 480.0, 877.0, 1212.0, 1375.0})
    AccumulateStep(o.projector, family, s, sa, &e);
  ASSERT_GT(e.points, 0);
  const double family_mean = e.family_mm / e.points, per_step_mean = e.per_step_mm / e.points;
  std::printf("mean error: family %.5f mm, per-step cones %.5f mm (extra %.5f mm); family worst %.4f mm\n", family_mean,
              per_step_mean, family_mean - per_step_mean, e.family_worst_mm);
  EXPECT_EQ(e.family_lost, 0);
  EXPECT_LE(family_mean - per_step_mean, 0.01);
  EXPECT_LT(e.family_worst_mm, 0.5);
}

TEST(ConeFamily, TriangulatesWithinTenMicrometresOfPerStepConesOverAFullScan) {
  ExpectFamilyAsGoodAsPerStepCones(LaserScannerConfig{});
}

// a calibrated scanner: the laser port tilted 1.5°, the fan tilted ≈ 0.2° to the mirror axis (as every
// estimate is: quick seed 1's laser came out at roll/pitch 0.17°/−0.15°). The directions' conic then has a
// cross term (the ellipse turned about the port normal); the start without it (before issue 20's lcalacc
// branch) stopped the LM at its 300-iteration cap, in a valley 0.087 mm worse than per-step cones (0.21 mm
// near the planar step); 785 iterations converged to the same valley
TEST(ConeFamily, FitsAFanTiltedToTheMirrorAxisAndATiltedPort) {
  LaserScannerConfig c;  // quick seed 1's truth (studies' TruthScanner), the fan tilted as its estimate
  c.mirror.step_deg = 0.0080007;
  c.mirror.surface_offset_m = 0.00248;
  c.mirror.X_CM = {.translation_m = {0.2, -0.00228, -0.00172}, .rpy_deg = {37.968, -0.785, 90.226}};
  c.laser.X_CL.translation_m = {0.24933, 0.00053, 0.00103};
  c.laser.X_CL.rpy_deg += Eigen::Vector3d(0.17, -0.15, 0.0);
  c.laser_port.normal = Eigen::Vector3d(-0.2789, 0.0245, 0.9600).normalized();
  c.laser_port.inner_offset_m = -0.0229;
  ExpectFamilyAsGoodAsPerStepCones(c);
}

TEST(ConeFamily, AFullScanModelComesFromTheCoefficientsWithoutAFit) {
  const LaserScannerConfig c;
  const LaserScannerOptics o = BuildOptics(c);
  ConeFamilyOptions fo;
  fo.knots = 13;
  fo.degree = 6;
  fo.max_iterations = 30;
  const ConeFamily family = FitConeFamily(o.projector, c.scan.step_begin, c.scan.step_end, fo);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<StepSheet> sheets = ConeFamilySheets(family, o.projector, c.scan.step_begin, c.scan.step_end);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("full-scan model from the family: %zu steps in %.2f ms (a figure, not a check)\n", sheets.size(), ms);
  ASSERT_EQ(sheets.size(), 2751u);
  int planar = 0;
  for (const StepSheet& sh : sheets) {
    // each sheet's mirror is the step's, and the cone's axis stays near the port normal (the refracted
    // directions' exact cone axis, docs/laser.md §3)
    EXPECT_NEAR((sh.mirror.plane.normal - o.projector.Mirror(sh.step).plane.normal).norm(), 0.0, 1e-15);
    if (!sh.fit.cone_valid) {
      ++planar;
      continue;
    }
    EXPECT_GT(sh.fit.cone.X_CQ.linear().col(2).dot(o.projector.port().geometry().normal), std::cos(0.35));
    EXPECT_GT(sh.fit.cone.beta_end_rad, sh.fit.cone.beta_begin_rad);
  }
  EXPECT_LE(planar, 1);
}

// the family in the scanner description: the coefficients written and read back give bit-identical
// sheets; a description whose family does not cover the scan, or has the wrong count, is refused
TEST(ConeFamily, TheDescriptionCarriesTheFamily) {
  LaserScannerConfig c;
  c.scan.step_begin = -200;
  c.scan.step_end = 200;
  const LaserScannerOptics o = BuildOptics(c);
  ConeFamilyOptions fo;
  fo.knots = 7;
  fo.degree = 4;
  fo.max_iterations = 20;
  const ConeFamily family = FitConeFamily(o.projector, c.scan.step_begin, c.scan.step_end, fo);
  c.triangulation.cone_family = ToConeFamilyConfig(family);
  EXPECT_NO_THROW(c.Validate());
  EXPECT_EQ(c.triangulation.cone_family->coefficients.size(), 50u);
  const ConeFamily back = FromConeFamilyConfig(*c.triangulation.cone_family, c.laser_port.normal);
  for (int s : {-200, -37, 0, 111, 200}) {
    const StepSheet a = ConeFamilySheet(family, o.projector, s), b = ConeFamilySheet(back, o.projector, s);
    ASSERT_EQ(a.fit.cone_valid, b.fit.cone_valid);
    EXPECT_EQ(a.fit.cone.a, b.fit.cone.a);
    EXPECT_EQ(a.fit.cone.b, b.fit.cone.b);
    EXPECT_EQ((a.fit.cone.X_CQ.matrix() - b.fit.cone.X_CQ.matrix()).norm(), 0.0);
  }
  LaserScannerConfig wide;  // beyond the fitted steps
  wide.scan = c.scan;
  wide.scan.step_end = 300;
  wide.triangulation.cone_family = ToConeFamilyConfig(family);
  EXPECT_THROW(wide.Validate(), sim::InputError);
  ConeFamilyConfig short_family = ToConeFamilyConfig(family);
  short_family.coefficients.resize(49);
  LaserScannerConfig cut;
  cut.scan = c.scan;
  cut.triangulation.cone_family = short_family;
  EXPECT_THROW(cut.Validate(), sim::InputError);
}

}  // namespace
}  // namespace seatwin::optics
