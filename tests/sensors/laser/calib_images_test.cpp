// Calibration step 1 from rendered images (Palomer Ch.6 §4.1.1): passive images of a chessboard scene object,
// OpenCV's corners against the projected true corners, and cv::calibrateCamera against the true intrinsics.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <memory>

#include "optics/calib_camera_in_air.h"
#include "optics/calib_camera_viewport.h"
#include "optics/calib_laser_in_air.h"
#include "optics/cone_family.h"
#include "render/ray_scene.h"
#include "scenes/calib_target.h"
#include "sensors/laser/calib_images.h"
#include "sensors/laser/laser_scan.h"

namespace seatwin::sensors::laser {
namespace {

constexpr double kPi = 3.14159265358979323846;

// one rendered in-air view: the image, its board and the board's true corner pixels (bare pinhole)
struct View {
  LaserImage image;
  scenes::PlacedChessboard board;
  ProjectedCorners truth;
};

// 12 views of a 10 × 7 board (30 mm squares) at 0.45–0.75 m, tilted 15–35° about both axes and shifted so
// the corners reach the image's edges (distortion is observable only there); camera at W's origin
std::vector<View> RenderViews(const optics::LaserScannerConfig& config, int threads) {
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  const scenes::ChessboardTarget target;
  std::vector<View> views;
  for (int k = 0; k < 12; ++k) {
    const double z = 0.45 + 0.025 * k;
    const double ax = (k % 2 ? 1 : -1) * (15.0 + 20.0 * ((k / 2) % 3) / 2.0) * kPi / 180.0;
    const double ay = (k % 3 == 0 ? 1 : -1) * (15.0 + 5.0 * (k % 4)) * kPi / 180.0;
    const Eigen::Vector2d shift(0.06 * ((k % 3) - 1), 0.05 * (((k / 3) % 3) - 1));
    const Eigen::Vector3d centre_T(0.5 * 8 * target.square_m, 0.5 * 5 * target.square_m, 0.0);
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(shift.x(), shift.y(), z) - X_WT.linear() * centre_T;
    scenes::Scene scene;
    scene.materials = {scenes::Material{}};
    const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, target, X_WT, 0);
    const auto rays = render::RayScene::Build(scene);
    View v{RenderPassiveImage(config, optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                              PassiveImaging{.through_port = false, .threads = threads}, 7, k),
           board, ProjectChessboardCorners(optics, board, Eigen::Isometry3d::Identity(), false)};
    views.push_back(std::move(v));
  }
  return views;
}

optics::GrayImageView ViewOf(const View& v) { return {v.image.width, v.image.height, v.image.dn.data()}; }

// rms and max distance of detected to true corners, in the order (or the reversed order, a 180° turn that
// OpenCV cannot tell) that matches better
void CornerError(const std::vector<Eigen::Vector2d>& found, const std::vector<Eigen::Vector2d>& truth, double* rms,
                 double* worst) {
  double best_sq = INFINITY;
  for (int reversed = 0; reversed < 2; ++reversed) {
    double sq = 0.0, w = 0.0;
    for (size_t i = 0; i < truth.size(); ++i) {
      const double d = (found[reversed ? found.size() - 1 - i : i] - truth[i]).norm();
      sq += d * d;
      w = std::max(w, d);
    }
    if (sq < best_sq) {
      best_sq = sq;
      *worst = w;
    }
  }
  *rms = std::sqrt(best_sq / truth.size());
}

// the corners against the projected true corners
void CheckCorners(const std::vector<View>& views) {
  double sum_sq = 0.0, worst = 0.0;
  int n = 0;
  for (const View& v : views) {
    ASSERT_TRUE(v.truth.all_in_image);
    const optics::ChessboardDetection d = optics::DetectChessboardCorners(ViewOf(v), 9, 6);
    ASSERT_TRUE(d.found);
    ASSERT_EQ(d.corners_px.size(), 54u);
    double rms = 0.0, w = 0.0;
    CornerError(d.corners_px, v.truth.uv_px, &rms, &w);
    sum_sq += rms * rms * 54;
    n += 54;
    worst = std::max(worst, w);
  }
  const double rms = std::sqrt(sum_sq / n);
  std::printf("[figure] corners of %zu views: rms %.4f px, worst %.4f px\n", views.size(), rms, worst);
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(worst, 0.3);
}

void CheckTransposedPatternSize(const std::vector<View>& views) {
  // 6 × 9 instead of 9 × 6 (the likely slip: width and height swapped; same corner count): OpenCV finds the
  // board but orders its corners column-major, so the comparison above fails by hundreds of pixels. (A
  // size one corner off, 8 × 6 or 9 × 5, is simply not found, in 15–20 s per image: not run here.)
  for (size_t k = 0; k < 4; ++k) {
    const View& v = views[k];
    const optics::ChessboardDetection d = optics::DetectChessboardCorners(ViewOf(v), 6, 9);
    if (!d.found) continue;
    ASSERT_EQ(d.corners_px.size(), 54u);
    double rms = 0.0, worst = 0.0;
    CornerError(d.corners_px, v.truth.uv_px, &rms, &worst);
    EXPECT_GT(rms, 10.0) << "view " << k;
  }
}

// step 1 against the true intrinsics
void CheckCalibrateCamera(const std::vector<View>& views, const optics::PinholeConfig& c,
                          optics::PinholeIntrinsics* estimate) {
  std::vector<std::vector<Eigen::Vector3d>> points_T;
  std::vector<std::vector<Eigen::Vector2d>> corners_px;
  for (const View& v : views) {
    const optics::ChessboardDetection d = optics::DetectChessboardCorners(ViewOf(v), 9, 6);
    ASSERT_TRUE(d.found);
    points_T.push_back(scenes::ChessboardCorners_T(v.board.board));
    corners_px.push_back(d.corners_px);
  }
  const optics::InAirCameraCalibration r = optics::CalibrateCameraInAir(points_T, corners_px, c.width_px, c.height_px);
  const auto& e = r.intrinsics;
  *estimate = e;
  const double est[9] = {e.fx_px, e.fy_px, e.cx_px, e.cy_px, e.k1, e.k2, e.p1, e.p2, e.k3};
  const double truth[9] = {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.k1, c.k2, c.p1, c.p2, c.k3};
  const char* names[9] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  std::printf("[figure] calibrateCamera over %zu views: rms %.4f px\n", points_T.size(), r.rms_px);
  for (int i = 0; i < 9; ++i) {
    std::printf("[figure]   %s: estimated %.6g, true %.6g, sigma %.3g, error/sigma %+.2f\n", names[i], est[i], truth[i],
                r.sigma(i), (est[i] - truth[i]) / r.sigma(i));
    EXPECT_LT(std::abs(est[i] - truth[i]), 3.0 * r.sigma(i)) << names[i];
  }
  // the full covariance (Schur complement of the poses over cv::projectPoints' Jacobians, computed apart from
  // calibrateCamera): its diagonal is OpenCV's own σ² but for OpenCV's degrees of freedom, which count a corner
  // once (σ̂² = Σ|r|²/(N − p), N corners, p = 9 + 6 views) where it has two residuals (Σ|r|²/(2N − p)): 1 %
  const double n_corners = 54.0 * views.size(), n_params = 9.0 + 6.0 * views.size();
  const double dof_ratio = std::sqrt((n_corners - n_params) / (2.0 * n_corners - n_params));
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(std::sqrt(r.covariance(i, i)), dof_ratio * r.sigma(i), 0.01 * r.sigma(i)) << names[i];
  EXPECT_LT((r.covariance - r.covariance.transpose()).norm(), 1e-9 * r.covariance.norm());
  using Matrix9 = Eigen::Matrix<double, 9, 9>;
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix9>(r.covariance).eigenvalues().minCoeff(), 0.0);
  // the σ are those of a real calibration, not loose enough to pass anything
  EXPECT_LT(r.sigma(0), 2.0);  // px
  EXPECT_LT(r.sigma(4), 0.01);
  EXPECT_LT(r.rms_px, 0.2);
}

