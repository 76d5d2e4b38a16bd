// The report against the truth (laser_calibrate.h, CompareWithTruth): each parameter's true value in the report's
// parametrisation, its error over σ, and the NEES of the main parameters.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "optics/calib_camera_viewport.h"
#include "optics/calib_laser_in_air.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

using nlohmann::json;

// the true values in the report's parametrisation
std::map<std::string, double> TrueParameters(const optics::LaserScannerConfig& nominal,
                                             const optics::LaserScannerConfig& truth) {
  std::map<std::string, double> t;
  const optics::PinholeConfig& c = truth.camera;
  const double cam[9] = {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.k1, c.k2, c.p1, c.p2, c.k3};
  const char* names[9] = {"fx_px", "fy_px", "cx_px", "cy_px", "k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 9; ++i) t[std::string("camera.") + names[i]] = cam[i];
  const auto port = [&](const char* name, const optics::PortConfig& n0, const optics::PortConfig& p) {
    const Eigen::Vector2d uv = optics::PortTilt(n0.normal.normalized(), p.normal.normalized());
    t[std::string(name) + ".tilt_u_rad"] = uv.x();
    t[std::string(name) + ".tilt_v_rad"] = uv.y();
    t[std::string(name) + ".inner_offset_m"] = p.inner_offset_m;
  };
  port("camera_port", nominal.camera_port, truth.camera_port);
  port("laser_port", nominal.laser_port, truth.laser_port);
  optics::LaserScannerConfig nominal_air = nominal, truth_air = truth;
  nominal_air.in_air = truth_air.in_air = true;
  const optics::LaserProjector true_projector = optics::BuildOptics(truth_air).projector;
  const Eigen::Matrix<double, 13, 1> x = optics::InAirLaserParameters(optics::BuildOptics(nominal_air).projector,
                                                                      true_projector.mirror(), true_projector.X_CL());
  for (int i = 0; i < 12; ++i) t[kInAirLaserParameterNames[i]] = x(i);
  return t;
}

// NEES = eᵀ Σ⁻¹ e of the main parameters (report["main_covariance"]) and whether it lies in χ²₁₂'s two-sided
// 95 % interval [4.4038, 23.3367] (the 0.025 and 0.975 quantiles of χ² with 12 degrees of freedom)
json MainNees(const json& report, const std::map<std::string, double>& truth) {
  const json& mc = report.at("main_covariance");
  const int d = static_cast<int>(mc["names"].size());
  Eigen::MatrixXd S(d, d);
  Eigen::VectorXd e(d);
  std::map<std::string, double> est;
  for (const json& p : report["parameters"]) est[p["name"].get<std::string>()] = p["estimate"].get<double>();
  for (int i = 0; i < d; ++i) {
    const std::string name = mc["names"][i].get<std::string>();
    e(i) = est.at(name) - truth.at(name);
    for (int j = 0; j < d; ++j) S(i, j) = mc["matrix"][i][j].get<double>();
  }
  // scaled to a unit diagonal (the parameters' units span 10 decades)
  const Eigen::VectorXd w = S.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Ss = w.asDiagonal() * S * w.asDiagonal();
  const Eigen::VectorXd es = w.asDiagonal() * e;
  const double nees = es.dot(Ss.ldlt().solve(es));
  constexpr double kLo = 4.4038, kHi = 23.3367;  // χ²₁₂(0.025), χ²₁₂(0.975)
  return {
      {"nees", nees}, {"dof", d}, {"interval_95", {kLo, kHi}}, {"inside_95", d == 12 && nees >= kLo && nees <= kHi}};
}

}  // namespace

json CompareWithTruth(const json& report, const optics::LaserScannerConfig& nominal,
                      const optics::LaserScannerConfig& truth) {
  const std::map<std::string, double> t = TrueParameters(nominal, truth);
  // the main ones (the issue's: the viewports' normals and distances, C_t_L, ρ, fx/fy) and the other
  // data-determined ones (cx, cy; the mirror's tilt and axis position; the fan's tilt); the prior-held δ,
  // mirror roll and focal point keep their priors' σ
  const std::set<std::string> main{"camera.fx_px",
                                   "camera.fy_px",
                                   "camera.cx_px",
                                   "camera.cy_px",
                                   "camera_port.tilt_u_rad",
                                   "camera_port.tilt_v_rad",
                                   "camera_port.inner_offset_m",
                                   "mirror.rho_rad",
                                   "mirror.w_y_rad",
                                   "mirror.w_z_rad",
                                   "mirror.axis_a_m",
                                   "mirror.axis_b_m",
                                   "laser.w_x_rad",
                                   "laser.t_z_m",
                                   "laser_port.tilt_u_rad",
                                   "laser_port.tilt_v_rad",
                                   "laser_port.inner_offset_m"};
  json out = report;
  double worst = 0.0;
  for (json& p : out["parameters"]) {
    const std::string name = p["name"].get<std::string>();
    const double truth_value = t.at(name);
    const double z = (p["estimate"].get<double>() - truth_value) / p["sigma"].get<double>();
    p["true"] = truth_value;
    p["error_over_sigma"] = z;
    p["main"] = main.count(name) > 0;
    if (main.count(name)) worst = std::max(worst, std::abs(z));
  }
  out["main_worst_abs_error_over_sigma"] = worst;
  out["main_within_3_sigma"] = worst <= 3.0;
  out["main_nees"] = MainNees(report, t);
  return out;
}

}  // namespace seatwin::studies
