#include "optics/triangulation_covariance.h"

namespace seatwin::optics {
namespace {

// p_C of pixel uv through the camera's water ray and the step's cone
Triangulation ConeAt(const RefractiveCamera& camera, const StepSheet& sheet, const Eigen::Vector2d& uv_px) {
  const CameraRay ray = camera.PixelToWaterRay(uv_px);
  if (!ray.valid) return {};
  return TriangulateCone(sheet, ray.water);
}

}  // namespace

TriangulationWithCovariance TriangulateConeWithCovariance(const RefractiveCamera& camera, const StepSheet& sheet,
                                                          const Eigen::Vector2d& uv_px,
                                                          const Eigen::Matrix2d& pixel_cov_px2, double h_px) {
  TriangulationWithCovariance out;
  const Triangulation centre = ConeAt(camera, sheet, uv_px);
  if (!centre.valid) return out;
  // J by central differences of the same chain: column k = (p(uv + h e_k) − p(uv − h e_k)) / 2h
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step[k] = h_px;
    const Triangulation plus = ConeAt(camera, sheet, uv_px + step), minus = ConeAt(camera, sheet, uv_px - step);
    if (!plus.valid || !minus.valid) return out;
    out.J_C_px.col(k) = (plus.p_C - minus.p_C) / (2.0 * h_px);
  }
  out.valid = true;
  out.p_C = centre.p_C;
  out.cov_C_m2 = out.J_C_px * pixel_cov_px2 * out.J_C_px.transpose();
  return out;
}

}  // namespace seatwin::optics
