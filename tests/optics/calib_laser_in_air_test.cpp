// Calibration step 2 (optics/calib_laser_in_air.h): Π and C_t_L from stripe points on planes in air. Points
// from the projector's own trace (LaserProjector::Trace) seen through the true camera with pixel noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "optics/calib_laser_in_air.h"
#include "optics/laser_scanner_config.h"
#include "sim/pose.h"

namespace seatwin::optics {
namespace {

struct Data {
  LaserScannerConfig nominal, truth;
  std::vector<InAirLaserPoint> points;
};

// truth: the nominal in-air scanner with realistic errors (ρ +0.5 %, δ +0.5 mm, mirror ±1°, ±3 mm, laser
// ±3 mm and tilted ≈ 1° about x_L, y_L); 5 planes at 0.4–1.0 m, 9 steps, 11 interior points and both ends;
// with `single_plane_steps`, also 2 steps per plane that no other plane sees (as the rendered sets have:
// each plane's steps are those whose stripe stays in its image)
Data MakeData(double noise_px, unsigned seed, bool single_plane_steps = false) {
  Data d;
  d.nominal.in_air = true;
  d.truth = d.nominal;
  d.truth.mirror.step_deg *= 1.005;
  d.truth.mirror.surface_offset_m += 0.0005;
  d.truth.mirror.X_CM.rpy_deg += Eigen::Vector3d(1.0, 0.5, -0.8);
  d.truth.mirror.X_CM.translation_m += Eigen::Vector3d(0.0, -0.003, 0.002);
  d.truth.laser.X_CL.translation_m += Eigen::Vector3d(0.003, 0.002, -0.002);
  const LaserScannerOptics o = BuildOptics(d.truth);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  const std::vector<std::pair<Eigen::Vector3d, double>> planes{{{0.1, 0.05, -1.0}, 0.4},
                                                               {{-0.2, 0.1, -1.0}, 0.55},
                                                               {{0.25, -0.1, -1.0}, 0.7},
                                                               {{0.0, 0.2, -1.0}, 0.85},
                                                               {{-0.1, -0.2, -1.0}, 1.0}};
  const double a0 = o.projector.alpha_begin_rad(), a1 = o.projector.alpha_end_rad();
  for (size_t k = 0; k < planes.size(); ++k) {
    const Eigen::Vector3d normal = planes[k].first.normalized();
    const Plane3 plane{normal, planes[k].second * normal.z()};
    std::vector<double> steps;
    for (int j = 0; j < 9; ++j) steps.push_back(-1200.0 + 300.0 * j);
    if (single_plane_steps)
      for (const double s : {-1150.0 + 100.0 * k, 650.0 + 100.0 * k}) steps.push_back(s);
    for (const double step : steps) {
      const MirrorAtStep m = o.projector.Mirror(step);
      for (int i = -1; i <= 11; ++i) {
        const int end = i < 0 ? -1 : i > 10 ? 1 : 0;
        const double a = end < 0 ? a0 : end > 0 ? a1 : a0 + (a1 - a0) * (0.05 + 0.9 * i / 10.0);
        const LaserRay r = o.projector.Trace(a, m);
        double t = 0.0;
        if (!r.valid || !IntersectPlane(r.water, plane, &t)) continue;
        const CameraProjection p = o.camera.Project(r.water.At(t));
        if (!p.in_image) continue;
        const CameraRay cr = o.camera.PixelToWaterRay(p.uv_px + Eigen::Vector2d(noise(rng), noise(rng)));
        if (!cr.valid || !IntersectPlane(cr.water, plane, &t)) continue;
        d.points.push_back({step, cr.water.At(t), end});
      }
    }
  }
  return d;
}

Eigen::Matrix<double, 13, 1> TrueParameters(const Data& d) {
  const LaserScannerOptics n = BuildOptics(d.nominal), t = BuildOptics(d.truth);
  return InAirLaserParameters(n.projector, t.projector.mirror(), t.projector.X_CL());
}

// the largest difference of the in-air rays (after the mirror and the slab) of two models over steps and
// fan angles: direction (rad) and position where each crosses z = 0.7 m (m)
void RayDifference(const LaserProjector& a, const LaserProjector& b, double* dir_rad, double* pos_m) {
  *dir_rad = *pos_m = 0.0;
  const Plane3 far{Eigen::Vector3d::UnitZ(), 0.7};
  for (double s = -1200.0; s <= 1200.0; s += 300.0)
    for (int i = 0; i <= 8; ++i) {
      // at the same fraction of each model's fan (the fan angle's zero is a gauge)
      const double fa = a.alpha_begin_rad() + (a.alpha_end_rad() - a.alpha_begin_rad()) * i / 8.0;
      const double fb = b.alpha_begin_rad() + (b.alpha_end_rad() - b.alpha_begin_rad()) * i / 8.0;
      const LaserRay ra = a.Trace(fa, s), rb = b.Trace(fb, s);
      ASSERT_TRUE(ra.valid && rb.valid);
      double ta = 0.0, tb = 0.0;
      ASSERT_TRUE(IntersectPlane(ra.water, far, &ta) && IntersectPlane(rb.water, far, &tb));
      *dir_rad = std::max(*dir_rad, (ra.water.dir - rb.water.dir).norm());
      *pos_m = std::max(*pos_m, (ra.water.At(ta) - rb.water.At(tb)).norm());
    }
}

LaserProjector Estimated(const LaserProjector& nominal, const InAirLaserResult& r) {
  return LaserProjector(r.X_CL, r.mirror, nominal.port().geometry(), r.alpha_begin_rad, r.alpha_end_rad);
}

TEST(CalibLaserInAir, RecoversPiAndTheLaserPoseFromNoiseFreePoints) {
  const Data d = MakeData(0.0, 1);
  ASSERT_GE(d.points.size(), 250u);  // of 5 × 9 × 13 (some fall outside the image)
  const LaserProjector nominal = BuildOptics(d.nominal).projector, truth = BuildOptics(d.truth).projector;
  // the priors off: the noise-free optimum is exact
  const InAirLaserResult r = CalibrateLaserInAir(
      nominal, d.points,
      {.delta_prior_sigma_m = 0.0, .mirror_roll_prior_sigma_rad = 0.0, .focal_point_prior_sigma_m = 0.0});
  std::printf("%s\n", r.message.c_str());
  const Eigen::Matrix<double, 13, 1> x = TrueParameters(d);
  EXPECT_NEAR(r.parameters(0), x(0), 1e-8 * x(0));                             // ρ, relative
  for (int i = 1; i < 13; ++i) EXPECT_NEAR(r.parameters(i), x(i), 1e-6) << i;  // m, rad
  EXPECT_NEAR(r.alpha_begin_rad, truth.alpha_begin_rad(), 1e-6);
  EXPECT_NEAR(r.alpha_end_rad, truth.alpha_end_rad(), 1e-6);
  double dir = 0.0, pos = 0.0;
  RayDifference(Estimated(nominal, r), truth, &dir, &pos);
  EXPECT_LT(dir, 1e-6);
  EXPECT_LT(pos, 1e-6);
  RayDifference(nominal, truth, &dir, &pos);
  EXPECT_GT(pos, 0.005);  // the nominal's rays are millimetres off: it did move
}

TEST(CalibLaserInAir, JacobiansMatchCentralDifferences) {
  const Data d = MakeData(0.0, 2);
  const LaserProjector p = BuildOptics(d.nominal).projector;
  Eigen::Matrix<double, 13, 1> x = TrueParameters(d);
  for (size_t k : {size_t{0}, d.points.size() / 2, d.points.size() - 1}) {
    const double alpha = 0.05;
    double e[3], J[39], Ja[3];
    InAirLaserResidual(p, d.points[k], x.data(), alpha, e, J, Ja);
    for (int c = 0; c < 14; ++c) {
      const double h = c == 0 ? 1e-9 : 1e-6;
      Eigen::Matrix<double, 13, 1> a = x, b = x;
      double aa = alpha, ab = alpha, ea[3], eb[3];
      if (c < 13) {
        a(c) += h;
        b(c) -= h;
      } else {
        aa += h;
        ab -= h;
      }
      InAirLaserResidual(p, d.points[k], a.data(), aa, ea);
      InAirLaserResidual(p, d.points[k], b.data(), ab, eb);
      for (int row = 0; row < 3; ++row) {
        const double numeric = (ea[row] - eb[row]) / (2.0 * h);
        const double analytic = c < 13 ? J[row * 13 + c] : Ja[row];
        EXPECT_NEAR(analytic, numeric, 1e-6 * (1.0 + std::abs(numeric))) << k << " " << c << " " << row;
      }
    }
  }
}

// the closed form (C1)–(C5) from noise-free points: ρ, the axis and the fan plane much nearer the truth than
// the nominal is (they are exact only for δ = 0 and a fan plane through the axis: the refinement ends it)
TEST(CalibLaserInAir, ClosedFormStartIsNearTheTruth) {
  const Data d = MakeData(0.0, 1);
  const LaserProjector nominal = BuildOptics(d.nominal).projector, truth = BuildOptics(d.truth).projector;
  const InAirLaserStart s = InAirLaserClosedForm(nominal, d.points);
  ASSERT_TRUE(s.ok);
  const auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::min(1.0, a.dot(b)));
  };
  const double rho = truth.mirror().step_rad;
  EXPECT_LT(std::abs(s.mirror.step_rad - rho), 0.02 * std::abs(nominal.mirror().step_rad - rho));
  const Eigen::Vector3d axis = truth.mirror().X_CM.linear().col(0), fan = truth.X_CL().linear().col(2);
  EXPECT_LT(angle(s.mirror.X_CM.linear().col(0), axis), 1e-4);  // rad; the nominal is 0.015 off
  EXPECT_GT(angle(nominal.mirror().X_CM.linear().col(0), axis), 0.01);
  // the fan plane's tilt to the axis (its turn about the axis is the mirror roll's gauge)
  const double tilt_true = std::asin(axis.dot(fan));
  std::printf("fan tilt to the axis: true %.3e, closed form %.3e, nominal %.3e rad\n", tilt_true,
              std::asin(s.mirror.X_CM.linear().col(0).dot(s.X_CL.linear().col(2))),
              std::asin(nominal.mirror().X_CM.linear().col(0).dot(nominal.X_CL().linear().col(2))));
  EXPECT_NEAR(std::asin(s.mirror.X_CM.linear().col(0).dot(s.X_CL.linear().col(2))), tilt_true, 1e-4);
  // the refinement (with its priors) reaches the same optimum from it as from the nominal (with the priors the
  // nominal start converges too: the drift was never the start's)
  const InAirLaserResult r = CalibrateLaserInAir(nominal, d.points);
  const InAirLaserResult r_nominal = CalibrateLaserInAir(nominal, d.points, {.closed_form_start = false});
  std::printf("iterations from the closed form %d, from the nominal %d\n", r.iterations, r_nominal.iterations);
  EXPECT_TRUE(r.closed_form_ok);
  for (int i = 0; i < 13; ++i) EXPECT_NEAR(r.parameters(i), r_nominal.parameters(i), i == 0 ? 1e-12 : 1e-7) << i;
}

