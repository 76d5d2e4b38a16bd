#include "sensors/laser/triangulation.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace seatwin::sensors::laser {
namespace {

// signed distance between the camera line and the laser line at α (its zero is the distance minimum)
struct SignedMiss {
  const LaserProjector& projector;
  const MirrorAtStep& mirror;
  const Ray3& cam;
  int* evaluations;
  bool operator()(double alpha, double* f, Ray3* laser) const {
    ++*evaluations;
    const LaserRay r = projector.Trace(alpha, mirror);
    if (!r.valid) return false;
    const Eigen::Vector3d c = cam.dir.cross(r.water.dir);
    const double cn = c.norm();
    if (cn < 1e-15) return false;
    *f = (r.water.origin - cam.origin).dot(c) / cn;
    if (laser) *laser = r.water;
    return true;
  }
};

}  // namespace

SheetSamples SampleSheet(const LaserProjector& projector, double step, const SheetSampling& sampling) {
  SheetSamples out;
  const MirrorAtStep mirror = projector.Mirror(step);
  const double a0 = projector.alpha_begin_rad(), a1 = projector.alpha_end_rad();
  for (int i = 0; i < sampling.rays; ++i) {
    const double alpha = sampling.rays == 1 ? 0.5 * (a0 + a1) : a0 + (a1 - a0) * i / (sampling.rays - 1);
    const LaserRay r = projector.Trace(alpha, mirror);
    if (!r.valid) {
      ++out.invalid_rays;
      continue;
    }
    out.rays.push_back(r.water);
    for (int k = 0; k < sampling.points_per_ray; ++k)
      out.points.push_back(r.water.At(sampling.first_m + k * sampling.spacing_m));
  }
  return out;
}

StepSheet CalibrateStep(const LaserProjector& projector, double step, const SheetSampling& sampling) {
  StepSheet out;
  out.step = step;
  out.mirror = projector.Mirror(step);
  const SheetSamples s = SampleSheet(projector, step, sampling);
  SheetFitOptions options;
  options.axis_hint = projector.port().geometry().normal;
  out.fit = FitSheet(s.points, s.rays, options);
  // widen the extent by 2% of its span so edge pixels are kept
  if (out.fit.cone_valid)
    out.cone = MakeConeKernel(out.fit.cone, 0.02 * (out.fit.cone.beta_end_rad - out.fit.cone.beta_begin_rad));
  return out;
}

Triangulation TriangulateRayModel(const LaserProjector& projector, const MirrorAtStep& mirror, const Ray3& camera_ray,
                                  double tolerance_rad) {
  Triangulation out;
  SignedMiss miss{projector, mirror, camera_ray, &out.evaluations};
  // bracket: the fan's aperture
  double a = projector.alpha_begin_rad(), b = projector.alpha_end_rad();
  double fa = 0.0, fb = 0.0;
  if (!miss(a, &fa, nullptr) || !miss(b, &fb, nullptr)) return out;
  if (fa * fb > 0.0) return out;
  // brent's method (inverse quadratic interpolation, secant, bisection)
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 0; it < 100; ++it) {
    if (fb * fc > 0.0) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 0.5 * tolerance_rad;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) break;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        const double qq = fa / fc, r = fb / fc;
        p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
        q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0)
        q = -q;
      else
        p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = d;
      }
    } else {
      d = m;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : std::copysign(tol, m);
    if (!miss(b, &fb, nullptr)) return out;
  }
  // the point on the camera ray closest to the laser ray
  Ray3 laser;
  double f = 0.0;
  if (!miss(b, &f, &laser)) return out;
  double t_cam = 0.0;
  out.miss_m = LineLineDistance(camera_ray, laser, &t_cam, nullptr);
  if (t_cam <= 0.0) return out;
  out.alpha_rad = b;
  out.p_C = camera_ray.At(t_cam);
  out.valid = true;
  return out;
}

Triangulation TriangulateCone(const StepSheet& sheet, const Ray3& camera_ray) {
  if (!sheet.fit.cone_valid) return TriangulatePlane(sheet, camera_ray);
  Triangulation out;
  const SurfaceHit h = IntersectCone(sheet.cone, camera_ray);
  out.valid = h.valid;
  out.p_C = h.point;
  return out;
}

Triangulation TriangulatePlane(const StepSheet& sheet, const Ray3& camera_ray) {
  Triangulation out;
  const SurfaceHit h = IntersectSheetPlane(sheet.fit.plane, camera_ray);
  out.valid = h.valid;
  out.p_C = h.point;
  return out;
}

}  // namespace seatwin::sensors::laser
