// seatwin-bench mbes [--json] [--quick] [--range-m R] [--subrays K]: pings/s of the multibeam for 512 beams
// and its cost over raw ray tracing; seatwin-bench mbes-survey [--scenario FILE] [--pings N] [--rounds R]
// [--json]: the multibeam of a scenario over its own world on one thread (docs/mbes.md gives the figures).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bench/benches.h"
#include "bench/timing.h"
#include "render/ray_scene.h"
#include "sensors/mbes/mbes.h"
#include "sensors/nav/dvl.h"
#include "sim/parallel_for.h"

namespace seatwin::bench {

namespace {

using namespace seatwin::sensors::mbes;
using sim::ParallelFor;
constexpr double kDeg = std::numbers::pi / 180.0;

// a gently undulating seabed heightfield at `altitude_m` below the origin, 0.5 m cells, covering a swath
scenes::Scene Terrain(double altitude_m, double half_across_m, double half_along_m) {
  scenes::Scene s;
  scenes::SceneObject o;
  o.name = "bench_seabed";
  const double cell = 0.5;
  const int nx = static_cast<int>(2 * half_along_m / cell) + 1, ny = static_cast<int>(2 * half_across_m / cell) + 1;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = -half_along_m + i * cell, y = -half_across_m + j * cell;
      const double z = altitude_m + 0.3 * std::sin(x / 5.3) * std::cos(y / 7.1) + 0.2 * std::sin(0.9 * y + 0.3 * x);
      o.mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  for (int i = 0; i + 1 < nx; ++i) {
    for (int j = 0; j + 1 < ny; ++j) {
      const int a = i * ny + j, b = a + 1, c = a + ny, d = c + 1;
      o.mesh.triangles.emplace_back(a, c, b);
      o.mesh.triangles.emplace_back(b, c, d);
    }
  }
  s.objects.push_back(std::move(o));
  return s;
}

struct BenchCase {
  double range_m;
  int subrays, across, along, threads;
  double pings_per_s = 0.0, ms_per_ping = 0.0, raw_ms = 0.0, ratio = 0.0, ns_per_subray = 0.0;
  double valid_fraction = 0.0;
};

// one case: interleaved rounds of pings and of the same first-segment rays through IntersectBatch alone
// (split into the same beam blocks); the fastest round of each counts (the machine is shared, so the
// minimum is the least disturbed estimate of either)
BenchCase MeasureCase(const render::RayScene& scene, const MbesModel& model, BenchCase bc, bool quick) {
  const double budget_s = quick ? 0.1 : 1.0;
  const int threads = bc.threads;
  sim::TrajectorySample truth;
  std::vector<render::Ray> rays;
  model.LaunchRays(model.TrueSensorPose(truth.X_WB, 0.0, 0.0), &rays);
  std::vector<render::Hit> hits(rays.size());
  const std::size_t per_block = 8 * static_cast<std::size_t>(bc.subrays);
  auto trace = [&] {
    ParallelFor(threads, rays.size(), per_block, [&](int, std::size_t b, std::size_t e) {
      scene.IntersectBatch(std::span<const render::Ray>(rays.data() + b, e - b),
                           std::span<render::Hit>(hits.data() + b, e - b));
    });
  };
  MbesState state;
  sim::WorkerPool pool(threads);
  MbesOutput out = model.Sample(scene, truth, &state, 1, 0, pool);
  trace();
  const int rounds = quick ? 2 : 7;
  double best_ping = 1e30, best_raw = 1e30;
  std::size_t valid = 0, sampled = 0;
  std::uint64_t index = 1;
  for (int round = 0; round < rounds; ++round) {
    int n = 0;
    const auto t0 = Clock::now();
    double elapsed = 0.0;
    while (n < 2 || elapsed < budget_s / rounds) {
      out = model.Sample(scene, truth, &state, 1, index++, pool);
      for (auto v : out.ping.valid) valid += v;
      sampled += out.ping.valid.size();
      ++n;
      elapsed = Seconds(t0, Clock::now());
    }
    best_ping = std::min(best_ping, elapsed / n);
    int m = 0;
    const auto r0 = Clock::now();
    double raw_elapsed = 0.0;
    while (m < 2 || raw_elapsed < 0.5 * budget_s / rounds) {
      trace();
      ++m;
      raw_elapsed = Seconds(r0, Clock::now());
    }
    best_raw = std::min(best_raw, raw_elapsed / m);
  }
  bc.ms_per_ping = 1e3 * best_ping;
  bc.pings_per_s = 1.0 / best_ping;
  bc.valid_fraction = static_cast<double>(valid) / static_cast<double>(sampled);
  bc.raw_ms = 1e3 * best_raw;
  bc.ratio = bc.ms_per_ping / bc.raw_ms;
  bc.ns_per_subray = 1e6 * bc.ms_per_ping / static_cast<double>(rays.size());
  return bc;
}

void PrintMbesBench(const std::vector<BenchCase>& cases, bool json) {
  double headline = 0.0, ratio = 0.0;
  for (const BenchCase& b : cases)
    if (b.range_m == 60.0 && b.subrays == 114 && b.threads == 2) {
      headline = b.pings_per_s;
      ratio = b.ratio;
    }
  if (json) {
    nlohmann::json j;
    j["pings_per_s_512x114_60m_2t"] = headline;
    j["cost_per_ray_over_raw"] = ratio;
    j["goals"] = {{"pings_per_s_512x114_60m_2t", ">= 10"}, {"cost_per_ray_over_raw", "<= 2"}};
    j["dave_rtx2080ti_hz"] = {{"512x114_60m", 0.5}, {"512x11_60m", 3.0}, {"512x11_10m", 10.0}};
    j["geometry"] = "512 beams over 130 deg, altitude = range * cos(65 deg) over a 0.5 m heightfield, Embree";
    nlohmann::json rows = nlohmann::json::array();
    for (const BenchCase& b : cases)
      rows.push_back({{"range_m", b.range_m},
                      {"subrays", b.subrays},
                      {"grid", std::to_string(b.across) + "x" + std::to_string(b.along)},
                      {"threads", b.threads},
                      {"pings_per_s", b.pings_per_s},
                      {"ms_per_ping", b.ms_per_ping},
                      {"raw_intersect_batch_ms", b.raw_ms},
                      {"cost_over_raw", b.ratio},
                      {"ns_per_subray", b.ns_per_subray},
                      {"valid_fraction", b.valid_fraction}});
    j["cases"] = rows;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("seatwin bench mbes: 512 beams, 130 deg swath, outermost beam at the stated range\n");
  std::printf("%8s %8s %7s %8s %10s %10s %9s %9s %7s\n", "range_m", "subrays", "threads", "pings/s", "ms/ping",
              "raw_ms", "ratio", "ns/ray", "valid");
  for (const BenchCase& b : cases)
    std::printf("%8.0f %8d %7d %8.1f %10.2f %10.2f %9.2f %9.1f %7.3f\n", b.range_m, b.subrays, b.threads, b.pings_per_s,
                b.ms_per_ping, b.raw_ms, b.ratio, b.ns_per_subray, b.valid_fraction);
  std::printf(
      "headline: %.1f pings/s at 512x114 / 60 m / 2 threads (goal >= 10; DAVE RTX 2080 Ti: 0.5 Hz), "
      "cost over raw IntersectBatch %.2f (goal <= 2)\n",
      headline, ratio);
}

int RunMbesBench(bool json, bool quick, double only_range_m, int only_subrays) {
  const double swath_half = 65.0 * kDeg;
  std::vector<BenchCase> cases;
  for (double range : {10.0, 60.0}) {
    if (only_range_m > 0.0 && range != only_range_m) continue;
    // the outermost beam reaches `range`: altitude = range·cos 65°
    const double altitude = range * std::cos(swath_half);
    const auto scene = render::RayScene::Build(Terrain(altitude, range * std::sin(swath_half) * 1.3 + 5.0, 12.0));
    for (auto [k, na, nb] : {std::tuple{1, 1, 1}, std::tuple{11, 11, 1}, std::tuple{114, 19, 6}}) {
      if (only_subrays > 0 && k != only_subrays) continue;
      MbesConfig c;
      c.beam_count = 512;
      c.subrays_across = na;
      c.subrays_along = nb;
      c.max_range_m = 1.2 * range;
      c.sound_speed_profile = SoundSpeedProfileConfig::Constant(1500.0);
      const MbesModel model(c, MbesMount{});
      for (int threads : {1, 2})
        cases.push_back(MeasureCase(*scene, model, BenchCase{range, k, na, nb, threads}, quick));
    }
  }
  PrintMbesBench(cases, json);
  return 0;
}

// ---- mbes-stats: the range statistics' independence of the sub-ray grid (issue 17 item 3) and the DVL's
// output σ against its datasheet figure ----

// a flat seabed of two triangles at z = 0, ±half_m around the origin
scenes::Scene FlatSeabedScene(double half_m) {
  scenes::Scene s;
  scenes::SceneObject o;
  o.name = "bench_flat_seabed";
  const float h = static_cast<float>(half_m);
  o.mesh.vertices = {{-h, -h, 0.0f}, {h, -h, 0.0f}, {-h, h, 0.0f}, {h, h, 0.0f}};
  o.mesh.triangles = {{0, 2, 1}, {1, 2, 3}};
  s.objects.push_back(std::move(o));
  return s;
}

// per beam angle (0°, 30°, 60°, the ± sides pooled): range-error bias, σ and miss rate
struct GridStats {
  std::array<double, 3> bias_m{}, sigma_m{}, miss{};
};

// `pings` pings of 5 beams at 0, ±30, ±60° over the flat seabed, altitude drawn per ping in [20, 21] m (so that
// the range samples slide under the echo), on sub-ray grid na × nb
GridStats MeasureGrid(const render::RayScene& scene, int na, int nb, int pings, sim::WorkerPool& pool) {
  MbesConfig c;
  c.beam_count = 5;
  c.swath_deg = 120.0;
  c.subrays_across = na;
  c.subrays_along = nb;
  c.sound_speed_profile = SoundSpeedProfileConfig::Constant(1500.0);
  const MbesModel model(c, MbesMount{});
  std::array<double, 3> sum{}, sum2{}, n{}, missed{};
  MbesState state;
  for (int k = 0; k < pings; ++k) {
    sim::Rng alt(1, sim::StreamId("bench.mbes_stats.altitude"), static_cast<std::uint64_t>(k));
    sim::TrajectorySample t;
    t.X_WB = sim::MakePose(0, 0, -(20.0 + alt.Uniform()), 0, 0, 0);
    const MbesOutput out = model.Sample(scene, t, &state, 17, static_cast<std::uint64_t>(k), pool);
    for (std::size_t i = 0; i < 5; ++i) {
      const std::size_t a = i == 2 ? 0 : (i == 1 || i == 3) ? 1 : 2;
      if (!out.ping.valid[i]) {
        missed[a] += 1.0;
        continue;
      }
      const double e = out.ping.range_m[i] - out.truth.true_range_m[i];
      sum[a] += e;
      sum2[a] += e * e;
      n[a] += 1.0;
    }
  }
  GridStats g;
  for (std::size_t a = 0; a < 3; ++a) {
    g.bias_m[a] = n[a] > 0 ? sum[a] / n[a] : 0.0;
    g.sigma_m[a] = n[a] > 1 ? std::sqrt(std::max(0.0, sum2[a] / n[a] - g.bias_m[a] * g.bias_m[a])) : 0.0;
    g.miss[a] = missed[a] / (n[a] + missed[a]);
  }
  return g;
}

// the DVL's horizontal output σ at 1 m/s over a flat seabed (no beam biases) against the datasheet σ
// k·|v| + σ₀ (the accuracy "±0.3 % ± 0.2 cm/s" as sensors/nav/dvl.h defines it: SpecSigmaMps), through DvlModel's
// public API
double DvlOutputSigmaOverSpec(int samples) {
  sensors::nav::DvlConfig c;
  c.beam_bias_sigma_mps = 0.0;
  const sensors::nav::DvlModel dvl(c, "dvl");
  const auto scene = render::RayScene::Build(FlatSeabedScene(200.0));
  sim::TrajectorySample t;
  t.X_WB = sim::MakePose(0, 0, -10.0, 0, 0, 0);
  t.nu_B(0) = 1.0;
  const sensors::nav::DvlState state = dvl.InitialState(3);
  double s2 = 0.0;
  int n = 0;
  for (int k = 0; k < samples; ++k) {
    const sensors::nav::DvlMeasurement m = dvl.Sample(t, *scene, state, 3, static_cast<std::uint64_t>(k));
    if (!m.sample.valid) continue;
    const Eigen::Vector3d v_true = m.truth.v_S;
    s2 += (m.sample.v_S - v_true).head<2>().squaredNorm();
    n += 2;
  }
  const double spec = dvl.SpecSigmaMps(1.0);
  return n > 0 ? std::sqrt(s2 / n) / spec : 0.0;
}

int RunMbesStats(bool json, int pings) {
  const auto scene = render::RayScene::Build(FlatSeabedScene(200.0));
  sim::WorkerPool pool(1);
  const auto t0 = Clock::now();
  const GridStats g7 = MeasureGrid(*scene, 7, 5, pings, pool), g14 = MeasureGrid(*scene, 14, 10, pings, pool);
  const GridStats g28 = MeasureGrid(*scene, 28, 20, pings, pool);
  const double dvl = DvlOutputSigmaOverSpec(10000);
  const char* names[3] = {"0deg", "30deg", "60deg"};
  nlohmann::json j;
  bool independent = true;
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string n = names[a];
    const double sr = g14.sigma_m[a] / g7.sigma_m[a], s28 = g7.sigma_m[a] / g28.sigma_m[a];
    const double mr = g7.miss[a] > 0 || g14.miss[a] > 0
                          ? std::abs(g14.miss[a] - g7.miss[a]) / std::max(g7.miss[a], g14.miss[a])
                          : 0.0;
    const double db = std::abs(g14.bias_m[a] - g7.bias_m[a]);
    const bool bias_ok = db <= 0.1 * std::abs(g7.bias_m[a]) || db <= 0.1 * g7.sigma_m[a];
    independent = independent && std::abs(sr - 1.0) <= 0.1 && mr <= 0.1 && bias_ok && std::abs(s28 - 1.0) <= 0.05;
    j["sigma_ratio_14x10_over_7x5_" + n] = sr;
    j["sigma_ratio_7x5_over_28x20_" + n] = s28;
    j["miss_rate_relative_difference_14x10_vs_7x5_" + n] = mr;
    j["bias_difference_over_sigma_14x10_vs_7x5_" + n] = g7.sigma_m[a] > 0 ? db / g7.sigma_m[a] : 0.0;
    for (const auto& [grid, gs] : {std::pair{"7x5", &g7}, std::pair{"14x10", &g14}, std::pair{"28x20", &g28}}) {
      j["sigma_mm_" + std::string(grid) + "_" + n] = 1e3 * gs->sigma_m[a];
      j["bias_mm_" + std::string(grid) + "_" + n] = 1e3 * gs->bias_m[a];
      j["miss_rate_" + std::string(grid) + "_" + n] = gs->miss[a];
    }
  }
  j["grid_independent"] = independent;
  j["dvl_output_sigma_over_spec"] = dvl;
  j["pings_per_grid"] = pings;
  j["seconds"] = Seconds(t0, Clock::now());
  if (json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%8s %28s %28s %28s\n", "angle", "sigma mm 7x5/14x10/28x20", "bias mm 7x5/14x10/28x20",
                "miss 7x5/14x10/28x20");
    for (std::size_t a = 0; a < 3; ++a)
      std::printf("%8s %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f %9.4f %9.4f %9.4f\n", names[a], 1e3 * g7.sigma_m[a],
                  1e3 * g14.sigma_m[a], 1e3 * g28.sigma_m[a], 1e3 * g7.bias_m[a], 1e3 * g14.bias_m[a],
                  1e3 * g28.bias_m[a], g7.miss[a], g14.miss[a], g28.miss[a]);
    std::printf(
        "grid independent (sigma, miss within 10 %%, bias within 10 %% or 0.1 sigma; 7x5 within 5 %% of "
        "28x20): %s; DVL output sigma / spec %.3f\n",
        independent ? "yes" : "no", dvl);
  }
  return independent ? 0 : 1;
}

}  // namespace

