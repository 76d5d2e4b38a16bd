#include "optics/calib_camera_viewport.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "optics/calib_covariance.h"
#include "optics/calib_snell.h"
#include "optics/calib_solve.h"

namespace seatwin::optics {
namespace {

// (V1) for one corner
struct ViewportResidual {
  Eigen::Vector3d r0, P, n0, e1, e2;
  double eta_ag, eta_gw;
  template <class T>
  bool operator()(const T* uvdt, const T* pose, T* e) const {
    T n[3];
    for (int i = 0; i < 3; ++i) n[i] = T(n0[i]) + uvdt[0] * e1[i] + uvdt[1] * e2[i];
    const T nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (T& v : n) v /= nn;
    const T d0[3] = {T(r0[0]), T(r0[1]), T(r0[2])};
    const T t1 = uvdt[2] / (n[0] * d0[0] + n[1] * d0[1] + n[2] * d0[2]);
    T d1[3], d2[3], o2[3];
    CalibSnell(d0, n, eta_ag, d1);
    const T t2 = uvdt[3] / (n[0] * d1[0] + n[1] * d1[1] + n[2] * d1[2]);
    for (int i = 0; i < 3; ++i) o2[i] = t1 * d0[i] + t2 * d1[i];
    CalibSnell(d1, n, eta_gw, d2);
    const T Pt[3] = {T(P[0]), T(P[1]), T(P[2])};
    T X[3];
    ceres::AngleAxisRotatePoint(pose, Pt, X);
    const T q[3] = {X[0] + pose[3] - o2[0], X[1] + pose[4] - o2[1], X[2] + pose[5] - o2[2]};
    const T len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    e[0] = (d2[1] * q[2] - d2[2] * q[1]) / len;
    e[1] = (d2[2] * q[0] - d2[0] * q[2]) / len;
    e[2] = (d2[0] * q[1] - d2[1] * q[0]) / len;
    return true;
  }
};

ViewportResidual MakeResidual(const FlatPortGeometry& port, const Eigen::Vector3d& r0, const Eigen::Vector3d& P) {
  ViewportResidual r{.r0 = r0, .P = P, .n0 = port.normal, .e1 = {}, .e2 = {}, .eta_ag = 0, .eta_gw = 0};
  PortTiltBasis(port.normal, &r.e1, &r.e2);
  r.eta_ag = port.n_inside / port.n_glass;
  r.eta_gw = port.n_glass / port.n_outside;
  return r;
}

void PoseToParams(const Eigen::Isometry3d& X, double* p) {
  const Eigen::AngleAxisd aa(X.linear());
  const Eigen::Vector3d w = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    p[i] = w[i];
    p[3 + i] = X.translation()[i];
  }
}

Eigen::Isometry3d ParamsToPose(const double* p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w(p[0], p[1], p[2]);
  if (w.norm() > 0.0) X.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  X.translation() << p[3], p[4], p[5];
  return X;
}

// the joint covariance of (u, v, d) and the poses (Ceres's dense SVD over the whole problem: 3 + 6·views
// parameters), scaled by σ̂²; the thickness dropped
Eigen::MatrixXd PortAndPoseCovariance(ceres::Problem* problem, double* uvdt, std::vector<std::array<double, 6>>& poses,
                                      double sigma2) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.min_reciprocal_condition_number = 1e-24;
  ceres::Covariance cov(co);
  std::vector<const double*> blocks{uvdt};
  for (auto& p : poses) blocks.push_back(p.data());
  const int n = 4 + 6 * static_cast<int>(poses.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(n, n);
  if (!cov.Compute(blocks, problem) || !cov.GetCovarianceMatrix(blocks, c.data())) return {};
  std::vector<int> keep{0, 1, 2};
  for (int i = 4; i < n; ++i) keep.push_back(i);
  Eigen::MatrixXd out(n - 1, n - 1);
  for (int i = 0; i < n - 1; ++i)
    for (int j = 0; j < n - 1; ++j) out(i, j) = sigma2 * c(keep[i], keep[j]);
  return out;
}

}  // namespace

Eigen::Matrix<double, 6, 1> PoseParameters(const Eigen::Isometry3d& X) {
  Eigen::Matrix<double, 6, 1> p;
  PoseToParams(X, p.data());
  return p;
}

Eigen::Isometry3d PoseFromParameters(const Eigen::Matrix<double, 6, 1>& p) { return ParamsToPose(p.data()); }

