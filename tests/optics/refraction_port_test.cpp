// Closed-form checks of the optical primitives, the flat port, the pinhole and the refractive camera.
#include <gtest/gtest.h>

#include <cmath>

#include "optics/flat_port.h"
#include "optics/pinhole.h"
#include "optics/refraction.h"
#include "optics/refractive_camera.h"

namespace seatwin::optics {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Refract, SnellClosedFormAtEachAngle) {
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  for (double th : {0.0, 10.0, 30.0, 45.0, 60.0, 85.0}) {
    const Eigen::Vector3d d(std::sin(th * kDeg), 0.0, std::cos(th * kDeg));
    const Refraction r = Refract(d, n, 1.0003, 1.49);
    ASSERT_TRUE(r.transmitted);
    // n1 sin θ1 = n2 sin θ2, the transmitted ray stays in the plane of incidence, unit length
    const double sin_t = std::hypot(r.dir.x(), r.dir.y());
    EXPECT_NEAR(1.0003 * std::sin(th * kDeg), 1.49 * sin_t, 1e-14);
    EXPECT_NEAR(r.dir.y(), 0.0, 1e-15);
    EXPECT_NEAR(r.dir.norm(), 1.0, 1e-15);
    EXPECT_GT(r.dir.z(), 0.0);
  }
}

TEST(Refract, NormalOrientationDoesNotMatter) {
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.05, 1.0).normalized();
  const Refraction a = Refract(d, n, 1.49, 1.34), b = Refract(d, -n, 1.49, 1.34);
  EXPECT_LT((a.dir - b.dir).norm(), 1e-15);
}

TEST(Refract, TotalInternalReflectionIsData) {
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const double critical = std::asin(1.34 / 1.49);
  const Eigen::Vector3d below(std::sin(critical - 1e-6), 0.0, std::cos(critical - 1e-6));
  const Eigen::Vector3d above(std::sin(critical + 1e-6), 0.0, std::cos(critical + 1e-6));
  EXPECT_TRUE(Refract(below, n, 1.49, 1.34).transmitted);
  const Refraction r = Refract(above, n, 1.49, 1.34);
  EXPECT_FALSE(r.transmitted);
  // the reported direction is the mirror reflection
  EXPECT_LT((r.dir - Reflect(above, n)).norm(), 1e-15);
}

TEST(Reflect, LawOfReflection) {
  const Eigen::Vector3d m = Eigen::Vector3d(0.2, -0.4, 1.0).normalized();
  const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.3, -0.5).normalized();
  const Eigen::Vector3d r = Reflect(d, m);
  // equal angles, coplanar with d and m, unit length
  EXPECT_NEAR(r.dot(m), -d.dot(m), 1e-15);
  EXPECT_NEAR(r.dot(d.cross(m)), 0.0, 1e-15);
  EXPECT_NEAR(r.norm(), 1.0, 1e-15);
}

FlatPortGeometry Port() {
  return {.normal = Eigen::Vector3d(0.05, -0.03, 1.0).normalized(),
          .inner_offset_m = 0.012,
          .thickness_m = 0.015,
          .n_inside = 1.0003,
          .n_glass = 1.49,
          .n_outside = 1.34};
}

TEST(FlatPort, SnellInvariantAndParallelShiftInAir) {
  const FlatPort port(Port());
  const Ray3 in{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.2, 1.0).normalized()};
  const PortTrace tr = port.TraceOut(in);
  ASSERT_TRUE(tr.valid);
  const Eigen::Vector3d n = port.geometry().normal;
  auto sin_of = [&](const Eigen::Vector3d& d) { return d.cross(n).norm(); };
  EXPECT_NEAR(1.0003 * sin_of(in.dir), 1.49 * sin_of(tr.glass.dir), 1e-14);
  EXPECT_NEAR(1.49 * sin_of(tr.glass.dir), 1.34 * sin_of(tr.outside.dir), 1e-14);
  EXPECT_NEAR(port.outer_plane().SignedDistance(tr.outside.origin), 0.0, 1e-15);
  // in air both sides have the same index: the outgoing ray is parallel to the incoming one
  FlatPortGeometry g = Port();
  g.n_outside = g.n_inside;
  const PortTrace air = FlatPort(g).TraceOut(in);
  ASSERT_TRUE(air.valid);
  EXPECT_LT((air.outside.dir - in.dir).norm(), 1e-15);
}

