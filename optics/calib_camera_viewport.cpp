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

double ScalarOf(double x) { return x; }
template <int N>
double ScalarOf(const ceres::Jet<double, N>& x) {
  return x.a;
}

// (V2) g(κ) = Σ_k h_k·κ/√(n_k² − κ²ρ²) − 1 and g'(κ), the layer heights h = (d, t, z − d − t)
template <class T>
void PortEquation(const T* h, const double* n_k, const T& rho2, const T& kappa, T* g, T* dg) {
  *g = T(-1.0);
  *dg = T(0.0);
  for (int k = 0; k < 3; ++k) {
    const T s = n_k[k] * n_k[k] - kappa * kappa * rho2;
    const T rs = sqrt(s);
    *g += h[k] * kappa / rs;
    *dg += h[k] * n_k[k] * n_k[k] / (s * rs);
  }
}

// the root κ of (V2): Newton in doubles from the paraxial κ₀ = 1/Σ h_k/n_k (for h > 0, g is convex and
// increasing on κ > 0 and g(κ₀) ≥ 0: the iterates fall monotonically onto the root), then one Newton step in
// T, which at the root carries the implicit derivative −(∂g/∂θ)/g' exactly. h_0 = d and h_1 = t may be ≤ 0
// (the model continued past the camera centre, as LM may visit on its way); false when the corner is not
// beyond the port (h_2 ≤ 0) or Newton does not reach the root
template <class T>
bool SolvePortEquation(const T* h, const double* n_k, const T& rho2, T* kappa) {
  const double hd[3] = {ScalarOf(h[0]), ScalarOf(h[1]), ScalarOf(h[2])};
  const double paraxial = hd[0] / n_k[0] + hd[1] / n_k[1] + hd[2] / n_k[2];
  if (!(hd[2] > 0.0) || !(paraxial > 0.0)) return false;
  const double r2 = std::max(0.0, ScalarOf(rho2)), n_min = std::min({n_k[0], n_k[1], n_k[2]});
  double k = 1.0 / paraxial, g = 0.0, dg = 1.0;
  if (k * k * r2 >= 0.99 * n_min * n_min) k = 0.99 * n_min / std::sqrt(r2);
  for (int it = 0; it < 60; ++it) {
    PortEquation(hd, n_k, r2, k, &g, &dg);
    const double step = g / dg;
    k -= step;
    if (!(k > 0.0) || k * k * r2 >= n_min * n_min) return false;
    if (std::abs(step) <= 1e-15 * k) break;
  }
  if (!(std::abs(g) < 1e-9)) return false;
  T gt, dgt;
  PortEquation(h, n_k, rho2, T(k), &gt, &dgt);
  *kappa = T(k) - gt / dgt;
  return true;
}

// (V1)–(V3) for one corner: the refractive projection of the board corner against the measured pixel
struct ViewportResidual {
  Eigen::Vector2d xy;  // the measured pixel, undistorted normalised
  Eigen::Matrix2d J;   // ∂(distorted normalised)/∂(undistorted) at xy
  Eigen::Vector3d P, n0, e1, e2;
  double n_k[3];  // inside, glass, outside
  template <class T>
  bool operator()(const T* uvdt, const T* pose, T* e) const {
    T n[3];
    for (int i = 0; i < 3; ++i) n[i] = T(n0[i]) + uvdt[0] * e1[i] + uvdt[1] * e2[i];
    const T nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (T& v : n) v /= nn;
    const T Pt[3] = {T(P[0]), T(P[1]), T(P[2])};
    T X[3];
    ceres::AngleAxisRotatePoint(pose, Pt, X);
    for (int i = 0; i < 3; ++i) X[i] += pose[3 + i];
    const T z = n[0] * X[0] + n[1] * X[1] + n[2] * X[2];
    const T rho2 = X[0] * X[0] + X[1] * X[1] + X[2] * X[2] - z * z;
    const T h[3] = {uvdt[2], uvdt[3], z - uvdt[2] - uvdt[3]};
    T kappa;
    if (!SolvePortEquation(h, n_k, rho2, &kappa)) return false;
    // r0 ∝ √(1 − κ²ρ²/n_a²)·n + (κ/n_a)·(X − z·n)                                                   (V3)
    const T c = sqrt(1.0 - kappa * kappa * rho2 / (n_k[0] * n_k[0]));
    T r0[3];
    for (int i = 0; i < 3; ++i) r0[i] = c * n[i] + (kappa / n_k[0]) * (X[i] - z * n[i]);
    if (!(r0[2] > T(0.0))) return false;
    const T dx = r0[0] / r0[2] - xy[0], dy = r0[1] / r0[2] - xy[1];
    e[0] = J(0, 0) * dx + J(0, 1) * dy;
    e[1] = J(1, 0) * dx + J(1, 1) * dy;
    return true;
  }
};

