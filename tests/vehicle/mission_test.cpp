// Mission compilation: the legs of each mission type.
#include "vehicle/mission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/error.h"

namespace seatwin::vehicle {
namespace {

WaypointConfig Wp(const Eigen::Vector3d& p, double hold_s = 0.0, std::optional<double> heading_deg = {}) {
  WaypointConfig w;
  w.p_m = p;
  w.hold_s = hold_s;
  w.heading_deg = heading_deg;
  return w;
}

double PathLength(const MissionPlan& p, bool surveyed_only) {
  double s = 0.0;
  for (const Leg& l : p.legs)
    if (l.type == Leg::Type::kLine && (l.surveyed || !surveyed_only)) s += (l.b_W - l.a_W).norm();
  return s;
}

TEST(Mission, LawnmowerSingleIsBoustrophedonToStarboard) {
  MissionConfig c;
  c.lawnmower.line_count = 3;
  c.lawnmower.line_length_m = 50.0;
  c.lawnmower.line_spacing_m = 10.0;
  c.start.translation_m = {-20.0, 0.0, 0.0};
  const MissionPlan p = CompileMission(c);
  ASSERT_EQ(p.legs.size(), 2u + 5u);  // transit + settle + 3 lines + 2 connections
  EXPECT_FALSE(p.legs[0].surveyed);
  EXPECT_EQ(p.legs[1].type, Leg::Type::kHold);
  EXPECT_FALSE(p.legs[1].surveyed);
  EXPECT_NEAR((p.legs[2].b_W - Eigen::Vector2d(50.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p.legs[4].b_W - Eigen::Vector2d(0.0, 10.0)).norm(), 0.0, 1e-12);  // second line east of first
  EXPECT_NEAR(PathLength(p, true), 3 * 50.0 + 2 * 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.legs[3].vertical_a_m, 10.0);
}

TEST(Mission, LawnmowerCrossingCoversTheSameRectangleAt90Degrees) {
  MissionConfig c;
  c.lawnmower.line_count = 3;
  c.lawnmower.line_length_m = 20.0;
  c.lawnmower.line_spacing_m = 10.0;
  c.lawnmower.passes = "crossing";
  const MissionPlan p = CompileMission(c);
  // every point stays inside [0, 20] × [0, 20]
  for (const Leg& l : p.legs) {
    for (const Eigen::Vector2d& q : {l.a_W, l.b_W}) {
      EXPECT_GE(q.x(), -1e-9);
      EXPECT_LE(q.x(), 20.0 + 1e-9);
      EXPECT_GE(q.y(), -1e-9);
      EXPECT_LE(q.y(), 20.0 + 1e-9);
    }
  }
  // 3 lines + 2 links, then 3 cross lines (x = 20, 10, 0) + 2 links
  EXPECT_NEAR(PathLength(p, true), 3 * 20.0 + 2 * 10.0 + 3 * 20.0 + 2 * 10.0, 1e-9);
}

TEST(Mission, LawnmowerRepeatedFliesBackAndForth) {
  MissionConfig c;
  c.lawnmower.line_count = 2;
  c.lawnmower.passes = "repeated";
  c.lawnmower.repeat_count = 3;
  const MissionPlan p = CompileMission(c);
  EXPECT_NEAR(PathLength(p, true), 3 * (2 * 100.0 + 10.0), 1e-9);
  EXPECT_NEAR((p.legs.back().b_W - Eigen::Vector2d(0.0, 10.0)).norm(), 0.0, 1e-12);  // odd repeat: ends as the first
}

TEST(Mission, ZeroLoopLengthIsLapsTimesThePerimeter) {
  MissionConfig c;
  c.type = "zero_loop";
  c.zero_loop.straight_length_m = 40.0;
  c.zero_loop.width_m = 20.0;
  c.zero_loop.laps = 1.5;
  c.zero_loop.arc_step_deg = 1.0;
  const MissionPlan p = CompileMission(c);
  const double perimeter = 2 * 40.0 + std::numbers::pi * 20.0;
  EXPECT_NEAR(PathLength(p, true), 1.5 * perimeter, 1e-3 * perimeter);
  // the loop's points lie on the stadium: |y| ≤ 10, |x| ≤ 30
  for (const Leg& l : p.legs) {
    if (!l.surveyed) continue;
    EXPECT_LE(std::abs(l.b_W.y()), 10.0 + 1e-9);
    EXPECT_LE(std::abs(l.b_W.x()), 30.0 + 1e-9);
  }
}

TEST(Mission, OrbitHasItsStopsAndFacesTheCentre) {
  MissionConfig c;
  c.type = "orbit";
  c.orbit.center_m = {5.0, 5.0};
  c.orbit.radius_m = 8.0;
  c.orbit.laps = 1.0;
  c.orbit.stop_angles_deg = {180.0, 270.0, 0.0, 90.0};
  const MissionPlan p = CompileMission(c);
  int holds = 0;
  for (const Leg& l : p.legs) {
    if (!l.surveyed) continue;
    EXPECT_EQ(l.heading_mode, HeadingMode::kTowardsPoint);
    EXPECT_NEAR((l.a_W - c.orbit.center_m).norm(), 8.0, 1e-9);
    if (l.type == Leg::Type::kHold) ++holds;
  }
  EXPECT_EQ(holds, 5);  // 4 stops, the start bearing again after one full lap
  EXPECT_NEAR(PathLength(p, true), 2.0 * std::numbers::pi * 8.0, 0.01 * 2.0 * std::numbers::pi * 8.0);
}

TEST(Mission, AlongTrackOrbitFliesTheTangentAndHoldsIt) {
  MissionConfig c;
  c.type = "orbit";
  c.orbit.center_m = {5.0, 5.0};
  c.orbit.radius_m = 8.0;
  c.orbit.laps = 1.0;
  c.orbit.heading = "along_track";
  for (const bool clockwise : {true, false}) {
    c.orbit.clockwise = clockwise;
    c.orbit.stop_angles_deg = {180.0, 270.0};
    const MissionPlan p = CompileMission(c);
    int holds = 0, lines = 0;
    for (std::size_t i = 0; i < p.legs.size(); ++i) {
      const Leg& l = p.legs[i];
      if (!l.surveyed) continue;
      EXPECT_NEAR((l.a_W - c.orbit.center_m).norm(), 8.0, 1e-9);
      if (l.type == Leg::Type::kLine) {
        ++lines;
        EXPECT_EQ(l.heading_mode, HeadingMode::kAlongPath);
        // each chord is perpendicular to the radius through its midpoint
        const Eigen::Vector2d mid = 0.5 * (l.a_W + l.b_W) - c.orbit.center_m;
        EXPECT_NEAR(mid.normalized().dot((l.b_W - l.a_W).normalized()), 0.0, 1e-9);
        continue;
      }
      // a stop holds the tangent's bearing: the direction of travel, not the centre
      ++holds;
      ASSERT_EQ(l.heading_mode, HeadingMode::kFixed);
      const Eigen::Vector2d heading(std::cos(l.heading_rad), std::sin(l.heading_rad));
      const Eigen::Vector2d radial = (l.a_W - c.orbit.center_m).normalized();
      EXPECT_NEAR(heading.dot(radial), 0.0, 1e-9);
      const Leg* next = nullptr;
      for (std::size_t j = i + 1; j < p.legs.size() && !next; ++j)
        if (p.legs[j].type == Leg::Type::kLine) next = &p.legs[j];
      if (next) {
        EXPECT_GT(heading.dot((next->b_W - next->a_W).normalized()), std::cos(5.0 * std::numbers::pi / 180.0));
      }
    }
    EXPECT_EQ(holds, 3);  // two stops, the start bearing again after the lap
    EXPECT_GT(lines, 60);
  }
}

TEST(Mission, WaypointsWithHoldsAndValidation) {
  MissionConfig c;
  c.type = "waypoints";
  EXPECT_THROW(c.Validate(), sim::InputError);
  c.waypoints = {Wp({0, 0, 5}), Wp({10, 0, 8}, 30.0)};
  c.Validate();
  const MissionPlan p = CompileMission(c);
  ASSERT_EQ(p.legs.size(), 3u);  // settle hold at start, the line, the hold
  EXPECT_EQ(p.legs[2].type, Leg::Type::kHold);
  EXPECT_DOUBLE_EQ(p.legs[2].duration_s, 30.0);
  EXPECT_DOUBLE_EQ(p.legs[1].vertical_b_m, 8.0);
}

}  // namespace
}  // namespace seatwin::vehicle
