#pragma once
/// @file
/// The pan-and-tilt unit (PTU) that carries the multibeam: a pure kinematic chain with encoder noise and
/// a time offset (docs/physics.md §4.6; thesis Ch.2 §2.2: one submap per sweep).
///
/// Frames: M is the PTU's base (its mount pose X_BM on the vehicle is the multibeam mount passed to the
/// model); the sensor frame S is M rotated by the pan angle ψ about M's z axis, then by the tilt angle θ
/// about the resulting y axis: R_MS = Rz(ψ)·Ry(θ). Tilt 0 keeps S's z (the nadir beam) along M's z (down);
/// tilt +90° turns it to M's +x (forward-looking). Each axis moves as a triangle wave between its limits
/// at its speed, starting at `*_start_deg` moving towards the upper limit; a sweep is one pass from one
/// limit to the other, counted by the tilt axis (by the pan axis when tilt does not move).

#include <Eigen/Geometry>
#include <cstdint>

#include "sim/config.h"
#include "sim/rng.h"
#include "sim/time.h"

namespace seatwin::sensors::mbes {

/// Scenario config of the PTU (all angles in degrees, speeds in °/s).
///
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | enabled | – | false | false: a fixed mount (angles 0, sweep 0) |
/// | tilt_min_deg, tilt_max_deg | ° | 0, 90 | tilt limits (down-looking to forward-looking) |
/// | tilt_speed_deg_s | °/s | 10 | tilt rate (0 = fixed at tilt_start_deg) |
/// | tilt_start_deg | ° | 0 | tilt at t = 0 |
/// | pan_min_deg, pan_max_deg | ° | 0, 0 | pan limits |
/// | pan_speed_deg_s | °/s | 0 | pan rate (0 = fixed at pan_start_deg) |
/// | pan_start_deg | ° | 0 | pan at t = 0 |
/// | encoder_noise_deg | ° | 0.01 | 1σ white noise of each encoder reading |
/// | encoder_resolution_deg | ° | 0.0 | reading quantisation step (0 = none) |
/// | time_offset_s | s | 0.0 | encoder readings are the angles at t + time_offset_s |
struct PanTiltConfig {
  bool enabled = false;
  double tilt_min_deg = 0.0;
  double tilt_max_deg = 90.0;
  double tilt_speed_deg_s = 10.0;
  double tilt_start_deg = 0.0;
  double pan_min_deg = 0.0;
  double pan_max_deg = 0.0;
  double pan_speed_deg_s = 0.0;
  double pan_start_deg = 0.0;
  double encoder_noise_deg = 0.01;
  double encoder_resolution_deg = 0.0;
  double time_offset_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("enabled", &enabled);
    a->Visit("tilt_min_deg", &tilt_min_deg, sim::Range{-180.0, 180.0});
    a->Visit("tilt_max_deg", &tilt_max_deg, sim::Range{-180.0, 180.0});
    a->Visit("tilt_speed_deg_s", &tilt_speed_deg_s, sim::Range{0.0, 1000.0});
    a->Visit("tilt_start_deg", &tilt_start_deg, sim::Range{-180.0, 180.0});
    a->Visit("pan_min_deg", &pan_min_deg, sim::Range{-180.0, 180.0});
    a->Visit("pan_max_deg", &pan_max_deg, sim::Range{-180.0, 180.0});
    a->Visit("pan_speed_deg_s", &pan_speed_deg_s, sim::Range{0.0, 1000.0});
    a->Visit("pan_start_deg", &pan_start_deg, sim::Range{-180.0, 180.0});
    a->Visit("encoder_noise_deg", &encoder_noise_deg, sim::Range{0.0, 10.0});
    a->Visit("encoder_resolution_deg", &encoder_resolution_deg, sim::Range{0.0, 10.0});
    a->Visit("time_offset_s", &time_offset_s, sim::Range{-10.0, 10.0});
  }

  /// @throws sim::InputError when a limit pair is inverted or a start lies outside its limits.
  void Validate(const std::string& key_prefix) const;
  bool operator==(const PanTiltConfig&) const = default;
};

/// The PTU's evolving state (kept by the caller, MuJoCo model/data split): the true angles at `t_ns`,
/// the tilt direction and the sweep counter, plus the encoder readings of the last ping.
struct PanTiltState {
  sim::TimeNs t_ns = 0;
  double tilt_rad = 0.0;
  double pan_rad = 0.0;
  int direction = +1;              ///< +1 moving towards the upper limit, −1 towards the lower
  std::uint32_t sweep_index = 0;   ///< completed passes from one limit to the other
  double measured_tilt_rad = 0.0;  ///< encoder reading (noise, quantisation, time offset)
  double measured_pan_rad = 0.0;
  bool operator==(const PanTiltState&) const = default;
};

/// The true PTU state at time t_ns (a pure function of the config and time; readings left at the truth).
PanTiltState PanTiltAt(const PanTiltConfig& config, sim::TimeNs t_ns);

/// Advances `state` to t_ns: true angles, direction, sweep counter, and encoder readings drawn from `rng`
/// (two normals, tilt then pan, always drawn so the draw order does not depend on the config).
void AdvancePanTilt(const PanTiltConfig& config, sim::TimeNs t_ns, sim::Rng& rng, PanTiltState* state);

/// R_MS = Rz(pan)·Ry(tilt) for angles in radians (valid at any tilt, 90° included).
Eigen::Matrix3d PanTiltRotation(double pan_rad, double tilt_rad);

}  // namespace seatwin::sensors::mbes