ViewportResidual MakeResidual(const FlatPortGeometry& port, const Pinhole& pinhole, const Eigen::Vector2d& uv_px,
                              const Eigen::Vector3d& P) {
  ViewportResidual r{.xy = pinhole.FromPixel(uv_px),
                     .J = {},
                     .P = P,
                     .n0 = port.normal,
                     .e1 = {},
                     .e2 = {},
                     .n_k = {port.n_inside, port.n_glass, port.n_outside}};
  pinhole.Distort(r.xy, &r.J);
  PortTiltBasis(port.normal, &r.e1, &r.e2);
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

bool CameraViewportResidual(const FlatPortGeometry& port, const Pinhole& pinhole, const Eigen::Vector2d& uv_px,
                            const Eigen::Vector3d& P_O, const double* uvdt, const double* pose6, double* e2,
                            double* J_port, double* J_pose) {
  ceres::AutoDiffCostFunction<ViewportResidual, 2, 4, 6> f(
      new ViewportResidual(MakeResidual(port, pinhole, uv_px, P_O)));
  const double* params[2] = {uvdt, pose6};
  double* jac[2] = {J_port, J_pose};
  return f.Evaluate(params, e2, (J_port != nullptr || J_pose != nullptr) ? jac : nullptr);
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
      auto* r = new ViewportResidual(MakeResidual(nominal, pinhole, views[i].uv_px[k], views[i].P_O[k]));
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ViewportResidual, 2, 4, 6>(r), nullptr, uvdt,
                               poses[i].data());
      out.residuals += 2;
    }
  }
  if (!problem.HasParameterBlock(uvdt)) throw std::invalid_argument("CalibrateCameraViewport: no corner");
  if (!options.estimate_thickness) problem.SetManifold(uvdt, new ceres::SubsetManifold(4, {3}));
  const int free_params = (options.estimate_thickness ? 4 : 3) + 6 * static_cast<int>(views.size());
  const CalibSolveSummary sum = SolveCalibration(&problem, options.max_iterations, out.residuals - free_params);
  out.iterations = sum.iterations;
  out.converged = sum.converged;
  out.message = sum.message;
  const double sigma2 = sum.sigma2;
  out.sigma_hat_rad = std::sqrt(sigma2);
  out.rms_rad = std::sqrt(2.0 * sum.final_cost / std::max(1, out.residuals / 2));  // per corner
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
  for (size_t i = 0; i < views.size(); ++i) {
    double sum2 = 0.0;
    int n = 0;
    for (size_t k = 0; k < views[i].uv_px.size(); ++k) {
      double e[2];
      if (!CameraViewportResidual(nominal, pinhole, views[i].uv_px[k], views[i].P_O[k], uvdt, poses[i].data(), e))
        continue;
      sum2 += e[0] * e[0] + e[1] * e[1];
      ++n;
    }
    out.view_rms_rad.push_back(n > 0 ? std::sqrt(sum2 / n) : 0.0);
  }
  return out;
}

std::vector<int> OutlierViews(const std::vector<double>& view_rms_rad, double factor) {
  std::vector<int> out;
  if (view_rms_rad.size() < 3) return out;
  std::vector<double> sorted = view_rms_rad;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t i = 0; i < view_rms_rad.size(); ++i)
    if (view_rms_rad[i] > factor * median) out.push_back(static_cast<int>(i));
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
    auto* r = new ViewportResidual(MakeResidual(port, pinhole, view.uv_px[k], view.P_O[k]));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ViewportResidual, 2, 4, 6>(r), nullptr, uvdt, pose.data());
  }
  problem.SetParameterBlockConstant(uvdt);
  const CalibSolveSummary sum = SolveCalibration(&problem, 100, 2 * static_cast<int>(view.uv_px.size()) - 6);
  if (covariance != nullptr && !BlockCovariance<6>(&problem, pose.data(), sum.sigma2, covariance))
    covariance->setZero();
  return ParamsToPose(pose.data());
}

}  // namespace seatwin::optics
