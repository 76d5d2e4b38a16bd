#pragma once
/// @file
/// The templated laser light path of the laser calibration residuals (calib_laser_in_air step 2 and
/// calib_laser_viewport step 4; automatic differentiation through the mirror and the port), the point-to-ray
/// error (A1)/(L1):
///   p1 = t_CL + λ1·r0 on the mirror {m·p = c}, λ1 = (c − m·t_CL)/(m·r0); r1 = r0 − 2(m·r0)m;
///   p2 = p1 + λ2·r1 on {n·p = d}; r2 = Snell(r1; η_ag); p3 = p2 + (t/(n·r2))·r2; r3 = Snell(r2; η_go);
///   e = r3 × (P − p3)
/// (frame C, metres; |e| is the distance of P to the outside ray r3). m, n unit; r0 unit.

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

}  // namespace seatwin::optics
