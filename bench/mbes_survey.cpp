// seatwin-bench mbes-survey: the multibeam of a scenario (default: pockmarks_survey, 256 beams x 35
// sub-rays) over its own world, pinging along a straight line at the mission's altitude, on the calling
// thread: CPU per ping, of its ray queries alone, and of the raw Embree calls of the same rays.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "bench/benches.h"
#include "bench/embree_raw.h"
#include "bench/timing.h"
#include "render/ray_scene.h"
#include "scenarios/scenario.h"
#include "scenes/world_config.h"
#include "sensors/mbes/mbes.h"
#include "sim/diagnostics.h"
#include "sim/error.h"

namespace seatwin::bench {
namespace {

using namespace seatwin::sensors::mbes;

// FNV-1a over the bytes of a float / int array
void HashBytes(const void* data, std::size_t bytes, std::uint64_t* h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) *h = (*h ^ p[i]) * 1099511628211ull;
}

struct SurveyOptions {
  std::string scenario = "scenarios/reference/pockmarks_survey.yaml";
  int pings = 1000;
  int rounds = 3;
  bool json = false;
};

// the scenario's world, multibeam and line: from the mission start along x at 0.8 m/s, the seabed
// `altitude` below (a vertical ray)
struct Survey {
  std::uint64_t seed = 0;
  std::unique_ptr<render::RayScene> scene;
  std::unique_ptr<MbesModel> model;
  std::vector<sim::TrajectorySample> line;
};

Survey LoadSurvey(const SurveyOptions& o) {
  const scenarios::Scenario sc = scenarios::LoadScenarioFile(o.scenario);
  if (!sc.sensors.mbes) throw sim::InputError({"<" + o.scenario + ">", 0, 0}, "sensors.mbes", "a multibeam", "none");
  sim::Diagnostics diagnostics;
  const scenes::Scene world = scenes::BuildWorld(sc.world, sc.random_seed,
                                                 scenarios::ScenarioBaseDir(o.scenario).string(), &diagnostics);
  if (world.objects.empty()) throw sim::InputError({"<" + o.scenario + ">", 0, 0}, "world", "a scene", "open water");
  Survey s;
  s.seed = sc.random_seed;
  s.scene = render::RayScene::Build(world);
  MbesMount mount;
  mount.X_BS_nominal = sc.sensors.mbes->X_BS.ToPoseVec();
  mount.X_BS_true = sim::Compound(mount.X_BS_nominal, sc.sensors.mbes->X_BS_error.ToPoseVec());
  s.model = std::make_unique<MbesModel>(sc.sensors.mbes->model, mount, "mbes", "sensors.mbes");
  const double altitude = sc.mission.altitude_m > 0.0 ? sc.mission.altitude_m : 10.0;
  const double step_m = 0.8 / s.model->config().ping_rate_hz;
  const sim::PoseVec start = sc.mission.start.ToPoseVec();
  s.line.resize(static_cast<std::size_t>(o.pings));
  for (int k = 0; k < o.pings; ++k) {
    sim::TrajectorySample& t = s.line[static_cast<std::size_t>(k)];
    t.t_ns = sim::SecondsToNs(k / s.model->config().ping_rate_hz);
    t.X_WB = start;
    t.X_WB(0) += step_m * k;
    const render::Hit down = s.scene->Intersect(
        render::Ray{Eigen::Vector3d(t.X_WB(0), t.X_WB(1), -1000.0), Eigen::Vector3d::UnitZ(), 0.0, 1e4});
    t.X_WB(2) = (down.valid ? down.point_W.z() : 35.0) - altitude;
  }
  return s;
}

// the least thread CPU time per ping over the rounds, of each path, and the last round's counts
struct SurveyTimes {
  double ping = 1e30, raw = 1e30, embree = 1e30;
  std::uint64_t hash = 0, first_hash = 0;
  std::size_t valid = 0, beams = 0, rays_traced = 0;
};

// the whole pings (TracePing on this thread); their output hash and counts
double TimePings(const Survey& s, MbesModel::Workspace* workspace, SurveyTimes* st) {
  st->hash = 1469598103934665603ull;
  st->valid = st->beams = st->rays_traced = 0;
  MbesState state;
  const double t0 = ThreadCpuSeconds();
  for (std::size_t k = 0; k < s.line.size(); ++k) {
    MbesPingStats stats;
    const MbesPingRequest request = s.model->BeginPing(s.line[k], &state, s.seed, static_cast<std::uint64_t>(k));
    const MbesOutput out = s.model->TracePing(*s.scene, request, workspace, &stats);
    HashBytes(out.ping.range_m.data(), out.ping.range_m.size() * sizeof(float), &st->hash);
    HashBytes(out.ping.intensity_db.data(), out.ping.intensity_db.size() * sizeof(float), &st->hash);
    HashBytes(out.ping.sigma_range_m.data(), out.ping.sigma_range_m.size() * sizeof(float), &st->hash);
    HashBytes(out.truth.true_range_m.data(), out.truth.true_range_m.size() * sizeof(float), &st->hash);
    st->valid += stats.valid_beams;
    st->beams += out.ping.valid.size();
    st->rays_traced += stats.rays_traced;
  }
  return (ThreadCpuSeconds() - t0) / static_cast<double>(s.line.size());
}

// the launch rays of every ping in the model's blocks of beams, through IntersectBatch (raw = false) or
// through the raw Embree call IntersectBatch makes, without hit records (raw = true)
double TimeRays(const Survey& s, bool raw) {
  const std::size_t block = MbesModel::beams_per_block() * static_cast<std::size_t>(s.model->subrays_per_beam());
  std::vector<render::Ray> rays;
  std::vector<render::Hit> hits;
  RawHits raw_hits;
  const RawKernel raw_kernel = RawKernelOf(render::BatchOptions{});
  const double t0 = ThreadCpuSeconds();
  for (const sim::TrajectorySample& t : s.line) {
    s.model->LaunchRays(s.model->TrueSensorPose(t.X_WB, 0.0, 0.0), &rays);
    if (!raw) hits.resize(rays.size());
    for (std::size_t b = 0; b < rays.size(); b += block) {
      const std::size_t e = std::min(rays.size(), b + block);
      const std::span<const render::Ray> chunk(rays.data() + b, e - b);
      if (raw)
        RawIntersect(*s.scene, chunk, raw_kernel, &raw_hits);
      else
        s.scene->IntersectBatch(chunk, std::span<render::Hit>(hits.data() + b, e - b));
    }
  }
  return (ThreadCpuSeconds() - t0) / static_cast<double>(s.line.size());
}

void PrintSurvey(const SurveyOptions& o, const Survey& s, const SurveyTimes& t, bool stable) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(t.hash));
  const double valid_fraction = static_cast<double>(t.valid) / static_cast<double>(std::max<std::size_t>(t.beams, 1));
  if (o.json) {
    nlohmann::json j;
    j["scenario"] = o.scenario;
    j["pings"] = o.pings;
    j["rounds"] = o.rounds;
    j["beams"] = s.model->config().beam_count;
    j["subrays_per_beam"] = s.model->subrays_per_beam();
    j["triangles"] = s.scene->triangle_count();
    j["cpu_ms_per_ping"] = 1e3 * t.ping;
    j["raw_intersect_batch_cpu_ms_per_ping"] = 1e3 * t.raw;
    j["raw_embree_cpu_ms_per_ping"] = 1e3 * t.embree;
    j["physics_cpu_ms_per_ping"] = 1e3 * (t.ping - t.raw);
    j["rays_per_ping"] = static_cast<double>(t.rays_traced) / o.pings;
    j["valid_fraction"] = valid_fraction;
    j["output_hash"] = hex;
    j["deterministic"] = stable;
    j["statistic"] = "least thread CPU time of the rounds, one thread";
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("seatwin bench mbes-survey: %s, %d pings x %d rounds, %d beams x %d sub-rays, %zu triangles\n",
              o.scenario.c_str(), o.pings, o.rounds, s.model->config().beam_count, s.model->subrays_per_beam(),
              s.scene->triangle_count());
  std::printf("  ping (TracePing, 1 thread)   %.3f ms CPU\n", 1e3 * t.ping);
  std::printf("  IntersectBatch of the rays   %.3f ms CPU\n", 1e3 * t.raw);
  std::printf("  raw Embree calls of the same %.3f ms CPU\n", 1e3 * t.embree);
  std::printf("  the rest (physics, records)  %.3f ms CPU\n", 1e3 * (t.ping - t.raw));
  std::printf("  valid beams %.3f, output hash %s%s\n", valid_fraction, hex,
              stable ? "" : " (NOT the same in every round)");
}

