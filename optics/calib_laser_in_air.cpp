#include "optics/calib_laser_in_air.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "optics/calib_covariance.h"
#include "optics/calib_laser_path.h"
#include "optics/calib_solve.h"

namespace seatwin::optics {
namespace {

using Vec13 = Eigen::Matrix<double, 13, 1>;

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  return w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// v in C of R0·Exp(w)·v_local
template <class T>
void Rotate(const Eigen::Matrix3d& R0, const T* w, const T* v_local, T* out) {
  T u[3];
  ceres::AngleAxisRotatePoint(w, v_local, u);
  for (int i = 0; i < 3; ++i) out[i] = R0(i, 0) * u[0] + R0(i, 1) * u[1] + R0(i, 2) * u[2];
}

// (A1) for one point
struct InAirResidual {
  Eigen::Matrix3d R0_M, R0_L;
  Eigen::Vector3d t0_M, P, n;
  double step, port_offset, thickness, eta_ag, eta_ga;
  template <class T>
  bool operator()(const T* p, const T* alpha, T* e) const {
    // the mirror at this step: m = R_CM·Rx(s·ρ)·z_M, surface m·(x − t_CM) = δ
    const T th = step * p[0];
    const T z_rot[3] = {T(0.0), -sin(th), cos(th)};
    T m[3], tM[3];
    Rotate(R0_M, p + 2, z_rot, m);
    for (int i = 0; i < 3; ++i) tM[i] = t0_M[i] + p[5] * R0_M(i, 1) + p[6] * R0_M(i, 2);
    // the fan ray from t_CL, reflected, through the port slab (nominal, in air)
    const T fan[3] = {cos(alpha[0]), sin(alpha[0]), T(0.0)};
    T r0[3];
    Rotate(R0_L, p + 10, fan, r0);
    const CalibSlab<T> slab{.n = {T(n[0]), T(n[1]), T(n[2])},
                            .offset = T(port_offset),
                            .thickness = T(thickness),
                            .eta_ag = eta_ag,
                            .eta_go = eta_ga};
    CalibLaserPathError(p + 7, r0, m, CalibDot(m, tM) + p[1], slab, P.data(), e);
    return true;
  }
};

InAirResidual MakeResidual(const LaserProjector& nominal, const InAirLaserPoint& point) {
  const FlatPortGeometry& g = nominal.port().geometry();
  return {.R0_M = nominal.mirror().X_CM.linear(),
          .R0_L = nominal.X_CL().linear(),
          .t0_M = nominal.mirror().X_CM.translation(),
          .P = point.P_C,
          .n = g.normal,
          .step = point.step,
          .port_offset = g.inner_offset_m,
          .thickness = g.thickness_m,
          .eta_ag = g.n_inside / g.n_glass,
          .eta_ga = g.n_glass / g.n_outside};
}

using InAirCost = ceres::AutoDiffCostFunction<InAirResidual, 3, 13, 1>;

// the datasheet prior on δ, scaled to the point residuals
struct DeltaPrior {
  double delta0, weight;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = weight * (p[1] - delta0);
    return true;
  }
};

// the model of the 13 parameters
void ToModel(const LaserProjector& nominal, const Vec13& p, InAirLaserResult* out) {
  out->parameters = p;
  out->mirror.step_rad = p(0);
  out->mirror.surface_offset_m = p(1);
  const Eigen::Matrix3d R0_M = nominal.mirror().X_CM.linear();
  out->mirror.X_CM.linear() = R0_M * Exp(p.segment<3>(2));
  out->mirror.X_CM.translation() = nominal.mirror().X_CM.translation() + p(5) * R0_M.col(1) + p(6) * R0_M.col(2);
  out->X_CL.linear() = nominal.X_CL().linear() * Exp(p.segment<3>(10));
  out->X_CL.translation() = p.segment<3>(7);
}

}  // namespace

