#pragma once
/// @file
/// The scenario's `manipulator:` section (issue 21; docs/scenarios.md "Manipulator scenarios", docs/manipulation.md):
/// a scenario with it runs the manipulation episode of manip/episode.h instead of a vehicle mission.
///
///     manipulator:
///       tank_size_m: [4.5, 3.5, 2.0]             # W: z up, floor z = 0, inner walls at x = 0, L_x, y = 0, L_y
///       X_WB: {translation_m: [0.3, 0.35, 1.5]}  # the gantry base (head reference at q_x = q_y = 0), axes of W
///       obstacles: [{name: box, kind: box, size_m: [0.3, 0.3, 0.7], X_WO: {translation_m: [2.1, 1.1, 0.35]}}, ...]
///       waypoints_m: [[1.0, 1.0, 0.55], ...]     # tool positions in W; the attitude tool_rpy_deg at all of them
///       cycles: 3
///       map: {resolution_m: 0.02, unknown: free, update_period_s: 0.5, padding_m: 0.03}
///       planner: {max_iterations: 20000, range: 0.5, motion_step: 0.02}
///       scanner: {look_ahead_m: 0.6, laser: {...optics::LaserScannerConfig}}
///       encoders: {sigma_m: 1e-4, sigma_rad: 2e-4}   # joint-reading noise of the scans' kinematics (0: exact)
///       guard: {ahead_s: 1.0, margin_m: 0.0, max_unknown: 0, max_hold_s: 3.0}   # look before moving (0 s: off)
///
/// Obstacle kinds: box (size_m = full extents), cylinder or cup (size_m = radius, radius, height; axis the
/// obstacle frame's z, centred), sphere (size_m = radius, radius, radius); X_WO the obstacle's centre in W.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "manip/episode.h"
#include "manip/scanner_loop.h"
#include "optics/laser_scanner_config.h"
#include "sim/config.h"

namespace seatwin::scenarios {

struct ManipObstacleConfig {
  std::string name = "obstacle";
  std::string kind = "box";
  Eigen::Vector3d size_m{0.3, 0.3, 0.3};
  sim::PoseConfig X_WO;

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("kind", &kind, sim::OneOf{{"box", "cylinder", "cup", "sphere"}});
    a->Visit("size_m", &size_m, sim::Range{1e-3, 100.0});
    a->Visit("X_WO", &X_WO);
  }
  bool operator==(const ManipObstacleConfig&) const = default;
};

struct ManipMapConfig {
  double resolution_m = 0.02;
  std::string unknown = "free";                     ///< free (the thesis) | occupied (after a pan-and-tilt sweep)
  double update_period_s = 0.5;                     ///< the planner's map snapshot refreshed, the path re-checked
  double padding_m = 0.03;                          ///< the arm's shapes grown by this against the map
  std::vector<Eigen::Vector2d> sweep_pan_tilt_deg;  ///< unknown = occupied: the initial sweep's (pan, tilt) poses
  int sweep_scans_per_pose = 1;
  /// unknown = occupied: next-best-view explorations towards an unseen goal, per transit (manip/episode.h; 0: off),
  /// and the viewpoints' tool lift above the straight tool line (m)
  int explorations = 3;
  double explore_lift_m = 0.3;

  template <class A>
  void Serialize(A* a) {
    a->Visit("resolution_m", &resolution_m, sim::Range{0.005, 1.0});
    a->Visit("unknown", &unknown, sim::OneOf{{"free", "occupied"}});
    a->Visit("update_period_s", &update_period_s, sim::Range{0.0, 100.0});
    a->Visit("padding_m", &padding_m, sim::Range{0.0, 1.0});
    a->Visit("sweep_pan_tilt_deg", &sweep_pan_tilt_deg, sim::Range{-180.0, 180.0});
    a->Visit("sweep_scans_per_pose", &sweep_scans_per_pose, sim::Range{1, 100});
    a->Visit("explorations", &explorations, sim::Range{0, 100});
    a->Visit("explore_lift_m", &explore_lift_m, sim::Range{0.0, 2.0});
  }
  bool operator==(const ManipMapConfig&) const = default;
};

struct ManipPlannerConfig {
  int max_iterations = 20000;
  double range = 0.5;
  double motion_step = 0.02;
  int max_replans = 20;    ///< per execution
  int max_recoveries = 3;  ///< retreat-and-retry of a failed execution, per transit (manip/episode.h)

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_iterations", &max_iterations, sim::Range{1, 10000000});
    a->Visit("range", &range, sim::Range{1e-3, 100.0});
    a->Visit("motion_step", &motion_step, sim::Range{1e-4, 1.0});
    a->Visit("max_replans", &max_replans, sim::Range{0, 1000});
    a->Visit("max_recoveries", &max_recoveries, sim::Range{0, 100});
  }
  bool operator==(const ManipPlannerConfig&) const = default;
};

struct ManipScannerConfig {
  double look_ahead_m = 0.6;   ///< the pan-and-tilt aims this far ahead of the tool towards its goal
  double arm_margin_m = 0.03;  ///< returns within this of the arm's model are its own
  double max_range_m = 4.0;
  double min_range_m = 0.5;  ///< nearer points dropped (manip/scanner_loop.h)
  double column_sigma_px = 0.2;
  double near_range_m = 1.0;      ///< nearer points need a peak of near_min_peak_dn (manip/scanner_loop.h)
  double near_min_peak_dn = 0.0;  ///< 0: off
  optics::LaserScannerConfig laser = manip::ManipulatorScannerConfig();

