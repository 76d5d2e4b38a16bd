#include "studies/cone_study.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace seatwin::studies {

using namespace seatwin::optics;
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

LaserScannerConfig WithAperture(LaserScannerConfig c, double aperture_deg) {
  c.laser.aperture_begin_deg = -0.5 * aperture_deg;
  c.laser.aperture_end_deg = 0.5 * aperture_deg;
  return c;
}

// the worst exact distance of points to a fitted cone
double WorstGeometric(const EllipticalCone& cone, const std::vector<Eigen::Vector3d>& points) {
  double worst = 0.0;
  for (const auto& p : points) worst = std::max(worst, ConeGeometricDistance(cone, p));
  return worst;
}

StudyFit FitAt(const LaserScannerConfig& config, double aperture_deg, double gamma_deg, const SheetSampling& sampling,
               int max_iterations) {
  const LaserScannerOptics o = BuildOptics(WithAperture(config, aperture_deg));
  const double step = StepForIncidence(o.projector, gamma_deg * kDeg);
  const SheetSamples s = SampleSheet(o.projector, step, sampling);
  const Eigen::Vector3d n = o.projector.port().geometry().normal;
  SheetFitOptions fo;
  fo.axis_hint = n;
  fo.max_iterations = max_iterations;
  const SheetFit f = FitSheet(s.points, s.rays, fo);
  StudyFit out;
  out.gamma_deg = gamma_deg;
  out.aperture_deg = aperture_deg;
  out.rays = static_cast<int>(s.rays.size());
  out.plane_worst_mm = f.plane_max_m * 1e3;
  out.plane_rms_mm = f.plane_rms_m * 1e3;
  out.cone_degenerate = !f.cone_valid;
  out.cone_converged = f.cone_converged;
  out.cone_iterations = f.cone_iterations;
  // a planar sheet is the b → 0 limit of the cone: report the plane's (exact) errors
  out.cone_worst_mm = f.cone_valid ? WorstGeometric(f.cone, s.points) * 1e3 : out.plane_worst_mm;
  out.cone_sampson_worst_mm = f.cone_valid ? f.cone_max_m * 1e3 : out.plane_worst_mm;
  out.cone_rms_mm = f.cone_valid ? f.cone_rms_m * 1e3 : out.plane_rms_mm;
  out.cone_cost_mm2 = f.cone_valid ? f.cone_cost_m2 * 1e6 : 0.5 * std::pow(f.plane_rms_m * 1e3, 2) * s.points.size();

  // the virtual source S: the laser origin mirrored in the mirror plane of this step
  const MirrorAtStep m = o.projector.Mirror(step);
  const Eigen::Vector3d L = o.projector.X_CL().translation();
  const Eigen::Vector3d S = L - 2.0 * m.plane.SignedDistance(L) * m.plane.normal;
  out.source_to_port_m = o.projector.port().geometry().inner_offset_m - n.dot(S);
  // where each refracted ray crosses the port-normal line through S
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  for (const Ray3& r : s.rays) {
    // a ray (nearly) along n has an ill-conditioned crossing; it does not bend, so it carries no spread
    if (r.dir.cross(n).norm() < 1e-3) continue;
    double z = 0.0, t = 0.0;
    out.line_miss_max_m = std::max(out.line_miss_max_m, LineLineDistance({S, n}, r, &z, &t));
    z_lo = std::min(z_lo, z);
    z_hi = std::max(z_hi, z);
  }
  out.apex_spread_mm = (z_hi - z_lo) * 1e3;
  if (gamma_deg > 0.0 && out.apex_spread_mm > 0.0)
    out.law_coefficient = out.cone_worst_mm / (out.apex_spread_mm * std::sin(gamma_deg * kDeg));

  // control: the same directions from one common point lie on a cone exactly
  if (f.cone_valid) {
    std::vector<Ray3> rays = s.rays;
    std::vector<Eigen::Vector3d> points;
    const Eigen::Vector3d origin = s.rays[s.rays.size() / 2].origin;
    for (Ray3& r : rays) {
      r.origin = origin;
      for (int k = 0; k < sampling.points_per_ray; ++k)
        points.push_back(r.At(sampling.first_m + k * sampling.spacing_m));
    }
    const SheetFit c = FitSheet(points, rays, fo);
    out.concurrent_cone_worst_mm = c.cone_valid ? WorstGeometric(c.cone, points) * 1e3 : c.plane_max_m * 1e3;
  }
  return out;
}

}  // namespace