void RegisterMbesBench(CLI::App& app, BenchContext& ctx) {
  auto* mb = app.add_subcommand("mbes",
                                "Multibeam: pings/s for 512 beams x {1, 11, 114} sub-rays at 10 and 60 m, "
                                "1 and 2 threads, cost over raw ray tracing");
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  auto only_range = std::make_shared<double>(0.0);
  auto only_subrays = std::make_shared<int>(0);
  mb->add_flag("--json", *json, "print one JSON object");
  mb->add_flag("--quick", *quick, "a shorter run (CI smoke test)");
  mb->add_option("--range-m", *only_range, "only this range (10 or 60)");
  mb->add_option("--subrays", *only_subrays, "only this sub-ray count (1, 11 or 114)");
  mb->callback([json, quick, only_range, only_subrays, &ctx]() {
    ctx.exit_code = RunMbesBench(*json, *quick, *only_range, *only_subrays);
  });
  auto* st = app.add_subcommand("mbes-stats",
                                "Multibeam range error sigma, bias and miss rate at 0, 30, 60 deg on the 7x5, 14x10 "
                                "and 28x20 sub-ray grids (grid independence); DVL output sigma over its spec");
  auto st_json = std::make_shared<bool>(false);
  auto pings = std::make_shared<int>(2000);
  st->add_flag("--json", *st_json, "print one JSON object");
  st->add_option("--pings", *pings, "pings per grid (default 2000: 2000 samples at 0 deg, 4000 at 30 and 60)");
  st->callback([st_json, pings, &ctx]() { ctx.exit_code = RunMbesStats(*st_json, std::max(10, *pings)); });
  RegisterMbesSurveyBench(app, ctx);
}

}  // namespace seatwin::bench