TEST(FlatPort, ForwardSolveRoundTripAndIterations) {
  const FlatPort port(Port());
  int worst_it = 0;
  double worst_miss = 0.0;
  for (double ax = -0.6; ax <= 0.6; ax += 0.1)
    for (double ay = -0.5; ay <= 0.5; ay += 0.1) {
      const Ray3 in{Eigen::Vector3d::Zero(), Eigen::Vector3d(ax, ay, 1.0).normalized()};
      const PortTrace tr = port.TraceOut(in);
      ASSERT_TRUE(tr.valid);
      for (double range : {0.05, 0.5, 3.0}) {
        const Eigen::Vector3d p = tr.outside.At(range);
        const PortProjection pp = port.ProjectInward(Eigen::Vector3d::Zero(), p);
        ASSERT_TRUE(pp.valid);
        worst_it = std::max(worst_it, pp.iterations);
        worst_miss = std::max(worst_miss, (pp.dir_inside - in.dir).norm());
        EXPECT_LT((pp.outer_point - tr.outside.origin).norm(), 1e-12);
      }
    }
  EXPECT_LE(worst_it, 6);
  EXPECT_LT(worst_miss, 1e-13);
}

TEST(FlatPort, ForwardSolveRecoversTheTracedDirectionOnEveryLayerStack) {
  // the solve against the generating process: a direction traced out by vector Snell (TraceOut, no solve)
  // and a point on its outside ray must give back that direction and its outer-interface crossing, on
  // stacks where each layer is the densest or the least dense one (glass < water makes the glass the TIR
  // limit), up to 5e-4 rad short of grazing
  struct Stack {
    double na, ng, nw;
  };
  int worst_it = 0;
  double worst = 0.0, worst_outer = 0.0;
  for (const Stack st : {Stack{1.0003, 1.49, 1.34}, Stack{1.0003, 1.0003, 1.34}, Stack{1.0003, 1.77, 1.33},
                         Stack{1.0003, 1.49, 1.0003}, Stack{1.34, 1.49, 1.0003}, Stack{1.0003, 1.2, 1.34}}) {
    FlatPortGeometry g = Port();
    g.n_inside = st.na;
    g.n_glass = st.ng;
    g.n_outside = st.nw;
    const FlatPort port(g);
    // inside directions up to 5e-4 rad short of grazing in the least dense medium that bounds them
    const double sin_max = std::min({1.0, st.ng / st.na, st.nw / st.na}) * (1.0 - 5e-4);
    for (double f : {0.0, 0.05, 0.3, 0.6, 0.9, 0.99, 1.0})
      for (double phi : {0.3, 2.1, 4.4}) {
        const double sa = f * sin_max;
        const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - g.normal.x() * g.normal;
        const Eigen::Vector3d u = e1.normalized(), w = g.normal.cross(u);
        const Eigen::Vector3d d = std::sqrt(1.0 - sa * sa) * g.normal + sa * (std::cos(phi) * u + std::sin(phi) * w);
        const PortTrace tr = port.TraceOut({Eigen::Vector3d::Zero(), d});
        ASSERT_TRUE(tr.valid) << st.na << " " << st.ng << " " << st.nw << " f " << f;
        for (double range : {1e-4, 0.05, 1.0, 20.0}) {
          const Eigen::Vector3d p = tr.outside.At(range);
          const PortProjection pp = port.ProjectInward(Eigen::Vector3d::Zero(), p);
          ASSERT_TRUE(pp.valid);
          worst = std::max(worst, (pp.dir_inside - d).norm());
          worst_outer = std::max(worst_outer, (pp.outer_point - tr.outside.origin).norm() / (1.0 + range));
          worst_it = std::max(worst_it, pp.iterations);
        }
      }
  }
  // rounding level: 1.2e-14 and 5.2e-14 measured
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worst_outer, 1e-13);
  // up to 5e-4 rad from grazing the solve stays within its 6 evaluations
  EXPECT_LE(worst_it, 6);
}

