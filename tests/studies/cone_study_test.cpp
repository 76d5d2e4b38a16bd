// The cone-limit study's physics: why the elliptical cone is not exact behind a flat port, and the exact
// distance it is measured with (docs/laser.md §3–4).
#include <gtest/gtest.h>

#include <cmath>

#include "optics/sheet_surfaces.h"
#include "studies/cone_study.h"

namespace seatwin::studies {
namespace {

using namespace seatwin::optics;

constexpr double kDeg = M_PI / 180.0;

TEST(ConeDistance, ExactDistanceMatchesTheCircularConeClosedForm) {
  // right circular cone of half-angle φ (a = b = tan φ), tilted and moved: for a point at cylindrical
  // (r, z) the distance to the surface is |r cos φ − z sin φ| when the foot is on h ≥ 0, else |p − apex|
  EllipticalCone cone;
  const double phi = 25.0 * kDeg;
  cone.a = cone.b = std::tan(phi);
  cone.X_CQ.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  cone.X_CQ.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  for (double r : {0.0, 0.05, 0.2, 0.6})
    for (double z : {-0.3, -0.01, 0.02, 0.4, 1.0})
      for (double psi : {0.3, 2.0, 4.0}) {
        const Eigen::Vector3d q(r * std::cos(psi), r * std::sin(psi), z);
        const double along = r * std::sin(phi) + z * std::cos(phi);  // foot position along the generatrix
        const double expected = along >= 0.0 ? std::abs(r * std::cos(phi) - z * std::sin(phi)) : q.norm();
        EXPECT_NEAR(ConeGeometricDistance(cone, cone.X_CQ * q), expected, 1e-12) << r << " " << z;
      }
}

TEST(ConeDistance, SampsonAgreesWithTheExactDistanceNearAnEllipticalCone) {
  EllipticalCone cone;
  cone.a = 1.1;
  cone.b = 0.3;
  for (double beta : {1.2, 1.6, 1.9})
    for (double h : {0.1, 0.5})
      for (double off : {1e-7, 1e-4}) {
        const Eigen::Vector3d on(cone.a * h * std::cos(beta), cone.b * h * std::sin(beta), h);
        // off the surface along its normal
        const Eigen::Vector3d grad(2.0 * on.x() / (cone.a * cone.a), 2.0 * on.y() / (cone.b * cone.b), -2.0 * on.z());
        const Eigen::Vector3d p = on + off * grad.normalized();
        EXPECT_NEAR(ConeGeometricDistance(cone, p), off, 1e-6 * off + 1e-15);
        EXPECT_NEAR(std::abs(ConeDistance(cone, p)), off, 1e-2 * off);
      }
}

struct Sheet {
  SheetSamples samples;
  Eigen::Vector3d S, n;
};

Sheet SheetAt(const LaserScannerConfig& c, double gamma_deg) {
  const LaserScannerOptics o = BuildOptics(c);
  const double step = StepForIncidence(o.projector, gamma_deg * kDeg);
  Sheet s;
  s.samples = SampleSheet(o.projector, step, {.rays = 35, .points_per_ray = 5, .first_m = 0.1, .spacing_m = 0.1});
  const MirrorAtStep m = o.projector.Mirror(step);
  const Eigen::Vector3d L = o.projector.X_CL().translation();
  s.S = L - 2.0 * m.plane.SignedDistance(L) * m.plane.normal;
  s.n = o.projector.port().geometry().normal;
  return s;
}

TEST(ConeLimit, EveryRefractedRayCrossesThePortNormalThroughTheVirtualSource) {
  const Sheet s = SheetAt(LaserScannerConfig{}, 15.0);
  ASSERT_EQ(s.samples.invalid_rays, 0);
  double z_lo = 1e9, z_hi = -1e9;
  for (const Ray3& r : s.samples.rays) {
    double z = 0.0;
    EXPECT_LT(LineLineDistance({s.S, s.n}, r, &z), 1e-12);
    z_lo = std::min(z_lo, z);
    z_hi = std::max(z_hi, z);
  }
  // ... at different heights: the rays are not concurrent (millimetres of spread for a 55° fan)
  EXPECT_GT(z_hi - z_lo, 1e-3);
}

TEST(ConeLimit, TheSameDirectionsFromOnePointLieOnACone) {
  const Sheet s = SheetAt(LaserScannerConfig{}, 20.0);
  std::vector<Ray3> rays = s.samples.rays;
  std::vector<Eigen::Vector3d> points;
  for (Ray3& r : rays) {
    r.origin = s.samples.rays[17].origin;
    for (int k = 0; k < 5; ++k) points.push_back(r.At(0.1 + 0.1 * k));
  }
  SheetFitOptions fo;
  fo.axis_hint = s.n;
  const SheetFit concurrent = FitSheet(points, rays, fo);
  const SheetFit real = FitSheet(s.samples.points, s.samples.rays, fo);
  ASSERT_TRUE(concurrent.cone_valid && real.cone_valid);
  double worst = 0.0;
  for (const auto& p : points) worst = std::max(worst, ConeGeometricDistance(concurrent.cone, p));
  EXPECT_LT(worst, 1e-12);  // exact up to rounding, while the plane is millimetres off
  EXPECT_GT(concurrent.plane_max_m, 1e-3);
  EXPECT_GT(real.cone_max_m, 1e-5);  // the real, non-concurrent rays: tens of micrometres
}

TEST(ConeLimit, ConeErrorGrowsWithIncidenceAndSourceDistanceAsTheLawSays) {
  // worst ≈ κ·Δz·sin γ with one κ: linear in sin γ at fixed geometry, and ∝ Δz (∝ D) at fixed γ
  ConeStudyOptions opt;
  opt.a_gamma_max_deg = 20.0;
  opt.a_gamma_step_deg = 10.0;
  opt.fit_max_iterations = 3000;
  opt.b_gamma_count = 0;
  opt.c_aperture_min_deg = 1.0;  // (c) off
  opt.c_aperture_max_deg = 0.0;
  opt.d_thickness_m.clear();
  opt.d_glass_index.clear();
  opt.d_water_index.clear();
  opt.d_port_gap_m = {0.01, 0.1};
  const ConeStudy st = RunConeStudy(LaserScannerConfig{}, opt);
  ASSERT_EQ(st.a.size(), 3u);
  EXPECT_LT(st.a[0].cone_worst_mm, 1e-9);  // γ = 0: planar, exact
  const StudyFit &g10 = st.a[1], &g20 = st.a[2];
  EXPECT_TRUE(g10.cone_converged && g20.cone_converged);
  EXPECT_LT(g20.cone_worst_mm, 0.05 * g20.plane_worst_mm);
  // twice the incidence, twice the error (sin 20°/sin 10° = 1.97, and Δz grows by 4 %): it does grow
  EXPECT_NEAR(g20.cone_worst_mm / g10.cone_worst_mm,
              std::sin(20.0 * kDeg) * g20.apex_spread_mm / (std::sin(10.0 * kDeg) * g10.apex_spread_mm), 0.02);
  EXPECT_NEAR(g10.law_coefficient, g20.law_coefficient, 0.01 * g20.law_coefficient);
  ASSERT_EQ(st.d_port_gap.size(), 2u);
  const StudyFit &near = st.d_port_gap[0], &far = st.d_port_gap[1];
  EXPECT_GT(far.apex_spread_mm, 2.0 * near.apex_spread_mm);
  EXPECT_NEAR(far.cone_worst_mm / near.cone_worst_mm, far.apex_spread_mm / near.apex_spread_mm,
              0.2 * far.apex_spread_mm / near.apex_spread_mm);
  EXPECT_NEAR(far.plane_worst_mm, near.plane_worst_mm, 1e-6);  // the plane's error is the directions' alone
  EXPECT_LT(g20.concurrent_cone_worst_mm, 1e-9);
  // one κ over 1–22°: here the 10° and 20° points (γ = 0 is outside the range), between their own κ, and the
  // law holds at both within 1 %
  EXPECT_EQ(st.law_fit_points, 2);
  EXPECT_GE(st.law_coefficient_fit, std::min(g10.law_coefficient, g20.law_coefficient));
  EXPECT_LE(st.law_coefficient_fit, std::max(g10.law_coefficient, g20.law_coefficient));
  EXPECT_LT(st.law_fit_worst_rel_residual, 0.01);
}

StudyFit LawPoint(double gamma_deg, double spread_mm, double worst_mm) {
  StudyFit f;
  f.gamma_deg = gamma_deg;
  f.apex_spread_mm = spread_mm;
  f.cone_worst_mm = worst_mm;
  return f;
}

TEST(ConeLimit, LawCoefficientFitIsTheLeastSquaresSlopeThroughTheOriginOverItsRange) {
  // points on worst = 0.07·Δz·sin γ for γ = 1…22°, plus points outside [1°, 22°] that must not count
  std::vector<StudyFit> fits{LawPoint(0.0, 6.0, 5.0), LawPoint(0.5, 6.0, 5.0), LawPoint(30.0, 6.0, 5.0)};
  for (int g = 1; g <= 22; ++g)
    fits.push_back(LawPoint(g, 6.0 + 0.01 * g, 0.07 * (6.0 + 0.01 * g) * std::sin(g * kDeg)));
  const LawFit exact = FitLawCoefficient(fits, 1.0, 22.0);
  EXPECT_EQ(exact.points, 22);
  EXPECT_NEAR(exact.kappa, 0.07, 1e-14);
  EXPECT_LT(exact.worst_rel_residual, 1e-12);
  // two points off the law: x = (1, 2), worst = (0.1, 0.1) → κ = (0.1 + 0.2)/(1 + 4) = 0.06,
  // residuals |0.1 − 0.06| / 0.1 = 0.4 and |0.1 − 0.12| / 0.1 = 0.2
  const double s10 = std::sin(10.0 * kDeg);
  const LawFit two = FitLawCoefficient({LawPoint(10.0, 1.0 / s10, 0.1), LawPoint(10.0, 2.0 / s10, 0.1)}, 1.0, 22.0);
  EXPECT_NEAR(two.kappa, 0.06, 1e-15);
  EXPECT_NEAR(two.worst_rel_residual, 0.4, 1e-13);
  EXPECT_EQ(FitLawCoefficient({LawPoint(0.0, 6.0, 1.0)}, 1.0, 22.0).points, 0);
}

}  // namespace
}  // namespace seatwin::studies
