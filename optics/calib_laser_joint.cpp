#include "optics/calib_laser_joint.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>

#include "optics/calib_camera_viewport.h"
#include "optics/calib_laser_path.h"
#include "optics/calib_solve.h"

namespace seatwin::optics {
namespace {

constexpr int kFixed = 12;  // the laser's turn about z_L (a rotation about z_L only renames α)

// (A1) or (L1) of one point, weighted: the 16 parameters (13, u, v, d) and its fan angle
struct JointResidual {
  Eigen::Matrix3d R0_M, R0_L;
  Eigen::Vector3d t0_M, P, n0, e1, e2;
  double step, thickness, eta_ag, eta_go, weight;
  template <class T>
  bool operator()(const T* p, const T* alpha, T* e) const {
    const T th = step * p[0];
    const T z_rot[3] = {T(0.0), -sin(th), cos(th)};
    T m[3], tM[3], r0[3], n[3];
    Rotate(R0_M, p + 2, z_rot, m);
    for (int i = 0; i < 3; ++i) tM[i] = t0_M[i] + p[5] * R0_M(i, 1) + p[6] * R0_M(i, 2);
    const T fan[3] = {cos(alpha[0]), sin(alpha[0]), T(0.0)};
    Rotate(R0_L, p + 10, fan, r0);
    for (int i = 0; i < 3; ++i) n[i] = T(n0[i]) + p[13] * e1[i] + p[14] * e2[i];
    const T nn = sqrt(CalibDot(n, n));
    for (T& v : n) v /= nn;
    const CalibSlab<T> slab{
        .n = {n[0], n[1], n[2]}, .offset = p[15], .thickness = T(thickness), .eta_ag = eta_ag, .eta_go = eta_go};
    CalibLaserPathError(p + 7, r0, m, CalibDot(m, tM) + p[1], slab, P.data(), e);
    for (int i = 0; i < 3; ++i) e[i] *= weight;
    return true;
  }
};
using JointCost = ceres::AutoDiffCostFunction<JointResidual, 3, 16, 1>;

JointResidual MakeResidual(const LaserProjector& nominal, double step, const Eigen::Vector3d& P, double weight) {
  const FlatPortGeometry& g = nominal.port().geometry();
  JointResidual r{.R0_M = nominal.mirror().X_CM.linear(),
                  .R0_L = nominal.X_CL().linear(),
                  .t0_M = nominal.mirror().X_CM.translation(),
                  .P = P,
                  .n0 = g.normal,
                  .e1 = {},
                  .e2 = {},
                  .step = step,
                  .thickness = g.thickness_m,
                  .eta_ag = g.n_inside / g.n_glass,
                  .eta_go = g.n_glass / g.n_outside,
                  .weight = weight};
  PortTiltBasis(g.normal, &r.e1, &r.e2);
  return r;
}

using JointPrior = LaserPriorResidual;  // (A2) in units of the priors' σ, calib_laser_path.h
using PriorCost = ceres::AutoDiffCostFunction<JointPrior, 4, 16>;

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  return w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// the mirror, laser pose and water port of the parameters (calib_laser_in_air.h's model, Ω_L about n0)
void ToModel(const LaserJointInput& in, const LaserJointVector& p, LaserJointResult* out) {
  const LaserProjector& nom = in.air;
  const Eigen::Matrix3d R0_M = nom.mirror().X_CM.linear();
  out->mirror = nom.mirror();
  out->mirror.step_rad = p(0);
  out->mirror.surface_offset_m = p(1);
  out->mirror.X_CM.linear() = R0_M * Exp(p.segment<3>(2));
  out->mirror.X_CM.translation() = nom.mirror().X_CM.translation() + p(5) * R0_M.col(1) + p(6) * R0_M.col(2);
  out->X_CL.linear() = nom.X_CL().linear() * Exp(p.segment<3>(10));
  out->X_CL.translation() = p.segment<3>(7);
  const FlatPortGeometry& g = in.water.port().geometry();
  Eigen::Vector3d e1, e2;
  PortTiltBasis(g.normal, &e1, &e2);
  out->laser_port = g;
  out->laser_port.normal = (g.normal + p(13) * e1 + p(14) * e2).normalized();
  out->laser_port.inner_offset_m = p(15);
}

// one point's residual block and its start α (the ray through P of the start model)
struct PointBlock {
  std::unique_ptr<JointCost> cost;
  double alpha = 0.0;
};

PointBlock MakeBlock(const LaserProjector& nominal, const LaserProjector& start, double step, const Eigen::Vector3d& P,
                     double weight) {
  PointBlock b{std::make_unique<JointCost>(new JointResidual(MakeResidual(nominal, step, P, weight))), 0.0};
  const LaserRay through = start.RayThrough(P, start.Mirror(step), &b.alpha);
  if (!through.valid) b.alpha = 0.5 * (start.alpha_begin_rad() + start.alpha_end_rad());
  return b;
}

// the 15 × 16 selection of the free parameters
Eigen::Matrix<double, 15, 16> FreeSelection() {
  Eigen::Matrix<double, 15, 16> P = Eigen::Matrix<double, 15, 16>::Zero();
  for (int i = 0, j = 0; j < 16; ++j)
    if (j != kFixed) P(i++, j) = 1.0;
  return P;
}

// S⁺ by the eigen-decomposition of S scaled to a unit diagonal, ratios below 1e-24 dropped
Eigen::Matrix<double, 15, 15> PseudoInverse(const Eigen::Matrix<double, 15, 15>& S) {
  const Eigen::Matrix<double, 15, 1> d = S.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, 15, 15> Ss = d.asDiagonal() * S * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 15, 15>> es(Ss);
  const double cut = 1e-24 * es.eigenvalues().maxCoeff();
  Eigen::Matrix<double, 15, 1> inv = Eigen::Matrix<double, 15, 1>::Zero();
  for (int i = 0; i < 15; ++i)
    if (es.eigenvalues()(i) > cut) inv(i) = 1.0 / es.eigenvalues()(i);
  return d.asDiagonal() * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * d.asDiagonal();
}

// per point: the free-parameter Jacobian with α projected out, Π_k J_k (3 × 15), and Π_k ∂e/∂P (3 × 3)
struct ReducedPoint {
  Eigen::Matrix<double, 3, 15> J;
  Eigen::Matrix3d E_P;
};

ReducedPoint Reduce(const JointCost& cost, const JointResidual& f, const LaserJointVector& p, double alpha) {
  Eigen::Matrix<double, 3, 16, Eigen::RowMajor> Jp;
  Eigen::Vector3d ja, e;
  const double* params[2] = {p.data(), &alpha};
  double* jac[2] = {Jp.data(), ja.data()};
  cost.Evaluate(params, e.data(), jac);
  const Eigen::Matrix3d Pi = Eigen::Matrix3d::Identity() - ja * ja.transpose() / std::max(ja.squaredNorm(), 1e-300);
  ReducedPoint r{Pi * Jp * FreeSelection().transpose(), Eigen::Matrix3d::Zero()};
  // e is affine in P: central differences are exact up to rounding
  for (int j = 0; j < 3; ++j) {
    JointResidual g = f;
    Eigen::Vector3d ep, em;
    const double h = 1e-3;
    g.P(j) += h;
    g(p.data(), &alpha, ep.data());
    g.P(j) -= 2.0 * h;
    g(p.data(), &alpha, em.data());
    r.E_P.col(j) = Pi * (ep - em) / (2.0 * h);
  }
  return r;
}

}  // namespace

LaserJointResult RefineLaserJoint(const LaserJointInput& in, const Eigen::Matrix<double, 13, 1>& start13,
                                  const Eigen::Vector3d& start_uvd) {
  LaserJointResult out;
  LaserJointVector p;
  p << start13, start_uvd;
  p(kFixed) = 0.0;
  ToModel(in, p, &out);
  const LaserProjector start_air(out.X_CL, out.mirror, in.air.port().geometry(), in.air.alpha_begin_rad(),
                                 in.air.alpha_end_rad());
  const LaserProjector start_water(out.X_CL, out.mirror, out.laser_port, in.water.alpha_begin_rad(),
                                   in.water.alpha_end_rad());
  std::vector<PointBlock> blocks;
  for (const InAirLaserPoint& q : in.air_points)
    blocks.push_back(MakeBlock(in.air, start_air, q.step, q.P_C, 1.0 / in.air_sigma_m));
  for (const LaserPlanePoint& q : in.water_points)
    blocks.push_back(MakeBlock(in.water, start_water, q.step, q.P_C, 1.0 / in.water_sigma_m));
  // the Problem does not own the point costs (kept to evaluate the Jacobians after the solve)
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (PointBlock& b : blocks) problem.AddResidualBlock(b.cost.get(), nullptr, p.data(), &b.alpha);
  const auto weight = [](double sigma) { return sigma > 0.0 ? 1.0 / sigma : 0.0; };
  const JointPrior prior{.R0_L = in.air.X_CL().linear(),
                         .t0_L = in.air.X_CL().translation(),
                         .delta0 = in.air.mirror().surface_offset_m,
                         .w_delta = weight(in.priors.delta_prior_sigma_m),
                         .w_roll = weight(in.priors.mirror_roll_prior_sigma_rad),
                         .w_focal = weight(in.priors.focal_point_prior_sigma_m)};
  const int prior_rows = (prior.w_delta > 0.0 ? 1 : 0) + (prior.w_roll > 0.0 ? 1 : 0) + (prior.w_focal > 0.0 ? 2 : 0);
  PriorCost prior_cost(new JointPrior(prior));
  problem.AddResidualBlock(&prior_cost, nullptr, p.data());
  problem.SetManifold(p.data(), new ceres::SubsetManifold(16, {kFixed}));
  const int n = static_cast<int>(blocks.size());
  const CalibSolveSummary sum = SolveCalibration(&problem, in.max_iterations, n - 15 + prior_rows);
  out.iterations = sum.iterations;
  out.converged = sum.converged;
  out.sigma_hat = std::sqrt(sum.sigma2);
  out.parameters = p;
  ToModel(in, p, &out);
  // S and the influences
  std::vector<ReducedPoint> reduced;
  Eigen::Matrix<double, 15, 15> S = Eigen::Matrix<double, 15, 15>::Zero();
  double sum_air = 0.0, sum_water = 0.0;
  for (int k = 0; k < n; ++k) {
    const JointResidual* f = &blocks[k].cost->functor();
    reduced.push_back(Reduce(*blocks[k].cost, *f, p, blocks[k].alpha));
    S += reduced.back().J.transpose() * reduced.back().J;
    Eigen::Vector3d e;
    (*f)(p.data(), &blocks[k].alpha, e.data());
    (k < static_cast<int>(in.air_points.size()) ? sum_air : sum_water) += e.squaredNorm() / (f->weight * f->weight);
  }
  Eigen::Matrix<double, 4, 16, Eigen::RowMajor> Jprior;
  Eigen::Vector4d rprior;
  const double* pp[1] = {p.data()};
  double* jp[1] = {Jprior.data()};
  prior_cost.Evaluate(pp, rprior.data(), jp);
  const Eigen::Matrix<double, 15, 16> sel = FreeSelection();
  S += sel * Jprior.transpose() * Jprior * sel.transpose();
  const Eigen::Matrix<double, 15, 15> Sinv = PseudoInverse(S);
  out.covariance = sum.sigma2 * sel.transpose() * Sinv * sel;
  for (int k = 0; k < n; ++k) {
    const LaserJointInfluence g = -sel.transpose() * Sinv * reduced[k].J.transpose() * reduced[k].E_P;
    (k < static_cast<int>(in.air_points.size()) ? out.air_influence : out.water_influence).push_back(g);
  }
  out.rms_air_m = std::sqrt(sum_air / std::max<size_t>(1, in.air_points.size()));
  out.rms_water_m = std::sqrt(sum_water / std::max<size_t>(1, in.water_points.size()));
  return out;
}

}  // namespace seatwin::optics