// a step seen on one plane only is a line in that plane, not a sheet: (C1) must not fit a plane to it. With
// 1 px noise (the rendered quick set's 0.45 px at f = 950 px is ≈ 0.9 px of this 1900 px camera) such a
// line's squared width over length passes the old bound 1e-6 (its plane was then the projection plane: the
// start put the mirror axis 0.49 m off and the refinement ended at 13.5 mm rms, as at quick seeds 2 and 4 of
// issue 20); now the start is as good as without those steps and the refinement from it converges
TEST(CalibLaserInAir, ClosedFormIgnoresStepsSeenOnOnePlane) {
  const Data d = MakeData(1.0, 3, true), plain = MakeData(1.0, 3, false);
  ASSERT_GT(d.points.size(), plain.points.size() + 40);
  const LaserProjector nominal = BuildOptics(d.nominal).projector;
  const InAirLaserStart s = InAirLaserClosedForm(nominal, d.points);
  ASSERT_TRUE(s.ok);
  const Eigen::Matrix<double, 13, 1> p = InAirLaserParameters(nominal, s.mirror, s.X_CL), t = TrueParameters(d);
  std::printf("closed form: axis position (a, b) off by %.2f, %.2f mm; mirror tilt off by %.2e, %.2e rad\n",
              (p(5) - t(5)) * 1e3, (p(6) - t(6)) * 1e3, p(3) - t(3), p(4) - t(4));
  EXPECT_LT(std::abs(p(5) - t(5)), 0.02);  // m (measured 1.5, 9.0 mm: (C4)'s δ-sized bias)
  EXPECT_LT(std::abs(p(6) - t(6)), 0.02);
  EXPECT_LT(std::abs(p(3) - t(3)), 0.003);  // rad; the nominal is ≈ 0.015 off
  EXPECT_LT(std::abs(p(4) - t(4)), 0.003);
  const InAirLaserResult r = CalibrateLaserInAir(nominal, d.points, {.covariance = false});
  EXPECT_TRUE(r.closed_form_ok);
  EXPECT_LT(r.rms_m, 1e-3);  // the points' noise (0.35 mm), not a diverged fit's centimetres
  EXPECT_NEAR(r.parameters(0), t(0), 1e-3 * t(0));
}

