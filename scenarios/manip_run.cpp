#include "scenarios/manip_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "manip/episode.h"
#include "manip/kinematics.h"
#include "manip/urdf_chain.h"
#include "scenarios/manip_config.h"
#include "sim/dataset.h"
#include "sim/pose.h"

namespace seatwin::scenarios {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

manip::WorldShape Obstacle(const ManipObstacleConfig& o) {
  manip::WorldShape s;
  s.link = o.name;
  s.kind = o.kind == "box"      ? manip::ShapeKind::kBox
           : o.kind == "sphere" ? manip::ShapeKind::kSphere
                                : manip::ShapeKind::kCylinder;
  s.size = s.kind == manip::ShapeKind::kSphere ? Eigen::Vector3d::Constant(o.size_m.x()) : o.size_m;
  if (s.kind == manip::ShapeKind::kCylinder) s.size.y() = s.size.x();
  s.X_LS = sim::ToIsometry(o.X_WO.ToPoseVec());
  return s;
}

std::string F(double v) { return sim::FormatDouble(v); }

std::string TrajectoryCsv(const manip::EpisodeResult& r) {
  std::ostringstream s;
  s << "t_s,transit,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,clearance_m";
  for (int j = 0; j < 8; ++j) s << ",q" << j;
  s << ",pan_rad,tilt_rad\n";
  for (const manip::EpisodeSample& e : r.samples) {
    const Eigen::Vector3d p = e.X_WT.translation(), rpy = sim::RpyFromRotation(e.X_WT.linear()) / kDegToRad;
    s << F(e.t_s) << ',' << e.transit << ',' << F(p.x()) << ',' << F(p.y()) << ',' << F(p.z()) << ',' << F(rpy.x())
      << ',' << F(rpy.y()) << ',' << F(rpy.z()) << ',' << F(e.clearance_m);
    for (int j = 0; j < e.q_arm.size(); ++j) s << ',' << F(e.q_arm[j]);
    s << ',' << F(e.q_pan_tilt[0]) << ',' << F(e.q_pan_tilt[1]) << '\n';
  }
  return s.str();
}

std::string ObstaclesCsv(const manip::EpisodeResult& r) {
  std::ostringstream s;
  s << "name,kind,size_x_m,size_y_m,size_z_m,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n";
  const char* kinds[] = {"box", "cylinder", "sphere"};
  for (const manip::WorldShape& w : r.world) {
    const Eigen::Vector3d p = w.X_LS.translation(), rpy = sim::RpyFromRotation(w.X_LS.linear()) / kDegToRad;
    s << w.link << ',' << kinds[static_cast<int>(w.kind)] << ',' << F(w.size.x()) << ',' << F(w.size.y()) << ','
      << F(w.size.z()) << ',' << F(p.x()) << ',' << F(p.y()) << ',' << F(p.z()) << ',' << F(rpy.x()) << ','
      << F(rpy.y()) << ',' << F(rpy.z()) << '\n';
  }
  return s.str();
}

std::string TransitsCsv(const manip::EpisodeResult& r) {
  std::ostringstream s;
  s << "transit,waypoint,reached,replans,error_m,error_deg,duration_s,invalid_start,invalid_goal,no_path,"
       "replans_exhausted\n";
  for (std::size_t k = 0; k < r.transits.size(); ++k) {
    const manip::TransitResult& t = r.transits[k];
    s << k << ',' << t.waypoint << ',' << (t.reached ? 1 : 0) << ',' << t.replans << ',' << F(t.error_m) << ','
      << F(t.error_deg) << ',' << F(t.duration_s) << ',' << t.invalid_start << ',' << t.invalid_goal << ',' << t.no_path
      << ',' << t.replans_exhausted << '\n';
  }
  return s.str();
}

std::string VoxelsCsv(const manip::EpisodeResult& r) {
  std::ostringstream s;
  s << "x_m,y_m,z_m\n";
  for (const Eigen::Vector3d& p : r.occupied_voxels_W) s << F(p.x()) << ',' << F(p.y()) << ',' << F(p.z()) << '\n';
  return s.str();
}

/// Steps, while the arm stands still in a transit, at which the pan-and-tilt's motion reverses: s_k · s_{k−1} < 0
/// for its joint steps s_k = q_pt,k − q_pt,k−1 (both longer than 1e-6 rad). A hold whose aim flips between two
/// targets reverses at every step.
int HoldPanTiltReversals(const std::vector<manip::EpisodeSample>& samples) {
  int reversals = 0;
  for (std::size_t k = 2; k < samples.size(); ++k) {
    const manip::EpisodeSample &a = samples[k - 2], &b = samples[k - 1], &c = samples[k];
    if (c.transit < 0 || c.q_arm != b.q_arm || b.q_arm != a.q_arm) continue;
    const Eigen::VectorXd s0 = b.q_pan_tilt - a.q_pan_tilt, s1 = c.q_pan_tilt - b.q_pan_tilt;
    reversals += s0.norm() > 1e-6 && s1.norm() > 1e-6 && s0.dot(s1) < 0.0;
  }
  return reversals;
}

void AddMetrics(const manip::EpisodeResult& r, std::map<std::string, double>* metrics) {
  auto& m = *metrics;
  int reached = 0, replans = 0;
  double err_m = 0.0, err_deg = 0.0;
  for (const manip::TransitResult& t : r.transits) {
    const bool ok = t.reached && t.error_m < 0.005 && t.error_deg < 1.0;  // reached within 5 mm and 1 deg
    reached += ok;
    replans += t.replans;
    err_m = std::max(err_m, t.error_m);
    err_deg = std::max(err_deg, t.error_deg);
  }
  m["manip.transits"] = static_cast<double>(r.transits.size());
  m["manip.waypoints_reached"] = reached;
  m["manip.waypoint_error_max_m"] = err_m;
  m["manip.waypoint_error_max_deg"] = err_deg;
  m["manip.replans"] = replans;
  m["manip.replans_first_transit"] = r.transits.empty() ? 0.0 : r.transits.front().replans;
  m["manip.plans"] = r.plans;
  m["manip.recoveries"] = r.recoveries;
  m["manip.explorations"] = r.explorations;
  m["manip.holds"] = r.holds;
  m["manip.hold_timeouts"] = r.hold_timeouts;
  m["manip.hold_s"] = r.hold_s;
  m["manip.hold_pan_tilt_reversals"] = HoldPanTiltReversals(r.samples);
  m["manip.presumed_voxels"] = static_cast<double>(r.presumed_voxels);
  m["manip.collisions"] = r.collision_steps;
  m["manip.contacts"] = r.contacts;
  m["manip.min_clearance_m"] = r.min_clearance_m;
  m["manip.tool_path_length_m"] = r.tool_path_length_m;
  m["manip.joint_path_length"] = r.joint_path_length;
  m["manip.duration_s"] = r.samples.empty() ? 0.0 : r.samples.back().t_s;
  m["manip.images"] = static_cast<double>(r.images);
  m["manip.points_inserted"] = static_cast<double>(r.points_inserted);
  m["manip.arm_points_removed"] = static_cast<double>(r.arm_points_removed);
  m["manip.dim_near_points"] = static_cast<double>(r.dim_near_points);
  m["manip.map_voxels_right"] = static_cast<double>(r.map_score.right);
  m["manip.map_voxels_wrong"] = static_cast<double>(r.map_score.wrong);
  m["manip.map_voxels_unknown"] = static_cast<double>(r.map_score.unknown);
  m["manip.map_free_in_solid"] = static_cast<double>(r.map_score.free_in_solid);
  m["manip.map_occupied_in_free"] = static_cast<double>(r.map_score.occupied_in_free);
}

}  // namespace