double SheetIncidence(const LaserProjector& projector, double step) {
  const MirrorAtStep m = projector.Mirror(step);
  const double mid = 0.5 * (projector.alpha_begin_rad() + projector.alpha_end_rad());
  const double half = 0.25 * (projector.alpha_end_rad() - projector.alpha_begin_rad());
  const LaserRay r0 = projector.Trace(mid - half, m), r1 = projector.Trace(mid + half, m);
  const Eigen::Vector3d N = r1.air.dir.cross(r0.air.dir).normalized();
  return std::asin(std::clamp(projector.port().geometry().normal.dot(N), -1.0, 1.0));
}

double StepForIncidence(const LaserProjector& projector, double gamma_rad) {
  // secant on γ(s) − γ*, which is close to linear (2ρ per step)
  double s0 = 0.0, s1 = 0.5 * gamma_rad / projector.mirror().step_rad + 1.0;
  double f0 = SheetIncidence(projector, s0) - gamma_rad, f1 = SheetIncidence(projector, s1) - gamma_rad;
  for (int it = 0; it < 50 && std::abs(f1) > 1e-13 && f1 != f0; ++it) {
    const double s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
    s0 = s1;
    f0 = f1;
    s1 = s2;
    f1 = SheetIncidence(projector, s1) - gamma_rad;
  }
  return s1;
}

