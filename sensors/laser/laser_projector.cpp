#include "sensors/laser/laser_projector.h"

#include <cmath>

namespace seatwin::sensors::laser {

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

}  // namespace seatwin::sensors::laser