// Step 3 fed from rendered underwater views: the true camera port differs from the nominal by a 2.2° tilt
// and +3 mm of inner offset; 8 boards at 0.6–0.95 m are rendered through it (seen through step 1's
// estimated intrinsics, as a lab would), their corners detected, each board's start pose from solvePnP ignoring the
// port, and CalibrateCameraViewport started from the nominal port must land within 3σ of the true one.
void CheckCameraViewport(const optics::PinholeIntrinsics& step1) {
  optics::LaserScannerConfig truth;
  const Eigen::Vector3d n_true = (Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(-0.025, Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix() *
                                 Eigen::Vector3d::UnitZ();
  truth.camera_port.normal = n_true;
  truth.camera_port.inner_offset_m = 0.013;
  const optics::LaserScannerConfig nominal;
  const optics::LaserScannerOptics optics = optics::BuildOptics(truth);
  const scenes::ChessboardTarget target;
  std::vector<optics::ChessboardView> views;
  double sum_sq = 0.0, worst = 0.0;
  int n = 0;
  for (int k = 0; k < 8; ++k) {
    const double ax = (k % 2 ? 1 : -1) * (15.0 + 10.0 * (k % 3)) * kPi / 180.0;
    const double ay = (k % 3 == 0 ? 1 : -1) * (10.0 + 5.0 * (k % 4)) * kPi / 180.0;
    const Eigen::Vector3d centre_T(0.5 * 8 * target.square_m, 0.5 * 5 * target.square_m, 0.0);
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
    X_WT.translation() = Eigen::Vector3d(0.08 * ((k % 3) - 1), 0.06 * ((k / 3) % 3 - 1), 0.6 + 0.05 * k) -
                         X_WT.linear() * centre_T;
    scenes::Scene scene;
    const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, target, X_WT, 0);
    const auto rays = render::RayScene::Build(scene);
    const LaserImage im = RenderPassiveImage(truth, optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                                             PassiveImaging{.threads = 2}, 11, k);
    const ProjectedCorners projected = ProjectChessboardCorners(optics, board, Eigen::Isometry3d::Identity(), true);
    ASSERT_TRUE(projected.all_in_image) << "view " << k;
    const optics::ChessboardDetection d = optics::DetectChessboardCorners({im.width, im.height, im.dn.data()}, 9, 6);
    ASSERT_TRUE(d.found) << "view " << k;
    double rms = 0.0, w = 0.0;
    CornerError(d.corners_px, projected.uv_px, &rms, &w);
    sum_sq += rms * rms * 54;
    n += 54;
    worst = std::max(worst, w);
    optics::ChessboardView v{d.corners_px, scenes::ChessboardCorners_T(target), {}};
    v.X_CO_start = optics::EstimateBoardPose(step1, v.P_O, v.uv_px);
    views.push_back(std::move(v));
  }
  std::printf("[figure] underwater corners of 8 views: rms %.4f px, worst %.4f px\n", std::sqrt(sum_sq / n), worst);
  const optics::FlatPortGeometry nominal_port = optics::MakePortGeometry(nominal.camera_port, nominal);
  // step 3 alone, with the true intrinsics: its σ is conditional on them (step 1's k2/k3 errors of ≈ 1σ move d by
  // millimetres; the study's NEES carries step 1's covariance through, this test does not)
  const optics::CameraViewportResult r = optics::CalibrateCameraViewport(optics::Pinhole(truth.camera.ToIntrinsics()),
                                                                         nominal_port, views);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.covariance_ok);
  const Eigen::Vector2d tilt_true = optics::PortTilt(nominal_port.normal, n_true);
  const double d_true = truth.camera_port.inner_offset_m;
  const double est[3] = {r.parameters(0), r.parameters(1), r.parameters(2)};
  const double tru[3] = {tilt_true.x(), tilt_true.y(), d_true};
  const char* names[3] = {"u (rad)", "v (rad)", "d (m)"};
  std::printf("[figure] step 3 from rendered views: sigma_hat %.3g rad, %d iterations\n", r.sigma_hat_rad,
              r.iterations);
  for (int i = 0; i < 3; ++i) {
    const double sigma = std::sqrt(r.covariance(i, i));
    std::printf("[figure]   %s: estimated %.6g, true %.6g, nominal %.6g, sigma %.3g, error/sigma %+.2f\n", names[i],
                est[i], tru[i], i == 2 ? nominal.camera_port.inner_offset_m : 0.0, sigma, (est[i] - tru[i]) / sigma);
    EXPECT_LT(std::abs(est[i] - tru[i]), 3.0 * sigma) << names[i];
  }
  // the truth is far from the nominal in units of σ: the test sees the fit move
  EXPECT_GT(std::abs(tilt_true.x()) / std::sqrt(r.covariance(0, 0)), 5.0);
  EXPECT_GT(0.003 / std::sqrt(r.covariance(2, 2)), 2.0);
}