namespace {

// (b) a wide fan projected on a plane parallel to the viewport
void ProjectWideFan(const LaserScannerConfig& config, const ConeStudyOptions& opt, ConeStudy* study) {
  ConeStudy& out = *study;
  const LaserScannerOptics o = BuildOptics(WithAperture(config, opt.b_aperture_deg));
  const FlatPort& port = o.projector.port();
  const Eigen::Vector3d n = port.geometry().normal;
  const Plane3 screen{n, port.outer_plane().offset_m + opt.b_plane_distance_m};
  const Eigen::Vector3d ev = (Eigen::Vector3d::UnitY() - n.y() * n).normalized();
  const Eigen::Vector3d eu = ev.cross(n);
  for (int gi = 0; gi < opt.b_gamma_count; ++gi) {
    const double g = opt.b_gamma_min_deg +
                     (opt.b_gamma_max_deg - opt.b_gamma_min_deg) * gi / std::max(1, opt.b_gamma_count - 1);
    const MirrorAtStep m = o.projector.Mirror(StepForIncidence(o.projector, g * kDeg));
    for (int i = 0; i < opt.b_rays; ++i) {
      StudyProjection p;
      p.gamma_deg = g;
      const double alpha = o.projector.alpha_begin_rad() +
                           (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad()) * i / (opt.b_rays - 1);
      p.alpha_deg = alpha / kDeg;
      const LaserRay r = o.projector.Trace(alpha, m);
      double t = 0.0;
      if (r.valid && IntersectPlane(r.water, screen, &t)) {
        const Eigen::Vector3d q = r.water.At(t);
        p.u_m = q.dot(eu);
        p.v_m = q.dot(ev);
        p.valid = true;
      }
      out.b.push_back(p);
    }
  }
}

// (c): the knee (largest distance below the chord of the normalised curve) and the steepest rise of the
// cone-fit cost against aperture
void FindKnee(ConeStudy* study) {
  ConeStudy& out = *study;
  const double x0 = out.c.front().aperture_deg, x1 = out.c.back().aperture_deg;
  const double y0 = out.c.front().cone_cost_mm2, y1 = out.c.back().cone_cost_mm2;
  double best = -1.0, steep = -1.0;
  for (size_t i = 0; i < out.c.size(); ++i) {
    // knee: largest distance below the chord of the normalised curve
    const double X = (out.c[i].aperture_deg - x0) / (x1 - x0);
    const double Y = (out.c[i].cone_cost_mm2 - y0) / std::max(1e-300, y1 - y0);
    if (X - Y > best) {
      best = X - Y;
      out.c_knee_aperture_deg = out.c[i].aperture_deg;
    }
    if (i + 1 < out.c.size()) {
      const double slope = (out.c[i + 1].cone_cost_mm2 - out.c[i].cone_cost_mm2) /
                           (out.c[i + 1].aperture_deg - out.c[i].aperture_deg);
      if (slope > steep) {
        steep = slope;
        out.c_steepest_aperture_deg = 0.5 * (out.c[i].aperture_deg + out.c[i + 1].aperture_deg);
      }
    }
  }
}

// (d) beyond the thesis: thickness, glass index, water index, source-to-port distance
void VaryPort(const LaserScannerConfig& config, const ConeStudyOptions& opt, const SheetSampling& sa,
              ConeStudy* study) {
  ConeStudy& out = *study;
  for (double t : opt.d_thickness_m) {
    LaserScannerConfig c = config;
    c.laser_port.thickness_m = t;
    out.d_thickness.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa, opt.fit_max_iterations));
    out.d_thickness.back().parameter = t;
  }
  for (double ng : opt.d_glass_index) {
    LaserScannerConfig c = config;
    c.laser_port.glass_index = ng;
    out.d_glass.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa, opt.fit_max_iterations));
    out.d_glass.back().parameter = ng;
  }
  for (double nw : opt.d_water_index) {
    LaserScannerConfig c = config;
    c.water_index = nw;
    out.d_water.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa, opt.fit_max_iterations));
    out.d_water.back().parameter = nw;
  }
  for (double gap : opt.d_port_gap_m) {
    // the laser port moved along its normal: the source-to-port distance D changes, nothing else
    LaserScannerConfig c = config;
    c.laser_port.inner_offset_m = c.laser_port.normal.normalized().dot(c.mirror.X_CM.translation_m) + gap;
    out.d_port_gap.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa, opt.fit_max_iterations));
    out.d_port_gap.back().parameter = gap;
  }
}

}  // namespace

LawFit FitLawCoefficient(const std::vector<StudyFit>& fits, double gamma_min_deg, double gamma_max_deg) {
  LawFit out;
  double sxy = 0.0, sxx = 0.0;
  const auto in_range = [&](const StudyFit& f) {
    return f.gamma_deg >= gamma_min_deg - 1e-9 && f.gamma_deg <= gamma_max_deg + 1e-9;
  };
  for (const StudyFit& f : fits) {
    if (!in_range(f)) continue;
    const double x = f.apex_spread_mm * std::sin(f.gamma_deg * kDeg);
    sxy += x * f.cone_worst_mm;
    sxx += x * x;
    ++out.points;
  }
  if (out.points == 0 || !(sxx > 0.0)) return {};
  out.kappa = sxy / sxx;
  for (const StudyFit& f : fits)
    if (in_range(f) && f.cone_worst_mm > 0.0)
      out.worst_rel_residual = std::max(
          out.worst_rel_residual,
          std::abs(f.cone_worst_mm - out.kappa * f.apex_spread_mm * std::sin(f.gamma_deg * kDeg)) / f.cone_worst_mm);
  return out;
}