// interleaved rounds: the whole ping, then IntersectBatch alone on the same launch rays, then the raw
// Embree calls; thread CPU time, the least of the rounds
int RunMbesSurveyBench(const SurveyOptions& o) {
  if (o.pings < 1 || o.rounds < 1) throw sim::InputError({}, "--pings", "at least 1", std::to_string(o.pings));
  const Survey s = LoadSurvey(o);
  MbesModel::Workspace workspace;
  SurveyTimes t;
  for (int round = 0; round < o.rounds; ++round) {
    t.ping = std::min(t.ping, TimePings(s, &workspace, &t));
    if (round == 0) t.first_hash = t.hash;
    t.raw = std::min(t.raw, TimeRays(s, false));
    t.embree = std::min(t.embree, TimeRays(s, true));
  }
  const bool stable = t.hash == t.first_hash;
  PrintSurvey(o, s, t, stable);
  return stable ? 0 : 1;
}

}  // namespace

void RegisterMbesSurveyBench(CLI::App& app, BenchContext& ctx) {
  auto* ms = app.add_subcommand("mbes-survey",
                                "Multibeam of a scenario over its world (default pockmarks_survey): "
                                "CPU per ping on one thread, and of its ray queries alone");
  auto so = std::make_shared<SurveyOptions>();
  ms->add_option("--scenario", so->scenario, "scenario YAML (default scenarios/reference/pockmarks_survey.yaml)");
  ms->add_option("--pings", so->pings, "pings per round (default 1000)");
  ms->add_option("--rounds", so->rounds, "interleaved rounds, the least counts (default 3)");
  ms->add_flag("--json", so->json, "print one JSON object");
  ms->callback([so, &ctx]() { ctx.exit_code = RunMbesSurveyBench(*so); });
}

}  // namespace seatwin::bench
