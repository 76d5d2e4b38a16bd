#include "optics/cone_family.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>

namespace seatwin::optics {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kShape = 8;    // apex (3), w (3), log a, b: the parameters the joint fit (F4) refines
constexpr int kParams = 10;  // + β_lo, β_hi

// (F1) the Chebyshev basis T_0(t) … T_D(t)
Eigen::VectorXd ChebyshevBasis(double t, int degree) {
  Eigen::VectorXd T(degree + 1);
  T(0) = 1.0;
  if (degree >= 1) T(1) = t;
  for (int j = 1; j < degree; ++j) T(j + 1) = 2.0 * t * T(j) - T(j - 1);
  return T;
}

double NormalisedStep(double s, double s0, double s1) { return (2.0 * s - s0 - s1) / (s1 - s0); }

// the Sampson distance G/|∇G| of x_C to the cone with parameters p = (apex, w, log a, b) (F1)
template <class T>
T FamilySampson(const T* p, const Eigen::Vector3d& x_C, const Eigen::Matrix3d& R0) {
  const T d[3] = {T(x_C.x()) - p[0], T(x_C.y()) - p[1], T(x_C.z()) - p[2]};
  T d0[3];
  for (int i = 0; i < 3; ++i) d0[i] = T(R0(0, i)) * d[0] + T(R0(1, i)) * d[1] + T(R0(2, i)) * d[2];
  const T wm[3] = {-p[3], -p[4], -p[5]};
  T q[3];
  ceres::AngleAxisRotatePoint(wm, d0, q);  // q = Exp(w)ᵀ R0ᵀ (x − apex)
  const T ia2 = exp(-2.0 * p[6]), b2 = p[7] * p[7];
  const T G = b2 * q[0] * q[0] * ia2 + q[1] * q[1] - b2 * q[2] * q[2];
  const T gx = 2.0 * b2 * q[0] * ia2, gy = 2.0 * q[1], gz = -2.0 * b2 * q[2];
  return G / sqrt(gx * gx + gy * gy + gz * gz + 1e-300);
}

// (F4) one knot's Sampson distances as functions of the 8·(D+1) shape coefficients (row-major c_ij); the
// Jacobian by the chain rule ∂r/∂c_ij = ∂r/∂p_i · T_j(t), with ∂r/∂p by forward-mode Jets
class KnotCost : public ceres::CostFunction {
 public:
  KnotCost(std::vector<Eigen::Vector3d> points, Eigen::VectorXd basis, const Eigen::Matrix3d& R0)
      : points_(std::move(points)), T_(std::move(basis)), R0_(R0) {
    set_num_residuals(static_cast<int>(points_.size()));
    mutable_parameter_block_sizes()->push_back(kShape * static_cast<int>(T_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(T_.size());
    using Jet = ceres::Jet<double, kShape>;
    Jet p[kShape];
    for (int i = 0; i < kShape; ++i) {
      double v = 0.0;
      for (int j = 0; j < n; ++j) v += parameters[0][i * n + j] * T_(j);
      p[i] = Jet(v, i);
    }
    for (size_t k = 0; k < points_.size(); ++k) {
      const Jet r = FamilySampson(p, points_[k], R0_);
      residuals[k] = r.a;
      if (jacobians == nullptr || jacobians[0] == nullptr) continue;
      double* row = jacobians[0] + k * kShape * n;
      for (int i = 0; i < kShape; ++i)
        for (int j = 0; j < n; ++j) row[i * n + j] = r.v[i] * T_(j);
    }
    return true;
  }

 private:
  std::vector<Eigen::Vector3d> points_;
  Eigen::VectorXd T_;
  Eigen::Matrix3d R0_;
};

// (F2) the physics start at one knot: axis = the port normal, the directions' conic A·u² + B·uv + C·v² = 1
// (u = d_x/d_z, v = d_y/d_z in R0; centred: the in-air sheet's directions are a great circle, which the flat
// port maps to a cone about its normal), its principal axes giving the turn w_z about the normal (the
// eigenvector nearer x0 is the cone's x_Q), a and b. Without the cross term (the start before issue 20's
// lcalacc branch) a fan tilted to the mirror axis — every calibrated scanner's — left the ellipse's turn to
// the LM, which then stopped in a worse valley (0.086 mm extra error at quick seed 1's estimate).
Eigen::Matrix<double, kShape, 1> KnotStart(const SheetSamples& s, const Eigen::Matrix3d& R0) {
  Eigen::MatrixXd M(s.rays.size(), 3);
  std::vector<Eigen::Vector2d> uv;
  for (size_t i = 0; i < s.rays.size(); ++i) {
    const Eigen::Vector3d d = R0.transpose() * s.rays[i].dir;
    uv.emplace_back(d.x() / d.z(), d.y() / d.z());
    M.row(i) << uv.back().x() * uv.back().x(), uv.back().x() * uv.back().y(), uv.back().y() * uv.back().y();
  }
  const Eigen::Vector3d ABC = M.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(M.rows()));
  Eigen::Matrix2d Q;
  Q << ABC(0), 0.5 * ABC(1), 0.5 * ABC(1), ABC(2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Q);
  // the principal axis nearer x0 is x_Q (its eigenvalue 1/a²), the other y_Q (1/b²)
  const int ix = std::abs(es.eigenvectors()(0, 0)) >= std::abs(es.eigenvectors()(0, 1)) ? 0 : 1;
  Eigen::Vector2d ex = es.eigenvectors().col(ix);
  if (ex.x() < 0.0) ex = -ex;
  const Eigen::Vector2d ey(-ex.y(), ex.x());
  const double lx = es.eigenvalues()(ix), ly = es.eigenvalues()(1 - ix);
  double mean_v = 0.0;
  for (const Eigen::Vector2d& q : uv) mean_v += q.dot(ey);
  const double b = ly > 1.0 ? std::copysign(1.0 / std::sqrt(ly), mean_v) : 0.0;
  Eigen::Matrix<double, kShape, 1> p;
  p.head<3>() = ClosestPointToRays(s.rays.data(), static_cast<int>(s.rays.size()));
  p.segment<3>(3) << 0.0, 0.0, std::atan2(ex.y(), ex.x());
  p(6) = -0.5 * std::log(std::max(lx, 1e-12));
  p(7) = b;
  return p;
}

// (F3) Chebyshev least squares of each parameter (columns of `values`, one row per knot)
Eigen::MatrixXd FitRows(const Eigen::MatrixXd& basis, const Eigen::MatrixXd& values) {
  return basis.colPivHouseholderQr().solve(values).transpose();
}

// (F5) the fan extent [β_lo, β_hi] of a knot's samples (b > 0 convention: cos β = q_x/(a q_z))
Eigen::Vector2d KnotExtent(const ConeFamily& f, double step, const std::vector<Eigen::Vector3d>& points) {
  const Eigen::Matrix<double, kParams, 1> p = ConeFamilyParameters(f, step);
  const Eigen::Vector3d w = p.segment<3>(3);
  const Eigen::Matrix3d R = f.R0_CQ * (w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                                                      : Eigen::Matrix3d::Identity());
  const double a = std::exp(p(6));
  Eigen::Vector2d e(kPi, 0.0);
  for (const Eigen::Vector3d& x : points) {
    const Eigen::Vector3d q = R.transpose() * (x - p.head<3>());
    const double beta = std::acos(std::clamp(q.x() / (a * q.z()), -1.0, 1.0));
    e(0) = std::min(e(0), beta);
    e(1) = std::max(e(1), beta);
  }
  return e;
}

struct Knots {
  std::vector<double> steps;
  std::vector<SheetSamples> samples;
  Eigen::MatrixXd basis;  // knots × (D + 1)
};

// Chebyshev–Lobatto knot steps (they include both ends) and their sheets
Knots SampleKnots(const LaserProjector& projector, double s0, double s1, const ConeFamilyOptions& o) {
  Knots k;
  k.basis.resize(o.knots, o.degree + 1);
  for (int i = 0; i < o.knots; ++i) {
    const double t = -std::cos(kPi * i / (o.knots - 1));
    k.steps.push_back(0.5 * (s0 + s1) + 0.5 * (s1 - s0) * t);
    k.samples.push_back(SampleSheet(projector, k.steps.back(), o.sampling));
    k.basis.row(i) = ChebyshevBasis(t, o.degree).transpose();
  }
  return k;
}

// (F4) the joint LM refinement of the shape rows
void RefineJointly(const Knots& k, const ConeFamilyOptions& o, ConeFamily* f) {
  const int n = o.degree + 1;
  std::vector<double> c(kShape * n);
  for (int i = 0; i < kShape; ++i)
    for (int j = 0; j < n; ++j) c[i * n + j] = f->coefficients(i, j);
  ceres::Problem problem;
  for (size_t i = 0; i < k.steps.size(); ++i)
    problem.AddResidualBlock(new KnotCost(k.samples[i].points, k.basis.row(i).transpose(), f->R0_CQ), nullptr,
                             c.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  for (int i = 0; i < kShape; ++i)
    for (int j = 0; j < n; ++j) f->coefficients(i, j) = c[i * n + j];
  f->iterations = static_cast<int>(sum.iterations.size()) - 1;
  f->converged = sum.termination_type == ceres::CONVERGENCE;
  f->message = sum.BriefReport();
  std::vector<double> r;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, &r, nullptr, nullptr);
  double ss = 0.0;
  for (double v : r) {
    ss += v * v;
    f->max_m = std::max(f->max_m, std::abs(v));
  }
  f->rms_m = r.empty() ? 0.0 : std::sqrt(ss / r.size());
}

}  // namespace

Eigen::Matrix3d ConeFamilyFrame(const Eigen::Vector3d& n_C) {
  Eigen::Matrix3d R;
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  R.col(2) = n_C.normalized();
  R.col(0) = (y - y.dot(R.col(2)) * R.col(2)).normalized();
  R.col(1) = R.col(2).cross(R.col(0));
  return R;
}

Eigen::Matrix<double, 10, 1> ConeFamilyParameters(const ConeFamily& f, double step) {
  const double t = NormalisedStep(step, f.step_begin, f.step_end);
  return f.coefficients * ChebyshevBasis(t, static_cast<int>(f.coefficients.cols()) - 1);
}

bool ConeFamilyCone(const ConeFamily& f, double step, EllipticalCone* cone, Plane3* plane) {
  const Eigen::Matrix<double, kParams, 1> p = ConeFamilyParameters(f, step);
  const Eigen::Vector3d w = p.segment<3>(3);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = f.R0_CQ * (w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity());
  X.translation() = p.head<3>();
  plane->normal = X.linear().col(1);
  plane->offset_m = plane->normal.dot(X.translation());
  const double b = p(7);
  if (std::abs(b) < 1e-12) return false;
  cone->X_CQ = X;
  cone->a = std::exp(p(6));
  cone->b = std::abs(b);
  cone->beta_begin_rad = b > 0.0 ? p(8) : -p(9);
  cone->beta_end_rad = b > 0.0 ? p(9) : -p(8);
  return true;
}

StepSheet ConeFamilySheet(const ConeFamily& f, const LaserProjector& projector, double step) {
  StepSheet out;
  out.step = step;
  out.mirror = projector.Mirror(step);
  out.fit.cone_valid = ConeFamilyCone(f, step, &out.fit.cone, &out.fit.plane);
  if (out.fit.cone_valid)
    out.cone = MakeConeKernel(out.fit.cone,
                              f.margin_fraction * (out.fit.cone.beta_end_rad - out.fit.cone.beta_begin_rad));
  out.fit.message = "cone family";
  return out;
}

std::vector<StepSheet> ConeFamilySheets(const ConeFamily& f, const LaserProjector& projector, int step_begin,
                                        int step_end, int stride) {
  std::vector<StepSheet> out;
  out.reserve(step_end < step_begin ? 0 : (step_end - step_begin) / stride + 1);
  for (int s = step_begin; s <= step_end; s += stride) out.push_back(ConeFamilySheet(f, projector, s));
  return out;
}

ConeFamily FitConeFamily(const LaserProjector& projector, double s0, double s1, const ConeFamilyOptions& o) {
  ConeFamily f;
  f.step_begin = s0;
  f.step_end = s1;
  f.margin_fraction = o.margin_fraction;
  f.R0_CQ = ConeFamilyFrame(projector.port().geometry().normal);
  const Knots k = SampleKnots(projector, s0, s1, o);
  // (F2)–(F3)
  Eigen::MatrixXd start(o.knots, kShape);
  for (int i = 0; i < o.knots; ++i) start.row(i) = KnotStart(k.samples[i], f.R0_CQ).transpose();
  f.coefficients = Eigen::MatrixXd::Zero(kParams, o.degree + 1);
  f.coefficients.topRows(kShape) = FitRows(k.basis, start);
  RefineJointly(k, o, &f);
  // (F5)
  Eigen::MatrixXd extent(o.knots, 2);
  for (int i = 0; i < o.knots; ++i) extent.row(i) = KnotExtent(f, k.steps[i], k.samples[i].points).transpose();
  f.coefficients.bottomRows(2) = FitRows(k.basis, extent);
  return f;
}

ConeFamilyConfig ToConeFamilyConfig(const ConeFamily& family) {
  ConeFamilyConfig c{.step_begin = family.step_begin,
                     .step_end = family.step_end,
                     .degree = static_cast<int>(family.coefficients.cols()) - 1,
                     .margin_fraction = family.margin_fraction,
                     .coefficients = {}};
  for (int i = 0; i < family.coefficients.rows(); ++i)
    for (int j = 0; j < family.coefficients.cols(); ++j) c.coefficients.push_back(family.coefficients(i, j));
  return c;
}

ConeFamily FromConeFamilyConfig(const ConeFamilyConfig& config, const Eigen::Vector3d& laser_port_normal_C) {
  ConeFamily f;
  f.step_begin = config.step_begin;
  f.step_end = config.step_end;
  f.R0_CQ = ConeFamilyFrame(laser_port_normal_C.normalized());
  f.margin_fraction = config.margin_fraction;
  f.coefficients = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      config.coefficients.data(), 10, config.degree + 1);
  f.converged = true;
  f.message = "from a scanner description";
  return f;
}

