#include "sensors/laser/cone_study.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace seatwin::sensors::laser {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

LaserScannerConfig WithAperture(LaserScannerConfig c, double aperture_deg) {
  c.laser.aperture_begin_deg = -0.5 * aperture_deg;
  c.laser.aperture_end_deg = 0.5 * aperture_deg;
  return c;
}

StudyFit FitAt(const LaserScannerConfig& config, double aperture_deg, double gamma_deg,
               const SheetSampling& sampling) {
  const LaserScannerOptics o = BuildOptics(WithAperture(config, aperture_deg));
  const double step = StepForIncidence(o.projector, gamma_deg * kDeg);
  const SheetSamples s = SampleSheet(o.projector, step, sampling);
  SheetFitOptions fo;
  fo.axis_hint = o.projector.port().geometry().normal;
  const SheetFit f = FitSheet(s.points, s.rays, fo);
  StudyFit out;
  out.gamma_deg = gamma_deg;
  out.aperture_deg = aperture_deg;
  out.rays = static_cast<int>(s.rays.size());
  out.plane_worst_mm = f.plane_max_m * 1e3;
  out.plane_rms_mm = f.plane_rms_m * 1e3;
  out.cone_degenerate = !f.cone_valid;
  // a planar sheet is the b → 0 limit of the cone: report the plane's (exact) errors
  out.cone_worst_mm = f.cone_valid ? f.cone_max_m * 1e3 : out.plane_worst_mm;
  out.cone_rms_mm = f.cone_valid ? f.cone_rms_m * 1e3 : out.plane_rms_mm;
  out.cone_cost_mm2 = f.cone_valid ? f.cone_cost_m2 * 1e6 : 0.5 * std::pow(f.plane_rms_m * 1e3, 2) * s.points.size();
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

ConeStudy RunConeStudy(const LaserScannerConfig& config, const ConeStudyOptions& opt) {
  ConeStudy out;
  // (a) plane and cone fit errors against incidence
  SheetSampling sa = opt.a_sampling;
  sa.rays = opt.a_rays;
  for (double g = 0.0; g <= opt.a_gamma_max_deg + 1e-9; g += opt.a_gamma_step_deg)
    out.a.push_back(FitAt(config, opt.a_aperture_deg, g, sa));

  // (b) a 175° fan projected on a plane parallel to the viewport
  {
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

  // (c) cone-fit cost against aperture at fixed incidence
  for (double ap = opt.c_aperture_min_deg; ap <= opt.c_aperture_max_deg + 1e-9; ap += opt.c_aperture_step_deg)
    out.c.push_back(FitAt(config, ap, opt.c_gamma_deg, sa));
  if (out.c.size() >= 3) {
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

  // (d) beyond the thesis: thickness, glass index, water index
  for (double t : opt.d_thickness_m) {
    LaserScannerConfig c = config;
    c.laser_port.thickness_m = t;
    out.d_thickness.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa));
    out.d_thickness.back().parameter = t;
  }
  for (double ng : opt.d_glass_index) {
    LaserScannerConfig c = config;
    c.laser_port.glass_index = ng;
    out.d_glass.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa));
    out.d_glass.back().parameter = ng;
  }
  for (double nw : opt.d_water_index) {
    LaserScannerConfig c = config;
    c.water_index = nw;
    out.d_water.push_back(FitAt(c, opt.a_aperture_deg, opt.d_gamma_deg, sa));
    out.d_water.back().parameter = nw;
  }

  // the geometry used, for the report
  std::ostringstream os;
  const Eigen::Vector3d n = config.laser_port.normal.normalized();
  os << "laser port: normal (" << n.x() << ", " << n.y() << ", " << n.z() << ") in C, inner interface n.p = "
     << config.laser_port.inner_offset_m << " m, thickness " << config.laser_port.thickness_m * 1e3
     << " mm, glass index " << config.laser_port.glass_index << "; air " << config.air_index << ", water "
     << config.water_index << "; mirror axis at (" << config.mirror.X_CM.translation_m.transpose()
     << ") m with surface offset " << config.mirror.surface_offset_m * 1e3 << " mm; laser at ("
     << config.laser.X_CL.translation_m.transpose() << ") m; incidence set by the mirror step; samples every "
     << opt.a_sampling.spacing_m * 1e3 << " mm from " << opt.a_sampling.first_m * 1e3
     << " mm beyond the outer interface along each ray.";
  out.geometry = os.str();
  return out;
}

}  // namespace seatwin::sensors::laser
