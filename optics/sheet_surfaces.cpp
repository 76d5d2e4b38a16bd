#include "optics/sheet_surfaces.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace seatwin::optics {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapPi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// sampson distance of a point (already centred on the initial apex) to the cone
struct ConeResidual {
  Eigen::Vector3d p;    // point minus initial apex
  Eigen::Matrix3d R0t;  // initial R_CQ transposed
  template <class T>
  bool operator()(const T* apex, const T* w, const T* logab, T* r) const {
    // p_Q = Exp(w)ᵀ R0ᵀ (p − apex)
    T d[3] = {T(p.x()) - apex[0], T(p.y()) - apex[1], T(p.z()) - apex[2]};
    T d0[3];
    for (int i = 0; i < 3; ++i) d0[i] = T(R0t(i, 0)) * d[0] + T(R0t(i, 1)) * d[1] + T(R0t(i, 2)) * d[2];
    const T wm[3] = {-w[0], -w[1], -w[2]};
    T q[3];
    ceres::AngleAxisRotatePoint(wm, d0, q);
    const T ia2 = exp(-2.0 * logab[0]), ib2 = exp(-2.0 * logab[1]);
    const T F = q[0] * q[0] * ia2 + q[1] * q[1] * ib2 - q[2] * q[2];
    const T gx = 2.0 * q[0] * ia2, gy = 2.0 * q[1] * ib2, gz = -2.0 * q[2];
    r[0] = F / sqrt(gx * gx + gy * gy + gz * gz);
    return true;
  }
};

void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = (a - a.dot(n) * n).normalized();
  *e2 = n.cross(*e1);
}

}  // namespace

ConeKernel MakeConeKernel(const EllipticalCone& cone, double margin_rad) {
  ConeKernel k;
  k.X_CQ = cone.X_CQ;
  k.R_QC = cone.X_CQ.linear().transpose();
  k.p_QC = -k.R_QC * cone.X_CQ.translation();
  k.inv_a = 1.0 / cone.a;
  k.inv_b = 1.0 / cone.b;
  k.inv_a2 = k.inv_a * k.inv_a;
  k.inv_b2 = k.inv_b * k.inv_b;
  const double b0 = cone.beta_begin_rad - margin_rad, b1 = cone.beta_end_rad + margin_rad;
  k.wide = (b1 - b0) >= kPi;
  k.c0x = std::cos(b0);
  k.c0y = std::sin(b0);
  k.c1x = std::cos(b1);
  k.c1y = std::sin(b1);
  return k;
}

SurfaceHit IntersectCone(const ConeKernel& k, const Ray3& ray_C) {
  SurfaceHit out;
  // the ray in Q
  const Eigen::Vector3d o = k.R_QC * ray_C.origin + k.p_QC;
  const Eigen::Vector3d v = k.R_QC * ray_C.dir;
  // quadratic coefficients, eq. (A.18) divided by a²b²
  const double A = v.x() * v.x() * k.inv_a2 + v.y() * v.y() * k.inv_b2 - v.z() * v.z();
  const double B = 2.0 * (o.x() * v.x() * k.inv_a2 + o.y() * v.y() * k.inv_b2 - o.z() * v.z());
  const double C = o.x() * o.x() * k.inv_a2 + o.y() * o.y() * k.inv_b2 - o.z() * o.z();
  double roots[2];
  int count = 0;
  const double scale = std::abs(B) + std::abs(C) + 1e-300;
  if (std::abs(A) < 1e-14 * scale) {
    // ray parallel to a generatrix: linear
    if (B != 0.0) roots[count++] = -C / B;
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return out;
    const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
    roots[count++] = q / A;
    if (q != 0.0) roots[count++] = C / q;
  }
  // nearest root in front, on the h > 0 nappe, inside the fan's extent
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const double l = roots[i];
    if (!(l > 0.0) || l >= best) continue;
    const double x = (o.x() + l * v.x()) * k.inv_a, y = (o.y() + l * v.y()) * k.inv_b;
    const double z = o.z() + l * v.z();
    if (z <= 0.0) continue;
    const bool after0 = k.c0x * y - k.c0y * x >= 0.0;
    const bool before1 = x * k.c1y - y * k.c1x >= 0.0;
    if (k.wide ? !(after0 || before1) : !(after0 && before1)) continue;
    best = l;
  }
  if (!std::isfinite(best)) return out;
  out.valid = true;
  out.lambda_m = best;
  out.point = ray_C.At(best);
  return out;
}