// One test (ctest runs each test in its own process: the 12 renders are shared this way): the corners, the
// transposed pattern size, step 1, and step 3 fed with step 1's estimate.
TEST(InAirChessboard, CornersAndIntrinsicsFromRenderedViews) {
  optics::LaserScannerConfig config;
  config.in_air = true;
  const std::vector<View> views = RenderViews(config, 2);
  {
    SCOPED_TRACE("corners against the projected true corners");
    CheckCorners(views);
  }
  {
    SCOPED_TRACE("the transposed pattern size fails the corner check");
    CheckTransposedPatternSize(views);
  }
  {
    SCOPED_TRACE("calibrateCamera recovers the intrinsics within 3 sigma");
    optics::PinholeIntrinsics step1;
    CheckCalibrateCamera(views, config.camera, &step1);
    SCOPED_TRACE("step 3 from rendered underwater views through step 1's intrinsics");
    CheckCameraViewport(step1);
  }
}

// The image is a pure function of (seed, image index): identical at 1 and 3 threads, different for another seed;
// and noise-free, a pixel deep inside a square reads its albedo exactly (white_e·ρ·e^{−cR}·gain).
TEST(PassiveImage, ReproducibleAtAnyThreadCountAndExactInsideASquare) {
  optics::LaserScannerConfig config;
  config.camera = {.width_px = 320, .height_px = 200, .fx_px = 300, .fy_px = 300, .cx_px = 159.5, .cy_px = 99.5};
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  scenes::Scene scene;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.translation() = Eigen::Vector3d(-0.12, -0.075, 0.5);
  const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, scenes::ChessboardTarget{}, X_WT, 0);
  const auto rays = render::RayScene::Build(scene);
  const auto render = [&](int threads, std::uint64_t seed) {
    return RenderPassiveImage(config, optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                              PassiveImaging{.threads = threads}, seed, 3)
        .dn;
  };
  EXPECT_EQ(render(1, 5), render(3, 5));
  EXPECT_NE(render(1, 5), render(1, 6));
  config.imaging.noise = false;
  const std::vector<float> clean = render(2, 5);
  // the centre of square (1, 1), p_T = (15 mm, 15 mm), i + j = 2: dark, ±12 px from its edges
  const Eigen::Vector3d centre_C = X_WT * Eigen::Vector3d(0.015, 0.015, 0.0);  // camera at W's origin
  const optics::CameraProjection proj = optics.camera.Project(centre_C);
  ASSERT_TRUE(proj.in_image);
  const Eigen::Vector2d mid = proj.uv_px;
  const double R_water = (centre_C - proj.outer_point).norm();
  const double gain = (std::pow(2.0, config.imaging.adc_bits) - 1.0) / config.imaging.full_well_e;
  const double expected = 12000.0 * 0.05 * std::exp(-config.water.attenuation_c_per_m * R_water) * gain;
  const float got = clean[static_cast<size_t>(std::lround(mid.y())) * 320 + std::lround(mid.x())];
  EXPECT_NEAR(got, expected, 1e-5 * expected);  // float storage: 6e-8
}

