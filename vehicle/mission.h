#pragma once
/// @file
/// Missions: the scenario's mission description (MissionConfig) compiled into a list of legs (straight
/// lines and station-keeping holds) that the guidance (guidance.h) follows through the controllers.
///
/// Frames: W (NED, metres). Horizontal positions are [north, east]; headings ψ are from north, clockwise
/// (the yaw of X_WB). Vertical targets are depths z (m, positive down) or altitudes above the seabed (m),
/// per `vertical_mode`. Mission types:
///  - `waypoints`: straight lines through `waypoints[i].p_m` = [x, y, depth-or-altitude], each with an
///    optional speed, hold time and heading;
///  - `lawnmower`: `line_count` parallel lines of `line_length_m`, `line_spacing_m` apart, the first along
///    `line_heading_deg` from `origin_m`, successive lines to its right (starboard), flown alternately;
///    `passes`: `single`, `repeated` (the pattern flown `repeat_count` times, back and forth) or `crossing`
///    (then the same area again with lines at 90°);
///  - `zero_loop`: `laps` laps (e.g. 1.5) of a zero-shaped (stadium) loop: two straights of
///    `straight_length_m`, `width_m` apart, joined by half circles, major axis along `heading_deg`,
///    centred on `center_m`, flown clockwise from the start of the port straight (Ch.5 §4.3's harbour
///    corner loop), arcs as polylines of `arc_step_deg`;
///  - `orbit`: `laps` circles of `radius_m` around `center_m`, with station-keeping stops of
///    `stop_duration_s` at each of `stop_angles_deg` (bearing from the centre, degrees from north);
///    `heading`: `towards_center` (the bow faces the structure and the vehicle sways along the circle: for a
///    forward-looking or pan-and-tilt sensor) or `along_track` (the bow along the circle, as a vehicle with a
///    down-looking multibeam flies an orbit: the across-track swath then covers the structure; stops hold
///    the heading of the circle's tangent there).
/// Every mission starts with a transit leg from `start` to its first point and a hold there until the
/// vertical target is reached within 0.1 m (at most 300 s); neither counts in the tracking statistics. It ends when the
/// last leg is done; the vehicle then keeps station at its last target.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "sim/config.h"

namespace seatwin::vehicle {

/// One waypoint of a `waypoints` mission.
struct WaypointConfig {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  ///< [x, y] in W and the depth or altitude (m)
  double speed_mps = 0.0;                         ///< approach speed; 0 = the mission's speed
  double hold_s = 0.0;                            ///< station keeping at the waypoint (s)
  std::optional<double> heading_deg;              ///< heading while holding (default: arrival heading)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("p_m", &p_m);
    a->Visit("speed_mps", &speed_mps, sim::Range{0.0, 10.0});
    a->Visit("hold_s", &hold_s, sim::Range{0.0, 1e7});
    a->Visit("heading_deg", &heading_deg, sim::Range{-360.0, 360.0});
  }
  bool operator==(const WaypointConfig&) const = default;
};

/// Lawnmower survey (see the file comment). Defaults: 5 lines of 100 m, 10 m apart.
struct LawnmowerConfig {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();
  double line_heading_deg = 0.0;
  double line_length_m = 100.0;
  double line_spacing_m = 10.0;
  int line_count = 5;
  std::string passes = "single";
  int repeat_count = 2;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("origin_m", &origin_m);
    a->Visit("line_heading_deg", &line_heading_deg, sim::Range{-360.0, 360.0});
    a->Visit("line_length_m", &line_length_m, sim::Range{0.1, 1e6});
    a->Visit("line_spacing_m", &line_spacing_m, sim::Range{0.01, 1e5});
    a->Visit("line_count", &line_count, sim::Range{1, 100000});
    a->Visit("passes", &passes, sim::OneOf{{"single", "repeated", "crossing"}});
    a->Visit("repeat_count", &repeat_count, sim::Range{1, 1000});
  }
  bool operator==(const LawnmowerConfig&) const = default;
};

/// Zero-shaped loop (see the file comment). Defaults: 40 m straights, 20 m wide, 1.5 laps.
struct ZeroLoopConfig {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double heading_deg = 0.0;
  double straight_length_m = 40.0;
  double width_m = 20.0;
  double laps = 1.5;
  double arc_step_deg = 10.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("center_m", &center_m);
    a->Visit("heading_deg", &heading_deg, sim::Range{-360.0, 360.0});
    a->Visit("straight_length_m", &straight_length_m, sim::Range{0.0, 1e6});
    a->Visit("width_m", &width_m, sim::Range{0.1, 1e6});
    a->Visit("laps", &laps, sim::Range{0.01, 1000.0});
    a->Visit("arc_step_deg", &arc_step_deg, sim::Range{0.5, 90.0});
  }
  bool operator==(const ZeroLoopConfig&) const = default;
};

