#pragma once
/// @file
/// The water column's sound-speed profile as horizontal layers of constant speed, and acoustic ray
/// propagation through it (docs/physics.md §4.5).
///
/// Depth is the W z coordinate (NED: positive down, W's origin at the sea surface). The profile is built
/// from samples (depth, c) — given directly or from temperature and salinity with Mackenzie (1981) — and cut
/// into layers `layer_thickness_m` thick, each with the linearly interpolated speed at its mid-depth; above
/// the first and below the last sample the speed is constant. A ray is piecewise straight: inside a layer it
/// goes straight; at a boundary Snell's law holds with θ from the vertical, sin θ / c = constant, so the
/// horizontal part of the unit direction scales by c₂/c₁; when that would exceed 1 the ray turns (total
/// reflection: the vertical component flips).

#include <Eigen/Core>
#include <vector>

#include "sim/config.h"

namespace seatwin::sensors::mbes {

/// Scenario config of the true sound-speed profile. Two forms are accepted:
///  - temperatures: `depth_m` + `temperature_degc` (+ `salinity_ppt`): the speeds come from Mackenzie (1981);
///  - speeds: `depth_m` + `sound_speed_mps` (a measured SVP): the rays are bent by these speeds, and the
///    absorption (Ainslie & McColm, which needs T and S) uses `temperature_degc` / `salinity_ppt`, i.e.
///    13 °C and 38 ‰ at every depth unless given.
/// `salinity_ppt` takes one value per depth or a single value for the whole column; so does
/// `temperature_degc` in the speeds form (in the temperatures form it sets the speeds: one per depth).
///
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | depth_m | m | [0] | sample depths, strictly increasing |
/// | temperature_degc | °C | [13] | temperature at each sample (with speeds: or one for all); docs/physics.md §4.1 |
/// | salinity_ppt | ‰ | [38] | salinity at each sample, or one for all |
/// | sound_speed_mps | m/s | [] | if not empty: the speeds at each sample (then T and S only feed absorption) |
/// | layer_thickness_m | m | 1.0 | thickness of the constant-speed layers the rays are traced through |
struct SoundSpeedProfileConfig {
  std::vector<double> depth_m{0.0};
  std::vector<double> temperature_degc{13.0};
  std::vector<double> salinity_ppt{38.0};
  std::vector<double> sound_speed_mps{};
  double layer_thickness_m = 1.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("depth_m", &depth_m);
    a->Visit("temperature_degc", &temperature_degc);
    a->Visit("salinity_ppt", &salinity_ppt);
    a->Visit("sound_speed_mps", &sound_speed_mps);
    a->Visit("layer_thickness_m", &layer_thickness_m, sim::Range{0.01, 1000.0});
  }

  /// @throws sim::InputError (key path under `key_prefix`) when depth_m is empty or not increasing,
  /// sound_speed_mps is neither empty nor one per depth, temperature_degc or salinity_ppt has neither
  /// one value per depth nor (as above) a single one, or a given speed lies outside 1300–1700 m/s.
  void Validate(const std::string& key_prefix) const;

  /// A profile with one constant speed.
  static SoundSpeedProfileConfig Constant(double sound_speed_mps);
  bool operator==(const SoundSpeedProfileConfig&) const = default;
};

/// The layered profile (immutable after construction).
class SoundSpeedProfile {
 public:
  /// @pre config.Validate passed.
  explicit SoundSpeedProfile(const SoundSpeedProfileConfig& config);

  /// Speed (m/s) of the layer containing depth z_m.
  double SpeedAt(double z_m) const { return speed_[LayerOf(z_m)]; }

  /// Temperature (°C) and salinity (‰) interpolated at depth z_m (for absorption).
  double TemperatureAt(double z_m) const;
  double SalinityAt(double z_m) const;

  /// Index of the layer containing z_m (layer i spans [top(i), top(i+1)), the first and last unbounded).
  int LayerOf(double z_m) const;
  int layer_count() const { return static_cast<int>(speed_.size()); }
  /// Upper boundary depth of layer i (−∞ for i = 0).
  double LayerTop(int i) const;
  /// Lower boundary depth of layer i (+∞ for the last).
  double LayerBottom(int i) const;
  double LayerSpeed(int i) const { return speed_[i]; }
  /// True when there is a single layer (straight rays).
  bool homogeneous() const { return speed_.size() == 1; }

  /// Harmonic mean speed between depths z0 and z1 along a vertical path: |z1−z0| / ∫ dz/c.
  double HarmonicMeanSpeed(double z0_m, double z1_m) const;

  /// The end point of a ray launched at p0_W with unit direction d0_W after one-way travel time
  /// `time_s`, ignoring any scene (how processing that knows the profile places a sounding).
  Eigen::Vector3d PointAfterTime(const Eigen::Vector3d& p0_W, const Eigen::Vector3d& d0_W, double time_s) const;

  /// Refracts unit direction d at a horizontal boundary from speed c_from into c_to (Snell, sin θ / c
  /// constant, θ from the vertical); turns the ray (flips d.z) when sin θ would exceed 1.
  static Eigen::Vector3d Refract(const Eigen::Vector3d& d, double c_from, double c_to);

  /// Distance along unit direction d from depth z (inside layer i) to the layer's boundary in the
  /// direction of travel (+∞ when d runs horizontally or into an unbounded side).
  double DistanceToBoundary(int layer, double z_m, const Eigen::Vector3d& d) const;

 private:
  double z_first_ = 0.0;  // top boundary of layer 1
  double thickness_ = 1.0;
  std::vector<double> speed_;
  std::vector<double> sample_z_, sample_t_, sample_s_;
};

}  // namespace seatwin::sensors::mbes