TEST(FlatPort, ForwardSolveNeedsOneEvaluationOverTheImage) {
  // the scanner's camera port (10 mm PMMA 10 mm in front of the centre) over a 1920 x 1200, f = 1900 image
  const FlatPort port({.normal = Eigen::Vector3d::UnitZ(),
                       .inner_offset_m = 0.01,
                       .thickness_m = 0.01,
                       .n_inside = 1.0003,
                       .n_glass = 1.49,
                       .n_outside = 1.34});
  long evaluations = 0, points = 0;
  for (double x = -0.51; x <= 0.51; x += 0.03)
    for (double y = -0.32; y <= 0.32; y += 0.04)
      for (double range : {0.3, 1.0, 3.0}) {
        const PortTrace tr = port.TraceOut({Eigen::Vector3d::Zero(), Eigen::Vector3d(x, y, 1.0).normalized()});
        evaluations += port.ProjectInward(Eigen::Vector3d::Zero(), tr.outside.At(range)).iterations;
        ++points;
      }
  // the guess is good enough that nearly every point needs one evaluation (the previous guess needed 2)
  EXPECT_LT(static_cast<double>(evaluations) / points, 1.2);
}

TEST(FlatPort, GaussNewtonBaselineAgrees) {
  const FlatPort port(Port());
  const Ray3 in{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, -0.3, 1.0).normalized()};
  const Eigen::Vector3d p = port.TraceOut(in).outside.At(0.8);
  const PortProjection gn = port.ProjectInwardGaussNewton(Eigen::Vector3d::Zero(), p);
  ASSERT_TRUE(gn.valid);
  EXPECT_LT((gn.dir_inside - in.dir).norm(), 1e-10);
  EXPECT_GT(gn.iterations, 1);
}

TEST(FlatPort, RejectsPointsInsideThePort) {
  const FlatPort port(Port());
  EXPECT_FALSE(port.ProjectInward(Eigen::Vector3d::Zero(), {0.0, 0.0, 0.015}).valid);
}

TEST(Pinhole, UndistortInvertsDistort) {
  const Pinhole cam({.width_px = 1920,
                     .height_px = 1200,
                     .fx_px = 1900,
                     .fy_px = 1890,
                     .cx_px = 960.2,
                     .cy_px = 601.1,
                     .k1 = -0.12,
                     .k2 = 0.05,
                     .k3 = -0.01,
                     .p1 = 3e-4,
                     .p2 = -2e-4});
  for (double x = -0.5; x <= 0.5; x += 0.05)
    for (double y = -0.35; y <= 0.35; y += 0.05) {
      const Eigen::Vector2d xy(x, y);
      bool ok = false;
      const Eigen::Vector2d back = cam.FromPixel(cam.ToPixel(xy), &ok);
      ASSERT_TRUE(ok);
      EXPECT_LT((back - xy).norm(), 1e-14);
    }
}

TEST(Pinhole, DistortionJacobianMatchesFiniteDifferences) {
  PinholeIntrinsics k;
  k.k1 = -0.12;
  k.k2 = 0.05;
  k.k3 = -0.01;
  k.p1 = 3e-4;
  k.p2 = -2e-4;
  const Pinhole cam(k);
  const Eigen::Vector2d xy(0.31, -0.22);
  Eigen::Matrix2d J;
  cam.Distort(xy, &J);
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d h = Eigen::Vector2d::Zero();
    h[k] = 1e-6;
    const Eigen::Vector2d fd = (cam.Distort(xy + h) - cam.Distort(xy - h)) / 2e-6;
    EXPECT_LT((fd - J.col(k)).norm(), 1e-8);
  }
}

TEST(RefractiveCamera, PixelRayPointPixelRoundTripBelow1e9px) {
  const RefractiveCamera cam({.width_px = 1920,
                              .height_px = 1200,
                              .fx_px = 1900,
                              .fy_px = 1900,
                              .cx_px = 959.5,
                              .cy_px = 599.5,
                              .k1 = -0.05,
                              .k2 = 0.02,
                              .k3 = 0.0,
                              .p1 = 1e-4,
                              .p2 = -1e-4},
                             Port());
  double worst = 0.0;
  for (double u = 0.0; u < 1920.0; u += 97.3)
    for (double v = 0.0; v < 1200.0; v += 71.1) {
      const CameraRay ray = cam.PixelToWaterRay({u, v});
      ASSERT_TRUE(ray.valid);
      for (double range : {0.1, 1.0, 4.0}) {
        const CameraProjection pr = cam.Project(ray.water.At(range));
        ASSERT_TRUE(pr.valid);
        EXPECT_TRUE(pr.in_image);
        EXPECT_LE(pr.iterations, 6);
        worst = std::max(worst, (pr.uv_px - Eigen::Vector2d(u, v)).norm());
      }
    }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace seatwin::optics
