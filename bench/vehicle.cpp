// seatwin-bench vehicle [--json] [--quick] [--world NAME] [--duration-s S] [--seed N]: real-time factor of
// the vehicle dynamics (Fossen 6-DoF, thrusters, controllers, Bullet contacts and altimeter) plus the
// navigation sensors (DVL ray-traced with Embree, AHRS, depth, USBL with occlusion) for a lawnmower survey at
// constant altitude in a 0.2 m/s cross current over the 1 km² seabed, and the mission-tracking figures of
// that run. The baseline in the same run is the dynamics alone in open water.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/benches.h"
#include "bench/timing.h"
#include "render/ray_scene.h"
#include "scenes/scene_utils.h"
#include "scenes/world_config.h"
#include "sensors/nav/ahrs.h"
#include "sensors/nav/depth.h"
#include "sensors/nav/dvl.h"
#include "sensors/nav/usbl.h"
#include "sim/error.h"
#include "vehicle/simulator.h"

namespace seatwin::bench {
namespace {

struct BenchOptions {
  bool json = false;
  bool quick = false;
  std::string world = "seabed_1km2";
  double duration_s = 3600.0;
  std::uint64_t seed = 1;
};

// the survey: 4 lines of 400 m, 25 m apart, at 5 m altitude, 0.5 m/s, crossing a 0.2 m/s current
vehicle::MissionConfig SurveyMission(bool quick) {
  vehicle::MissionConfig m;
  m.type = "lawnmower";
  m.vertical_mode = "altitude";
  m.altitude_m = 5.0;
  m.speed_mps = 0.5;
  m.lawnmower.origin_m = quick ? Eigen::Vector2d(-50.0, -50.0) : Eigen::Vector2d(-200.0, -200.0);
  m.lawnmower.line_heading_deg = 0.0;
  m.lawnmower.line_length_m = quick ? 100.0 : 400.0;
  m.lawnmower.line_spacing_m = quick ? 10.0 : 25.0;
  m.lawnmower.line_count = 4;
  m.start.translation_m = {m.lawnmower.origin_m.x() - 10.0, m.lawnmower.origin_m.y(), 5.0};
  return m;
}

vehicle::CurrentConfig CrossCurrent() {
  vehicle::CurrentConfig c;
  c.velocity_W_mps = {0.0, 0.2, 0.0};
  return c;
}

// the sample counts and the checksum of the full run (the checksum keeps the samples alive)
struct SensorCounts {
  std::int64_t dvl = 0, ahrs = 0, depth = 0, usbl = 0, dvl_valid = 0, usbl_valid = 0;
  double checksum = 0.0;
};

// the full run: dynamics over the scene (contacts, altimeter) + DVL, AHRS, depth, USBL; wall seconds
double RunWithSensors(vehicle::Simulator& sim, const render::RayScene& rays, const BenchOptions& o, sim::TimeNs t_end,
                      SensorCounts* n) {
  const sensors::nav::DvlModel dvl(sensors::nav::DvlConfig{});
  const sensors::nav::AhrsModel ahrs(sensors::nav::AhrsConfig{});
  const sensors::nav::DepthModel depth(sensors::nav::DepthConfig{});
  const sensors::nav::UsblModel usbl(sensors::nav::UsblConfig{});
  const sensors::nav::DvlState dvl_state = dvl.InitialState(o.seed);
  sensors::nav::AhrsState ahrs_state = ahrs.InitialState(o.seed);
  const sim::Schedule s_dvl = dvl.schedule(), s_ahrs = ahrs.schedule(), s_depth = depth.schedule(),
                      s_usbl = usbl.schedule();
  const Clock::time_point t_run = Clock::now();
  while (sim.t_ns() < t_end) {
    sim.Step();
    const sim::TrajectorySample truth = sim.truth();
    // every sensor whose next tick is due
    while (s_dvl.TickTime(n->dvl) <= truth.t_ns) {
      const auto m = dvl.Sample(truth, rays, dvl_state, o.seed, static_cast<std::uint64_t>(n->dvl++));
      n->dvl_valid += m.sample.valid ? 1 : 0;
      n->checksum += m.sample.altitude_m;
    }
    while (s_ahrs.TickTime(n->ahrs) <= truth.t_ns)
      n->checksum += ahrs.Sample(truth, &ahrs_state, o.seed, static_cast<std::uint64_t>(n->ahrs++)).sample.rpy_rad[2];
    while (s_depth.TickTime(n->depth) <= truth.t_ns)
      n->checksum += depth.Sample(truth, {}, o.seed, static_cast<std::uint64_t>(n->depth++)).sample.depth_m;
    while (s_usbl.TickTime(n->usbl) <= truth.t_ns)
      n->usbl_valid += usbl.Sample(truth, &rays, {}, o.seed, static_cast<std::uint64_t>(n->usbl++)).fix.valid ? 1 : 0;
  }
  return Seconds(t_run);
}

// what the report needs besides the simulators
struct VehicleTimes {
  std::size_t triangles = 0;
  double gen_s = 0, bvh_s = 0, setup_s = 0, base_s = 0, run_s = 0;
};

void PrintVehicle(const BenchOptions& o, const vehicle::Simulator& sim, const vehicle::Simulator& base,
                  const VehicleTimes& t, const SensorCounts& n, const nlohmann::json& j) {
  const double sim_s = sim::NsToSeconds(sim.t_ns());
  const vehicle::TrackingStats& st = sim.tracking();
  std::printf("seatwin bench vehicle: %s (%zu triangles), %.0f s simulated at %.0f Hz\n", o.world.c_str(), t.triangles,
              sim_s, vehicle::VehicleConfig{}.rate_hz);
  std::printf("  real-time factor (dynamics + contacts + altimeter + DVL/AHRS/depth/USBL): %.0f×  (%.2f s wall)\n",
              sim_s / t.run_s, t.run_s);
  std::printf("  baseline, dynamics + controllers only, open water:                     %.0f×  (%.2f s wall)\n",
              sim::NsToSeconds(base.t_ns()) / t.base_s, t.base_s);
  std::printf("  samples: dvl %lld (bottom lock %.1f %%), ahrs %lld, depth %lld, usbl %lld (valid %.1f %%)\n",
              static_cast<long long>(n.dvl), 100.0 * j["dvl_bottom_lock_fraction"].get<double>(),
              static_cast<long long>(n.ahrs), static_cast<long long>(n.depth), static_cast<long long>(n.usbl),
              100.0 * j["usbl_valid_fraction"].get<double>());
  std::printf("  mission: legs %zu/%zu%s, cross-track RMS %.3f m (max %.3f), altitude RMS %.3f m (max %.3f)\n",
              sim.mission_complete() ? sim.status().leg_count : sim.status().leg, sim.status().leg_count,
              sim.mission_complete() ? " (complete)" : "", st.CrossTrackRms(), st.max_abs_cross_track_m,
              st.VerticalRms(), st.max_abs_vertical_m);
  std::printf("  setup: world %.1f s, Embree %.1f s, collision index %.2f s; peak RSS %.2f GB\n", t.gen_s, t.bvh_s,
              t.setup_s, PeakRssGb());
}

nlohmann::json VehicleJson(const BenchOptions& o, const vehicle::Simulator& sim, const vehicle::Simulator& base,
                           const VehicleTimes& t, const SensorCounts& n) {
  const double sim_s = sim::NsToSeconds(sim.t_ns());
  const vehicle::TrackingStats& st = sim.tracking();
  return {{"benchmark", "vehicle"},
          {"world", o.world},
          {"triangles", t.triangles},
          {"simulated_s", sim_s},
          {"dynamics_rate_hz", vehicle::VehicleConfig{}.rate_hz},
          {"wall_s", t.run_s},
          {"real_time_factor", sim_s / t.run_s},
          {"baseline_dynamics_only_wall_s", t.base_s},
          {"baseline_dynamics_only_real_time_factor", sim::NsToSeconds(base.t_ns()) / t.base_s},
          {"cost_ratio_full_over_dynamics_only", t.run_s / t.base_s},
          {"samples", {{"dvl", n.dvl}, {"ahrs", n.ahrs}, {"depth", n.depth}, {"usbl", n.usbl}}},
          {"dvl_bottom_lock_fraction", n.dvl > 0 ? double(n.dvl_valid) / double(n.dvl) : 0.0},
          {"usbl_valid_fraction", n.usbl > 0 ? double(n.usbl_valid) / double(n.usbl) : 0.0},
          {"mission",
           {{"type", "lawnmower, altitude 5 m, 0.5 m/s, 0.2 m/s cross current"},
            {"complete", sim.mission_complete()},
            {"legs_done", sim.mission_complete() ? sim.status().leg_count : sim.status().leg},
            {"legs", sim.status().leg_count},
            {"cross_track_rms_m", st.CrossTrackRms()},
            {"cross_track_max_m", st.max_abs_cross_track_m},
            {"altitude_rms_m", st.VerticalRms()},
            {"altitude_max_m", st.max_abs_vertical_m},
            {"contact_steps", st.contact_steps}}},
          {"baseline_mission_depth_hold",
           {{"cross_track_rms_m", base.tracking().CrossTrackRms()}, {"depth_rms_m", base.tracking().VerticalRms()}}},
          {"setup_s", {{"world_generation", t.gen_s}, {"embree_build", t.bvh_s}, {"collision_index", t.setup_s}}},
          {"peak_rss_gb", PeakRssGb()},
          {"checksum", n.checksum},
          {"goal_real_time_factor", 1000.0}};
}

void RunBench(const BenchOptions& o, BenchContext& ctx) {
  // world and its tracer (setup, not timed in the real-time factor)
  VehicleTimes t;
  const Clock::time_point t_gen = Clock::now();
  scenes::Scene world = scenes::BuildWorld(scenes::BuiltinWorld(o.world), o.seed, "", nullptr);
  t.gen_s = Seconds(t_gen);
  t.triangles = scenes::TriangleCount(world);
  const Clock::time_point t_bvh = Clock::now();
  const std::unique_ptr<render::RayScene> rays = render::RayScene::Build(std::move(world));
  t.bvh_s = Seconds(t_bvh);
  const vehicle::MissionConfig mission = SurveyMission(o.quick);
  const vehicle::CurrentConfig current = CrossCurrent();
  const sim::TimeNs t_end = sim::SecondsToNs(o.duration_s);
  // baseline: dynamics and controllers alone, open water, depth hold
  vehicle::MissionConfig open = mission;
  open.vertical_mode = "depth";
  open.depth_m = 25.0;
  vehicle::Simulator base(vehicle::VehicleConfig{}, open, current, nullptr, o.seed);
  const Clock::time_point t_base = Clock::now();
  while (base.t_ns() < t_end) base.Step();
  t.base_s = Seconds(t_base);
  const Clock::time_point t_setup = Clock::now();
  vehicle::Simulator sim(vehicle::VehicleConfig{}, mission, current, &rays->scene(), o.seed);
  t.setup_s = Seconds(t_setup);
  SensorCounts n;
  t.run_s = RunWithSensors(sim, *rays, o, t_end, &n);
  const nlohmann::json j = VehicleJson(o, sim, base, t, n);
  if (o.json)
    std::printf("%s\n", j.dump().c_str());
  else
    PrintVehicle(o, sim, base, t, n, j);
  if (sim::NsToSeconds(sim.t_ns()) / t.run_s < 1000.0) ctx.exit_code = 1;
}

}  // namespace

void RegisterVehicleBench(CLI::App& app, BenchContext& ctx) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* b = app.add_subcommand(
      "vehicle", "Real-time factor of vehicle dynamics + navigation sensors on a 1-hour lawnmower survey");
  b->add_flag("--json", opts->json, "print one JSON object");
  b->add_flag("--quick", opts->quick, "the 250 m 'seabed' world and 10 simulated minutes");
  b->add_option("--world", opts->world, "built-in world name (default seabed_1km2)");
  b->add_option("--duration-s", opts->duration_s, "simulated seconds (default 3600)");
  b->add_option("--seed", opts->seed, "random seed");
  b->callback([opts, &ctx]() {
    BenchOptions o = *opts;
    if (o.quick) {
      if (o.world == "seabed_1km2") o.world = "seabed";
      if (o.duration_s == 3600.0) o.duration_s = 600.0;
    }
    if (!(o.duration_s > 0.0))
      throw sim::InputError({}, "--duration-s", "a positive duration", std::to_string(o.duration_s));
    RunBench(o, ctx);
  });
}

}  // namespace seatwin::bench