SurfaceHit IntersectSheetPlane(const Plane3& plane, const Ray3& ray_C) {
  SurfaceHit out;
  double t = 0.0;
  if (!IntersectPlane(ray_C, plane, &t, 1e-12)) return out;
  out.valid = true;
  out.lambda_m = t;
  out.point = ray_C.At(t);
  return out;
}

double ConeDistance(const EllipticalCone& cone, const Eigen::Vector3d& p_C) {
  const Eigen::Vector3d q = cone.X_CQ.inverse() * p_C;
  const double ia2 = 1.0 / (cone.a * cone.a), ib2 = 1.0 / (cone.b * cone.b);
  const double F = q.x() * q.x() * ia2 + q.y() * q.y() * ib2 - q.z() * q.z();
  const Eigen::Vector3d g(2.0 * q.x() * ia2, 2.0 * q.y() * ib2, -2.0 * q.z());
  return F / g.norm();
}

double ConeGeometricDistance(const EllipticalCone& cone, const Eigen::Vector3d& p_C) {
  const Eigen::Vector3d q = cone.X_CQ.inverse() * p_C;
  // squared distance to the generatrix at β (its h ≥ 0 half), from the difference vector (no cancellation)
  auto dist2 = [&](double beta) {
    const Eigen::Vector3d g = Eigen::Vector3d(cone.a * std::cos(beta), cone.b * std::sin(beta), 1.0).normalized();
    return (q - std::max(0.0, q.dot(g)) * g).squaredNorm();
  };
  // coarse scan over the full turn, then golden section around the best sample
  constexpr int kScan = 256;
  double best = std::numeric_limits<double>::infinity(), best_beta = 0.0;
  for (int i = 0; i < kScan; ++i) {
    const double beta = -kPi + 2.0 * kPi * i / kScan;
    const double d = dist2(beta);
    if (d < best) {
      best = d;
      best_beta = beta;
    }
  }
  const double invphi = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = best_beta - 2.0 * kPi / kScan, hi = best_beta + 2.0 * kPi / kScan;
  double x1 = hi - invphi * (hi - lo), x2 = lo + invphi * (hi - lo);
  double f1 = dist2(x1), f2 = dist2(x2);
  while (hi - lo > 1e-13) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - invphi * (hi - lo);
      f1 = dist2(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + invphi * (hi - lo);
      f2 = dist2(x2);
    }
  }
  return std::sqrt(std::min({best, f1, f2}));
}

namespace {

// docs/laser.md (3.1) the total-least-squares plane: normal = eigenvector of the scatter's least eigenvalue, through
// the mean
void FitPlanePca(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& orient, SheetFit* out) {
  const int n = static_cast<int>(points.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : points) S += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.dot(orient) < 0.0) normal = -normal;
  out->plane = {normal, normal.dot(mean)};
  double ss = 0.0;
  for (const auto& p : points) {
    const double d = out->plane.SignedDistance(p);
    ss += d * d;
    out->plane_max_m = std::max(out->plane_max_m, std::abs(d));
  }
  out->plane_rms_m = std::sqrt(ss / n);
}

// the cone's initial guess: apex, frame R0 (axis = the hint) and half-width slopes
struct ConeGuess {
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  double a = 1.0, b = 0.1;
};

// docs/laser.md (3.2) apex = the point closest to the back-extended rays; (3.3) the directions' conic on the plane z =
// 1, A x² + 2B xy + C y² = 1, whose principal axes give the roll and (a, b)
ConeGuess InitialCone(const std::vector<Eigen::Vector3d>& points, const std::vector<Ray3>& rays,
                      const Eigen::Vector3d& axis_hint) {
  ConeGuess g;
  const int n = static_cast<int>(points.size());
  g.apex = ClosestPointToRays(rays.data(), static_cast<int>(rays.size()));
  const Eigen::Vector3d zq = axis_hint.normalized();
  Eigen::Vector3d e1, e2;
  TangentBasis(zq, &e1, &e2);
  Eigen::MatrixXd M(n, 3);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = points[i] - g.apex;
    const double px = u.dot(e1) / u.dot(zq), py = u.dot(e2) / u.dot(zq);
    M.row(i) << px * px, 2.0 * px * py, py * py;
  }
  const Eigen::Vector3d abc = M.colPivHouseholderQr().solve(ones);
  Eigen::Matrix2d Q2;
  Q2 << abc[0], abc[1], abc[1], abc[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e2s(Q2);
  Eigen::Vector2d ax(1.0, 0.0);
  if (e2s.eigenvalues()[0] > 0.0) {
    ax = e2s.eigenvectors().col(0);
    g.a = 1.0 / std::sqrt(e2s.eigenvalues()[0]);
    g.b = 1.0 / std::sqrt(e2s.eigenvalues()[1]);
  } else if (e2s.eigenvalues()[1] > 0.0) {
    // a very long ellipse: the small eigenvalue is noise; take b from the other, a generous
    ax = e2s.eigenvectors().col(0);
    g.b = 1.0 / std::sqrt(e2s.eigenvalues()[1]);
    g.a = 10.0 * g.b;
  }
  const Eigen::Vector3d xq = (ax.x() * e1 + ax.y() * e2).normalized();
  g.R0.col(0) = xq;
  g.R0.col(1) = zq.cross(xq);
  g.R0.col(2) = zq;
  return g;
}

