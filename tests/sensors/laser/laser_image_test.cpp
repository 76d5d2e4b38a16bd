// Image formation, stripe detection and the rendered tank-wall scan (cf. Palomer Fig 7.8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "analytic_scene.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_io.h"
#include "sensors/laser/laser_scan.h"

namespace seatwin::sensors::laser {
namespace {

LaserImage Row(double centre, double sigma, double peak, double background) {
  LaserImage img;
  img.width = 64;
  img.height = 1;
  for (int x = 0; x < 64; ++x)
    img.dn.push_back(static_cast<float>(background + peak * std::exp(-0.5 * std::pow((x - centre) / sigma, 2))));
  return img;
}

TEST(StripeDetection, SubPixelDetectorsAgainstAnExactGaussian) {
  double worst_g = 0.0, worst_c = 0.0, worst_b = 0.0;
  for (double centre = 30.0; centre < 31.0; centre += 0.05) {
    const LaserImage img = Row(centre, 1.2, 1000.0, 20.0);
    const RowPeak g = DetectRowPeak(img, 0, PeakDetector::kGaussian3, 50.0);
    const RowPeak c = DetectRowPeak(img, 0, PeakDetector::kCentreOfMass, 50.0);
    const RowPeak b = DetectRowPeak(img, 0, PeakDetector::kBlaisRioux, 50.0);
    ASSERT_TRUE(g.valid && c.valid && b.valid);
    worst_g = std::max(worst_g, std::abs(g.column_px - centre));
    worst_c = std::max(worst_c, std::abs(c.column_px - centre));
    worst_b = std::max(worst_b, std::abs(b.column_px - centre));
  }
  EXPECT_LT(worst_g, 1e-4);  // exact for a sampled Gaussian (up to float storage)
  EXPECT_LT(worst_c, 0.05);
  EXPECT_LT(worst_b, 0.05);
  EXPECT_GT(worst_c, 1e-4);  // the truncated window biases the centre of mass
  // below the threshold nothing is detected
  EXPECT_FALSE(DetectRowPeak(Row(30.0, 1.2, 30.0, 20.0), 0, PeakDetector::kGaussian3, 50.0).valid);
}

optics::LaserScannerConfig Quiet() {
  optics::LaserScannerConfig c;
  c.imaging.noise = false;
  c.imaging.ambient_e = 0.0;
  c.water.backscatter_samples = 0;
  return c;
}

double Sum(const LaserImage& img) {
  double s = 0.0;
  for (float v : img.dn) s += v;
  return s;
}

// the closed form of (5.3) for a plane z = 1 in front of the scanner, from the generating chain (optics::Trace, the
// plane hit, the camera's forward projection) and not the renderer: E·ℓ·w_s = (P/N)e^{−cR_L} cancels the ray
// tube, so each visible ray gives ρ(P/N)/π·cos θ_v·k_e/R_c²·e^{−c(R_L + R_c)} electrons
struct PlaneClosedForm {
  double sum_w = 0.0, sum_w_att = 0.0;  // Σ cos θ_v/R_c² and Σ cos θ_v/R_c²·e^{−c(R_L + R_c)}
};

PlaneClosedForm ClosedFormOnPlane(const optics::LaserScannerConfig& c, const optics::LaserScannerOptics& o,
                                  double atten) {
  PlaneClosedForm out;
  const int N = c.laser.rays_per_line;
  const optics::MirrorAtStep m = o.projector.Mirror(0.0);
  const double a0 = o.projector.alpha_begin_rad(), a1 = o.projector.alpha_end_rad();
  for (int i = 0; i < N; ++i) {
    const optics::LaserRay r = o.projector.Trace(a0 + (a1 - a0) * (i + 0.5) / N, m);
    double t = 0.0;
    if (!r.valid || !optics::IntersectPlane(r.water, {Eigen::Vector3d::UnitZ(), 1.0}, &t)) continue;
    const Eigen::Vector3d p = r.water.At(t);
    const optics::CameraProjection pr = o.camera.Project(p);
    if (!pr.in_image) continue;
    const double R_c = (p - pr.outer_point).norm();
    const double w = std::abs((pr.outer_point - p).z()) / R_c / (R_c * R_c);
    out.sum_w += w;
    out.sum_w_att += w * std::exp(-atten * (t + R_c));
  }
  return out;
}

TEST(ImageFormation, LambertianAndBeerLambertScaling) {
  optics::LaserScannerConfig c = Quiet();
  c.imaging.full_well_e = 1e12;  // no clipping
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 1.0);
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  scene.mutable_scene().materials[0].reflectance = 0.25;
  c.water.attenuation_c_per_m = 0.0;
  const StepImage a = RenderStep(c, o, scene, X_WC, 0.0, 1, 0);
  scene.mutable_scene().materials[0].reflectance = 0.5;
  const StepImage b = RenderStep(c, o, scene, X_WC, 0.0, 1, 0);
  EXPECT_GT(a.stats.in_image, 500);
  EXPECT_NEAR(Sum(b.image) / Sum(a.image), 2.0, 1e-9);
  // the absolute signal against the closed form (5.3): DN = gain·ρ(P/N)/π·k_e·Σ cos θ_v/R_c²
  const PlaneClosedForm cf = ClosedFormOnPlane(c, o, 0.4);
  const optics::ImagingConfig& im = c.imaging;
  const optics::PinholeIntrinsics& K = o.camera.pinhole().intrinsics();
  const double photon_j = 6.62607015e-34 * 299792458.0 / (im.wavelength_nm * 1e-9);
  const double k_e = im.pixel_etendue_m2_sr * K.fx_px * K.fy_px * im.exposure_s * im.quantum_efficiency / photon_j;
  const double gain = (std::pow(2.0, im.adc_bits) - 1.0) / im.full_well_e;
  const double expected_dn = gain * 0.5 * c.laser.power_w / c.laser.rays_per_line / M_PI * k_e * cf.sum_w;
  const double abs_err = std::abs(Sum(b.image) / expected_dn - 1.0);
  // Beer–Lambert on both legs: the ratio of the attenuated to the clear image
  c.water.attenuation_c_per_m = 0.4;
  const StepImage att = RenderStep(c, o, scene, X_WC, 0.0, 1, 0);
  const double ratio = Sum(att.image) / Sum(b.image);
  const double ratio_err = std::abs(ratio / (cf.sum_w_att / cf.sum_w) - 1.0);
  // achieved: 6.2e-4 (the Gaussian tails cut at the image border) and 7.9e-6; bounds at 2×
  EXPECT_LT(abs_err, 1.3e-3);
  EXPECT_LT(ratio_err, 1.6e-5);
}

TEST(ImageFormation, OcclusionRemovesTheShadowedStripe) {
  const optics::LaserScannerConfig c = Quiet();
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 1.0);
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const StepImage free = RenderStep(c, o, scene, Eigen::Isometry3d::Identity(), 0.0, 1, 0);
  // a ball between the wall and the camera, off the laser sheet: it hides part of the stripe
  const int row = 600;
  const Eigen::Vector3d p = free.truth.point_W[row];
  ASSERT_TRUE(std::isfinite(free.truth.column_px[row]));
  scene.AddSphere(0.5 * p + Eigen::Vector3d(-0.01, 0.0, 0.0), 0.03);
  const StepImage hidden = RenderStep(c, o, scene, Eigen::Isometry3d::Identity(), 0.0, 1, 0);
  EXPECT_GT(hidden.stats.occluded, 10);
  EXPECT_FALSE(std::isfinite(hidden.truth.column_px[row]) && hidden.truth.object_id[row] == 0);
}