Vec13 InAirLaserParameters(const LaserProjector& nominal, const GalvoMirror& mirror, const Eigen::Isometry3d& X_CL) {
  const Eigen::Matrix3d R0_M = nominal.mirror().X_CM.linear();
  const Eigen::Vector3d t0 = nominal.mirror().X_CM.translation();
  const Eigen::Vector3d axis = mirror.X_CM.linear().col(0);
  // slide t_CM along its own axis into the plane through t0 orthogonal to the nominal axis
  const Eigen::Vector3d d = mirror.X_CM.translation() - t0;
  const Eigen::Vector3d t = mirror.X_CM.translation() - (d.dot(R0_M.col(0)) / axis.dot(R0_M.col(0))) * axis;
  Vec13 p;
  p(0) = mirror.step_rad;
  p(1) = mirror.surface_offset_m;
  p.segment<3>(2) = Log(R0_M.transpose() * mirror.X_CM.linear());
  p(5) = (t - t0).dot(R0_M.col(1));
  p(6) = (t - t0).dot(R0_M.col(2));
  p.segment<3>(7) = X_CL.translation();
  p.segment<3>(10) = Log(nominal.X_CL().linear().transpose() * X_CL.linear());
  return p;
}

void InAirLaserResidual(const LaserProjector& nominal, const InAirLaserPoint& point, const double* params13,
                        double alpha_rad, double* e3, double* J_params, double* J_alpha) {
  InAirCost f(new InAirResidual(MakeResidual(nominal, point)));
  const double* params[2] = {params13, &alpha_rad};
  double* jac[2] = {J_params, J_alpha};
  f.Evaluate(params, e3, (J_params != nullptr || J_alpha != nullptr) ? jac : nullptr);
}

InAirLaserResult CalibrateLaserInAir(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points,
                                     const InAirLaserOptions& options) {
  InAirLaserResult out;
  Vec13 p = InAirLaserParameters(nominal, nominal.mirror(), nominal.X_CL());
  std::vector<double> alpha(points.size());
  double edges[2] = {nominal.alpha_begin_rad(), nominal.alpha_end_rad()};
  ceres::Problem problem;
  for (size_t k = 0; k < points.size(); ++k) {
    double a = 0.0;
    const LaserRay through = nominal.RayThrough(points[k].P_C, nominal.Mirror(points[k].step), &a);
    alpha[k] = through.valid ? a : 0.5 * (edges[0] + edges[1]);
    double* block = points[k].end < 0 ? &edges[0] : points[k].end > 0 ? &edges[1] : &alpha[k];
    problem.AddResidualBlock(new InAirCost(new InAirResidual(MakeResidual(nominal, points[k]))), nullptr, p.data(),
                             block);
  }
  out.points = static_cast<int>(points.size());
  if (options.delta_prior_sigma_m > 0.0)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<DeltaPrior, 1, 13>(
            new DeltaPrior{nominal.mirror().surface_offset_m, options.point_sigma_m / options.delta_prior_sigma_m}),
        nullptr, p.data());
  // the gauge: a rotation about z_L only renames α (held at the nominal). The mirror's rotation about its own
  // axis is nearly undone by the laser rotated by 2ε about it, exactly only for δ = 0: it stays free
  problem.SetManifold(p.data(), new ceres::SubsetManifold(13, {12}));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.gradient_tolerance = 1e-20;
  so.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  out.iterations = static_cast<int>(sum.iterations.size()) - 1;
  out.converged = sum.termination_type == ceres::CONVERGENCE;
  out.message = sum.BriefReport();
  int interior = 0;
  for (const auto& q : points) interior += q.end == 0 ? 1 : 0;
  // two residual degrees of freedom a point, one per interior α, two edge angles, 12 model parameters
  const int dof = 2 * out.points - interior - 2 - 12 + (options.delta_prior_sigma_m > 0.0 ? 1 : 0);
  const double sigma2 = 2.0 * sum.final_cost / std::max(1, dof);
  out.sigma_hat_m = std::sqrt(sigma2);
  out.rms_m = std::sqrt(2.0 * sum.final_cost / std::max(1, out.points));
  out.covariance_ok = BlockCovariance<13>(&problem, p.data(), sigma2, &out.covariance);
  ToModel(nominal, p, &out);
  out.alpha_begin_rad = edges[0];
  out.alpha_end_rad = edges[1];
  return out;
}

}  // namespace seatwin::optics