// with 0.3 px noise over 8 seeds (before issue 20's fix: decimetres off, reporting σ of millimetres): every
// parameter within 3σ of the truth (σ from BlockCovariance), and for the parameters the data determine (ρ,
// the axis direction and position, the fan tilt about x_L) the scatter over the seeds agrees with σ; the
// prior-held ones (δ, the roll, the focal point in its fan plane, the laser's turn about the axis) keep
// their prior's σ (their scatter is far smaller: the data do not move them)
TEST(CalibLaserInAir, EstimatesWithinThreeSigmaOfTheTruthWithNoise) {
  const Data exact = MakeData(0.0, 1);
  const LaserProjector nominal = BuildOptics(exact.nominal).projector;
  const Eigen::Matrix<double, 13, 1> truth = TrueParameters(exact);
  const std::vector<unsigned> seeds{3, 4, 5, 6, 7, 8, 9, 10};
  Eigen::Matrix<double, 13, 1> sum = Eigen::Matrix<double, 13, 1>::Zero(), sum2 = sum, sigma = sum;
  for (unsigned seed : seeds) {
    const Data d = MakeData(0.3, seed);
    const InAirLaserResult r = CalibrateLaserInAir(nominal, d.points);
    ASSERT_TRUE(r.covariance_ok && r.converged && r.closed_form_ok) << r.message;
    EXPECT_LT(r.iterations, 100);
    const Eigen::Matrix<double, 13, 1> err = r.parameters - truth;
    for (int i = 0; i < 12; ++i) {  // 12: the gauge, held
      const double sig = std::sqrt(r.covariance(i, i));
      EXPECT_LT(std::abs(err(i)), 3.0 * sig) << "seed " << seed << " parameter " << i << " σ " << sig;
    }
    sum += err;
    sum2 += err.cwiseProduct(err);
    sigma += r.covariance.diagonal().cwiseSqrt();
    std::printf("seed %u: ρ error %.2e (σ %.2e) rad, axis position error %.2e, %.2e (σ %.2e, %.2e) m; σ̂ %.2e m\n", seed,
                err(0), std::sqrt(r.covariance(0, 0)), err(5), err(6), std::sqrt(r.covariance(5, 5)),
                std::sqrt(r.covariance(6, 6)), r.sigma_hat_m);
  }
  const double n = static_cast<double>(seeds.size());
  for (int i : {0, 3, 4, 5, 6, 10}) {
    const double sd = std::sqrt((sum2(i) - sum(i) * sum(i) / n) / (n - 1.0)), mean_sigma = sigma(i) / n;
    std::printf("parameter %d: scatter over seeds %.2e, mean σ %.2e, ratio %.2f\n", i, sd, mean_sigma, sd / mean_sigma);
    EXPECT_GT(sd / mean_sigma, 0.5) << i;  // 8 seeds: the sample σ is within ±27 % (1σ)
    EXPECT_LT(sd / mean_sigma, 2.0) << i;
  }
}

}  // namespace
}  // namespace seatwin::optics