/// Orbit around a structure with stops (see the file comment). Defaults: one 10 m orbit, 4 stops of 20 s.
struct OrbitConfig {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double radius_m = 10.0;
  double laps = 1.0;
  double start_angle_deg = 180.0;  ///< bearing of the first orbit point from the centre
  bool clockwise = true;           ///< seen from above (NED: increasing bearing)
  std::vector<double> stop_angles_deg{180.0, 270.0, 0.0, 90.0};
  double stop_duration_s = 20.0;
  double arc_step_deg = 5.0;
  std::string heading = "towards_center";  ///< towards_center | along_track (see the file comment)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("center_m", &center_m);
    a->Visit("radius_m", &radius_m, sim::Range{0.1, 1e6});
    a->Visit("laps", &laps, sim::Range{0.01, 1000.0});
    a->Visit("start_angle_deg", &start_angle_deg, sim::Range{-360.0, 360.0});
    a->Visit("clockwise", &clockwise);
    a->Visit("stop_angles_deg", &stop_angles_deg);
    a->Visit("stop_duration_s", &stop_duration_s, sim::Range{0.0, 1e7});
    a->Visit("arc_step_deg", &arc_step_deg, sim::Range{0.5, 90.0});
    a->Visit("heading", &heading, sim::OneOf{{"towards_center", "along_track"}});
  }
  bool operator==(const OrbitConfig&) const = default;
};

/// The mission of a scenario. Parameter table:
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | type | – | lawnmower | waypoints, lawnmower, zero_loop or orbit |
/// | vertical_mode | – | depth | depth or altitude hold |
/// | depth_m | m | 10 | target depth (depth mode, all but waypoints) |
/// | altitude_m | m | 5 | target altitude (altitude mode, all but waypoints) |
/// | speed_mps | m/s | 0.5 | cruise speed (Girona 500 survey speed, assumption) |
/// | acceptance_radius_m | m | 0.5 | a line ends when within this of its end (or past it) |
/// | start | pose | origin, level | initial X_WB of the vehicle |
struct MissionConfig {
  std::string type = "lawnmower";
  std::string vertical_mode = "depth";
  double depth_m = 10.0;
  double altitude_m = 5.0;
  double speed_mps = 0.5;
  double acceptance_radius_m = 0.5;
  sim::PoseConfig start;
  std::vector<WaypointConfig> waypoints;
  LawnmowerConfig lawnmower;
  ZeroLoopConfig zero_loop;
  OrbitConfig orbit;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("type", &type, sim::OneOf{{"waypoints", "lawnmower", "zero_loop", "orbit"}});
    a->Visit("vertical_mode", &vertical_mode, sim::OneOf{{"depth", "altitude"}});
    a->Visit("depth_m", &depth_m, sim::Range{-100.0, 12000.0});
    a->Visit("altitude_m", &altitude_m, sim::Range{0.0, 1000.0});
    a->Visit("speed_mps", &speed_mps, sim::Range{0.01, 10.0});
    a->Visit("acceptance_radius_m", &acceptance_radius_m, sim::Range{0.01, 1000.0});
    a->Visit("start", &start);
    a->Visit("waypoints", &waypoints);
    a->Visit("lawnmower", &lawnmower);
    a->Visit("zero_loop", &zero_loop);
    a->Visit("orbit", &orbit);
  }
  /// @throws sim::InputError (e.g. a `waypoints` mission without waypoints).
  void Validate(const std::string& key_prefix = "mission") const;
  bool operator==(const MissionConfig&) const = default;
};

/// How the heading reference of a leg is chosen.
enum class HeadingMode {
  kAlongPath,     ///< the direction of the line (a → b)
  kTowardsPoint,  ///< towards `heading_point_W` (orbits face the structure)
  kFixed          ///< `heading_rad`
};

/// One compiled leg.
struct Leg {
  enum class Type { kLine, kHold };
  Type type = Type::kLine;
  Eigen::Vector2d a_W = Eigen::Vector2d::Zero();  ///< line start (hold: the station)
  Eigen::Vector2d b_W = Eigen::Vector2d::Zero();  ///< line end (hold: equal to a_W)
  double vertical_a_m = 0.0;                      ///< depth or altitude target at a (linearly interpolated to b)
  double vertical_b_m = 0.0;
  double speed_mps = 0.5;
  double duration_s = 0.0;  ///< holds only
  HeadingMode heading_mode = HeadingMode::kAlongPath;
  Eigen::Vector2d heading_point_W = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  bool surveyed = true;  ///< counted in the tracking statistics (false for the initial transit)
  /// Holds only: when > 0, the hold also waits until |vertical error| < this (m), at most
  /// `settle_timeout_s` (the settle hold after the transit lets the vehicle reach its depth first).
  double settle_tolerance_m = 0.0;
  double settle_timeout_s = 0.0;
};

/// The legs of a mission.
struct MissionPlan {
  bool altitude_mode = false;  ///< vertical targets are altitudes
  double acceptance_radius_m = 0.5;
  std::vector<Leg> legs;
};

/// Compiles a mission into legs, starting with the transit from `config.start`. @pre Validate() passed.
MissionPlan CompileMission(const MissionConfig& config);

}  // namespace seatwin::vehicle
