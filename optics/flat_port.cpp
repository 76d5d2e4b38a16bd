#include "optics/flat_port.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/assert.h"

namespace seatwin::optics {
namespace {

// an orthonormal basis (e1, e2) of the plane perpendicular to n
void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = (a - a.dot(n) * n).normalized();
  *e2 = n.cross(*e1);
}

}  // namespace

FlatPort::FlatPort(const FlatPortGeometry& geometry) : g_(geometry) {
  SEATWIN_DEMAND(std::abs(g_.normal.norm() - 1.0) < 1e-9);
  SEATWIN_DEMAND(g_.thickness_m > 0.0 && g_.n_inside > 0.0 && g_.n_glass > 0.0 && g_.n_outside > 0.0);
  inner_ = inner_plane();
  outer_ = outer_plane();
  // the layers' tangents as functions of one layer's tangent: tan θ_k = r u/√(1 + k u²), r = n_j/n_k, k = 1 − r²
  const double idx[3] = {g_.n_inside, g_.n_glass, g_.n_outside};
  least_dense_ = 0;
  for (int i = 1; i < 3; ++i)
    if (idx[i] < idx[least_dense_]) least_dense_ = i;
  for (int i = 0; i < 3; ++i) {
    layer_r_[i] = idx[least_dense_] / idx[i];
    layer_k_[i] = 1.0 - layer_r_[i] * layer_r_[i];
  }
  for (int i = 0; i < 2; ++i) {
    guess_r_[i] = g_.n_outside / idx[i];
    guess_k_[i] = 1.0 - guess_r_[i] * guess_r_[i];
  }
  water_r_ = g_.n_outside / idx[least_dense_];
  water_k_ = 1.0 - water_r_ * water_r_;
}

PortTrace FlatPort::TraceOut(const Ray3& inside) const {
  PortTrace out;
  // inner interface π₀: inside → glass
  double t0 = 0.0;
  if (g_.normal.dot(inside.dir) <= 0.0 || !IntersectPlane(inside, inner_, &t0)) return out;
  out.inner_point = inside.At(t0);
  const Refraction r0 = Refract(inside.dir, g_.normal, g_.n_inside, g_.n_glass);
  if (!r0.transmitted) {
    out.tir = true;
    return out;
  }
  out.glass = {out.inner_point, r0.dir};
  // outer interface π₁: glass → outside
  const double t1 = g_.thickness_m / g_.normal.dot(r0.dir);
  const Eigen::Vector3d outer_point = out.inner_point + t1 * r0.dir;
  const Refraction r1 = Refract(r0.dir, g_.normal, g_.n_glass, g_.n_outside);
  if (!r1.transmitted) {
    out.tir = true;
    return out;
  }
  out.outside = {outer_point, r1.dir};
  out.valid = true;
  return out;
}

PortProjection FlatPort::ProjectInward(const Eigen::Vector3d& centre, const Eigen::Vector3d& p) const {
  PortProjection out;
  const Eigen::Vector3d& n = g_.normal;
  // docs/laser.md (2.1) port-aligned cylindrical coordinates of p about the axis through the centre
  const Eigen::Vector3d v = p - centre;
  const double z = n.dot(v);
  const Eigen::Vector3d radial = v - z * n;
  const double rho2 = radial.squaredNorm();
  AxialFrame f;
  f.D = g_.inner_offset_m - n.dot(centre);
  f.T = g_.thickness_m;
  f.W = z - f.D - f.T;
  if (f.D <= 0.0 || f.W <= 0.0) return out;
  // on the axis: no bending
  if (rho2 < 1e-30 * std::max(1.0, z * z)) {
    out.valid = true;
    out.dir_inside = n;
    out.outer_point = centre + (f.D + f.T) * n;
    return out;
  }
  f.rho = std::sqrt(rho2);
  f.er = radial / f.rho;
  return PathFromTangent(centre, f, SolveRadialBalance(f, InitialTangent(f)));
}

double FlatPort::InitialTangent(const AxialFrame& f) const {
  const double h[3] = {f.D, f.T, f.W};
  // docs/laser.md (2.3) in the water tangent τ: exact for the water leg, the thin layers by the series
  // tan θ_k ≈ r_k τ (1 − ½k_kτ² + ⅜k_k²τ⁴) about the paraxial root (r_k = n_w/n_k, k_k = 1 − r_k²)
  double tau = f.rho / (f.W + f.D * guess_r_[0] + f.T * guess_r_[1]);
  double den = f.W;
  for (int i = 0; i < 2; ++i) {
    const double x = guess_k_[i] * tau * tau;
    den += h[i] * guess_r_[i] * (1.0 + x * (-0.5 + 0.375 * x));
  }
  tau = f.rho / den;
  // τ → u, the tangent in the least dense layer m, clamped into the bracket [0, ρ/h_m]
  const double hi = f.rho / h[least_dense_];
  double u = tau;
  if (least_dense_ != 2) {
    const double w = 1.0 + water_k_ * tau * tau;
    u = w > 0.0 ? water_r_ * tau / std::sqrt(w) : hi;
  }
  return std::clamp(u, 0.0, hi);
}

FlatPort::LayerTangents FlatPort::TangentsAt(double u) const {
  LayerTangents l;
  for (int i = 0; i < 3; ++i) {
    if (i == least_dense_) {
      l.t[i] = u;
      l.d1[i] = 1.0;
      l.d2[i] = 0.0;
      continue;
    }
    // docs/laser.md (2.2) φ = r u q, φ' = r q³, φ'' = −3 r k u q⁵ with q = 1/√(1 + k u²)
    const double q = 1.0 / std::sqrt(1.0 + layer_k_[i] * u * u), q2 = q * q;
    l.t[i] = layer_r_[i] * u * q;
    l.d1[i] = layer_r_[i] * q * q2;
    l.d2[i] = -3.0 * layer_k_[i] * u * l.d1[i] * q2;
  }
  return l;
}

