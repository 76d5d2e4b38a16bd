#include "optics/corner_phase_model.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace seatwin::optics {
namespace {

constexpr int kPhaseTerms = 9, kDirectionTerms = 5;
static_assert(kPhaseTerms * kDirectionTerms == kCornerPhaseTerms);

}  // namespace

Eigen::Matrix<double, kCornerPhaseTerms, 1> CornerPhaseBasis(const CornerSite& s) {
  // φ = u − round(u): the corner's place inside its pixel, in [−½, ½)
  const Eigen::Vector2d phi = s.uv_px - s.uv_px.array().round().matrix();
  // b_j(φ) of (C1)
  Eigen::Matrix<double, kPhaseTerms, 1> b;
  b(0) = 1.0;
  constexpr int kM[4] = {1, -1, 0, 1}, kN[4] = {0, 1, 1, 1};
  for (int k = 0; k < 4; ++k) {
    const double t = 2.0 * std::numbers::pi * (kM[k] * phi.x() + kN[k] * phi.y());
    b(1 + 2 * k) = std::cos(t);
    b(2 + 2 * k) = std::sin(t);
  }
  // o_a(θ) of (C1)
  const double o[kDirectionTerms] = {1.0, std::cos(2.0 * s.theta_x_rad), std::sin(2.0 * s.theta_x_rad),
                                     std::cos(2.0 * s.theta_y_rad), std::sin(2.0 * s.theta_y_rad)};
  Eigen::Matrix<double, kCornerPhaseTerms, 1> f;
  for (int a = 0; a < kDirectionTerms; ++a) f.segment<kPhaseTerms>(kPhaseTerms * a) = o[a] * b;
  return f;
}

Eigen::Vector2d CornerPhaseModel::Error(const CornerSite& site) const {
  return coefficients.transpose() * CornerPhaseBasis(site);
}

Eigen::Vector2d CornerPhaseModel::Correct(const Eigen::Vector2d& detected_px, double theta_x_rad,
                                          double theta_y_rad) const {
  // (C2): u = ũ − e(u, θ) by fixed-point iteration from u = ũ, until a step is below 1e-9 px (20 at most)
  Eigen::Vector2d u = detected_px;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d next = detected_px - Error({u, theta_x_rad, theta_y_rad});
    const double step = (next - u).norm();
    u = next;
    if (step < 1e-9) break;
  }
  return u;
}

CornerPhaseModel FitCornerPhaseModel(std::span<const CornerSite> sites, std::span<const Eigen::Vector2d> residuals_px) {
  if (sites.size() != residuals_px.size() || sites.size() < 2 * static_cast<size_t>(kCornerPhaseTerms))
    throw std::invalid_argument("FitCornerPhaseModel: needs as many residuals as sites, at least 90");
  const Eigen::Index n = static_cast<Eigen::Index>(sites.size());
  Eigen::MatrixXd A(n, kCornerPhaseTerms), B(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.row(i) = CornerPhaseBasis(sites[i]).transpose();
    B.row(i) = residuals_px[i].transpose();
  }
  CornerPhaseModel m;
  m.coefficients = A.colPivHouseholderQr().solve(B);
  return m;
}

std::vector<Eigen::Vector2d> GridLineDirections(std::span<const Eigen::Vector2d> c, int nx, int ny) {
  if (nx < 2 || ny < 2 || c.size() != static_cast<size_t>(nx) * ny)
    throw std::invalid_argument("GridLineDirections: needs corners_x · corners_y corners, both ≥ 2");
  const auto at = [&](int x, int y) { return c[static_cast<size_t>(y) * nx + x]; };
  std::vector<Eigen::Vector2d> out;
  out.reserve(c.size());
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const Eigen::Vector2d ax = at(std::min(x + 1, nx - 1), y) - at(std::max(x - 1, 0), y);
      const Eigen::Vector2d ay = at(x, std::min(y + 1, ny - 1)) - at(x, std::max(y - 1, 0));
      out.emplace_back(std::atan2(ax.y(), ax.x()), std::atan2(ay.y(), ay.x()));
    }
  return out;
}

std::vector<Eigen::Vector2d> CorrectGridCorners(const CornerPhaseModel& model, std::span<const Eigen::Vector2d> c,
                                                int nx, int ny) {
  const std::vector<Eigen::Vector2d> theta = GridLineDirections(c, nx, ny);
  std::vector<Eigen::Vector2d> out;
  out.reserve(c.size());
  for (size_t i = 0; i < c.size(); ++i) out.push_back(model.Correct(c[i], theta[i].x(), theta[i].y()));
  return out;
}

}  // namespace seatwin::optics
