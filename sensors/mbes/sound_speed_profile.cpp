#include "sensors/mbes/sound_speed_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sensors/mbes/acoustics.h"
#include "sim/error.h"

namespace seatwin::sensors::mbes {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Interp(const std::vector<double>& x, const std::vector<double>& y, double v) {
  if (v <= x.front()) return y.front();
  if (v >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), v);
  const std::size_t i = static_cast<std::size_t>(it - x.begin()) - 1;
  const double f = (v - x[i]) / (x[i + 1] - x[i]);
  return y[i] + f * (y[i + 1] - y[i]);
}

std::string Join(const std::vector<double>& v) {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}

}  // namespace

void SoundSpeedProfileConfig::Validate(const std::string& key_prefix) const {
  const std::size_t n = depth_m.size();
  if (n == 0) throw sim::InputError({}, key_prefix + ".depth_m", "at least one sample", "[]");
  const std::string per_depth = std::to_string(n) + (n == 1 ? " value (one per depth_m)" : " values (one per depth_m)");
  // S: one per depth or one for the whole column; T too when the speeds are given (T then only feeds the
  // absorption), else one per depth (it sets the speeds)
  const std::string whole_column = n == 1 ? per_depth : "1 value (the whole column) or " + per_depth;
  const bool speeds_given = !sound_speed_mps.empty();
  if (temperature_degc.size() != n && !(speeds_given && temperature_degc.size() == 1))
    throw sim::InputError({}, key_prefix + ".temperature_degc",
                          speeds_given || n == 1 ? whole_column
                                                 : per_depth + ", or sound_speed_mps with one speed per depth",
                          Join(temperature_degc));
  if (salinity_ppt.size() != n && salinity_ppt.size() != 1)
    throw sim::InputError({}, key_prefix + ".salinity_ppt", whole_column, Join(salinity_ppt));
  if (!sound_speed_mps.empty() && sound_speed_mps.size() != n)
    throw sim::InputError({}, key_prefix + ".sound_speed_mps",
                          per_depth + ", or none (speeds from temperature_degc and salinity_ppt)",
                          Join(sound_speed_mps));
  for (std::size_t i = 1; i < n; ++i)
    if (!(depth_m[i] > depth_m[i - 1]))
      throw sim::InputError({}, key_prefix + ".depth_m", "strictly increasing depths", Join(depth_m));
  for (double c : sound_speed_mps)
    if (!(c >= 1300.0 && c <= 1700.0))
      throw sim::InputError({}, key_prefix + ".sound_speed_mps", "speeds in [1300, 1700] m/s", Join(sound_speed_mps));
  if (!(layer_thickness_m > 0.0))
    throw sim::InputError({}, key_prefix + ".layer_thickness_m", "> 0", std::to_string(layer_thickness_m));
}

SoundSpeedProfileConfig SoundSpeedProfileConfig::Constant(double c) {
  SoundSpeedProfileConfig p;
  p.sound_speed_mps = {c};
  return p;
}

namespace {
// one value per depth (a single value holds for the whole column)
std::vector<double> PerDepth(const std::vector<double>& v, std::size_t n) {
  return v.size() == 1 ? std::vector<double>(n, v.front()) : v;
}
}  // namespace

SoundSpeedProfile::SoundSpeedProfile(const SoundSpeedProfileConfig& config)
    : thickness_(config.layer_thickness_m),
      sample_z_(config.depth_m),
      sample_t_(PerDepth(config.temperature_degc, config.depth_m.size())),
      sample_s_(PerDepth(config.salinity_ppt, config.depth_m.size())) {
  // speeds at the samples: given, or Mackenzie from T, S, depth
  std::vector<double> c = config.sound_speed_mps;
  if (c.empty())
    for (std::size_t i = 0; i < sample_z_.size(); ++i)
      c.push_back(MackenzieSoundSpeed(sample_t_[i], sample_s_[i], std::max(0.0, sample_z_[i])));
  const bool constant = std::all_of(c.begin(), c.end(), [&](double v) { return std::abs(v - c[0]) < 1e-9; });
  if (constant || sample_z_.size() == 1) {
    speed_ = {c[0]};
    return;
  }
  // layers of equal thickness between the first and last sample, speed at mid-depth
  z_first_ = sample_z_.front();
  const double span = sample_z_.back() - sample_z_.front();
  const int inner = std::max(1, static_cast<int>(std::ceil(span / thickness_ - 1e-9)));
  speed_.push_back(c.front());  // half-space above the first sample
  for (int i = 0; i < inner; ++i) speed_.push_back(Interp(sample_z_, c, z_first_ + (i + 0.5) * thickness_));
  speed_.push_back(c.back());  // half-space below
}