  template <class A>
  void Serialize(A* a) {
    a->Visit("look_ahead_m", &look_ahead_m, sim::Range{0.0, 10.0});
    a->Visit("arm_margin_m", &arm_margin_m, sim::Range{0.0, 1.0});
    a->Visit("max_range_m", &max_range_m, sim::Range{0.1, 100.0});
    a->Visit("min_range_m", &min_range_m, sim::Range{0.0, 100.0});
    a->Visit("column_sigma_px", &column_sigma_px, sim::Range{0.0, 100.0});
    a->Visit("near_range_m", &near_range_m, sim::Range{0.0, 100.0});
    a->Visit("near_min_peak_dn", &near_min_peak_dn, sim::Range{0.0, 1e9});
    a->Visit("laser", &laser);
  }
  bool operator==(const ManipScannerConfig&) const = default;
};

/// Guarded motion (manip/episode.h): before each step the arm's shapes over the next ahead_s of the path must lie
/// in observed space, else the arm holds while the pan-and-tilt looks there (at most max_hold_s). ahead_s = 0: off.
struct ManipGuardConfig {
  double ahead_s = 0.0;
  double margin_m = 0.0;  ///< the shapes grown by this for the look-up
  int max_unknown = 0;    ///< unknown voxels tolerated in one state
  double max_hold_s = 3.0;

  template <class A>
  void Serialize(A* a) {
    a->Visit("ahead_s", &ahead_s, sim::Range{0.0, 100.0});
    a->Visit("margin_m", &margin_m, sim::Range{0.0, 1.0});
    a->Visit("max_unknown", &max_unknown, sim::Range{0, 1000000});
    a->Visit("max_hold_s", &max_hold_s, sim::Range{0.0, 1000.0});
  }
  bool operator==(const ManipGuardConfig&) const = default;
};

/// Joint readings (manip/scanner_loop.h ReadJoints): white noise σ on every reading of a prismatic (m) and a
/// revolute (rad) joint of the arm and the pan-and-tilt; the scans are placed at the joints as read. 0: exact.
/// The grade of docs/manipulation.md ("Joint readings"): sigma_m 1e-4 (a 0.1 mm linear-encoder gantry), sigma_rad
/// 2e-4 (a 14-bit absolute encoder, LSB 3.8e-4 rad, plus read-out noise).
struct ManipEncoderConfig {
  double sigma_m = 0.0;
  double sigma_rad = 0.0;

  template <class A>
  void Serialize(A* a) {
    a->Visit("sigma_m", &sigma_m, sim::Range{0.0, 1.0});
    a->Visit("sigma_rad", &sigma_rad, sim::Range{0.0, 1.0});
  }
  bool operator==(const ManipEncoderConfig&) const = default;
};

struct ManipulatorSection {
  Eigen::Vector3d tank_size_m{4.5, 3.5, 2.0};
  sim::PoseConfig X_WB{.translation_m = {0.3, 0.35, 1.5}, .rpy_deg = {0.0, 0.0, 0.0}};
  std::vector<ManipObstacleConfig> obstacles;
  std::vector<Eigen::Vector3d> waypoints_m;
  Eigen::Vector3d tool_rpy_deg{180.0, 0.0, 0.0};
  /// IK seed of the six arm joints (rad); the gantry's two are set under each way-point
  Eigen::Matrix<double, 6, 1> arm_seed_rad = (Eigen::Matrix<double, 6, 1>() << 0, 0.6, -1.2, 0, 0.6, 0).finished();
  Eigen::Vector2d pan_tilt_start_deg{0.0, 0.0};
  int cycles = 3;
  double dt_s = 0.1;
  double true_check_step = 0.01;  ///< joint-space step of the exact contact checks
  ManipMapConfig map;
  ManipPlannerConfig planner;
  ManipScannerConfig scanner;
  ManipGuardConfig guard;
  ManipEncoderConfig encoders;

  template <class A>
  void Serialize(A* a) {
    a->Visit("tank_size_m", &tank_size_m, sim::Range{0.1, 100.0});
    a->Visit("X_WB", &X_WB);
    a->Visit("obstacles", &obstacles);
    a->Visit("waypoints_m", &waypoints_m);
    a->Visit("tool_rpy_deg", &tool_rpy_deg, sim::Range{-360.0, 360.0});
    a->Visit("arm_seed_rad", &arm_seed_rad, sim::Range{-10.0, 10.0});
    a->Visit("pan_tilt_start_deg", &pan_tilt_start_deg, sim::Range{-180.0, 180.0});
    a->Visit("cycles", &cycles, sim::Range{1, 1000});
    a->Visit("dt_s", &dt_s, sim::Range{1e-3, 10.0});
    a->Visit("true_check_step", &true_check_step, sim::Range{1e-4, 1.0});
    a->Visit("map", &map);
    a->Visit("planner", &planner);
    a->Visit("scanner", &scanner);
    a->Visit("guard", &guard);
    a->Visit("encoders", &encoders);
  }
  /// @throws sim::InputError naming manipulator.<key> (fewer than two way-points, a bad laser section).
  void Validate() const;
  bool operator==(const ManipulatorSection&) const = default;
};

/// The episode's configuration from the section and the run's seed.
manip::EpisodeConfig ToEpisodeConfig(const ManipulatorSection& section, std::uint64_t seed);

}  // namespace seatwin::scenarios