// a board of `target` tilted 25° and 20° about x and y and turned `turn_deg` about its normal at `z` (camera at
// W's origin), its centre at (x, y)
Eigen::Isometry3d TiltedBoard(const scenes::ChessboardTarget& target, double x, double y, double z,
                              double turn_deg = 0.0) {
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = (Eigen::AngleAxisd(25.0 * kPi / 180.0, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(-20.0 * kPi / 180.0, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(turn_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()))
                      .toRotationMatrix();
  const Eigen::Vector3d centre_T(0.5 * 8 * target.square_m, 0.5 * 5 * target.square_m, 0.0);
  X_WT.translation() = Eigen::Vector3d(x, y, z) - X_WT.linear() * centre_T;
  return X_WT;
}

// The fast paths (the region of interest; one-square and margin pixels without sub-samples) render the image of
// the brute force (every pixel corner traced, every pixel on a board sub-sampled), noise-free: in air (bare
// pinhole), in water through the port, a projection plane (a 1 m margin beyond the image: no region), and a
// scene with another object (the region must be the whole image). The region is inside the image for the
// boards (the fast path is exercised) and holds their projected corners.
TEST(PassiveImage, FastPathsRenderTheBruteForceImage) {
  optics::LaserScannerConfig config;
  config.camera = {.width_px = 640, .height_px = 400, .fx_px = 630, .fy_px = 630, .cx_px = 319.5, .cy_px = 199.5};
  config.imaging.noise = false;
  scenes::ChessboardTarget plane;
  plane.square_m = 0.015;
  plane.margin_m = 1.0;
  struct Case {
    const char* name;
    bool in_air, through_port, other_object;
    scenes::ChessboardTarget target;
    double z, turn_deg;
    bool region_inside, corner_in_pixel = false;
  };
  // the last: facing the camera, turned 45° about its normal, the squares' outer corner (−s, −s) 0.1 px away from
  // the margin from pixel (320, 200)'s centre: that pixel's four corners lie in the margin on either side of
  // the squares (board axes along the pixel's diagonals) but a sixth of it sees the dark square (0, 0)
  const Case cases[] = {{"in air, bare pinhole", true, false, false, {}, 0.6, 0.0, true},
                        {"water, through the port, turned 45 deg", false, true, false, {}, 0.7, 45.0, true},
                        {"projection plane in air, through the port", true, true, false, plane, 0.5, 0.0, false},
                        {"another object in the scene", false, true, true, {}, 0.7, 0.0, false},
                        {"a square's corner inside a margin pixel", true, false, false, {}, 0.5, 45.0, true, true}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    config.in_air = c.in_air;
    const optics::LaserScannerOptics optics = optics::BuildOptics(config);
    scenes::Scene scene;
    scene.materials = {scenes::Material{}};
    Eigen::Isometry3d X_WT = TiltedBoard(c.target, 0.03, -0.02, c.z, c.turn_deg);
    if (c.corner_in_pixel) {
      X_WT.linear() = Eigen::AngleAxisd(c.turn_deg * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const double px_m = c.z / 630.0, s = c.target.square_m;
      const Eigen::Vector3d centre_W(0.5 * px_m, 0.5 * px_m, c.z);  // pixel (320, 200)'s ray at z
      const Eigen::Vector3d towards_margin = X_WT.linear() * Eigen::Vector3d(-1.0, -1.0, 0.0).normalized();
      X_WT.translation() = centre_W - 0.1 * px_m * towards_margin - X_WT.linear() * Eigen::Vector3d(-s, -s, 0.0);
    }
    const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, c.target, X_WT, 0);
    if (c.other_object) {  // a small plate beside the board, off the board's box
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = Eigen::Vector3d(-0.3, 0.1, 0.8);
      scenes::ChessboardTarget small;
      small.squares_x = small.squares_y = 2;
      scenes::AddChessboard(&scene, small, X, 0, "plate");
    }
    const auto rays = render::RayScene::Build(scene);
    const auto render = [&](bool fast) {
      return RenderPassiveImage(config, optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                                {.supersample = 12,
                                 .through_port = c.through_port,
                                 .threads = 2,
                                 .region_of_interest = fast,
                                 .uniform_pixels = fast},
                                1, 0)
          .dn;
    };
    const std::vector<float> fast = render(true), brute = render(false);
    float top = 0.0f, worst = 0.0f;
    for (size_t p = 0; p < brute.size(); ++p) {
      top = std::max(top, brute[p]);
      worst = std::max(worst, std::abs(fast[p] - brute[p]));
    }
    EXPECT_GT(top, 100.0f);
    EXPECT_LE(worst, 1e-6f * top);
    const PassiveRegion r = PassiveRegionOfInterest(optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                                                    c.through_port);
    const bool whole = r.u0 == 0 && r.v0 == 0 && r.u1 == 641 && r.v1 == 401;
    EXPECT_EQ(whole, !c.region_inside);
    const ProjectedCorners corners = ProjectChessboardCorners(optics, board, Eigen::Isometry3d::Identity(),
                                                              c.through_port);
    for (size_t i = 0; i < corners.uv_px.size(); ++i) {
      const Eigen::Vector2d& uv = corners.uv_px[i];
      if (!corners.in_image[i]) continue;
      EXPECT_TRUE(uv.x() + 0.5 > r.u0 && uv.x() + 0.5 < r.u1 - 1 && uv.y() + 0.5 > r.v0 && uv.y() + 0.5 < r.v1 - 1);
    }
  }
}

// The readout: a plain dark board filling the image (albedo 0.05, white_e 500: e = 25 e⁻ in air) reads, over
// its 256 000 pixels, mean gain·e and variance gain²·(e + read_noise_e²) + 1/12 (shot plus read noise, then
// the ADC's rounding, Sheppard): 2.18 DN²; shot noise alone would give 1.13.
TEST(PassiveImage, ReadoutNoiseIsShotPlusReadNoise) {
  optics::LaserScannerConfig config;
  config.in_air = true;
  config.camera = {.width_px = 640, .height_px = 400, .fx_px = 630, .fy_px = 630, .cx_px = 319.5, .cy_px = 199.5};
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  scenes::ChessboardTarget plain;
  plain.albedo_dark = plain.albedo_light = 0.05;
  plain.margin_m = 2.0;
  scenes::Scene scene;
  scene.materials = {scenes::Material{}};
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, plain, X_WT, 0);
  const auto rays = render::RayScene::Build(scene);
  const std::vector<float> dn = RenderPassiveImage(config, optics, *rays, std::span(&board, 1),
                                                   Eigen::Isometry3d::Identity(),
                                                   {.white_e = 500.0, .through_port = false, .threads = 2}, 3, 1)
                                    .dn;
  double sum = 0.0, sum_sq = 0.0;
  for (float x : dn) sum += x;
  const double mean = sum / dn.size();
  for (float x : dn) sum_sq += (x - mean) * (x - mean);
  const double var = sum_sq / (dn.size() - 1);
  const double gain = (std::pow(2.0, config.imaging.adc_bits) - 1.0) / config.imaging.full_well_e;
  const double e = 500.0 * 0.05, r = config.imaging.read_noise_e;
  std::printf("[figure] readout: mean %.4f DN (expected %.4f), variance %.4f DN^2 (expected %.4f)\n", mean, gain * e,
              var, gain * gain * (e + r * r) + 1.0 / 12.0);
  EXPECT_NEAR(mean, gain * e, 0.01);
  EXPECT_NEAR(var, gain * gain * (e + r * r) + 1.0 / 12.0, 0.03 * var);  // 11σ of the estimate: 0.28 %
}

// The corners do not depend on the sub-sample grid: a noise-free 960 × 600 view in water, OpenCV's corners with
// 16 × 16 sub-samples (the default) against 32 × 32 agree to 0.01 px; 4 × 4 (the default before) did not
// (0.14 px): its box filter steps the edges in quarter pixels, and the corners' rms against the truth was 0.063 px
// where it converges to 0.042 px (OpenCV and the blur's own)
TEST(PassiveImage, CornersConvergeInTheSubSampleGrid) {
  optics::LaserScannerConfig config;
  config.camera = {.width_px = 960, .height_px = 600, .fx_px = 950, .fy_px = 950, .cx_px = 479.5, .cy_px = 299.5};
  config.imaging.noise = false;
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  const scenes::ChessboardTarget target;
  scenes::Scene scene;
  scene.materials = {scenes::Material{}};
  const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, target, TiltedBoard(target, 0.0, 0.0, 0.7), 0);
  const auto rays = render::RayScene::Build(scene);
  const ProjectedCorners truth = ProjectChessboardCorners(optics, board, Eigen::Isometry3d::Identity(), true);
  std::vector<std::vector<Eigen::Vector2d>> corners;
  for (int n : {4, PassiveImaging{}.supersample, 32}) {
    const LaserImage im = RenderPassiveImage(config, optics, *rays, std::span(&board, 1), Eigen::Isometry3d::Identity(),
                                             {.supersample = n, .threads = 2}, 1, 0);
    const optics::ChessboardDetection d = optics::DetectChessboardCorners({im.width, im.height, im.dn.data()}, 9, 6);
    ASSERT_TRUE(d.found) << n;
    corners.push_back(d.corners_px);
    double rms = 0.0, worst = 0.0;
    CornerError(d.corners_px, truth.uv_px, &rms, &worst);
    std::printf("[figure] %d x %d sub-samples: corners against the truth rms %.4f px, worst %.4f px\n", n, n, rms,
                worst);
  }
  double d4 = 0.0, d16 = 0.0;
  for (size_t i = 0; i < corners[0].size(); ++i) {
    d4 = std::max(d4, (corners[0][i] - corners[2][i]).norm());
    d16 = std::max(d16, (corners[1][i] - corners[2][i]).norm());
  }
  std::printf("[figure] corners against 32 x 32 sub-samples: 4 x 4 worst %.5f px, default worst %.5f px\n", d4, d16);
  EXPECT_LT(d16, 0.01);
}

