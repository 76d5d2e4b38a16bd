// `seatwin laser-calibrate` (studies/laser_calibrate.h, docs/laser.md §9.6): the quick calibration set rendered by a
// truth scanner and calibrated from its images alone; the same calibration from the images with the truth deleted,
// byte for byte; the description's JSON round trip; the stripe filter of sensors/laser/calib_stripes.h.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "optics/calib_camera_in_air.h"
#include "optics/cone_family.h"
#include "optics/pinhole.h"
#include "sensors/laser/calib_stripes.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "studies/laser_calibrate.h"
#include "test_utils/cli.h"

namespace seatwin::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Read(const fs::path& p) { return ReadFileBytes(p); }

// the estimate, truth and σ of each parameter of a report against the truth
std::map<std::string, json> Parameters(const json& report) {
  std::map<std::string, json> out;
  for (const json& p : report["parameters"]) out[p["name"].get<std::string>()] = p;
  return out;
}

double Error(const json& p) { return p["estimate"].get<double>() - p["true"].get<double>(); }

// One test (the render is shared): the default run from the nominal, then --images without the truth.
TEST(LaserCalibrate, CalibratesFromImagesAloneAndTheTruthIsNeverRead) {
  const fs::path a = FreshTempDir("laser_calibrate_a"), b = FreshTempDir("laser_calibrate_b");
  std::string out;
  ASSERT_EQ(RunSeatwin("laser-calibrate --quick --threads 2 --seed 3 --out " + a.string(), &out), 0) << out;
  const json report = json::parse(Read(a / "report.json"));
  for (const char* step : {"2_laser_in_air", "3_camera_viewport", "4_laser_viewport"})
    EXPECT_TRUE(report["steps"][step]["converged"].get<bool>()) << step;
  EXPECT_LT(report["steps"]["1_camera_in_air"]["rms"].get<double>(), 0.2);    // px
  EXPECT_LT(report["steps"]["4_laser_viewport"]["rms"].get<double>(), 5e-4);  // m
  std::map<std::string, json> p = Parameters(report);
  // step 1's σ are complete (nothing upstream): the truth within 3σ
  for (const char* name : {"camera.fx_px", "camera.fy_px", "camera.cx_px", "camera.cy_px"})
    EXPECT_LT(std::abs(p[name]["error_over_sigma"].get<double>()), 3.0) << name;
  // the viewports' tilts (truth 1–3° off the nominal, whose tilt is 0): the fit moved from the nominal most of the
  // way, Ω_C within 0.25° of the truth and 20 % of the truth's offset; Ω_L within 30 % (its weak tilt, about the
  // sheet direction, has σ ≈ 0.3° at this set once the upstream errors are carried: measured 0.66° off, 1.9σ, at
  // seed 3), each component within 3.5σ below
  for (const char* port : {"camera_port", "laser_port"}) {
    const std::string u = std::string(port) + ".tilt_u_rad", v = std::string(port) + ".tilt_v_rad";
    const double err = std::hypot(Error(p[u]), Error(p[v]));
    const double off = std::hypot(p[u]["true"].get<double>(), p[v]["true"].get<double>());
    const bool camera = std::string(port) == "camera_port";
    if (camera) {
      EXPECT_LT(err, 0.25 * M_PI / 180.0) << port;
    }
    EXPECT_LT(err, (camera ? 0.2 : 0.3) * off) << port;
  }
  // ρ (truth up to 0.5 % off) to 0.1 % (measured 0.01 % and 0.05 % at seeds 1 and 3)
  EXPECT_LT(std::abs(Error(p["mirror.rho_rad"])) / p["mirror.rho_rad"]["true"].get<double>(), 1e-3);
  // the σ's are unconditional (the upstream steps' errors carried through): ρ and Ω_L within 3.5σ (their σ given
  // the upstream estimates put them 20–43σ off), and the NEES of the 12 main parameters below χ²₁₂'s 0.999
  // quantile (32.9); their σ grew from the conditional one by the upstream part
  for (const char* name :
       {"mirror.rho_rad", "laser_port.tilt_u_rad", "laser_port.tilt_v_rad", "laser_port.inner_offset_m",
        "camera_port.tilt_u_rad", "camera_port.tilt_v_rad", "camera_port.inner_offset_m"}) {
    EXPECT_LT(std::abs(p[name]["error_over_sigma"].get<double>()), 3.5) << name;
    if (p[name].contains("sigma_given_upstream")) {
      EXPECT_GT(p[name]["sigma"].get<double>(), p[name]["sigma_given_upstream"].get<double>()) << name;
    }
  }
  EXPECT_LT(report["main_nees"]["nees"].get<double>(), 32.9);
  EXPECT_EQ(report["main_nees"]["dof"].get<int>(), 12);
  // the truth deleted, the same images: the same calibration, byte for byte
  fs::remove_all(a / "truth");
  ASSERT_EQ(
      RunSeatwin("laser-calibrate --threads 1 --images " + (a / "images").string() + " --out " + b.string(), &out), 0)
      << out;
  for (const char* f : {"laser_scanner.json", "report.json"})
    EXPECT_EQ(Read(a / "calib" / f), Read(b / "calib" / f)) << f;
  EXPECT_FALSE(fs::exists(b / "report.json"));  // no truth, no comparison
  // the estimate is a valid description (DescriptionFromJson validates)
  const optics::LaserScannerConfig est = studies::DescriptionFromJson(Read(b / "calib" / "laser_scanner.json"),
                                                                      "laser_scanner.json");
  EXPECT_NE(est.camera.fx_px, optics::LaserScannerConfig{}.camera.fx_px);
  // and `seatwin laser-scan` scans with it
  const fs::path c = FreshTempDir("laser_calibrate_c");
  ASSERT_EQ(RunSeatwin("laser-scan --lines 2 --description " + (b / "calib" / "laser_scanner.json").string() +
                           " --out " + c.string(),
                       &out),
            0)
      << out;
  EXPECT_NE(out.find("mean |z - wall|"), std::string::npos) << out;
}