Eigen::Vector3d InAirRay(const Pinhole& pinhole, const Eigen::Vector2d& uv_px) {
  const Eigen::Vector2d xy = pinhole.FromPixel(uv_px);
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

void PortTiltBasis(const Eigen::Vector3d& n0, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d a = std::abs(n0.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = (a - a.dot(n0) * n0).normalized();
  *e2 = n0.cross(*e1);
}

Eigen::Vector2d PortTilt(const Eigen::Vector3d& n0, const Eigen::Vector3d& n) {
  Eigen::Vector3d e1, e2;
  PortTiltBasis(n0, &e1, &e2);
  return Eigen::Vector2d(n.dot(e1), n.dot(e2)) / n.dot(n0);
}

void CameraViewportResidual(const FlatPortGeometry& port, const Eigen::Vector3d& r0_C, const Eigen::Vector3d& P_O,
                            const double* uvdt, const double* pose6, double* e3, double* J_port, double* J_pose) {
  ceres::AutoDiffCostFunction<ViewportResidual, 3, 4, 6> f(new ViewportResidual(MakeResidual(port, r0_C, P_O)));
  const double* params[2] = {uvdt, pose6};
  double* jac[2] = {J_port, J_pose};
  f.Evaluate(params, e3, (J_port != nullptr || J_pose != nullptr) ? jac : nullptr);
}

CameraViewportResult CalibrateCameraViewport(const Pinhole& pinhole, const FlatPortGeometry& nominal,
                                             const std::vector<ChessboardView>& views,
                                             const CameraViewportOptions& options) {
  CameraViewportResult out;
  double uvdt[4] = {0.0, 0.0, nominal.inner_offset_m, nominal.thickness_m};
  std::vector<std::array<double, 6>> poses(views.size());
  ceres::Problem problem;
  for (size_t i = 0; i < views.size(); ++i) {
    PoseToParams(views[i].X_CO_start, poses[i].data());
    for (size_t k = 0; k < views[i].uv_px.size(); ++k) {
      auto* r = new ViewportResidual(MakeResidual(nominal, InAirRay(pinhole, views[i].uv_px[k]), views[i].P_O[k]));
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ViewportResidual, 3, 4, 6>(r), nullptr, uvdt,
                               poses[i].data());
      out.residuals += 3;
    }
  }
  if (!problem.HasParameterBlock(uvdt)) throw std::invalid_argument("CalibrateCameraViewport: no corner");
  if (!options.estimate_thickness) problem.SetManifold(uvdt, new ceres::SubsetManifold(4, {3}));
  const int free_params = (options.estimate_thickness ? 4 : 3) + 6 * static_cast<int>(views.size());
  // each corner's 3-vector residual is orthogonal to r2: 2 degrees of freedom per corner
  const CalibSolveSummary sum = SolveCalibration(&problem, options.max_iterations,
                                                 2 * (out.residuals / 3) - free_params);
  out.iterations = sum.iterations;
  out.converged = sum.converged;
  out.message = sum.message;
  const double sigma2 = sum.sigma2;
  out.sigma_hat_rad = std::sqrt(sigma2);
  out.rms_rad = std::sqrt(2.0 * sum.final_cost / std::max(1, out.residuals / 3));  // per corner
  if (options.covariance) out.covariance_ok = BlockCovariance<4>(&problem, uvdt, sigma2, &out.covariance);
  if (options.pose_covariance) out.covariance_with_poses = PortAndPoseCovariance(&problem, uvdt, poses, sigma2);
  Eigen::Vector3d e1, e2;
  PortTiltBasis(nominal.normal, &e1, &e2);
  out.parameters << uvdt[0], uvdt[1], uvdt[2], uvdt[3];
  out.port = nominal;
  out.port.normal = (nominal.normal + uvdt[0] * e1 + uvdt[1] * e2).normalized();
  out.port.inner_offset_m = uvdt[2];
  out.port.thickness_m = uvdt[3];
  for (const auto& p : poses) out.X_CO.push_back(ParamsToPose(p.data()));
  return out;
}

Eigen::Isometry3d EstimateBoardPoseThroughPort(const Pinhole& pinhole, const FlatPortGeometry& port,
                                               const ChessboardView& view, Eigen::Matrix<double, 6, 6>* covariance) {
  // the port's own normal is n0: (u, v) = 0 is the given port
  double uvdt[4] = {0.0, 0.0, port.inner_offset_m, port.thickness_m};
  std::array<double, 6> pose{};
  PoseToParams(view.X_CO_start, pose.data());
  ceres::Problem problem;
  for (size_t k = 0; k < view.uv_px.size(); ++k) {
    auto* r = new ViewportResidual(MakeResidual(port, InAirRay(pinhole, view.uv_px[k]), view.P_O[k]));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ViewportResidual, 3, 4, 6>(r), nullptr, uvdt, pose.data());
  }
  problem.SetParameterBlockConstant(uvdt);
  const CalibSolveSummary sum = SolveCalibration(&problem, 100, 2 * static_cast<int>(view.uv_px.size()) - 6);
  if (covariance != nullptr && !BlockCovariance<6>(&problem, pose.data(), sum.sigma2, covariance))
    covariance->setZero();
  return ParamsToPose(pose.data());
}

}  // namespace seatwin::optics