// a description with a cone family: CalibrateScan takes the scan's sheets from it (no per-step fit), and the
// cone triangulation of points on the exact light path agrees with the per-step cones' to 0.05 mm
TEST(CalibrateScan, UsesTheDescriptionsConeFamily) {
  optics::LaserScannerConfig c;
  c.scan.step_begin = -300;
  c.scan.step_end = 300;
  c.scan.step_stride = 100;
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  const std::vector<optics::StepSheet> per_step = CalibrateScan(c, o);
  optics::ConeFamilyOptions fo;
  fo.knots = 9;
  fo.degree = 6;
  fo.max_iterations = 30;
  c.triangulation.cone_family = optics::ToConeFamilyConfig(optics::FitConeFamily(o.projector, -300, 300, fo));
  const std::vector<optics::StepSheet> family = CalibrateScan(c, o);
  ASSERT_EQ(family.size(), per_step.size());
  for (size_t k = 0; k < family.size(); ++k) {
    ASSERT_EQ(family[k].step, per_step[k].step);
    // the family's sheets are not the per-step fits (which carry a plane fit and their own cone)
    EXPECT_NE(family[k].fit.cone.a, per_step[k].fit.cone.a);
    for (double alpha : {-0.3, 0.0, 0.3})
      for (double t : {0.5, 1.0}) {
        const optics::LaserRay r = o.projector.Trace(alpha, family[k].step);
        ASSERT_TRUE(r.valid);
        const Eigen::Vector3d P = r.water.At(t);
        const optics::CameraProjection px = o.camera.Project(P);
        if (!px.in_image) continue;
        const optics::Triangulation a = TriangulatePixel(o, family[k], px.uv_px, "cone");
        const optics::Triangulation b = TriangulatePixel(o, per_step[k], px.uv_px, "cone");
        ASSERT_TRUE(a.valid && b.valid);
        EXPECT_LT((a.p_C - P).norm(), (b.p_C - P).norm() + 5e-5) << family[k].step;
      }
  }
}