// DescriptionToJson writes every key of Serialize (with a cone family: an optional and a vector), read back equal
TEST(LaserCalibrate, TheDescriptionsJsonRoundTrips) {
  optics::LaserScannerConfig c = studies::TruthScanner(optics::LaserScannerConfig{}, 5);
  c.triangulation.cone_family = optics::ConeFamilyConfig{.step_begin = -1375,
                                                         .step_end = 1375,
                                                         .degree = 1,
                                                         .margin_fraction = 0.02,
                                                         .coefficients = std::vector<double>(20, 0.125)};
  c.triangulation.cone_family->coefficients[3] = 1.0 / 3.0;
  c.imaging.noise = false;
  const optics::LaserScannerConfig back = studies::DescriptionFromJson(studies::DescriptionToJson(c), "c.json");
  EXPECT_EQ(back, c);
  // and the truth differs from the nominal by the documented amounts
  const optics::LaserScannerConfig n;
  const double tilt = std::acos(c.camera_port.normal.normalized().dot(n.camera_port.normal)) * 180.0 / M_PI;
  EXPECT_GE(tilt, 1.0 - 1e-9);
  EXPECT_LE(tilt, 3.0 + 1e-9);
  EXPECT_LE(std::abs(c.laser_port.inner_offset_m - n.laser_port.inner_offset_m), 0.005);
}

// The default set's step 1 pins the principal point and the focal lengths twice as well as the 12 views of before
// (docs/laser.md §11, "The prism angle's ratio"): at default seed 2 the estimate's cx, cy (off by 0.17, 0.44 px;
// +0.6σ, +2.3σ) alone cost 0.012° of the 64° angle (the truth with them swapped in), as much as the noise floor
// (0.012°), so the angle was 2.0× the true calibration's; an excess ∝ σ must halve to reach 1.5×, i.e. 4× the
// views. Synthetic corners: the default camera's exact projection of the set's boards plus 0.03 px Gaussian noise
// per coordinate (the rendered detections' 0.042 px rms of |r|), calibrateCamera's covariance; this reproduces the
// rendered 12-view σ(fx, fy, cx, cy) of 0.19, 0.19, 0.28, 0.19 px (report.json, seed 2).
TEST(LaserCalibrate, TheDefaultInAirSetPinsThePrincipalPoint) {
  const optics::LaserScannerConfig nominal;
  const optics::Pinhole pinhole(nominal.camera.ToIntrinsics());
  const studies::CalibrationSetSize size;
  std::vector<Eigen::Vector3d> P_T;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x) P_T.emplace_back(0.03 * x, 0.03 * y, 0.0);
  const auto sigmas = [&](int views) {
    sim::Rng rng(1, sim::StreamId("test.in_air_set"), 0);
    std::vector<std::vector<Eigen::Vector3d>> points;
    std::vector<std::vector<Eigen::Vector2d>> corners;
    for (int k = 0; k < views; ++k) {
      const Eigen::Isometry3d X_CT = studies::InAirBoardPose(k);
      std::vector<Eigen::Vector2d> uv;
      for (const Eigen::Vector3d& p : P_T) {
        const Eigen::Vector3d X = X_CT * p;
        const Eigen::Vector2d px = pinhole.ToPixel(X.head<2>() / X.z());
        EXPECT_TRUE(pinhole.InImage(px)) << "view " << k;
        uv.push_back(px + Eigen::Vector2d(rng.Normal(0.0, 0.03), rng.Normal(0.0, 0.03)));
      }
      points.push_back(P_T);
      corners.push_back(uv);
    }
    const auto r = optics::CalibrateCameraInAir(points, corners, nominal.camera.width_px, nominal.camera.height_px);
    return Eigen::Vector4d(r.covariance.diagonal().head<4>().cwiseSqrt());
  };
  const Eigen::Vector4d before = sigmas(12), now = sigmas(size.in_air_boards);
  std::printf("[figure] sigma(fx, fy, cx, cy) px: 12 views %.3f %.3f %.3f %.3f; %d views %.3f %.3f %.3f %.3f\n",
              before[0], before[1], before[2], before[3], size.in_air_boards, now[0], now[1], now[2], now[3]);
  EXPECT_GT(before[2], 0.25);  // the old set's weak cx, as rendered
  for (int i = 0; i < 4; ++i) EXPECT_LE(now[i], 0.55 * before[i]) << i;
  EXPECT_LE(now[2], 0.15);
  EXPECT_LE(now[3], 0.15);
}