TEST(ImageFormation, NoiseIsReproducibleAndSeedDependent) {
  optics::LaserScannerConfig c;
  c.laser.rays_per_line = 256;
  c.camera.width_px = 320;
  c.camera.height_px = 200;
  c.camera.cx_px = 159.5;
  c.camera.cy_px = 99.5;
  c.camera.fx_px = c.camera.fy_px = 320.0;
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 1.0);
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const StepImage a = RenderStep(c, o, scene, Eigen::Isometry3d::Identity(), 0.0, 7, 3);
  const StepImage b = RenderStep(c, o, scene, Eigen::Isometry3d::Identity(), 0.0, 7, 3);
  const StepImage d = RenderStep(c, o, scene, Eigen::Isometry3d::Identity(), 0.0, 8, 3);
  EXPECT_EQ(a.image.dn, b.image.dn);
  EXPECT_NE(a.image.dn, d.image.dn);
  // ADC: integer DN within the 12-bit range
  for (float v : a.image.dn) {
    ASSERT_EQ(v, std::round(v));
    ASSERT_LE(v, 4095.0f);
  }
}

TEST(ImageFormation, ShotAndReadNoiseStatistics) {
  optics::LaserScannerConfig c;
  c.laser.power_w = 0.0;
  c.water.backscatter_samples = 0;
  c.imaging.ambient_e = 400.0;
  c.camera.width_px = 400;
  c.camera.height_px = 300;
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 1.0);
  const StepImage img = RenderStep(c, optics::BuildOptics(c), scene, Eigen::Isometry3d::Identity(), 0.0, 3, 0);
  double m = 0.0, m2 = 0.0;
  for (float v : img.image.dn) {
    m += v;
    m2 += double(v) * v;
  }
  const double n = img.image.dn.size();
  m /= n;
  const double var = m2 / n - m * m;
  // poisson(400 e) + N(0, 5 e), then DN = e·4095/20000 rounded (+1/12 DN² quantisation)
  const double gain = 4095.0 / 20000.0;
  EXPECT_NEAR(m, 400.0 * gain, 0.01 * 400.0 * gain);
  EXPECT_NEAR(var, (400.0 + 25.0) * gain * gain + 1.0 / 12.0, 0.03 * var);
}

