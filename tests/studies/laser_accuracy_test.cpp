// The accuracy experiments' measurements (studies/laser_accuracy*.h): the prism's planes, edge and angle on an
// exact synthetic point set (closed form: 200 mm, 64°), then on rendered noise-free scans of the true scanner,
// and the wall's flatness with the true description against a bent (plane-model) one.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "studies/laser_accuracy.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

constexpr double kDeg = M_PI / 180.0;

// points on the two sloped faces of the exact prism (frame P of scenes/tank.h: base edge on x at z = 0, apex
// at z = −h, extruded along y) and on its base plane beside it, moved by X
void ExactPrism(const Eigen::Isometry3d& X, std::vector<Eigen::Vector3d>* faces, std::vector<Eigen::Vector3d>* base) {
  const double e = 0.2, h = 0.1 * std::tan(58.0 * kDeg), L = 0.082;
  // s = 0 at the base edge, 1 at the ridge; the last ten 0.2 mm apart (within RANSAC's 2 mm of both faces)
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 10; ++j) {
      const double s = i <= 40 ? i / 40.0 : 1.0 - (i - 40) * 0.001, y = -0.5 * L + L * j / 10.0;
      faces->push_back(X * Eigen::Vector3d(-0.5 * e * (1 - s), y, -h * s));
      faces->push_back(X * Eigen::Vector3d(0.5 * e * (1 - s), y, -h * s));
      base->push_back(X * Eigen::Vector3d(-0.15 - 0.2 * s, y, 0.0));
      base->push_back(X * Eigen::Vector3d(0.15 + 0.2 * s, y + 0.01 * s, 0.0));
    }
}

TEST(LaserAccuracyGeometry, ExactPrismGivesItsEdgeAndApexAngle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.4, 1.0).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.05, -0.1, 0.8);
  std::vector<Eigen::Vector3d> faces, base;
  ExactPrism(X, &faces, &base);
  const PrismMeasurement m = MeasurePrism(faces, base, Eigen::Vector3d::Zero());
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.edge_m * 1e3, 200.0, 1e-6);
  EXPECT_NEAR(m.apex_angle_deg, 64.0, 1e-6);
  // every point on its own face (the ones near the ridge are within the threshold of both planes)
  EXPECT_EQ(m.face_points[0] + m.face_points[1], static_cast<int>(faces.size()));
  EXPECT_LT(std::max(m.face_rms_m[0], m.face_rms_m[1]), 1e-12);
}

TEST(LaserAccuracyGeometry, PlaneIntersectionAndFlatnessClosedForms) {
  const Plane3 a{Eigen::Vector3d::UnitX(), 1.0}, b{Eigen::Vector3d::UnitY(), 2.0};
  const auto l = IntersectPlanes(a, b);
  ASSERT_TRUE(l);
  EXPECT_NEAR((l->point - Eigen::Vector3d(1, 2, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(l->direction.z()), 1.0, 1e-15);
  // a wall at ±1 mm alternately about z = 1 m: mean |d| = max |d| = 1 mm
  std::vector<Eigen::Vector3d> w;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) w.emplace_back(0.01 * i, 0.01 * j, 1.0 + ((i + j) % 2 ? 1e-3 : -1e-3));
  const Flatness f = MeasureFlatness(w);
  EXPECT_NEAR(f.mean_abs_m, 1e-3, 1e-12);
  EXPECT_NEAR(f.max_abs_m, 1e-3, 1e-12);
}

// the quick scanner (960 × 600), noise-free, the prism or the wall rendered at every 24th step
optics::LaserScannerConfig NoiseFree() {
  optics::LaserScannerConfig c = QuickNominalScanner();
  c.imaging.noise = false;
  return c;
}

TEST(LaserAccuracy, NoiseFreeScansOfThePrismWithTheTrueDescription) {
  const optics::LaserScannerConfig truth = NoiseFree();
  AccuracyOptions o = DefaultAccuracyOptions(true, 1, 2);
  o.grid.stride = 24;
  o.row_stride = 4;
  for (int k : {2}) {
    const auto rays = render::RayScene::Build(PrismScene(PrismPose(k, 4)));
    const auto det = ScanDetections(truth, *rays, o.grid.Steps(), o.row_stride, 1, 0, 2);
    const DescriptionModel model(truth, "cone", o.grid);
    const PrismMeasurement m = MeasurePrism(TriangulateDetections(model, det, 0, 2),
                                            TriangulateDetections(model, det, 1, 2), Eigen::Vector3d::Zero());
    ASSERT_TRUE(m.valid) << k;
    // the stripe detector's bias on slanted faces (and the cone's fit error) only: ≤ 0.3 mm, ≤ 0.05°
    EXPECT_NEAR(m.edge_m * 1e3, 200.0, 0.3) << k;
    EXPECT_NEAR(m.apex_angle_deg, 64.0, 0.05) << k;
  }
}

TEST(LaserAccuracy, WallIsFlatWithTheTrueDescriptionAndBentWithPlanes) {
  const optics::LaserScannerConfig truth = NoiseFree();
  StepGrid grid;
  grid.stride = 48;
  const auto rays = render::RayScene::Build(WallScene(1.0));
  const auto det = ScanDetections(truth, *rays, grid.Steps(), 6, 1, 0, 2);
  const Flatness cone = MeasureFlatness(TriangulateDetections(DescriptionModel(truth, "cone", grid), det, 0, 2));
  const Flatness plane = MeasureFlatness(TriangulateDetections(DescriptionModel(truth, "plane", grid), det, 0, 2));
  ASSERT_GT(cone.points, 1000);
  EXPECT_EQ(cone.points, plane.points);
  constexpr double kBoundM = 0.4e-3;  // max |d| of a flat wall at 1 m, noise-free, true cones
  EXPECT_LT(cone.max_abs_m, kBoundM) << plane.max_abs_m;
  EXPECT_GT(plane.max_abs_m, kBoundM) << cone.max_abs_m;
}

}  // namespace
}  // namespace seatwin::studies

namespace seatwin::studies {
namespace {

TEST(LaserAccuracy, NoiseFreeGaugeBlocksWithTheTrueDescription) {
  optics::LaserScannerConfig truth = QuickNominalScanner();
  truth.imaging.noise = false;
  AccuracyOptions o = DefaultAccuracyOptions(true, 1, 2);
  o.wall_ranges_m.clear();
  o.prism_poses = 0;
  const AccuracyScans scans = RenderAccuracyScans(truth, o);
  const AccuracyFigures f = MeasureAccuracy(truth, "cone", scans, o);
  ASSERT_EQ(f.gauge_water.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(f.gauge_water[i].valid) << i;
    // (G1)'s end sampling (the stripes every gauge_step_stride steps) and the detector at the block's edges
    EXPECT_NEAR(f.gauge_water[i].length_m, kGaugeLengthsM[i], 0.5e-3) << i;
    EXPECT_NEAR(f.gauge_air[i].length_m, kGaugeLengthsM[i], 0.5e-3) << i;
  }
}

}  // namespace
}  // namespace seatwin::studies