FlatPort::HalleyState FlatPort::SolveRadialBalance(const AxialFrame& f, double u0) const {
  // G(u) = h_m u + Σ h_k φ_k(u) − ρ is increasing and concave with no asymptote, G(0) < 0 ≤ G(ρ/h_m)
  const double h[3] = {f.D, f.T, f.W};
  double lo = 0.0, hi = f.rho / h[least_dense_];
  HalleyState s;
  s.u = u0;
  for (; s.iterations < 6; ++s.iterations) {
    s.at_last = TangentsAt(s.u);
    double g = -f.rho, g1 = 0.0, g2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      g += h[i] * s.at_last.t[i];
      g1 += h[i] * s.at_last.d1[i];
      g2 += h[i] * s.at_last.d2[i];
    }
    s.g = g;
    s.du = 0.0;
    if (g == 0.0) {
      ++s.iterations;
      break;
    }
    if (g > 0.0)
      hi = std::min(hi, s.u);
    else
      lo = std::max(lo, s.u);
    // docs/laser.md (2.4) Halley's step, bisection when it leaves the bracket
    const double newton = g / g1;
    double step = newton / (1.0 - 0.5 * newton * g2 / g1);
    if (!std::isfinite(step)) step = newton;
    double u_new = s.u - step;
    const bool bisect = !(u_new >= lo && u_new <= hi);
    if (bisect) u_new = 0.5 * (lo + hi);
    s.du = u_new - s.u;
    s.u = u_new;
    // cubic convergence: after a Halley step below 1e-5 (relative) the error is below rounding
    if (!bisect && std::abs(s.du) <= 1e-5 * (1.0 + s.u)) {
      ++s.iterations;
      break;
    }
  }
  return s;
}

PortProjection FlatPort::PathFromTangent(const Eigen::Vector3d& centre, const AxialFrame& f,
                                         const HalleyState& s) const {
  PortProjection out;
  const Eigen::Vector3d& n = g_.normal;
  // docs/laser.md (2.5) the layer tangents at the final u, carried from the last evaluation to second order (error
  // O(du³))
  const LayerTangents& l = s.at_last;
  const double du = s.du;
  double tan_a = l.t[0] + du * (l.d1[0] + 0.5 * du * l.d2[0]);
  const double tan_g = l.t[1] + du * (l.d1[1] + 0.5 * du * l.d2[1]);
  if (least_dense_ == 0) tan_a = s.u;
  // inside direction from its tangent, and the crossing of the outer interface
  const double cos_a = 1.0 / std::sqrt(1.0 + tan_a * tan_a), sin_a = tan_a * cos_a;
  out.dir_inside = cos_a * n + sin_a * f.er;
  out.outer_point = centre + (f.D + f.T) * n + (f.D * tan_a + f.T * (least_dense_ == 1 ? s.u : tan_g)) * f.er;
  out.invariant = g_.n_inside * sin_a;
  out.iterations = s.iterations;
  out.residual_m = std::abs(s.g);
  out.valid = true;
  return out;
}

PortProjection FlatPort::ProjectInwardGaussNewton(const Eigen::Vector3d& centre, const Eigen::Vector3d& p) const {
  PortProjection out;
  const Eigen::Vector3d& n = g_.normal;
  Eigen::Vector3d e1, e2;
  TangentBasis(n, &e1, &e2);
  const Eigen::Vector3d v = p - centre;
  const double z = n.dot(v);
  if (z <= g_.inner_offset_m + g_.thickness_m - n.dot(centre)) return out;
  // residual: the perpendicular miss of p by the traced outside ray, in the tangent basis
  auto residual = [&](const Eigen::Vector2d& x, Eigen::Vector2d* r) {
    const Eigen::Vector3d d = (n + x.x() * e1 + x.y() * e2).normalized();
    const PortTrace tr = TraceOut({centre, d});
    if (!tr.valid) return false;
    const Eigen::Vector3d w = p - tr.outside.origin;
    const Eigen::Vector3d miss = w - w.dot(tr.outside.dir) * tr.outside.dir;
    *r = {miss.dot(e1), miss.dot(e2)};
    return true;
  };
  // straight-line initial guess
  Eigen::Vector2d x(v.dot(e1) / z, v.dot(e2) / z);
  Eigen::Vector2d r;
  if (!residual(x, &r)) return out;
  // Newton on the 2-D residual with a forward-difference Jacobian (h ≈ √ε), stopped like ProjectInward: after
  // a step below the size at which the convergence puts the next error below rounding (quadratic: 1e-8
  // relative), with no evaluation after it
  const double h = 1e-8;
  int it = 0;
  for (; it < 100; ++it) {
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d xp = x, rp;
      xp[k] += h;
      if (!residual(xp, &rp)) return out;
      J.col(k) = (rp - r) / h;
    }
    const Eigen::Vector2d step = -J.partialPivLu().solve(r);
    x += step;
    if (step.norm() <= 1e-8 * (1.0 + x.norm())) {
      ++it;
      break;
    }
    if (!residual(x, &r)) return out;
  }
  out.dir_inside = (n + x.x() * e1 + x.y() * e2).normalized();
  const PortTrace tr = TraceOut({centre, out.dir_inside});
  out.outer_point = tr.outside.origin;
  out.invariant = g_.n_inside * std::sqrt(std::max(0.0, 1.0 - std::pow(n.dot(out.dir_inside), 2)));
  out.iterations = it;
  out.residual_m = r.norm();
  out.valid = tr.valid;
  return out;
}

}  // namespace seatwin::optics