// the PNG is for a person: with the old linear [0, 4095] map the brightest stripe pixel of a 2.5 m wall is 26/255
// and the background 0/255; tone-mapped, the stripe is white and the ambient background visible
TEST(ImageFiles, PngToneMapShowsStripeAndBackground) {
  const optics::LaserScannerConfig c;
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 2.5);
  const StepImage img = RenderStep(c, optics::BuildOptics(c), scene, Eigen::Isometry3d::Identity(), 0.0, 1, 0);
  const float max_dn = *std::max_element(img.image.dn.begin(), img.image.dn.end());
  std::vector<float> sorted = img.image.dn;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  EXPECT_LT(max_dn / 4095.0f * 255.0f, 40.0f);                    // what the linear map showed: a dim stripe
  EXPECT_LT(sorted[sorted.size() / 2] / 4095.0f * 255.0f, 0.5f);  // on a black background
  const std::vector<float> tone = DisplayTone(img.image, 4095.0f);
  sorted = tone;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const float median = sorted[sorted.size() / 2];
  EXPECT_FLOAT_EQ(*std::max_element(tone.begin(), tone.end()), 1.0f);
  EXPECT_GT(median * 255.0f, 20.0f);   // the background is seen
  EXPECT_LT(median * 255.0f, 128.0f);  // and darker than the stripe's half
  const std::string stem = (std::filesystem::temp_directory_path() / "seatwin_laser_tone").string();
  WriteLaserImage(stem, img.image, 4095.0f);
  EXPECT_GT(std::filesystem::file_size(stem + ".png"), 1000u);
  EXPECT_GT(std::filesystem::file_size(stem + ".exr"), 1000u);
  std::filesystem::remove(stem + ".png");
  std::filesystem::remove(stem + ".exr");
}

// the flat tank wall of Fig 7.8, scanned without noise and triangulated with cones and with planes
TEST(Scan, TankWallConesOnTheWallPlanesBent) {
  optics::LaserScannerConfig c;
  c.imaging.noise = false;
  c.water.backscatter_samples = 0;  // the light curtain is deterministic but not on the wall
  c.scan.step_begin = -1300;
  c.scan.step_end = 1300;
  c.scan.step_stride = 260;
  testing::AnalyticScene scene;
  const double wall_z = 1.0;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), wall_z);
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const std::vector<optics::StepSheet> sheets = CalibrateScan(c, o);
  auto still = [](double) { return Eigen::Isometry3d::Identity(); };
  ScanOptions options;
  options.keep_images = 1;
  const ScanResult cone = RunScan(c, o, sheets, scene, still, options);
  ASSERT_GT(cone.points.size(), 10000u);
  double cone_worst = 0.0, cone_edge = 0.0, plane_edge = 0.0, det = 0.0;
  int edge = 0, untrue = 0;
  for (const ScanPoint& p : cone.points) {
    if (!std::isfinite(p.column_error_px)) {
      ++untrue;
      continue;
    }
    cone_worst = std::max(cone_worst, std::abs(p.p_W.z() - wall_z));
    det = std::max(det, std::abs(p.column_error_px));
    if (std::abs(p.uv_px.y() - 599.5) > 450.0) {
      const optics::Triangulation pl = TriangulatePixel(o, sheets[p.line], p.uv_px, "plane");
      ASSERT_TRUE(pl.valid);
      cone_edge += std::abs(p.p_W.z() - wall_z);
      plane_edge += std::abs(pl.p_C.z() - wall_z);
      ++edge;
    }
  }
  ASSERT_GT(edge, 500);
  cone_edge /= edge;
  plane_edge /= edge;
  RecordProperty("cone_worst_mm", std::to_string(cone_worst * 1e3));
  RecordProperty("cone_edge_mean_mm", std::to_string(cone_edge * 1e3));
  RecordProperty("plane_edge_mean_mm", std::to_string(plane_edge * 1e3));
  EXPECT_LT(cone_worst, 0.1e-3) << "detection worst " << det << " px";
  EXPECT_LT(untrue, static_cast<int>(cone.points.size() / 200));  // detections past the stripe ends
  EXPECT_GT(plane_edge, 10.0 * cone_edge) << "plane " << plane_edge * 1e3 << " mm, cone " << cone_edge * 1e3;
  // the PLY holds every point
  const std::string ply = (std::filesystem::temp_directory_path() / "seatwin_laser_test.ply").string();
  EXPECT_EQ(WriteScanPly(ply, cone), "");
  EXPECT_GT(std::filesystem::file_size(ply), cone.points.size() * 90);
  std::filesystem::remove(ply);
}

