#include "optics/pinhole.h"

#include <Eigen/Dense>
#include <cmath>

namespace seatwin::optics {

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
  // initial guess: the tangential terms at x_d removed, then the series inverse of the radial factor,
  // r = r_d (1 − k1 r_d² + (3k1² − k2) r_d⁴ + (8k1k2 − 12k1³ − k3) r_d⁶)
  const double k1 = k_.k1, k2 = k_.k2, k3 = k_.k3;
  const double xd = xy_d.x(), yd = xy_d.y(), rd2 = xd * xd + yd * yd;
  const Eigen::Vector2d radial_d(xd - 2.0 * k_.p1 * xd * yd - k_.p2 * (rd2 + 2.0 * xd * xd),
                                 yd - k_.p1 * (rd2 + 2.0 * yd * yd) - 2.0 * k_.p2 * xd * yd);
  const double c2 = 3.0 * k1 * k1 - k2, c3 = 8.0 * k1 * k2 - 12.0 * k1 * k1 * k1 - k3;
  const double r2 = radial_d.squaredNorm();
  Eigen::Vector2d x = radial_d * (1.0 + r2 * (-k1 + r2 * (c2 + r2 * c3)));
  bool ok = false;
  // newton on Distort(x) = x_d; quadratic convergence: after a step below 1e-9 the error is below 1e-17
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = Distort(x, &J) - xy_d;
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    const Eigen::Vector2d step((J(1, 1) * r.x() - J(0, 1) * r.y()) / det, (J(0, 0) * r.y() - J(1, 0) * r.x()) / det);
    x -= step;
    if (step.squaredNorm() < 1e-18) {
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

}  // namespace seatwin::optics