// docs/laser.md (3.4) Levenberg–Marquardt on the Sampson distances F/|∇F| over apex (3), rotation (3), log a, log b;
// the cone X_CQ = [R0·Exp(w) | apex0 + δ] (thesis Ch.6 §4.1.5 Eq (2)). @return false when unusable
bool SolveConeSampson(const std::vector<Eigen::Vector3d>& points, const ConeGuess& g, int max_iterations,
                      SheetFit* out) {
  double apex[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 0.0};
  double logab[2] = {std::log(g.a), std::log(g.b)};
  ceres::Problem problem;
  for (const auto& p : points) {
    auto* cost = new ceres::AutoDiffCostFunction<ConeResidual, 1, 3, 3, 2>(
        new ConeResidual{p - g.apex, g.R0.transpose()});
    problem.AddResidualBlock(cost, nullptr, apex, w, logab);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-6;
  so.gradient_tolerance = 1e-20;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out->cone_iterations = static_cast<int>(summary.iterations.size());
  out->cone_converged = summary.termination_type == ceres::CONVERGENCE;
  out->message = summary.BriefReport();
  if (!summary.IsSolutionUsable()) return false;
  Eigen::Matrix3d Rw;
  ceres::AngleAxisToRotationMatrix(w, Rw.data());
  out->cone.X_CQ = Eigen::Isometry3d::Identity();
  out->cone.X_CQ.linear() = g.R0 * Rw;
  out->cone.X_CQ.translation() = g.apex + Eigen::Vector3d(apex[0], apex[1], apex[2]);
  out->cone.a = std::exp(logab[0]);
  out->cone.b = std::exp(logab[1]);
  return true;
}

// docs/laser.md (3.5) the fan's extent [β0, β1] about the circular mean of the samples' β = atan2(y/b, x/a) in Q.
// @return whether every sample lies on the h > 0 nappe
bool ConeFanExtent(const std::vector<Eigen::Vector3d>& points, EllipticalCone* cone) {
  const Eigen::Isometry3d X_QC = cone->X_CQ.inverse();
  double cs = 0.0, sn = 0.0;
  std::vector<double> betas(points.size());
  bool on_nappe = true;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = X_QC * points[i];
    on_nappe = on_nappe && q.z() > 0.0;
    betas[i] = std::atan2(q.y() / cone->b, q.x() / cone->a);
    cs += std::cos(betas[i]);
    sn += std::sin(betas[i]);
  }
  const double mid = std::atan2(sn, cs);
  double lo = 0.0, hi = 0.0;
  for (double b : betas) {
    const double d = WrapPi(b - mid);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  cone->beta_begin_rad = mid + lo;
  cone->beta_end_rad = mid + hi;
  return on_nappe;
}

}  // namespace

SheetFit FitSheet(const std::vector<Eigen::Vector3d>& points, const std::vector<Ray3>& rays,
                  const SheetFitOptions& options) {
  SheetFit out;
  FitPlanePca(points, options.axis_hint.cross(rays.front().dir), &out);
  if (out.plane_max_m < options.planar_tolerance_m) {
    out.message = "planar sheet: the cone degenerates to the plane (b -> 0)";
    return out;
  }
  const ConeGuess guess = InitialCone(points, rays, options.axis_hint);
  if (!SolveConeSampson(points, guess, options.max_iterations, &out)) return out;
  const bool on_nappe = ConeFanExtent(points, &out.cone);
  double css = 0.0;
  for (const auto& p : points) {
    const double d = ConeDistance(out.cone, p);
    css += d * d;
    out.cone_max_m = std::max(out.cone_max_m, std::abs(d));
  }
  out.cone_rms_m = std::sqrt(css / static_cast<double>(points.size()));
  out.cone_cost_m2 = 0.5 * css;
  out.cone_valid = on_nappe;
  if (!on_nappe) out.message = "cone fit put sample points on the wrong nappe; " + out.message;
  return out;
}

}  // namespace seatwin::optics
