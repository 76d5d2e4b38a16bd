#include "optics/triangulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace seatwin::optics {
namespace {

// signed distance between the camera line and a laser line (its zero is the distance minimum)
bool SignedMissOf(const Ray3& cam, const Ray3& laser, double* f) {
  const Eigen::Vector3d c = cam.dir.cross(laser.dir);
  const double cn = c.norm();
  if (cn < 1e-15) return false;
  *f = (laser.origin - cam.origin).dot(c) / cn;
  return true;
}

// the signed miss at α, tracing the laser ray
struct SignedMiss {
  const LaserProjector& projector;
  const MirrorAtStep& mirror;
  const Ray3& cam;
  int* evaluations;
  bool operator()(double alpha, double* f, Ray3* laser) const {
    ++*evaluations;
    const LaserRay r = projector.Trace(alpha, mirror);
    if (!r.valid || !SignedMissOf(cam, r.water, f)) return false;
    if (laser) *laser = r.water;
    return true;
  }
};

// one end of Brent's bracket: α, f(α) and the laser ray traced there
struct BracketEnd {
  double alpha = 0.0, f = 0.0;
  Ray3 laser;
};

// Brent's method (inverse quadratic interpolation, secant, bisection) on the signed miss inside the bracket
// [a, b] with f(a)·f(b) ≤ 0, until the bracket is below `tolerance_rad`. @return the root end (with its
// laser ray), or false when a trace fails
bool BrentRoot(const SignedMiss& miss, BracketEnd a, BracketEnd b, double tolerance_rad, BracketEnd* root) {
  BracketEnd c = a;
  double d = b.alpha - a.alpha, e = d;
  for (int it = 0; it < 100; ++it) {
    if (b.f * c.f > 0.0) {
      c = a;
      d = e = b.alpha - a.alpha;
    }
    if (std::abs(c.f) < std::abs(b.f)) {
      a = b;
      b = c;
      c = a;
    }
    const double tol = 0.5 * tolerance_rad;
    const double m = 0.5 * (c.alpha - b.alpha);
    if (std::abs(m) <= tol || b.f == 0.0) break;
    if (std::abs(e) >= tol && std::abs(a.f) > std::abs(b.f)) {
      double p, q;
      const double s = b.f / a.f;
      if (a.alpha == c.alpha) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        const double qq = a.f / c.f, r = b.f / c.f;
        p = s * (2.0 * m * qq * (qq - r) - (b.alpha - a.alpha) * (r - 1.0));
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
    b.alpha += std::abs(d) > tol ? d : std::copysign(tol, m);
    if (!miss(b.alpha, &b.f, &b.laser)) return false;
  }
  *root = b;
  return true;
}

// the point on the camera ray closest to the laser ray of the root
Triangulation PointOnCameraRay(const Ray3& camera_ray, const BracketEnd& root, int evaluations) {
  Triangulation out;
  out.evaluations = evaluations;
  double t_cam = 0.0;
  out.miss_m = LineLineDistance(camera_ray, root.laser, &t_cam, nullptr);
  if (t_cam <= 0.0) return out;
  out.alpha_rad = root.alpha;
  out.p_C = camera_ray.At(t_cam);
  out.valid = true;
  return out;
}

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
  int evaluations = 0;
  const SignedMiss miss{projector, mirror, camera_ray, &evaluations};
  // bracket: the fan's aperture, traced for every pixel
  BracketEnd a{projector.alpha_begin_rad(), 0.0, {}}, b{projector.alpha_end_rad(), 0.0, {}}, root;
  if (!miss(a.alpha, &a.f, nullptr) || !miss(b.alpha, &b.f, nullptr)) return {};
  if (a.f * b.f > 0.0) return {};
  if (!BrentRoot(miss, a, b, tolerance_rad, &root)) return {};
  // the root's laser ray traced again
  if (!miss(root.alpha, &root.f, &root.laser)) return {};
  return PointOnCameraRay(camera_ray, root, evaluations);
}

RayModelBracket MakeRayModelBracket(const LaserProjector& projector, const MirrorAtStep& mirror) {
  RayModelBracket out;
  out.mirror = mirror;
  out.alpha_lo_rad = projector.alpha_begin_rad();
  out.alpha_hi_rad = projector.alpha_end_rad();
  const LaserRay lo = projector.Trace(out.alpha_lo_rad, mirror), hi = projector.Trace(out.alpha_hi_rad, mirror);
  out.laser_lo = lo.water;
  out.laser_hi = hi.water;
  out.valid = lo.valid && hi.valid;
  return out;
}

Triangulation TriangulateRayModelWarm(const LaserProjector& projector, const RayModelBracket& bracket,
                                      const Ray3& camera_ray, double alpha_guess_rad, double probe_rad,
                                      double tolerance_rad) {
  int evaluations = 0;
  const SignedMiss miss{projector, bracket.mirror, camera_ray, &evaluations};
  if (!bracket.valid) return {};
  // the known points, in increasing α: the cached ends, the guess and the probe
  BracketEnd pts[4];
  int n = 0;
  pts[n++] = {bracket.alpha_lo_rad, 0.0, bracket.laser_lo};
  if (!SignedMissOf(camera_ray, bracket.laser_lo, &pts[0].f)) return {};
  for (const double alpha : {alpha_guess_rad, alpha_guess_rad + probe_rad}) {
    if (!(alpha > bracket.alpha_lo_rad && alpha < bracket.alpha_hi_rad)) continue;
    BracketEnd p{alpha, 0.0, {}};
    if (!miss(alpha, &p.f, &p.laser)) return {};
    int k = n++;
    for (; k > 1 && pts[k - 1].alpha > alpha; --k) pts[k] = pts[k - 1];
    pts[k] = p;
  }
  pts[n] = {bracket.alpha_hi_rad, 0.0, bracket.laser_hi};
  if (!SignedMissOf(camera_ray, bracket.laser_hi, &pts[n].f)) return {};
  ++n;
  // the narrowest neighbouring pair with the sign change
  for (int k = 0; k + 1 < n; ++k) {
    if (pts[k].f * pts[k + 1].f > 0.0) continue;
    BracketEnd root;
    if (!BrentRoot(miss, pts[k], pts[k + 1], tolerance_rad, &root)) return {};
    return PointOnCameraRay(camera_ray, root, evaluations);
  }
  return {};
}

double FanAngleThrough(const LaserProjector& projector, const MirrorAtStep& mirror, const Eigen::Vector3d& p_C) {
  double alpha = std::numeric_limits<double>::quiet_NaN();
  return projector.RayThrough(p_C, mirror, &alpha).valid ? alpha : std::numeric_limits<double>::quiet_NaN();
}

namespace {

// the signed miss f(α) and the camera-ray parameter t(α) of the closest point, with their α-derivatives, from
// the laser ray b = r_α,3 and its derivative b': c = d_a × d_b, f = (o_b − o_a)·ĉ,
// t = ((o_b − o_a) × d_b)·c/|c|²
struct MissJet {
  double f = 0.0, f1 = 0.0, t = 0.0, t1 = 0.0;
};

bool MissJetOf(const Ray3& cam, const Ray3& b, const Ray3& b1, MissJet* j) {
  const Eigen::Vector3d c = cam.dir.cross(b.dir), c1 = cam.dir.cross(b1.dir);
  const double cc = c.squaredNorm();
  if (cc < 1e-30) return false;
  const double cn = std::sqrt(cc);
  const Eigen::Vector3d w = b.origin - cam.origin;
  const Eigen::Vector3d ch = c / cn, ch1 = (c1 - ch * ch.dot(c1)) / cn;
  j->f = w.dot(ch);
  j->f1 = b1.origin.dot(ch) + w.dot(ch1);
  const Eigen::Vector3d wxd = w.cross(b.dir);
  const double N = wxd.dot(c);
  const double N1 = (b1.origin.cross(b.dir) + w.cross(b1.dir)).dot(c) + wxd.dot(c1);
  j->t = N / cc;
  j->t1 = (N1 - j->t * 2.0 * c.dot(c1)) / cc;
  return true;
}

}  // namespace

Triangulation TriangulateExactFast(const LaserProjector& projector, const StepSheet& sheet, const Ray3& camera_ray) {
  Triangulation out;
  const Triangulation cone = TriangulateCone(sheet, camera_ray);
  if (!cone.valid) return out;
  // α₀: the fan angle of the ray model through the cone's point
  double alpha = FanAngleThrough(projector, sheet.mirror, cone.p_C);
  if (!std::isfinite(alpha)) return out;
  for (int it = 0; it < 4; ++it) {
    Ray3 d_water;
    const LaserRay r = projector.TraceWithDerivative(alpha, sheet.mirror, &d_water);
    ++out.evaluations;
    MissJet j;
    if (!r.valid || !MissJetOf(camera_ray, r.water, d_water, &j) || j.f1 == 0.0) return out;
    // the Newton step, and the point extrapolated to it along the camera ray
    const double step = -j.f / j.f1;
    alpha += step;
    if (std::abs(step) <= 1e-4) {
      const double t = j.t + step * j.t1;
      if (!(t > 0.0)) return out;
      out.valid = true;
      out.alpha_rad = alpha;
      out.p_C = camera_ray.At(t);
      return out;
    }
  }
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

}  // namespace seatwin::optics