double SoundSpeedProfile::TemperatureAt(double z) const { return Interp(sample_z_, sample_t_, z); }
double SoundSpeedProfile::SalinityAt(double z) const { return Interp(sample_z_, sample_s_, z); }

int SoundSpeedProfile::LayerOf(double z) const {
  if (speed_.size() == 1 || z < z_first_) return 0;
  const int i = 1 + static_cast<int>(std::floor((z - z_first_) / thickness_));
  return std::min(i, layer_count() - 1);
}

double SoundSpeedProfile::LayerTop(int i) const { return i == 0 ? -kInf : z_first_ + (i - 1) * thickness_; }

double SoundSpeedProfile::LayerBottom(int i) const { return i == layer_count() - 1 ? kInf : z_first_ + i * thickness_; }

double SoundSpeedProfile::HarmonicMeanSpeed(double z0, double z1) const {
  if (z1 < z0) std::swap(z0, z1);
  if (z1 - z0 < 1e-12) return SpeedAt(z0);
  // ∫ dz / c over the layers crossed
  double slowness = 0.0;
  double z = z0;
  while (z < z1) {
    const int i = LayerOf(z);
    const double zb = std::min(z1, LayerBottom(i));
    slowness += (zb - z) / speed_[i];
    z = zb;
    if (i == layer_count() - 1) break;
  }
  return (z1 - z0) / slowness;
}

double SoundSpeedProfile::DistanceToBoundary(int layer, double z, const Eigen::Vector3d& d) const {
  if (d.z() > 1e-12) return (LayerBottom(layer) - z) / d.z();
  if (d.z() < -1e-12) return (LayerTop(layer) - z) / d.z();
  return kInf;
}

Eigen::Vector3d SoundSpeedProfile::Refract(const Eigen::Vector3d& d, double c_from, double c_to) {
  // horizontal part scales with c_to / c_from (sin θ / c constant)
  const double k = c_to / c_from;
  const double hx = d.x() * k, hy = d.y() * k;
  const double h2 = hx * hx + hy * hy;
  if (h2 >= 1.0) return Eigen::Vector3d(d.x(), d.y(), -d.z());  // turning ray
  return Eigen::Vector3d(hx, hy, std::copysign(std::sqrt(1.0 - h2), d.z()));
}

Eigen::Vector3d SoundSpeedProfile::PointAfterTime(const Eigen::Vector3d& p0, const Eigen::Vector3d& d0,
                                                  double time_s) const {
  // march segment by segment until the travel time is spent
  Eigen::Vector3d p = p0, d = d0;
  double t = time_s;
  int layer = LayerOf(p.z());
  for (int guard = 0; guard < 100000 && t > 0.0; ++guard) {
    const double c = speed_[layer];
    const double s = DistanceToBoundary(layer, p.z(), d);
    if (s * 1.0 >= t * c) return p + d * (t * c);
    p += d * s;
    t -= s / c;
    const int next = d.z() > 0 ? layer + 1 : layer - 1;
    const Eigen::Vector3d dn = Refract(d, c, speed_[next]);
    if (dn.z() * d.z() > 0) layer = next;  // crossed (a turned ray stays in its layer)
    d = dn;
  }
  return p;
}

}  // namespace seatwin::sensors::mbes
