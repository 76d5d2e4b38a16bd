#pragma once
/// @file
/// The templated laser light path of the laser calibration residuals (calib_laser_in_air step 2 and
/// calib_laser_viewport step 4; automatic differentiation through the mirror and the port), the point-to-ray
/// error (A1)/(L1):
///   p1 = t_CL + λ1·r0 on the mirror {m·p = c}, λ1 = (c − m·t_CL)/(m·r0); r1 = r0 − 2(m·r0)m;
///   p2 = p1 + λ2·r1 on {n·p = d}; r2 = Snell(r1; η_ag); p3 = p2 + (t/(n·r2))·r2; r3 = Snell(r2; η_go);
///   e = r3 × (P − p3)
/// (frame C, metres; |e| is the distance of P to the outside ray r3). m, n unit; r0 unit.

#include <ceres/rotation.h>

#include <Eigen/Core>

#include "optics/calib_snell.h"

namespace seatwin::optics {

/// The port slab the ray crosses: normal n (inside → outside), inner offset d = n·p, thickness t and the
/// index ratios η_ag = n_inside/n_glass, η_go = n_glass/n_outside.
template <class T>
struct CalibSlab {
  T n[3];
  T offset, thickness;
  double eta_ag, eta_go;
};

template <class T>
T CalibDot(const T* a, const T* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// e = r3 × (P − p3) for the ray leaving t_CL along r0, reflected on {m·p = m_offset}, through `slab`.
template <class T>
void CalibLaserPathError(const T* t_CL, const T* r0, const T* m, const T& m_offset, const CalibSlab<T>& slab,
                         const double* P, T* e) {
  T p1[3], r1[3], p2[3], r2[3], p3[3], r3[3];
  const T mr0 = CalibDot(m, r0);
  const T l1 = (m_offset - CalibDot(m, t_CL)) / mr0;
  for (int i = 0; i < 3; ++i) {
    p1[i] = t_CL[i] + l1 * r0[i];
    r1[i] = r0[i] - 2.0 * mr0 * m[i];
  }
  const T l2 = (slab.offset - CalibDot(slab.n, p1)) / CalibDot(slab.n, r1);
  for (int i = 0; i < 3; ++i) p2[i] = p1[i] + l2 * r1[i];
  CalibSnell(r1, slab.n, slab.eta_ag, r2);
  const T l3 = slab.thickness / CalibDot(slab.n, r2);
  for (int i = 0; i < 3; ++i) p3[i] = p2[i] + l3 * r2[i];
  CalibSnell(r2, slab.n, slab.eta_go, r3);
  const T q[3] = {P[0] - p3[0], P[1] - p3[1], P[2] - p3[2]};
  e[0] = r3[1] * q[2] - r3[2] * q[1];
  e[1] = r3[2] * q[0] - r3[0] * q[2];
  e[2] = r3[0] * q[1] - r3[1] * q[0];
}

// v in C of R0·Exp(w)·v_local (a rotation about the nominal R0 by the rotation vector w)
template <class T>
void Rotate(const Eigen::Matrix3d& R0, const T* w, const T* v_local, T* out) {
  T u[3];
  ceres::AngleAxisRotatePoint(w, v_local, u);
  for (int i = 0; i < 3; ++i) out[i] = R0(i, 0) * u[0] + R0(i, 1) * u[1] + R0(i, 2) * u[2];
}

// (A2) the datasheet priors of the laser's parameters p (InAirLaserParameters' layout: p[1] δ, p[2] the mirror's
// roll about its axis (w_M x), p[7..9] t_CL, p[10..12] the laser's rotation vector), weighted w = scale / prior σ:
// δ, the roll, and the laser's focal point within its fan plane, R_CLᵀ(t_CL − t0_L) x, y (steps 2 and the joint
// refinement of 2 and 4)
struct LaserPriorResidual {
  Eigen::Matrix3d R0_L;
  Eigen::Vector3d t0_L;
  double delta0, w_delta, w_roll, w_focal;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = w_delta * (p[1] - delta0);
    r[1] = w_roll * p[2];
    T d[3], d_L0[3], d_L[3];
    for (int i = 0; i < 3; ++i) d[i] = p[7 + i] - t0_L[i];
    for (int i = 0; i < 3; ++i) d_L0[i] = R0_L(0, i) * d[0] + R0_L(1, i) * d[1] + R0_L(2, i) * d[2];
    const T minus_w[3] = {-p[10], -p[11], -p[12]};
    ceres::AngleAxisRotatePoint(minus_w, d_L0, d_L);
    r[2] = w_focal * d_L[0];
    r[3] = w_focal * d_L[1];
    return true;
  }
};

}  // namespace seatwin::optics
