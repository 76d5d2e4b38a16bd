#include "optics/laser_projector.h"

#include <cmath>

namespace seatwin::optics {
namespace {

// the derivative of a point carried along d to the plane {n·p = offset}: p = o + t d, t = (offset − n·o)/(n·d)
Eigen::Vector3d HitDerivative(const Eigen::Vector3d& n, const Eigen::Vector3d& d, double t, const Eigen::Vector3d& o1,
                              const Eigen::Vector3d& d1) {
  const double t1 = -(n.dot(o1) + t * n.dot(d1)) / n.dot(d);
  return o1 + t1 * d + t * d1;
}

// the derivative of Refract(d, normal, n1, n2).dir (transmitted) for a change d1 of d
Eigen::Vector3d RefractDerivative(const Eigen::Vector3d& d, const Eigen::Vector3d& d1, const Eigen::Vector3d& normal,
                                  const Refraction& r, double n1, double n2) {
  const Eigen::Vector3d m = normal.dot(d) > 0.0 ? Eigen::Vector3d(-normal) : normal;
  const double eta = n1 / n2;
  const double c1 = -m.dot(d1);
  const double ct1 = eta * eta * r.cos_incidence * c1 / r.cos_transmission;
  return eta * d1 + (eta * c1 - ct1) * m;
}

}  // namespace

LaserProjector::LaserProjector(const Eigen::Isometry3d& X_CL, const GalvoMirror& mirror, const FlatPortGeometry& port,
                               double alpha_begin_rad, double alpha_end_rad)
    : X_CL_(X_CL), mirror_(mirror), port_(port), alpha0_(alpha_begin_rad), alpha1_(alpha_end_rad) {}

MirrorAtStep LaserProjector::Mirror(double step) const {
  MirrorAtStep out;
  out.angle_rad = step * mirror_.step_rad;
  // m(s) = R_CM·Rx(sρ)·z_M
  const Eigen::Vector3d m_M(0.0, -std::sin(out.angle_rad), std::cos(out.angle_rad));
  const Eigen::Vector3d m_C = mirror_.X_CM.linear() * m_M;
  out.plane = {m_C, m_C.dot(mirror_.X_CM.translation()) + mirror_.surface_offset_m};
  return out;
}

LaserRay LaserProjector::Trace(double alpha_rad, const MirrorAtStep& mirror) const {
  LaserRay out;
  // r_α,0 from the laser origin
  const Ray3 r0{X_CL_.translation(), X_CL_.linear() * Eigen::Vector3d(std::cos(alpha_rad), std::sin(alpha_rad), 0.0)};
  // reflection on the mirror surface: r_α,1
  double t = 0.0;
  if (!IntersectPlane(r0, mirror.plane, &t)) return out;
  out.mirror_point = r0.At(t);
  out.air = {out.mirror_point, Reflect(r0.dir, mirror.plane.normal)};
  // refraction at π_L,0 and π_L,1: r_α,3
  const PortTrace tr = port_.TraceOut(out.air);
  out.tir = tr.tir;
  if (!tr.valid) return out;
  out.water = tr.outside;
  out.valid = true;
  return out;
}

namespace {

// d r_α,3/dα from the chain's values: the emitted direction d0 and its derivative d0', the mirror hit
// o + t_m d0 (plane normal m), the air direction d1 = Reflect(d0, m)
Ray3 WaterRayDerivative(const FlatPortGeometry& g, const Eigen::Vector3d& m, const Eigen::Vector3d& d0,
                        const Eigen::Vector3d& d0_1, double t_m, const Eigen::Vector3d& mirror_point,
                        const Eigen::Vector3d& d1) {
  const Eigen::Vector3d& n = g.normal;
  const Eigen::Vector3d pm_1 = HitDerivative(m, d0, t_m, Eigen::Vector3d::Zero(), d0_1);
  // reflection r_α,1, the inner interface and the glass ray r_α,2
  const Eigen::Vector3d d1_1 = Reflect(d0_1, m);
  const double t_0 = (g.inner_offset_m - n.dot(mirror_point)) / n.dot(d1);
  const Eigen::Vector3d p0_1 = HitDerivative(n, d1, t_0, pm_1, d1_1);
  const Refraction r0 = Refract(d1, n, g.n_inside, g.n_glass);
  const Eigen::Vector3d d2_1 = RefractDerivative(d1, d1_1, n, r0, g.n_inside, g.n_glass);
  // the outer interface and the water ray r_α,3
  const Refraction r1 = Refract(r0.dir, n, g.n_glass, g.n_outside);
  return {HitDerivative(n, r0.dir, g.thickness_m / n.dot(r0.dir), p0_1, d2_1),
          RefractDerivative(r0.dir, d2_1, n, r1, g.n_glass, g.n_outside)};
}

}  // namespace

LaserRay LaserProjector::TraceWithDerivative(double alpha_rad, const MirrorAtStep& mirror, Ray3* d_water_dalpha) const {
  LaserRay out;
  const FlatPortGeometry& g = port_.geometry();
  const Eigen::Vector3d& m = mirror.plane.normal;
  const Eigen::Vector3d& n = g.normal;
  // r_α,0 and its derivative; the mirror hit; the reflection r_α,1
  const Eigen::Vector3d& o = X_CL_.translation();
  const double ca = std::cos(alpha_rad), sa = std::sin(alpha_rad);
  const Eigen::Vector3d d0 = X_CL_.linear().col(0) * ca + X_CL_.linear().col(1) * sa;
  const Eigen::Vector3d d0_1 = X_CL_.linear().col(1) * ca - X_CL_.linear().col(0) * sa;
  const double md = m.dot(d0);
  if (std::abs(md) < 1e-15) return out;
  const double t_m = (mirror.plane.offset_m - m.dot(o)) / md;
  if (t_m < 0.0) return out;
  out.mirror_point = o + t_m * d0;
  out.air = {out.mirror_point, Reflect(d0, m)};
  const Eigen::Vector3d pm_1 = HitDerivative(m, d0, t_m, Eigen::Vector3d::Zero(), d0_1);
  const Eigen::Vector3d d1_1 = Reflect(d0_1, m);
  // the inner interface and the glass ray r_α,2
  const Eigen::Vector3d& d1 = out.air.dir;
  const double nd1 = n.dot(d1);
  if (nd1 <= 0.0) return out;
  const double t_0 = (g.inner_offset_m - n.dot(out.mirror_point)) / nd1;
  if (t_0 < 0.0) return out;
  const Eigen::Vector3d p0 = out.mirror_point + t_0 * d1;
  const Eigen::Vector3d p0_1 = HitDerivative(n, d1, t_0, pm_1, d1_1);
  const Refraction r0 = Refract(d1, n, g.n_inside, g.n_glass);
  if (!r0.transmitted) return out;
  const Eigen::Vector3d d2_1 = RefractDerivative(d1, d1_1, n, r0, g.n_inside, g.n_glass);
  // the outer interface and the water ray r_α,3
  const double t_1 = g.thickness_m / n.dot(r0.dir);
  const Refraction r1 = Refract(r0.dir, n, g.n_glass, g.n_outside);
  if (!r1.transmitted) return out;
  out.water = {p0 + t_1 * r0.dir, r1.dir};
  *d_water_dalpha = {HitDerivative(n, r0.dir, t_1, p0_1, d2_1),
                     RefractDerivative(r0.dir, d2_1, n, r1, g.n_glass, g.n_outside)};
  out.valid = true;
  return out;
}

LaserRay LaserProjector::RayThrough(const Eigen::Vector3d& p_C, const MirrorAtStep& mirror, double* alpha_rad,
                                    Ray3* d_water_dalpha) const {
  LaserRay out;
  const Eigen::Vector3d& o = X_CL_.translation();
  const Eigen::Vector3d& m = mirror.plane.normal;
  // the virtual source: the laser origin mirrored in the mirror plane; the air ray from it through the port
  const Eigen::Vector3d source = o - 2.0 * mirror.plane.SignedDistance(o) * m;
  const PortProjection pp = port_.ProjectInward(source, p_C);
  if (!pp.valid) return out;
  const Eigen::Vector3d d0 = Reflect(pp.dir_inside, m);
  const double t_m = (mirror.plane.offset_m - m.dot(o)) / m.dot(d0);
  out.mirror_point = o + t_m * d0;
  out.air = {out.mirror_point, pp.dir_inside};
  out.water = {pp.outer_point, (p_C - pp.outer_point).normalized()};
  out.valid = t_m > 0.0;
  if (alpha_rad) {
    const Eigen::Vector3d d_L = X_CL_.linear().transpose() * d0;
    *alpha_rad = std::atan2(d_L.y(), d_L.x());
  }
  if (d_water_dalpha)
    *d_water_dalpha = WaterRayDerivative(port_.geometry(), m, d0, X_CL_.linear().col(2).cross(d0), t_m,
                                         out.mirror_point, pp.dir_inside);
  return out;
}

}  // namespace seatwin::optics
