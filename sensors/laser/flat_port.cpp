#include "sensors/laser/flat_port.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sim/assert.h"

namespace seatwin::sensors::laser {
namespace {

// radial offset per unit axial length of a layer, and its first two derivatives in s
struct LayerTerm {
  double g, g1, g2;
};

inline LayerTerm Layer(double s, double n2) {
  const double r = 1.0 / std::sqrt(n2 - s * s);
  const double r3 = r * r * r;
  return {s * r, n2 * r3, 3.0 * n2 * s * r3 * r * r};
}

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
  n_lo_ = std::min({g_.n_inside, g_.n_glass, g_.n_outside});
  n_hi_ = std::max({g_.n_inside, g_.n_glass, g_.n_outside});
  s_max_ = n_lo_ * (1.0 - 1e-15);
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
  // port-aligned cylindrical coordinates of p about the axis through the centre
  const Eigen::Vector3d v = p - centre;
  const double z = n.dot(v);
  const Eigen::Vector3d radial = v - z * n;
  const double rho = radial.norm();
  const double D = g_.inner_offset_m - n.dot(centre);
  const double T = g_.thickness_m;
  const double W = z - D - T;
  if (D <= 0.0 || W <= 0.0) return out;
  const double na = g_.n_inside, ng = g_.n_glass, nw = g_.n_outside;
  const double na2 = na * na, ng2 = ng * ng, nw2 = nw * nw;
  // on the axis: no bending
  if (rho < 1e-15 * std::max(1.0, z)) {
    out.valid = true;
    out.dir_inside = n;
    out.outer_point = centre + (D + T) * n;
    return out;
  }
  const Eigen::Vector3d er = radial / rho;
  // brackets: pinhole (air) guess below the root, all-in-the-slowest-medium guess above it
  const double sin_straight = rho / std::sqrt(rho * rho + z * z);
  double lo = n_lo_ * sin_straight;
  double hi = std::min(s_max_, n_hi_ * sin_straight);
  // paraxial guess: g(s; n) ≥ s/n makes it an upper bracket too, tight for small angles
  const double s_par = rho / (D / na + T / ng + W / nw);
  hi = std::min(hi, s_par);
  // start from the guess that is exact for the water leg (linear in its tangent τ) and paraxial for the
  // thin layers: τ₀ = ρ / (W + D·n_w/n_a + T·n_w/n_g), s₀ = n_w τ₀/√(1 + τ₀²)
  const double tau = rho / (W + D * nw / na + T * nw / ng);
  double s = std::clamp(nw * tau / std::sqrt(1.0 + tau * tau), lo, hi);
  double f = 0.0;
  int it = 0;
  // safeguarded Halley on F(s) (monotone, convex)
  double radial_air = 0.0, radial_glass = 0.0;  // D·g_a, T·g_g at the last evaluation
  for (; it < 6; ++it) {
    const LayerTerm a = Layer(s, na2), gl = Layer(s, ng2), w = Layer(s, nw2);
    radial_air = D * a.g;
    radial_glass = T * gl.g;
    f = radial_air + radial_glass + W * w.g - rho;
    if (f == 0.0) break;
    const double f1 = D * a.g1 + T * gl.g1 + W * w.g1;
    const double f2 = D * a.g2 + T * gl.g2 + W * w.g2;
    if (f > 0.0) hi = std::min(hi, s);
    else lo = std::max(lo, s);
    const double newton = f / f1;
    double step = newton / (1.0 - 0.5 * newton * f2 / f1);
    if (!std::isfinite(step)) step = newton;
    double s_new = s - step;
    if (!(s_new >= lo && s_new <= hi)) s_new = 0.5 * (lo + hi);
    const double ds = s_new - s;
    s = s_new;
    // cubic convergence: after a Halley step below 1e-7 the error is below rounding; carry the radial
    // offsets to the new s to first order (their error is then O(ds²))
    if (std::abs(ds) <= 1e-7 * s && s_new != 0.5 * (lo + hi)) {
      radial_air += D * a.g1 * ds;
      radial_glass += T * gl.g1 * ds;
      ++it;
      break;
    }
  }
  // inside direction and the crossing of the outer interface
  const double sin_a = s / na;
  out.dir_inside = std::sqrt(1.0 - sin_a * sin_a) * n + sin_a * er;
  out.outer_point = centre + (D + T) * n + (radial_air + radial_glass) * er;
  out.invariant = s;
  out.iterations = it;
  out.residual_m = std::abs(f);
  out.valid = true;
  return out;
}

PortProjection FlatPort::ProjectInwardGaussNewton(const Eigen::Vector3d& centre,
                                                  const Eigen::Vector3d& p) const {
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
  const double h = 1e-7;
  int it = 0;
  for (; it < 100; ++it) {
    // central-difference Jacobian
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d xp = x, xm = x, rp, rm;
      xp[k] += h;
      xm[k] -= h;
      if (!residual(xp, &rp) || !residual(xm, &rm)) return out;
      J.col(k) = (rp - rm) / (2.0 * h);
    }
    const Eigen::Vector2d step = -J.partialPivLu().solve(r);
    x += step;
    if (!residual(x, &r)) return out;
    if (step.norm() < 1e-12) {
      ++it;
      break;
    }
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

}  // namespace seatwin::sensors::laser
