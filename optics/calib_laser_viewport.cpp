#include "optics/calib_laser_viewport.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "optics/calib_camera_viewport.h"
#include "optics/calib_covariance.h"
#include "optics/calib_laser_path.h"
#include "optics/calib_solve.h"

namespace seatwin::optics {
namespace {

// (L1) for one point, the mirror plane of its step and the in-air laser fixed
struct LaserResidual {
  Eigen::Vector3d L, ex, ey;  // t_CL and the fan plane's axes R_CL·x, R_CL·y
  Eigen::Vector3d m;          // mirror normal at the step
  double m_offset;            // m·p of the mirror surface
  Eigen::Vector3d P, n0, e1, e2;
  double eta_ag, eta_gw;
  template <class T>
  bool operator()(const T* uvdt, const T* alpha, T* e) const {
    T n[3];
    for (int i = 0; i < 3; ++i) n[i] = T(n0[i]) + uvdt[0] * e1[i] + uvdt[1] * e2[i];
    const T nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (T& v : n) v /= nn;
    const T ca = cos(alpha[0]), sa = sin(alpha[0]);
    T r0[3], tL[3], mm[3];
    for (int i = 0; i < 3; ++i) {
      r0[i] = ca * ex[i] + sa * ey[i];
      tL[i] = T(L[i]);
      mm[i] = T(m[i]);
    }
    const CalibSlab<T> slab{
        .n = {n[0], n[1], n[2]}, .offset = uvdt[2], .thickness = uvdt[3], .eta_ag = eta_ag, .eta_go = eta_gw};
    CalibLaserPathError(tL, r0, mm, T(m_offset), slab, P.data(), e);
    return true;
  }
};

LaserResidual MakeResidual(const LaserProjector& projector, const LaserPlanePoint& point) {
  const FlatPortGeometry& g = projector.port().geometry();
  const MirrorAtStep mirror = projector.Mirror(point.step);
  LaserResidual r{.L = projector.X_CL().translation(),
                  .ex = projector.X_CL().linear().col(0),
                  .ey = projector.X_CL().linear().col(1),
                  .m = mirror.plane.normal,
                  .m_offset = mirror.plane.offset_m,
                  .P = point.P_C,
                  .n0 = g.normal,
                  .e1 = {},
                  .e2 = {},
                  .eta_ag = g.n_inside / g.n_glass,
                  .eta_gw = g.n_glass / g.n_outside};
  PortTiltBasis(g.normal, &r.e1, &r.e2);
  return r;
}

using LaserCost = ceres::AutoDiffCostFunction<LaserResidual, 3, 4, 1>;

}  // namespace

void LaserViewportResidual(const LaserProjector& projector, const LaserPlanePoint& point, const double* uvdt,
                           double alpha_rad, double* e3, double* J_port, double* J_alpha) {
  LaserCost f(new LaserResidual(MakeResidual(projector, point)));
  const double* params[2] = {uvdt, &alpha_rad};
  double* jac[2] = {J_port, J_alpha};
  f.Evaluate(params, e3, (J_port != nullptr || J_alpha != nullptr) ? jac : nullptr);
}

LaserViewportResult CalibrateLaserViewport(const LaserProjector& nominal, const std::vector<LaserPlanePoint>& points,
                                           const LaserViewportOptions& options) {
  if (points.size() < 3)
    throw std::invalid_argument("CalibrateLaserViewport: " + std::to_string(points.size()) + " points, needs ≥ 3");
  LaserViewportResult out;
  const FlatPortGeometry& g = nominal.port().geometry();
  double uvdt[4] = {0.0, 0.0, g.inner_offset_m, g.thickness_m};
  std::vector<double> alpha(points.size());
  ceres::Problem problem;
  for (size_t k = 0; k < points.size(); ++k) {
    double a = 0.0;
    const LaserRay through = nominal.RayThrough(points[k].P_C, nominal.Mirror(points[k].step), &a);
    alpha[k] = through.valid ? a : 0.5 * (nominal.alpha_begin_rad() + nominal.alpha_end_rad());
    problem.AddResidualBlock(new LaserCost(new LaserResidual(MakeResidual(nominal, points[k]))), nullptr, uvdt,
                             &alpha[k]);
  }
  out.points = static_cast<int>(points.size());
  if (!options.estimate_thickness) problem.SetManifold(uvdt, new ceres::SubsetManifold(4, {3}));
  const CalibSolveSummary sum = SolveCalibration(&problem, options.max_iterations,
                                                 out.points - (options.estimate_thickness ? 4 : 3));
  out.iterations = sum.iterations;
  out.converged = sum.converged;
  out.message = sum.message;
  const double sigma2 = sum.sigma2;
  out.sigma_hat_m = std::sqrt(sigma2);
  out.rms_m = std::sqrt(2.0 * sum.final_cost / std::max(1, out.points));
  if (options.covariance) out.covariance_ok = BlockCovariance<4>(&problem, uvdt, sigma2, &out.covariance);
  Eigen::Vector3d e1, e2;
  PortTiltBasis(g.normal, &e1, &e2);
  out.parameters << uvdt[0], uvdt[1], uvdt[2], uvdt[3];
  out.port = g;
  out.port.normal = (g.normal + uvdt[0] * e1 + uvdt[1] * e2).normalized();
  out.port.inner_offset_m = uvdt[2];
  out.port.thickness_m = uvdt[3];
  return out;
}

}  // namespace seatwin::optics
