#include "sensors/mbes/soundings.h"

#include <cmath>

namespace seatwin::sensors::mbes {

Eigen::Vector3d PolarToSensor(double r, double b, Eigen::Matrix<double, 3, 2>* J) {
  const double s = std::sin(b), c = std::cos(b);
  if (J != nullptr) *J << 0.0, 0.0, s, r * c, c, -r * s;
  return Eigen::Vector3d(0.0, r * s, r * c);
}

std::vector<Sounding> PingSoundings(const sim::MbesPing& ping) {
  std::vector<Sounding> out;
  for (std::size_t i = 0; i < ping.beam_count(); ++i) {
    if (!ping.valid[i]) continue;
    // p = g(δ), P = J_g P_δ J_gᵀ
    Eigen::Matrix<double, 3, 2> J;
    Sounding s;
    s.beam = i;
    s.p_S = PolarToSensor(ping.range_m[i], ping.beam_angle_rad[i], &J);
    const Eigen::Vector2d var(std::pow(ping.sigma_range_m[i], 2), std::pow(ping.sigma_angle_rad[i], 2));
    s.P_S = J * var.asDiagonal() * J.transpose();
    out.push_back(s);
  }
  return out;
}

}  // namespace seatwin::sensors::mbes
