#include "sensors/laser/pinhole.h"

#include <Eigen/Dense>
#include <cmath>

namespace seatwin::sensors::laser {

Eigen::Vector2d Pinhole::Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double k = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
  const Eigen::Vector2d d(x * k + 2.0 * k_.p1 * x * y + k_.p2 * (r2 + 2.0 * x * x),
                          y * k + k_.p1 * (r2 + 2.0 * y * y) + 2.0 * k_.p2 * x * y);
  if (J) {
    // dk/dr² and the chain rule through r² = x² + y²
    const double dk = k_.k1 + r2 * (2.0 * k_.k2 + 3.0 * r2 * k_.k3);
    (*J)(0, 0) = k + 2.0 * x * x * dk + 2.0 * k_.p1 * y + 6.0 * k_.p2 * x;
    (*J)(0, 1) = 2.0 * x * y * dk + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
    (*J)(1, 0) = 2.0 * x * y * dk + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
    (*J)(1, 1) = k + 2.0 * y * y * dk + 6.0 * k_.p1 * y + 2.0 * k_.p2 * x;
  }
  return d;
}

Eigen::Vector2d Pinhole::Undistort(const Eigen::Vector2d& xy_d, bool* converged) const {
  Eigen::Vector2d x = xy_d;
  bool ok = false;
  // newton on Distort(x) = x_d
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = Distort(x, &J) - xy_d;
    const Eigen::Vector2d step = J.inverse() * r;
    x -= step;
    if (step.squaredNorm() < 1e-28) {
      ok = true;
      break;
    }
  }
  if (converged) *converged = ok && std::isfinite(x.x()) && std::isfinite(x.y());
  return x;
}

Eigen::Vector2d Pinhole::ToPixel(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d d = Distort(xy);
  return {k_.fx_px * d.x() + k_.cx_px, k_.fy_px * d.y() + k_.cy_px};
}

Eigen::Vector2d Pinhole::FromPixel(const Eigen::Vector2d& uv, bool* converged) const {
  return Undistort({(uv.x() - k_.cx_px) / k_.fx_px, (uv.y() - k_.cy_px) / k_.fy_px}, converged);
}

}  // namespace seatwin::sensors::laser