ConeFamilyError ConeFamilyExtraError(const ConeFamily& family, const LaserProjector& projector,
                                     const std::vector<double>& steps, const SheetSampling& sampling) {
  ConeFamilyError e;
  for (const double step : steps) {
    const StepSheet own = CalibrateStep(projector, step, sampling);
    const StepSheet fam = ConeFamilySheet(family, projector, step);
    const MirrorAtStep m = projector.Mirror(step);
    const double a0 = projector.alpha_begin_rad(), a1 = projector.alpha_end_rad();
    for (int i = 0; i < 13; ++i) {
      const LaserRay r = projector.Trace(a0 + (a1 - a0) * (0.03 + 0.94 * i / 12.0), m);
      if (!r.valid) continue;
      for (const double t : {0.3, 0.6, 0.9, 1.2}) {
        const Eigen::Vector3d p = r.water.At(t), u = p.normalized();
        const Ray3 camera{p - 0.4 * u, u};
        const Triangulation f = TriangulateCone(fam, camera), s = TriangulateCone(own, camera);
        if (!s.valid) continue;
        if (!f.valid) {
          ++e.family_lost;
          continue;
        }
        const double ef = (f.p_C - p).norm() * 1e3;
        e.family_mean_mm += ef;
        e.family_worst_mm = std::max(e.family_worst_mm, ef);
        e.per_step_mean_mm += (s.p_C - p).norm() * 1e3;
        ++e.points;
      }
    }
  }
  if (e.points > 0) {
    e.family_mean_mm /= e.points;
    e.per_step_mean_mm /= e.points;
  }
  e.extra_mm = e.family_mean_mm - e.per_step_mean_mm;
  return e;
}

}  // namespace seatwin::optics