TEST(Scan, CompensationRemovesTheMotionDistortion) {
  optics::LaserScannerConfig c;
  c.imaging.noise = false;
  c.scan.step_begin = -1000;
  c.scan.step_end = 1000;
  c.scan.step_stride = 500;
  c.scan.camera_rate_hz = 10.0;
  c.camera.width_px = 640;
  c.camera.height_px = 400;
  c.camera.cx_px = 319.5;
  c.camera.cy_px = 199.5;
  c.camera.fx_px = c.camera.fy_px = 633.0;
  c.laser.rays_per_line = 700;
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 1.0);
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const std::vector<optics::StepSheet> sheets = CalibrateScan(c, o);
  // mean distance of the scan's points to the lit points
  auto mean_error = [&](double speed_m_s, bool compensate) {
    // the platform moves across the stripes and towards the wall, and turns about y_C
    const Eigen::Vector3d v = speed_m_s * Eigen::Vector3d(1.0, 0.0, 0.5).normalized();
    const double turn_rad_s = 0.5 * speed_m_s;
    auto X_WC_at = [&](double t) {
      return Eigen::Isometry3d(Eigen::Translation3d(v * t) *
                               Eigen::AngleAxisd(turn_rad_s * t, Eigen::Vector3d::UnitY()));
    };
    ScanOptions opt;
    opt.compensate_motion = compensate;
    double sum = 0.0;
    int n = 0;
    for (const ScanPoint& p : RunScan(c, o, sheets, scene, X_WC_at, opt).points)
      if (std::isfinite(p.column_error_px)) {
        sum += (p.p_W - p.truth_W).norm();
        ++n;
      }
    EXPECT_GT(n, 1000);
    return sum / std::max(n, 1);
  };
  const double still = mean_error(0.0, false);
  EXPECT_LT(still, 0.1e-3);
  double raw_at[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    const double speed = i == 0 ? 0.05 : 0.2;
    const double raw = mean_error(speed, false), comp = mean_error(speed, true);
    // with compensation: the static error (the moving camera sees the wall from other places: within
    // 15 %); without: the platform's displacement during the scan
    EXPECT_NEAR(comp, still, 0.15 * still) << speed;
    EXPECT_GT(raw, 100.0 * still) << speed;
    raw_at[i] = raw;
  }
  // the distortion grows in proportion to the speed (4× the speed, 4× the error)
  EXPECT_NEAR(raw_at[1] / raw_at[0], 4.0, 0.4);
}

// docs/laser.md (5.7) against its closed form: the readout's DN over 2·10⁵ pixels has mean g·E[e] and variance
// g²·(laser_e²/M + E[e] + read_noise_e²) + 1/12 (speckle Gamma(M, 1/M), Poisson shot noise, read noise, then the
// ADC's rounding), g = (2¹² − 1)/full_well; for M = 8 (the default) and M = 20 (more looks than one product of
// uniforms holds), at a dim and a bright laser pixel. Tolerances 4 standard errors of the sample moments (the
// variance's from the fourth moment, Gamma's excess kurtosis 6/M): a speckle of M − 1 looks is 12–14 % off.
TEST(LaserReadout, MomentsAreSpeckleShotReadNoiseAndTheAdc) {
  for (const int looks : {8, 20})
    for (const double laser_e : {400.0, 4000.0}) {
      optics::ImagingConfig im;
      im.speckle_looks = looks;
      const double curtain_e = 25.0, gain = 4095.0 / im.full_well_e;
      const double mean_e = laser_e + curtain_e + im.ambient_e;
      const double var_e = laser_e * laser_e / looks + mean_e + im.read_noise_e * im.read_noise_e;
      const int n = 200000;
      double sum = 0.0, sum2 = 0.0;
      for (int p = 0; p < n; ++p) {
        const double dn = ReadoutDn(im, laser_e, curtain_e, sim::Rng(7, 11, static_cast<std::uint64_t>(p)));
        sum += dn;
        sum2 += dn * dn;
      }
      const double mean = sum / n, var = sum2 / n - mean * mean;
      const double var_dn = gain * gain * var_e + 1.0 / 12.0;
      const double kurtosis_factor = 2.0 + 6.0 / looks;  // (μ₄ − σ⁴)/σ⁴, speckle-dominated
      EXPECT_NEAR(mean, gain * mean_e, 4.0 * std::sqrt(var_dn / n)) << looks << " looks, " << laser_e << " e";
      EXPECT_NEAR(var, var_dn, 4.0 * var_dn * std::sqrt(kurtosis_factor / n)) << looks << " looks, " << laser_e;
    }
}

}  // namespace
}  // namespace seatwin::sensors::laser
