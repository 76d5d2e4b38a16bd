#pragma once
// Reference forward solve kept for the differential test (a rewritten algorithm is compared with the one it
// replaced): the previous FlatPort::ProjectInward, safeguarded Halley on the Snell invariant s (docs/physics.md
// §1.3, F(s) = 0), written against the public geometry only. Returns the inside unit direction from the
// origin-centred camera.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "sensors/laser/flat_port.h"

namespace seatwin::sensors::laser::reference {

struct ReferenceProjection {
  bool valid = false;
  Eigen::Vector3d dir_inside = Eigen::Vector3d::UnitZ();
  int iterations = 0;
};

inline ReferenceProjection ProjectInwardInvariant(const FlatPortGeometry& g, const Eigen::Vector3d& p) {
  ReferenceProjection out;
  const Eigen::Vector3d& n = g.normal;
  const double z = n.dot(p);
  const Eigen::Vector3d radial = p - z * n;
  const double rho = radial.norm();
  const double D = g.inner_offset_m, T = g.thickness_m, W = z - D - T;
  if (D <= 0.0 || W <= 0.0) return out;
  const double na = g.n_inside, ng = g.n_glass, nw = g.n_outside;
  out.valid = true;
  if (rho < 1e-15 * std::max(1.0, z)) {
    out.dir_inside = n;
    return out;
  }
  const Eigen::Vector3d er = radial / rho;
  const double n_lo = std::min({na, ng, nw}), n_hi = std::max({na, ng, nw});
  const double sin_straight = rho / std::sqrt(rho * rho + z * z);
  double lo = n_lo * sin_straight;
  double hi = std::min({n_lo * (1.0 - 1e-15), n_hi * sin_straight, rho / (D / na + T / ng + W / nw)});
  const double tau = rho / (W + D * nw / na + T * nw / ng);
  double s = std::clamp(nw * tau / std::sqrt(1.0 + tau * tau), lo, hi);
  // one layer's radial offset per unit axial length and its two derivatives in s
  auto layer = [&s](double n2, double* g0, double* g1, double* g2) {
    const double r = 1.0 / std::sqrt(n2 - s * s), r3 = r * r * r;
    *g0 = s * r;
    *g1 = n2 * r3;
    *g2 = 3.0 * n2 * s * r3 * r * r;
  };
  for (int it = 0; it < 50; ++it) {
    double a0, a1, a2, b0, b1, b2, c0, c1, c2;
    layer(na * na, &a0, &a1, &a2);
    layer(ng * ng, &b0, &b1, &b2);
    layer(nw * nw, &c0, &c1, &c2);
    const double f = D * a0 + T * b0 + W * c0 - rho;
    out.iterations = it + 1;
    if (f == 0.0) break;
    const double f1 = D * a1 + T * b1 + W * c1, f2 = D * a2 + T * b2 + W * c2;
    if (f > 0.0)
      hi = std::min(hi, s);
    else
      lo = std::max(lo, s);
    const double newton = f / f1;
    double s_new = s - newton / (1.0 - 0.5 * newton * f2 / f1);
    if (!(s_new >= lo && s_new <= hi)) s_new = 0.5 * (lo + hi);
    const double ds = s_new - s;
    s = s_new;
    if (std::abs(ds) <= 1e-15 * s) break;
  }
  const double sin_a = s / na;
  out.dir_inside = std::sqrt(1.0 - sin_a * sin_a) * n + sin_a * er;
  return out;
}

}  // namespace seatwin::sensors::laser::reference