// Step 1's detector error model makes its covariance honest (docs/laser.md §9.5). The generating process, written
// here apart from optics/corner_phase_model.h: each of a corner's two grid lines pulls its detection towards the
// pixel grid along each image axis in proportion to how square the line's normal is to that axis,
//   e_u = A·Σ_lines n_u²·[sin 2πφ_u + 0.1 sin 4πφ_u] + N(0, σ²),  e_v likewise in φ_v, n_v,
// A = 0.05 px (0.036 px rms, about the rendered default camera's 0.042), σ = 0.014 px (what the image noise
// adds); its second harmonic lies outside the model's span. The first 24 views of the default set (900 corners
// are needed), 8 sub-pixel shifts of the principal point (every corner's phase changed, nothing else): the
// independent-error covariance of the raw corners understates the scatter of fx, fy (as rendered with 48
// views: sd 0.15 px against σ 0.096 px); with the model fitted and removed (2 passes) it does not. ≈ 6 CPU-s.
TEST(LaserCalibrate, TheCornerModelMakesStepOnesCovarianceHonest) {
  const optics::LaserScannerConfig nominal;
  std::vector<Eigen::Vector3d> P_T;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x) P_T.emplace_back(0.03 * x, 0.03 * y, 0.0);
  const double shifts[8][2] = {{0.37, 0.61}, {0.71, 0.23}, {0.13, 0.82}, {0.55, 0.07},
                               {0.91, 0.44}, {0.29, 0.33}, {0.66, 0.91}, {0.04, 0.49}};
  double z2_raw = 0.0, z2_fixed = 0.0, z_fixed = 0.0, e2_raw = 0.0, e2_fixed = 0.0;
  int n = 0, corners = 0;
  for (int j = 0; j < 8; ++j) {
    optics::PinholeIntrinsics K = nominal.camera.ToIntrinsics();
    K.cx_px += shifts[j][0];
    K.cy_px += shifts[j][1];
    const optics::Pinhole pinhole(K);
    sim::Rng rng(1, sim::StreamId("test.corner_lock"), static_cast<std::uint64_t>(j));
    std::vector<std::vector<Eigen::Vector3d>> points;
    std::vector<std::vector<Eigen::Vector2d>> detected, truth;
    for (int k = 0; k < 24; ++k) {
      const Eigen::Isometry3d X_CT = studies::InAirBoardPose(k);
      std::vector<Eigen::Vector2d> uv, du;
      for (const Eigen::Vector3d& p : P_T) {
        const auto px = [&](const Eigen::Vector3d& q) {
          const Eigen::Vector3d X = X_CT * q;
          return pinhole.ToPixel(X.head<2>() / X.z());
        };
        const Eigen::Vector2d u = px(p);
        const Eigen::Vector2d phi = u - u.array().round().matrix();
        Eigen::Vector2d e = Eigen::Vector2d::Zero();
        for (const Eigen::Vector3d& along : {Eigen::Vector3d(1e-3, 0, 0), Eigen::Vector3d(0, 1e-3, 0)}) {
          const Eigen::Vector2d d = (px(p + along) - u).normalized();
          const Eigen::Vector2d normal(-d.y(), d.x());
          for (int a = 0; a < 2; ++a)
            e(a) += 0.05 * normal(a) * normal(a) *
                    (std::sin(2.0 * M_PI * phi(a)) + 0.1 * std::sin(4.0 * M_PI * phi(a)));
        }
        uv.push_back(u + e + Eigen::Vector2d(rng.Normal(0.0, 0.014), rng.Normal(0.0, 0.014)));
        du.push_back(u);
      }
      points.push_back(P_T);
      detected.push_back(uv);
      truth.push_back(du);
    }
    const auto raw = optics::CalibrateCameraInAir(points, detected, K.width_px, K.height_px);
    const auto fixed = optics::CalibrateCameraInAir(points, detected, K.width_px, K.height_px,
                                                    {.corners_x = 9, .corners_y = 6, .corner_passes = 2});
    ASSERT_TRUE(fixed.corners_corrected);
    ASSERT_FALSE(raw.corners_corrected);
    const double truth_f[2] = {K.fx_px, K.fy_px}, raw_f[2] = {raw.intrinsics.fx_px, raw.intrinsics.fy_px},
                 fixed_f[2] = {fixed.intrinsics.fx_px, fixed.intrinsics.fy_px};
    for (int i = 0; i < 2; ++i) {
      const double zr = (raw_f[i] - truth_f[i]) / std::sqrt(raw.covariance(i, i));
      const double zf = (fixed_f[i] - truth_f[i]) / std::sqrt(fixed.covariance(i, i));
      z2_raw += zr * zr;
      z2_fixed += zf * zf;
      z_fixed += zf;
      ++n;
    }
    for (size_t v = 0; v < detected.size(); ++v) {
      const auto c = optics::CorrectGridCorners(fixed.corner_model, detected[v], 9, 6);
      for (size_t i = 0; i < c.size(); ++i, ++corners) {
        e2_raw += (detected[v][i] - truth[v][i]).squaredNorm();
        e2_fixed += (c[i] - truth[v][i]).squaredNorm();
      }
    }
  }
  const double rms_z_raw = std::sqrt(z2_raw / n), rms_z_fixed = std::sqrt(z2_fixed / n);
  std::printf(
      "[figure] step 1 fx, fy error/sigma over 8 phase shifts, rms: raw %.2f, corrected %.2f (mean %+.2f); "
      "corner error rms %.4f -> %.4f px\n",
      rms_z_raw, rms_z_fixed, z_fixed / n, std::sqrt(e2_raw / corners), std::sqrt(e2_fixed / corners));
  EXPECT_GT(rms_z_raw, 1.5);  // the independent-error covariance of the raw corners is overconfident
  EXPECT_GT(rms_z_fixed, 0.5);
  EXPECT_LT(rms_z_fixed, 1.5);
  EXPECT_LT(std::abs(z_fixed / n), 0.8);
  EXPECT_LT(std::sqrt(e2_fixed / corners), 0.6 * std::sqrt(e2_raw / corners));
}

