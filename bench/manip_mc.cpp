// seatwin-manip-mc: the manipulation twin's Monte Carlo (issue 21, "beyond the thesis"): episodes of a manipulator
// scenario (default: manipulator_unknown_obstacles_short) over obstacle layouts and seeds, with the success rate
// (every way-point reached within 5 mm and 1°), collision rate (episodes with any contact of the arm with the TRUE
// world), replans and the planning wall time median / 95th percentile (wall times: here only, never metrics.json).
//
// Episode e runs seed = first_seed + e; its layout moves every obstacle by (dx, dy) ~ U(−s, s)² (s = --jitter-m)
// drawn from Rng(seed, "bench.manip_layout", 0), redrawn (index 1, 2, …) while an obstacle's footprint comes
// within 0.3 m of a way-point. --fast: the scanner binned 8 × 8, 128 fan rays, every 100th mirror step (a scan
// 0.56 s) — cheaper images, a sparser map. --calib-error-mm D: the scanner's believed optical frame is off by
// D mm along its x axis (a scanner–arm miscalibration); the clearance statistics show its effect.
// The CSV gets one line per episode, flushed as the episode ends (a stopped run keeps its finished episodes); wall_s
// and the planning times are wall-clock (load-dependent), cpu_s the episode's CPU time (it runs on one thread);
// invalid_start, invalid_goal, no_path and replans_exhausted count how its failed executions ended, summed over its
// transits (manip::TransitResult), explorations and recoveries its next-best-view moves and retreats.
// Not in CI. Usage: seatwin-manip-mc [--scenario FILE] [--episodes N] [--first-seed S] [--unknown free|occupied]
//                   [--guard-s A] [--fast] [--calib-error-mm D] [--csv FILE]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "manip/episode.h"
#include "manip/urdf_chain.h"
#include "scenarios/manip_config.h"
#include "scenarios/scenario.h"
#include "sensors/laser/laser_stripes.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace {

using namespace seatwin;

struct Options {
  std::string scenario = std::string(SEATWIN_SOURCE_DIR) +
                         "/scenarios/reference/manipulator_unknown_obstacles_short.yaml";
  int episodes = 100;
  std::uint64_t first_seed = 1;
  std::string unknown = "";  // empty: the scenario's
  double guard_s = -1.0;     // < 0: the scenario's
  double jitter_m = 0.15;
  bool fast = false;
  double calib_error_mm = 0.0;
  std::string csv;
};

bool NearWaypoint(const manip::WorldShape& o, const std::vector<Eigen::Vector3d>& waypoints) {
  const double r = o.kind == manip::ShapeKind::kBox ? 0.5 * o.size.head<2>().norm() : o.size.x();
  for (const Eigen::Vector3d& w : waypoints) {
    if ((o.X_LS.translation().head<2>() - w.head<2>()).norm() < r + 0.3) return true;
  }
  return false;
}

void JitterLayout(manip::EpisodeConfig* c, const std::vector<manip::WorldShape>& base, double jitter_m) {
  for (std::size_t i = 0; i < base.size(); ++i) {
    for (std::uint64_t draw = 0;; ++draw) {
      sim::Rng rng(c->seed, sim::StreamId("bench.manip_layout"), draw * 16 + i);
      manip::WorldShape o = base[i];
      o.X_LS.translation().x() += rng.Uniform(-jitter_m, jitter_m);
      o.X_LS.translation().y() += rng.Uniform(-jitter_m, jitter_m);
      if (!NearWaypoint(o, c->waypoints_W) || draw > 50) {
        c->obstacles[i] = o;
        break;
      }
    }
  }
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(p * (v.size() - 1) + 0.5)))];
}

