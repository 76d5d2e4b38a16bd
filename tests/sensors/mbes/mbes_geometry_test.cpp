// Closed-form geometry of the multibeam model: flat seabed, wall, 30° slope, pan-and-tilt at 90°,
// mount misalignment, latency, determinism over thread counts.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sensors/mbes/mbes.h"
#include "tests/sensors/mbes/plane_scene.h"

namespace seatwin::sensors::mbes {
namespace {

using testing::FlatSeabed;
using testing::PlaneScene;
constexpr double kDeg = std::numbers::pi / 180.0;

MbesConfig Exact(const std::string& mode) {
  MbesConfig c;
  c.mode = mode;
  c.beam_count = 64;
  c.subrays_across = 1;
  c.subrays_along = 1;
  c.level0_sigma_range_m = 0.0;
  c.level0_sigma_range_fraction = 0.0;
  c.speckle = false;
  c.noise_level_db = -100.0;  // geometry only: no receiver noise
  c.range_quantisation = false;
  c.sound_speed_profile = SoundSpeedProfileConfig::Constant(1500.0);
  return c;
}

sim::TrajectorySample At(double x, double y, double z) {
  sim::TrajectorySample t;
  t.X_WB = sim::MakePose(x, y, z, 0, 0, 0);
  return t;
}

TEST(MbesGeometry, FlatSeabedGivesHOverCosBeta) {
  const double h = 23.7;
  const PlaneScene scene = FlatSeabed(h + 2.0);
  for (const std::string mode : {"level0", "physical"}) {
    const MbesModel model(Exact(mode), MbesMount{});
    MbesState state;
    const MbesOutput out = model.Sample(scene, At(1.0, -3.0, 2.0), &state, 42, 0, 1);
    ASSERT_EQ(out.ping.beam_count(), 64u);
    for (std::size_t i = 0; i < 64; ++i) {
      ASSERT_EQ(out.ping.valid[i], 1) << mode << " beam " << i;
      const double beta = out.ping.beam_angle_rad[i];
      const double expected = h / std::cos(beta);
      EXPECT_NEAR(out.ping.range_m[i], expected, 1e-5 * expected) << mode << " beam " << i;
      EXPECT_NEAR(out.truth.true_range_m[i], expected, 1e-5 * expected);
      EXPECT_NEAR(out.truth.hit_W[i].z(), h + 2.0, 1e-4);
    }
    EXPECT_NEAR(out.ping.beam_angle_rad.front(), -65.0 * kDeg, 1e-6);
    EXPECT_NEAR(out.ping.beam_angle_rad.back(), 65.0 * kDeg, 1e-6);
    EXPECT_EQ(state.pings, 1u);
  }
}

TEST(MbesGeometry, FlatSeabedThroughEmbree) {
  // the same closed form through the real tracer: a 2-triangle seabed, float vertices
  scenes::Scene seabed;
  scenes::SceneObject o;
  o.name = "seabed";
  const float z = 31.5f, w = 500.0f;
  o.mesh.vertices = {{-w, -w, z}, {w, -w, z}, {w, w, z}, {-w, w, z}};
  o.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  seabed.objects.push_back(o);
  const auto scene = render::RayScene::Build(seabed);
  const MbesModel model(Exact("level0"), MbesMount{});
  MbesState state;
  const MbesOutput out = model.Sample(*scene, At(0.3, 0.2, 1.5), &state, 1, 0, 2);
  for (std::size_t i = 0; i < out.ping.beam_count(); ++i) {
    const double expected = 30.0 / std::cos(static_cast<double>(out.ping.beam_angle_rad[i]));
    EXPECT_NEAR(out.ping.range_m[i], expected, 1e-5 * expected) << i;
  }
}

TEST(MbesGeometry, WallAndSlopeGiveTheirClosedForms) {
  const double h = 20.0, d = 6.0;
  // a vertical wall at y = d facing the sensor, over a seabed at z = h
  const PlaneScene wall({{Eigen::Vector3d::UnitY(), d, 0}, {Eigen::Vector3d::UnitZ(), h, 0}});
  // a seabed rising 30° to starboard through (0, 0, h): n = (0, −sin 30°, cos 30°)
  const Eigen::Vector3d n(0.0, -std::sin(30 * kDeg), std::cos(30 * kDeg));
  const PlaneScene slope({{n, h * n.z(), 0}});
  MbesConfig c = Exact("level0");
  c.max_range_m = 500.0;
  const MbesModel model(c, MbesMount{});
  MbesState state;
  const MbesOutput w = model.Sample(wall, At(0, 0, 0), &state, 1, 0, 2);
  const MbesOutput s = model.Sample(slope, At(0, 0, 0), &state, 1, 1, 2);
  for (std::size_t i = 0; i < w.ping.beam_count(); ++i) {
    const double beta = w.ping.beam_angle_rad[i];
    const double to_floor = h / std::cos(beta);
    const double to_wall = beta > 0 ? d / std::sin(beta) : 1e9;
    const double expected_w = std::min(to_floor, to_wall);
    EXPECT_NEAR(w.ping.range_m[i], expected_w, 1e-5 * expected_w) << i;
    EXPECT_EQ(w.truth.object_id[i], to_wall < to_floor ? 0 : 1);
    const double cos_s = std::cos(beta + 30 * kDeg);
    if (cos_s <= 0.0 || h * std::cos(30 * kDeg) / cos_s > c.max_range_m) {  // past the horizon or the gate
      EXPECT_EQ(s.ping.valid[i], 0) << i;
      continue;
    }
    const double expected_s = h * std::cos(30 * kDeg) / cos_s;
    EXPECT_NEAR(s.ping.range_m[i], expected_s, 1e-5 * expected_s) << i;
  }
}

TEST(MbesGeometry, PanTiltAtNinetyDegreesLooksAtAWallAhead) {
  MbesConfig c = Exact("level0");
  c.pan_tilt.enabled = true;
  c.pan_tilt.tilt_speed_deg_s = 0.0;
  c.pan_tilt.tilt_start_deg = 90.0;
  c.pan_tilt.encoder_noise_deg = 0.0;
  const double d = 12.0;
  const PlaneScene wall({{Eigen::Vector3d::UnitX(), d, 0}});
  const MbesModel model(c, MbesMount{});
  MbesState state;
  const MbesOutput out = model.Sample(wall, At(0, 0, 5), &state, 3, 0, 1);
  for (std::size_t i = 0; i < out.ping.beam_count(); ++i) {
    const double beta = out.ping.beam_angle_rad[i];
    EXPECT_NEAR(out.ping.range_m[i], d / std::cos(beta), 1e-5 * d / std::cos(beta));
  }
  // the reported mount: a unit quaternion turning the nadir axis forward (no Euler singularity)
  EXPECT_NEAR(out.ping.q_BS.norm(), 1.0, 1e-12);
  EXPECT_TRUE((out.ping.q_BS * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_TRUE(out.ping.q_BS.isApprox(out.truth.q_BS, 1e-12));
}

TEST(MbesGeometry, SweepingPanTiltCountsSweepsAndReportsEncoders) {
  MbesConfig c = Exact("level0");
  c.beam_count = 8;
  c.pan_tilt.enabled = true;
  c.pan_tilt.tilt_speed_deg_s = 45.0;  // 2 s per sweep
  c.pan_tilt.encoder_noise_deg = 0.1;
  const PlaneScene scene = FlatSeabed(30.0);
  const MbesModel model(c, MbesMount{});
  MbesState state;
  const MbesOutput a = model.Sample(
      scene,
      [] {
        auto t = At(0, 0, 0);
        t.t_ns = sim::SecondsToNs(1.0);
        return t;
      }(),
      &state, 9, 0, 1);
  EXPECT_EQ(a.ping.sweep_index, 0u);
  EXPECT_NEAR(state.pan_tilt.tilt_rad, 45.0 * kDeg, 1e-12);
  // reported = nominal ∘ Ry(measured tilt); the angle between reported and true is the encoder error
  const Eigen::Quaterniond read(PanTiltRotation(state.pan_tilt.measured_pan_rad, state.pan_tilt.measured_tilt_rad));
  EXPECT_NEAR(a.ping.q_BS.angularDistance(read), 0.0, 1e-9);
  EXPECT_GT(a.ping.q_BS.angularDistance(a.truth.q_BS), 0.0);
  EXPECT_LT(a.ping.q_BS.angularDistance(a.truth.q_BS), 5 * 0.1 * kDeg);
  const MbesOutput b = model.Sample(
      scene,
      [] {
        auto t = At(0, 0, 0);
        t.t_ns = sim::SecondsToNs(5.0);
        return t;
      }(),
      &state, 9, 1, 1);
  EXPECT_EQ(b.ping.sweep_index, 2u);
}

TEST(MbesGeometry, MisalignmentIsInTheTruthOnly) {
  MbesMount mount;
  mount.X_BS_true = sim::MakePose(0.1, 0.0, 0.3, 1.0 * kDeg, 0.0, 0.0);
  mount.X_BS_nominal = sim::MakePose(0.1, 0.0, 0.3, 0.0, 0.0, 0.0);
  MbesConfig c = Exact("level0");
  c.latency_s = 0.025;
  const double h = 15.0;
  const PlaneScene scene = FlatSeabed(h);
  const MbesModel model(c, mount);
  MbesState state;
  sim::TrajectorySample t = At(0, 0, 0);
  t.t_ns = sim::SecondsToNs(2.0);
  const MbesOutput out = model.Sample(scene, t, &state, 5, 0, 1);
  EXPECT_TRUE(out.ping.q_BS.isApprox(Eigen::Quaterniond::Identity(), 1e-12));
  EXPECT_NEAR(out.truth.q_BS.angularDistance(Eigen::Quaterniond::Identity()), 1.0 * kDeg, 1e-12);
  EXPECT_EQ(out.ping.t_ns, t.t_ns + sim::SecondsToNs(0.025));
  EXPECT_EQ(out.truth.t_ns, t.t_ns);
  // the roll turns the fan: beam β really points at β + 1° (a roll about x turns y towards z... sign below)
  for (std::size_t i = 0; i < out.ping.beam_count(); ++i) {
    const double beta = out.ping.beam_angle_rad[i];
    // R_x(φ)·[0, sin β, cos β] = [0, sin β cos φ − cos β sin φ, sin β sin φ + cos β cos φ] = [0, sin(β−φ), cos(β−φ)]
    const double expected = (h - 0.3) / std::cos(beta - 1.0 * kDeg);
    EXPECT_NEAR(out.ping.range_m[i], expected, 1e-5 * expected);
  }
}

TEST(MbesGeometry, SameSeedSameStreamOnOneAndTwoThreads) {
  MbesConfig c;  // physical mode with every noise source on
  c.beam_count = 96;
  c.outlier_probability = 0.01;
  c.dropout_probability = 0.01;
  c.pan_tilt.enabled = true;
  c.sound_speed_profile.depth_m = {0.0, 60.0};
  c.sound_speed_profile.temperature_degc = {16.0, 13.0};
  c.sound_speed_profile.salinity_ppt = {38.0, 38.0};
  c.sound_speed_profile.layer_thickness_m = 5.0;
  const Eigen::Vector3d n(0.0, -std::sin(20 * kDeg), std::cos(20 * kDeg));
  const PlaneScene scene({{n, 30.0 * n.z(), 0}});
  const MbesModel model(c, MbesMount{});
  for (std::uint64_t k = 0; k < 3; ++k) {
    MbesState s1, s2;
    sim::TrajectorySample t = At(0, 0, 4);
    t.t_ns = sim::SecondsToNs(0.05 * k);
    const MbesOutput a = model.Sample(scene, t, &s1, 77, k, 1);
    const MbesOutput b = model.Sample(scene, t, &s2, 77, k, 2);
    EXPECT_EQ(a.ping, b.ping);
    EXPECT_EQ(a.truth, b.truth);
    EXPECT_EQ(s1, s2);
    // and a different seed changes the noise
    MbesState s3;
    const MbesOutput d = model.Sample(scene, t, &s3, 78, k, 2);
    EXPECT_NE(a.ping.range_m, d.ping.range_m);
  }
}

}  // namespace
}  // namespace seatwin::sensors::mbes