// WriteFileAtomically (the command's reports, descriptions and the set's manifest): a write that fails half-way
// (here at a 4 KiB file-size limit, EFBIG with SIGXFSZ ignored) throws, leaves the file as it was (a complete
// earlier version) and no temporary beside it; the old in-place write truncated the file to 4 KiB and returned
TEST(LaserCalibrate, AFailedWriteLeavesTheEarlierFileWholeAndNoTemporary) {
  const fs::path dir = FreshTempDir("laser_calibrate_atomic");
  const fs::path file = dir / "report.json";
  studies::WriteFileAtomically(file, "{\"complete\": true}\n");
  EXPECT_EQ(Read(file), "{\"complete\": true}\n");
  const std::string big(1 << 20, 'x');
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 4096;
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    studies::WriteFileAtomically(file, big);
  } catch (const sim::InputError& e) {
    threw = std::string(e.what()).find(file.string()) != std::string::npos;
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(Read(file), "{\"complete\": true}\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary left
  // and a write that succeeds replaces the file whole
  studies::WriteFileAtomically(file, big);
  EXPECT_EQ(Read(file), big);
}

// the stripe filter keeps the detections on the stripe's curve and drops the rows where another pixel won:
// u = 300 + 0.05 v + 2e-5 v² with 0.3 px noise, every 4th row replaced by a column 50–900 px away
TEST(StripeFilter, KeepsTheStripeAndDropsTheOffStripeRows) {
  sim::Rng rng(1, sim::StreamId("test.stripe_filter"), 0);
  std::vector<Eigen::Vector2d> uv;
  std::vector<bool> truth;
  for (int v = 0; v < 1200; v += 10) {
    const bool off = (v / 10) % 4 == 1;
    const double u = 300.0 + 0.05 * v + 2e-5 * v * v + (off ? rng.Uniform(50.0, 900.0) : rng.Normal(0.0, 0.3));
    uv.emplace_back(u, v);
    truth.push_back(!off);
  }
  EXPECT_EQ(sensors::laser::StripeInliers(uv), truth);
  // too few detections: none kept
  const std::vector<Eigen::Vector2d> few(uv.begin(), uv.begin() + 5);
  EXPECT_EQ(sensors::laser::StripeInliers(few), std::vector<bool>(5, false));
}

}  // namespace
}  // namespace seatwin::test