int Run(const Options& o) {
  const scenarios::Scenario scenario = scenarios::LoadScenarioFile(o.scenario);
  if (!scenario.manipulator) throw sim::InputError(sim::FileLocation{}, "manipulator", "a manipulator section", "none");
  const std::string models = manip::ModelDirectory();
  const manip::ArmKinematics arm(manip::LoadUrdfChain(models + "/gantry_arm.urdf", "world", "tool_link"));
  const manip::ArmKinematics pan_tilt(manip::LoadUrdfChain(models + "/pan_tilt.urdf", "head", "scanner_optical"));
  std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
  if (csv)
    std::fprintf(
        csv,
        "episode,seed,reached,transits,collision_steps,replans,min_clearance_m,plans,holds,wall_s,plan_median_s,"
        "plan_max_s,cpu_s,invalid_start,invalid_goal,no_path,replans_exhausted,explorations,recoveries\n");
  // the scanner's triangulator (its sheets' calibration, ~1 s) is a constant of the run: built once
  std::shared_ptr<const optics::StripeTriangulator> triangulator;
  int successes = 0, collided = 0, replans = 0;
  std::vector<double> plan_s, clearance;
  for (int e = 0; e < o.episodes; ++e) {
    manip::EpisodeConfig c = scenarios::ToEpisodeConfig(*scenario.manipulator, o.first_seed + e);
    const std::vector<manip::WorldShape> base = c.obstacles;
    JitterLayout(&c, base, o.jitter_m);
    if (!o.unknown.empty())
      c.unknown = o.unknown == "occupied" ? manip::UnknownSpace::kOccupied : manip::UnknownSpace::kFree;
    if (o.guard_s >= 0.0) c.observe_ahead_s = o.guard_s;
    if (o.fast) c.scanner.laser = sensors::laser::BinnedScannerConfig(8, 128, 100, 50.0);
    c.scanner_mount_error.translation().x() = 1e-3 * o.calib_error_mm;
    if (!triangulator) triangulator = manip::ScannerLoop::MakeTriangulator(c.scanner, "manipulator.scanner.laser");
    c.scanner_triangulator = triangulator;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t cpu0 = std::clock();
    const manip::EpisodeResult r = manip::RunEpisode(c, arm, pan_tilt);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;  // the episode runs on one thread
    int reached = 0, ep_replans = 0, invalid_start = 0, invalid_goal = 0, no_path = 0, exhausted = 0;
    for (const manip::TransitResult& t : r.transits) {
      reached += t.reached && t.error_m < 0.005 && t.error_deg < 1.0;
      ep_replans += t.replans;
      invalid_start += t.invalid_start, invalid_goal += t.invalid_goal, no_path += t.no_path;
      exhausted += t.replans_exhausted;
    }
    successes += reached == static_cast<int>(r.transits.size());
    collided += r.collision_steps > 0;
    replans += ep_replans;
    plan_s.insert(plan_s.end(), r.plan_wall_s.begin(), r.plan_wall_s.end());
    clearance.push_back(r.min_clearance_m);
    // this episode's planning wall times, so that a run stopped before its summary still gives them
    const double ep_plan_median_s = Percentile(r.plan_wall_s, 0.5), ep_plan_max_s = Percentile(r.plan_wall_s, 1.0);
    std::printf(
        "episode %d seed %llu: %d/%zu reached, %d collision steps, %d replans, clearance %.4f m, %d holds, %.1f s "
        "(CPU %.1f s), planning median %.4f s, max %.4f s\n",
        e, static_cast<unsigned long long>(c.seed), reached, r.transits.size(), r.collision_steps, ep_replans,
        r.min_clearance_m, r.holds, wall, cpu, ep_plan_median_s, ep_plan_max_s);
    std::fflush(stdout);
    if (csv) {
      // how the failed executions ended, summed over the transits (manip::TransitResult)
      std::fprintf(csv, "%d,%llu,%d,%zu,%d,%d,%.6f,%d,%d,%.3f,%.6f,%.6f,%.2f,%d,%d,%d,%d,%d,%d\n", e,
                   static_cast<unsigned long long>(c.seed), reached, r.transits.size(), r.collision_steps, ep_replans,
                   r.min_clearance_m, r.plans, r.holds, wall, ep_plan_median_s, ep_plan_max_s, cpu, invalid_start,
                   invalid_goal, no_path, exhausted, r.explorations, r.recoveries);
      std::fflush(csv);
    }
  }
  if (csv) std::fclose(csv);
  const double n = o.episodes;
  std::printf(
      "episodes %d: success %.3f, collision %.3f, replans/episode %.2f, plans %zu: planning wall median %.4f s, "
      "p95 %.4f s; min clearance median %.4f m, p5 %.4f m\n",
      o.episodes, successes / n, collided / n, replans / n, plan_s.size(), Percentile(plan_s, 0.5),
      Percentile(plan_s, 0.95), Percentile(clearance, 0.5), Percentile(clearance, 0.05));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"seatwin-manip-mc: Monte Carlo of the manipulator scenario over obstacle layouts and seeds"};
  Options o;
  app.add_option("--scenario", o.scenario, "Manipulator scenario YAML");
  app.add_option("--episodes", o.episodes, "Episodes")->check(CLI::Range(1, 1000000));
  app.add_option("--first-seed", o.first_seed, "Seed of episode 0");
  app.add_option("--unknown", o.unknown, "Unknown space: free | occupied (default: the scenario's)")
      ->check(CLI::IsMember({"free", "occupied"}));
  app.add_option("--guard-s", o.guard_s, "Guarded motion look-ahead (s; 0 off; default: the scenario's)");
  app.add_option("--jitter-m", o.jitter_m, "Obstacle layout jitter (m)");
  app.add_flag("--fast", o.fast, "Cheaper scanner (binned 8 x 8, 128 rays, every 100th step)");
  app.add_option("--calib-error-mm", o.calib_error_mm, "Scanner-arm miscalibration along the optical x axis (mm)");
  app.add_option("--csv", o.csv, "Per-episode CSV");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const sim::InputError& e) {
    std::fprintf(stderr, "seatwin-manip-mc: error: %s\n", e.what());
    return 2;
  }
}