// Step 2 fed from rendered stripe images (issue 20 item 2): the in-air scanner differs from the nominal as in
// tests/optics/calib_laser_in_air_test.cpp (ρ +0.5 %, δ +0.5 mm, mirror 1° / 3 mm, laser 3 mm); 5 plain
// projection planes at 0.4–1.0 m (their poses given: the chessboard that locates them is not rendered here),
// 5 mirror steps each (25 band images, ≈ 20 s of CPU), the stripe detected on every 20th row, the pixel's ray through
// the port in air ∩ the plane; CalibrateLaserInAir from the nominal lands within 3σ of the truth
TEST(StripeImages, InAirLaserFromRenderedProjectionPlanes) {
  optics::LaserScannerConfig nominal;
  nominal.in_air = true;
  optics::LaserScannerConfig truth = nominal;
  truth.mirror.step_deg *= 1.005;
  truth.mirror.surface_offset_m += 0.0005;
  truth.mirror.X_CM.rpy_deg += Eigen::Vector3d(1.0, 0.5, -0.8);
  truth.mirror.X_CM.translation_m += Eigen::Vector3d(0.0, -0.003, 0.002);
  truth.laser.X_CL.translation_m += Eigen::Vector3d(0.003, 0.002, -0.002);
  const optics::LaserScannerOptics o = optics::BuildOptics(truth);
  const std::vector<std::pair<Eigen::Vector3d, double>> planes{{{0.1, 0.05, -1.0}, 0.4},
                                                               {{-0.2, 0.1, -1.0}, 0.55},
                                                               {{0.25, -0.1, -1.0}, 0.7},
                                                               {{0.0, 0.2, -1.0}, 0.85},
                                                               {{-0.1, -0.2, -1.0}, 1.0}};
  std::vector<double> steps;
  for (int j = 0; j < 5; ++j) steps.push_back(-1200.0 + 600.0 * j);
  std::vector<optics::InAirLaserPoint> points;
  double column_sq = 0.0;
  int n_column = 0;
  for (size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector3d n = -planes[i].first.normalized();  // towards the camera's far side, as z_T
    const optics::Plane3 plane{n, planes[i].second * n.z()};
    scenes::ChessboardTarget plain;  // a plain white plane, 1.3 m wide (the pattern's albedos equal)
    plain.albedo_dark = plain.albedo_light = 0.85;
    plain.margin_m = 0.5;
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
    X_WT.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n).toRotationMatrix();
    const Eigen::Vector3d centre_T(0.5 * 8 * plain.square_m, 0.5 * 5 * plain.square_m, 0.0);
    X_WT.translation() = plane.offset_m * n - X_WT.linear() * centre_T;
    scenes::Scene scene;
    scenes::AddChessboard(&scene, plain, X_WT, 0);
    const auto rays = render::RayScene::Build(scene);
    const std::vector<StripePoint> found = StripePointsOnPlane(truth, o, *rays, Eigen::Isometry3d::Identity(), plane,
                                                               steps, 21, 100 * i, 20);
    for (const StripePoint& p : found) {
      points.push_back({p.step, p.P_C, 0});
      // the detection against the true stripe: the distance of P_C to the step's true sheet, in pixels
      double a = 0.0;
      const optics::LaserRay r = o.projector.RayThrough(p.P_C, o.projector.Mirror(p.step), &a);
      if (!r.valid) continue;
      const optics::LaserRay on = o.projector.Trace(a, p.step);
      double t = 0.0;
      if (!on.valid || !optics::IntersectPlane(on.water, plane, &t)) continue;
      const optics::CameraProjection px = o.camera.Project(on.water.At(t));
      if (!px.in_image) continue;
      column_sq += (px.uv_px - p.uv_px).squaredNorm();
      ++n_column;
    }
  }
  ASSERT_GE(points.size(), 1000u);  // of 25 × 60 rows
  const optics::LaserScannerOptics nom = optics::BuildOptics(nominal);
  const optics::InAirLaserResult r = optics::CalibrateLaserInAir(nom.projector, points);
  ASSERT_TRUE(r.converged && r.covariance_ok) << r.message;
  const Eigen::Matrix<double, 13, 1> x = optics::InAirLaserParameters(nom.projector, o.projector.mirror(),
                                                                      o.projector.X_CL());
  std::printf(
      "[figure] step 2 from %zu rendered stripe points (25 images): detection rms %.3f px, sigma_hat %.3g m, "
      "%d iterations\n",
      points.size(), std::sqrt(column_sq / std::max(1, n_column)), r.sigma_hat_m, r.iterations);
  const char* names[12] = {"rho", "delta", "wMx", "wMy", "wMz", "a", "b", "tx", "ty", "tz", "wLx", "wLy"};
  for (int i = 0; i < 12; ++i) {
    const double sigma = std::sqrt(r.covariance(i, i)), err = r.parameters(i) - x(i);
    std::printf("[figure]   %s: error %.3g, sigma %.3g, error/sigma %+.2f\n", names[i], err, sigma, err / sigma);
    EXPECT_LT(std::abs(err), 3.0 * sigma) << names[i];
  }
  // the data-determined ones are determined: ρ to 1e-4 relative, the axis position to a millimetre
  EXPECT_LT(std::sqrt(r.covariance(0, 0)), 1e-4 * x(0));
  EXPECT_LT(std::sqrt(r.covariance(5, 5)), 1e-3);
}

}  // namespace
}  // namespace seatwin::sensors::laser