void ManipulatorSection::Validate() const {
  if (waypoints_m.size() < 2)
    throw sim::InputError(sim::FileLocation{}, "manipulator.waypoints_m", "at least two way-points",
                          std::to_string(waypoints_m.size()));
  scanner.laser.Validate("manipulator.scanner.laser");
}

manip::EpisodeConfig ToEpisodeConfig(const ManipulatorSection& s, std::uint64_t seed) {
  manip::EpisodeConfig c;
  c.seed = seed;
  c.tank_size_m = s.tank_size_m;
  c.X_WB = sim::ToIsometry(s.X_WB.ToPoseVec());
  for (const ManipObstacleConfig& o : s.obstacles) c.obstacles.push_back(Obstacle(o));
  c.waypoints_W = s.waypoints_m;
  const Eigen::Vector3d rpy = s.tool_rpy_deg * kDegToRad;
  c.R_WT = sim::RotationFromRpy(rpy.x(), rpy.y(), rpy.z());
  c.q_arm_seed = Eigen::VectorXd::Zero(8);
  c.q_arm_seed.tail<6>() = s.arm_seed_rad;
  c.q_pan_tilt_start = s.pan_tilt_start_deg * kDegToRad;
  c.cycles = s.cycles;
  c.dt_s = s.dt_s;
  c.true_check_step = s.true_check_step;
  c.map_resolution_m = s.map.resolution_m;
  c.unknown = s.map.unknown == "occupied" ? manip::UnknownSpace::kOccupied : manip::UnknownSpace::kFree;
  c.map_update_period_s = s.map.update_period_s;
  c.padding_m = s.map.padding_m;
  for (const Eigen::Vector2d& pt : s.map.sweep_pan_tilt_deg) c.sweep_pan_tilt_rad.push_back(pt * kDegToRad);
  c.sweep_scans_per_pose = s.map.sweep_scans_per_pose;
  c.max_explorations = s.map.explorations;
  c.explore_lift_m = s.map.explore_lift_m;
  c.max_replans = s.planner.max_replans;
  c.max_recoveries = s.planner.max_recoveries;
  c.planner.max_iterations = s.planner.max_iterations;
  c.planner.range = s.planner.range;
  c.planner.motion_step = s.planner.motion_step;
  c.look_ahead_m = s.scanner.look_ahead_m;
  c.encoder_sigma_m = s.encoders.sigma_m;
  c.encoder_sigma_rad = s.encoders.sigma_rad;
  c.observe_ahead_s = s.guard.ahead_s;
  c.observe_margin_m = s.guard.margin_m;
  c.observe_max_unknown = s.guard.max_unknown;
  c.observe_max_hold_s = s.guard.max_hold_s;
  c.scanner = manip::ScannerLoopConfig{s.scanner.laser,           s.scanner.arm_margin_m,    s.scanner.max_range_m,
                                       s.scanner.min_range_m,     s.scanner.column_sigma_px, s.scanner.near_range_m,
                                       s.scanner.near_min_peak_dn};
  return c;
}

void RunManipulatorScenario(const Scenario& scenario, const sim::RunDirectory& dir, std::vector<std::string>* streams,
                            std::map<std::string, double>* metrics) {
  const std::string models = manip::ModelDirectory();
  const manip::ArmKinematics arm(manip::LoadUrdfChain(models + "/gantry_arm.urdf", "world", "tool_link"));
  const manip::ArmKinematics pan_tilt(manip::LoadUrdfChain(models + "/pan_tilt.urdf", "head", "scanner_optical"));
  const manip::EpisodeResult r = manip::RunEpisode(ToEpisodeConfig(*scenario.manipulator, scenario.random_seed), arm,
                                                   pan_tilt);
  const auto write = [&](const std::string& rel, const std::string& text) {
    dir.WriteText(rel, text);
    streams->push_back(rel);
  };
  write("truth/ee_trajectory.csv", TrajectoryCsv(r));
  write("truth/obstacles.csv", ObstaclesCsv(r));
  write("est/map_occupied.csv", VoxelsCsv(r));
  write("manip/transits.csv", TransitsCsv(r));
  AddMetrics(r, metrics);
}

}  // namespace seatwin::scenarios