namespace {

// the trend of (a): slope over γ ≥ 5°, growth ratio, and the range of the law coefficient κ
void Trend(ConeStudy* study) {
  ConeStudy& out = *study;
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, at5 = 0.0;
  int k = 0;
  for (const StudyFit& f : out.a) {
    if (std::abs(f.gamma_deg - 5.0) < 1e-9) at5 = f.cone_worst_mm;
    if (f.gamma_deg < 5.0 - 1e-9) continue;
    sx += f.gamma_deg;
    sy += f.cone_worst_mm;
    sxx += f.gamma_deg * f.gamma_deg;
    sxy += f.gamma_deg * f.cone_worst_mm;
    ++k;
  }
  if (k >= 2) out.a_cone_slope_mm_per_deg = (k * sxy - sx * sy) / (k * sxx - sx * sx);
  if (at5 > 0.0 && !out.a.empty()) out.a_cone_growth_ratio = out.a.back().cone_worst_mm / at5;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto* set : {&out.a, &out.d_thickness, &out.d_glass, &out.d_water, &out.d_port_gap})
    for (const StudyFit& f : *set)
      if (f.law_coefficient > 0.0) {
        lo = std::min(lo, f.law_coefficient);
        hi = std::max(hi, f.law_coefficient);
      }
  if (hi > 0.0) {
    out.law_coefficient_min = lo;
    out.law_coefficient_max = hi;
  }
}

// the geometry used, for the report
std::string Geometry(const LaserScannerConfig& config, const ConeStudyOptions& opt, const ConeStudy& out) {
  std::ostringstream os;
  const Eigen::Vector3d n = config.laser_port.normal.normalized();
  os << "laser port: normal (" << n.x() << ", " << n.y() << ", " << n.z()
     << ") in C, inner interface n.p = " << config.laser_port.inner_offset_m << " m, thickness "
     << config.laser_port.thickness_m * 1e3 << " mm, glass index " << config.laser_port.glass_index << "; air "
     << config.air_index << ", water " << config.water_index << "; mirror axis at ("
     << config.mirror.X_CM.translation_m.transpose() << ") m with surface offset "
     << config.mirror.surface_offset_m * 1e3 << " mm; laser at (" << config.laser.X_CL.translation_m.transpose()
     << ") m; incidence set by the mirror step; samples every " << opt.a_sampling.spacing_m * 1e3 << " mm from "
     << opt.a_sampling.first_m * 1e3
     << " mm beyond the outer interface along each ray; virtual source to inner interface D = "
     << (out.a.empty() ? 0.0 : out.a.back().source_to_port_m) * 1e3 << " mm at the largest incidence; fits: "
     << "Ceres LM on the Sampson distance, up to " << opt.fit_max_iterations
     << " iterations; errors: exact orthogonal distances.";
  return os.str();
}

}  // namespace

ConeStudy RunConeStudy(const LaserScannerConfig& config, const ConeStudyOptions& opt) {
  ConeStudy out;
  // (a) plane and cone fit errors against incidence
  SheetSampling sa = opt.a_sampling;
  sa.rays = opt.a_rays;
  for (double g = 0.0; g <= opt.a_gamma_max_deg + 1e-9; g += opt.a_gamma_step_deg)
    out.a.push_back(FitAt(config, opt.a_aperture_deg, g, sa, opt.fit_max_iterations));
  ProjectWideFan(config, opt, &out);
  // (c) cone-fit cost against aperture at fixed incidence
  for (double ap = opt.c_aperture_min_deg; ap <= opt.c_aperture_max_deg + 1e-9; ap += opt.c_aperture_step_deg)
    out.c.push_back(FitAt(config, ap, opt.c_gamma_deg, sa, opt.fit_max_iterations));
  if (out.c.size() >= 3) FindKnee(&out);
  VaryPort(config, opt, sa, &out);
  Trend(&out);
  const LawFit law = FitLawCoefficient(out.a, opt.law_fit_gamma_min_deg, opt.law_fit_gamma_max_deg);
  out.law_coefficient_fit = law.kappa;
  out.law_fit_worst_rel_residual = law.worst_rel_residual;
  out.law_fit_points = law.points;
  out.geometry = Geometry(config, opt, out);
  return out;
}

}  // namespace seatwin::studies
