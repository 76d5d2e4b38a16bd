// The vehicle scanner's scan clouds (optics/stripe_cloud.h): stripe pixels detected on formed images by the
// vehicle sensor (sensors/laser/laser_stripes.h), triangulated from the record alone with the scanner's
// description, lie on the known surfaces they came from; the per-point covariance is J Σ_uv Jᵀ of rank ≤ 2.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "analytic_scene.h"
#include "optics/stripe_cloud.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/ply.h"
#include "sim/pose.h"

namespace seatwin::sensors::laser {
namespace {

// the full-resolution default scanner without noise or light curtain, 11 steps across the fan; the exact
// ray model triangulates (the cone's own model error, up to 0.24 mm at 1.5 m at the fan's steepest steps, is
// docs/laser.md §4's subject, not the record's)
optics::LaserScannerConfig NoiseFreeScanner() {
  optics::LaserScannerConfig c;
  c.triangulation.method = "ray";
  c.imaging.noise = false;
  c.water.backscatter_samples = 0;
  c.scan.step_begin = -1300;
  c.scan.step_end = 1300;
  c.scan.step_stride = 260;
  c.scan.camera_rate_hz = 10.0;
  return c;
}

struct ScanOfScene {
  std::vector<sim::LaserStripes> records;
  std::vector<LaserStripesTruth> truths;
  std::vector<optics::ScanCloud> clouds;
};

// one scan from a vehicle that does not move (X_WB fixed), triangulated from the records alone
ScanOfScene ScanStill(const optics::LaserScannerConfig& c, const sim::PoseVec& X_WB, const sim::PoseVec& X_BC,
                      const render::RayScene& scene) {
  const LaserStripeModel model(c, LaserStripeMount{.X_BC_true = X_BC, .X_BC_nominal = X_BC}, 0.0);
  ScanOfScene out;
  for (std::uint64_t k = 0; k < model.steps().size(); ++k) {
    sim::TrajectorySample x;
    x.t_ns = sim::SecondsToNs(static_cast<double>(k) / c.scan.camera_rate_hz);
    x.X_WB = X_WB;  // zero velocity
    LaserStripesOutput s = model.Sample(x, scene, LaserStripeState{}, 3, k);
    out.records.push_back(std::move(s.stripes));
    out.truths.push_back(std::move(s.truth));
  }
  const optics::StripeTriangulator triangulator(c, model.sigma_uv_px());
  out.clouds = optics::TriangulateScans(triangulator, out.records, 2);
  return out;
}

// the largest distance of the cloud's points (placed in W with the camera pose) from the true surface of the
// object each came from; false peaks (no true stripe on the row) counted apart
struct SurfaceFit {
  double worst_m = 0.0;
  std::size_t points = 0, false_peaks = 0;
};

template <class Distance>
SurfaceFit FitToSurface(const ScanOfScene& s, const Eigen::Isometry3d& X_WC, const Distance& distance) {
  SurfaceFit fit;
  for (const optics::ScanCloud& c : s.clouds)
    for (std::size_t n = 0; n < c.size(); ++n) {
      const auto [k, i] = c.source[n];
      const int object = s.truths[k].object_id[i];
      if (object < 0) {
        ++fit.false_peaks;
        continue;
      }
      fit.worst_m = std::max(fit.worst_m, std::abs(distance(object, Eigen::Vector3d(X_WC * c.p_C[n]))));
      ++fit.points;
    }
  return fit;
}

TEST(ScanCloud, StillScanOfAWallAndABallLiesOnTheirSurfacesWithinATenthOfAMillimetre) {
  // a wall 1.3 m ahead of the camera with a ball of 0.2 m radius in front of it; camera = vehicle frame
  testing::AnalyticScene scene;
  const double wall_z = 1.3, r = 0.2;
  const Eigen::Vector3d ball(0.05, 0.0, 1.0);
  scene.AddPlane(Eigen::Vector3d::UnitZ(), wall_z);
  scene.AddSphere(ball, r);
  const ScanOfScene s = ScanStill(NoiseFreeScanner(), sim::PoseVec::Zero(), sim::PoseVec::Zero(), scene);
  ASSERT_EQ(s.clouds.size(), 1u);
  std::size_t on_ball = 0, grazing = 0;
  double grazing_worst_m = 0.0;
  // a row crossed by the stripe on the ball and on the wall beside it has one detection, on either segment
  // (the brighter); the truth names the segment at the true centre: the distance is to the nearer surface.
  // Near the ball's silhouette (the camera ray more than 75° off the normal) the stripe's image widens
  // unevenly and the detector's column is biased (0.7 px): those points are held to 0.2 mm apart.
  const SurfaceFit fit = FitToSurface(s, Eigen::Isometry3d::Identity(), [&](int object, const Eigen::Vector3d& p) {
    on_ball += object == 1;
    const double d = std::min(std::abs(p.z() - wall_z), std::abs((p - ball).norm() - r));
    if (object == 1 && std::abs((p - ball).normalized().dot(p.normalized())) < std::cos(75.0 * M_PI / 180.0)) {
      ++grazing, grazing_worst_m = std::max(grazing_worst_m, d);
      return 0.0;
    }
    return d;
  });
  RecordProperty("worst_mm", std::to_string(fit.worst_m * 1e3));
  RecordProperty("grazing_worst_mm", std::to_string(grazing_worst_m * 1e3));
  EXPECT_GT(fit.points, 8000u);
  EXPECT_GT(on_ball, 1500u);
  EXPECT_LT(fit.worst_m, 0.1e-3);
  EXPECT_LT(grazing, on_ball / 8);
  EXPECT_LT(grazing_worst_m, 0.2e-3);
  EXPECT_LT(fit.false_peaks, fit.points / 200);
  // every point carries a covariance J Σ_uv Jᵀ: symmetric, positive semi-definite, rank ≤ 2 (on the cone)
  const optics::ScanCloud& c = s.clouds[0];
  for (std::size_t n = 0; n < c.size(); n += 97) {
    const Eigen::Matrix3d& P = c.cov_C_m2[n];
    EXPECT_LT((P - P.transpose()).norm(), 1e-15);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues();
    EXPECT_GT(ev[2], 1e-12);                   // a column error of 0.3 px moves a point at 1 m by > 1 µm
    EXPECT_LT(std::abs(ev[0]), 1e-9 * ev[2]);  // row exact and the cone: rank 1 here
  }
}

TEST(ScanCloud, PosedVehicleAndMountPlaceTheSensorFrameCloudOnATiltedWall) {
  // the vehicle rolled, pitched and yawed somewhere in W, the scanner on a bow mount looking down-forward; the
  // wall 1.0 m along the camera axis, tilted 10° about the camera's x axis (the detector's bias on a slanted
  // stripe, 0.03 px at the image's last rows, is 0.16 mm at 1.5 m and 20°)
  const sim::PoseVec X_WB = sim::MakePose(3.0, -2.0, 4.0, 0.1, -0.05, 0.7);
  const sim::PoseVec X_BC = sim::MakePose(0.5, 0.1, 0.3, 0.2, 0.4, 1.5707963267948966);
  const Eigen::Isometry3d X_WC = sim::ToIsometry(sim::Compound(X_WB, X_BC));
  const Eigen::Vector3d n_C = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) *
                              Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n_W = X_WC.linear() * n_C, q_W = X_WC * Eigen::Vector3d(0.0, 0.0, 1.0);
  testing::AnalyticScene scene;
  scene.AddPlane(n_W, n_W.dot(q_W));
  const ScanOfScene s = ScanStill(NoiseFreeScanner(), X_WB, X_BC, scene);
  const SurfaceFit fit = FitToSurface(s, X_WC, [&](int, const Eigen::Vector3d& p) { return n_W.dot(p - q_W); });
  RecordProperty("worst_mm", std::to_string(fit.worst_m * 1e3));
  EXPECT_GT(fit.points, 8000u);
  EXPECT_LT(fit.worst_m, 0.1e-3);
  // the table of docs/dataset.md, and the PLY reads back to the cloud (float32)
  const sim::PlyTable t = sim::PlyFromBinary(optics::ScanCloudPly(s.clouds[0]), "scan");
  ASSERT_EQ(t.rows(), s.clouds[0].size());
  std::vector<std::string> names;
  for (const auto& [name, col] : t.float_columns) names.push_back(name);
  for (const auto& [name, col] : t.int_columns) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "u_px", "v_px", "intensity_dn", "cov_xx", "cov_xy",
                                             "cov_xz", "cov_yy", "cov_yz", "cov_zz", "image", "step"}));
  EXPECT_EQ((*t.Float("z"))[10], static_cast<float>(s.clouds[0].p_C[10].z()));
  EXPECT_EQ((*t.Float("cov_xz"))[10], static_cast<float>(s.clouds[0].cov_C_m2[10](0, 2)));
}

}  // namespace
}  // namespace seatwin::sensors::laser
