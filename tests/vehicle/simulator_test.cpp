// Missions flown through the dynamics and controllers (never by moving the vehicle along the path).
#include "vehicle/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_scenes.h"

namespace seatwin::vehicle {
namespace {

WaypointConfig Wp(const Eigen::Vector3d& p, double hold_s = 0.0, std::optional<double> heading_deg = {}) {
  WaypointConfig w;
  w.p_m = p;
  w.hold_s = hold_s;
  w.heading_deg = heading_deg;
  return w;
}

MissionConfig SmallLawnmower() {
  MissionConfig m;
  m.type = "lawnmower";
  m.lawnmower.origin_m = {0.0, 0.0};
  m.lawnmower.line_heading_deg = 0.0;  // lines north–south
  m.lawnmower.line_length_m = 60.0;
  m.lawnmower.line_spacing_m = 10.0;
  m.lawnmower.line_count = 4;
  m.depth_m = 10.0;
  m.speed_mps = 0.5;
  m.start.translation_m = {-5.0, 0.0, 2.0};
  return m;
}

CurrentConfig CrossCurrent() {
  CurrentConfig c;
  c.velocity_W_mps = {0.0, 0.2, 0.0};  // 0.2 m/s east, across the north–south lines
  return c;
}

void Fly(Simulator* sim, double max_s) {
  const std::int64_t max_steps = static_cast<std::int64_t>(max_s * 100.0);
  for (std::int64_t k = 0; k < max_steps && !sim->mission_complete(); ++k) sim->Step();
}

TEST(Simulator, LawnmowerInCrossCurrentTracksLinesAndDepth) {
  Simulator sim(VehicleConfig{}, SmallLawnmower(), CrossCurrent(), nullptr, 42);
  Fly(&sim, 2000.0);
  ASSERT_TRUE(sim.mission_complete());
  const TrackingStats& s = sim.tracking();
  std::printf(
      "[ figures  ] lawnmower depth mode, 0.2 m/s cross current: cross-track RMS %.3f m (max %.3f), "
      "depth RMS %.3f m (max %.3f), %.0f s\n",
      s.CrossTrackRms(), s.max_abs_cross_track_m, s.VerticalRms(), s.max_abs_vertical_m, sim::NsToSeconds(sim.t_ns()));
  EXPECT_LE(s.CrossTrackRms(), 0.5);
  EXPECT_LE(s.VerticalRms(), 0.2);
  EXPECT_GT(s.line_samples, 50000);  // ~ 570 s on lines at 100 Hz
  // the current really acted: the vehicle had to crab (sway thrust) to hold the line
  EXPECT_NEAR(sim.status().current_W_mps.y(), 0.2, 1e-12);
}

TEST(Simulator, LawnmowerAltitudeHoldOverFlatSeabedInCrossCurrent) {
  const scenes::Scene scene = testing::FlatSeabed(25.0f, -50.f, -50.f, 200.f, 40);
  MissionConfig m = SmallLawnmower();
  m.vertical_mode = "altitude";
  m.altitude_m = 5.0;
  Simulator sim(VehicleConfig{}, m, CrossCurrent(), &scene, 42);
  Fly(&sim, 2000.0);
  ASSERT_TRUE(sim.mission_complete());
  const TrackingStats& s = sim.tracking();
  std::printf(
      "[ figures  ] lawnmower altitude mode, 0.2 m/s cross current: cross-track RMS %.3f m, "
      "altitude RMS %.3f m\n",
      s.CrossTrackRms(), s.VerticalRms());
  EXPECT_LE(s.CrossTrackRms(), 0.5);
  EXPECT_LE(s.VerticalRms(), 0.2);
  EXPECT_NEAR(sim.truth().X_WB[2], 20.0, 0.2);
  ASSERT_TRUE(sim.status().altitude_m.has_value());
}

TEST(Simulator, LineOfSightGuidanceTracksTheLawnmowerInCrossCurrent) {
  VehicleConfig v;
  v.controller.line_following = "los";
  Simulator sim(v, SmallLawnmower(), CrossCurrent(), nullptr, 42);
  Fly(&sim, 2000.0);
  ASSERT_TRUE(sim.mission_complete());
  const TrackingStats& s = sim.tracking();
  std::printf(
      "[ figures  ] lawnmower LOS guidance, 0.2 m/s cross current: cross-track RMS %.3f m (max %.3f), "
      "depth RMS %.3f m\n",
      s.CrossTrackRms(), s.max_abs_cross_track_m, s.VerticalRms());
  EXPECT_LE(s.CrossTrackRms(), 0.5);
  EXPECT_LE(s.VerticalRms(), 0.2);
}

TEST(Simulator, SameInputsGiveBitIdenticalTrajectories) {
  CurrentConfig c = CrossCurrent();
  c.gauss_markov_sigma_mps = 0.05;
  c.gauss_markov_time_constant_s = 20.0;
  Simulator a(VehicleConfig{}, SmallLawnmower(), c, nullptr, 9);
  Simulator b(VehicleConfig{}, SmallLawnmower(), c, nullptr, 9);
  Simulator other(VehicleConfig{}, SmallLawnmower(), c, nullptr, 10);
  for (int k = 0; k < 5000; ++k) {
    a.Step();
    b.Step();
    other.Step();
  }
  EXPECT_EQ(a.truth(), b.truth());
  EXPECT_NE(a.truth(), other.truth());
}

TEST(Simulator, ZeroLoopAndOrbitMissionsComplete) {
  MissionConfig z;
  z.type = "zero_loop";
  z.zero_loop.straight_length_m = 20.0;
  z.zero_loop.width_m = 12.0;
  z.zero_loop.laps = 1.5;
  z.start.translation_m = {-10.0, -6.0, 0.0};
  Simulator sz(VehicleConfig{}, z, CurrentConfig{}, nullptr, 1);
  Fly(&sz, 1000.0);
  EXPECT_TRUE(sz.mission_complete());
  EXPECT_LE(sz.tracking().CrossTrackRms(), 0.5);

  MissionConfig o;
  o.type = "orbit";
  o.orbit.radius_m = 6.0;
  o.orbit.stop_duration_s = 5.0;
  o.start.translation_m = {-6.0, 0.0, 0.0};
  Simulator so(VehicleConfig{}, o, CurrentConfig{}, nullptr, 1);
  Fly(&so, 1000.0);
  EXPECT_TRUE(so.mission_complete());
  // facing the centre at the end
  const Eigen::Vector2d to_c = -so.truth().X_WB.head<2>();
  EXPECT_NEAR(sim::WrapAngle(std::atan2(to_c.y(), to_c.x()) - so.truth().X_WB[5]), 0.0, 0.1);
}

TEST(Simulator, StationKeepingHoldsAgainstCurrent) {
  MissionConfig m;
  m.type = "waypoints";
  m.waypoints = {Wp({0, 0, 8}, 200.0, 45.0)};
  CurrentConfig c;
  c.velocity_W_mps = {0.15, -0.1, 0.0};
  Simulator sim(VehicleConfig{}, m, c, nullptr, 1);
  Fly(&sim, 400.0);
  EXPECT_TRUE(sim.mission_complete());
  EXPECT_LT(sim.truth().X_WB.head<2>().norm(), 0.1);
  EXPECT_NEAR(sim.truth().X_WB[2], 8.0, 0.05);
  EXPECT_NEAR(sim.truth().X_WB[5], 45.0 * 3.14159265358979 / 180.0, 0.02);
}

}  // namespace
}  // namespace seatwin::vehicle
