// seatwin-bench rays [--json] [--quick] [--world NAME] [--workload KIND]: ray throughput of the query API
// on the 1 km² seabed and the harbour, against raw Embree calls on the same rays in the same run.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bench/benches.h"
#include "bench/ray_bench.h"
#include "bench/timing.h"
#include "render/ray_scene.h"
#include "scenes/scene_utils.h"
#include "scenes/world_config.h"

namespace seatwin::bench {
namespace {

nlohmann::json ToJson(const RayThroughput& t) {
  return {{"rays", t.rays},
          {"threads", t.threads},
          {"hit_fraction", t.hit_fraction},
          {"api_batch_mrays_s", t.api_batch_mrays_s},
          {"api_batch_exact_mrays_s", t.api_batch_exact_mrays_s},
          {"raw_batch_mrays_s", t.raw_batch_mrays_s},
          {"api_single_mrays_s", t.api_single_mrays_s},
          {"api_single_exact_mrays_s", t.api_single_exact_mrays_s},
          {"raw_single_mrays_s", t.raw_single_mrays_s},
          {"api_batch_wall_mrays_s", t.api_batch_wall_mrays_s},
          {"raw_batch_wall_mrays_s", t.raw_batch_wall_mrays_s},
          {"batch_ratio", t.batch_ratio},
          {"single_ratio", t.single_ratio},
          {"batch_exact_ratio", t.batch_exact_ratio},
          {"single_exact_ratio", t.single_exact_ratio}};
}

struct RaysOptions {
  bool json = false, quick = false;
  std::string only_world, only_workload;
};

// the worst API/raw ratios over every case, and where
struct Worst {
  double ratio = 0.0, exact = 0.0;
  std::string where, exact_where;
  void Take(const RayThroughput& t, const std::string& where_prefix, int threads) {
    const std::string th = "/" + std::to_string(threads) + "t";
    for (const auto& [r, label] : {std::pair{t.batch_ratio, "batch"}, std::pair{t.single_ratio, "single"}})
      if (r > ratio) {
        ratio = r;
        where = where_prefix + label + th;
      }
    for (const auto& [r, label] : {std::pair{t.batch_exact_ratio, "batch"}, std::pair{t.single_exact_ratio, "single"}})
      if (r > exact) {
        exact = r;
        exact_where = where_prefix + label + th;
      }
  }
};

void PrintCase(const char* kind, int threads, const RayThroughput& t) {
  std::fprintf(stderr,
               "  %-13s %dt: batch raw %.2f API %.2f (x%.3f) exact %.2f (x%.3f) | single raw %.2f API %.2f "
               "(x%.3f) exact %.2f (x%.3f) Mrays/s; hits %.0f%%\n",
               kind, threads, t.raw_batch_mrays_s, t.api_batch_mrays_s, t.batch_ratio, t.api_batch_exact_mrays_s,
               t.batch_exact_ratio, t.raw_single_mrays_s, t.api_single_mrays_s, t.single_ratio,
               t.api_single_exact_mrays_s, t.single_exact_ratio, 100 * t.hit_fraction);
}

// the batch kernels compared on the coherent fans and the random rays, one thread (the kAuto choice)
nlohmann::json KernelRates(const render::RayScene& rs, const std::vector<render::Ray>& fans,
                           const std::vector<render::Ray>& random, const std::string& only_workload, int repeats) {
  nlohmann::json kernels;
  for (const auto& [kname, k] :
       {std::pair{"single", BatchKernel::kSingle}, std::pair{"stream_coherent", BatchKernel::kStream},
        std::pair{"packet16", BatchKernel::kPacket16}})
    if (only_workload.empty() || only_workload == "coherent_fans")
      kernels[kname] = MeasureKernel(rs, fans, k, true, 1, repeats);
  for (const auto& [kname, k] :
       {std::pair{"random_single", BatchKernel::kSingle}, std::pair{"random_stream", BatchKernel::kStream},
        std::pair{"random_packet16", BatchKernel::kPacket16}})
    if (only_workload.empty() || only_workload == "random")
      kernels[kname] = MeasureKernel(rs, random, k, false, 1, repeats);
  return kernels;
}

// one world: generation, BVH build, both workloads on 1 and 2 threads, the kernels
nlohmann::json BenchWorld(const std::string& name, const RaysOptions& o, int repeats, Worst* worst) {
  const bool verbose = !o.json;
  scenes::WorldConfig config = scenes::BuiltinWorld(name);
  if (o.quick && name == "seabed_1km2") config.objects[0].seabed->resolution_m = 2.0;
  nlohmann::json w;
  w["world"] = name;
  auto t0 = Clock::now();
  scenes::Scene scene = scenes::BuildWorld(config, 1, "", nullptr);
  w["generate_s"] = Seconds(t0);
  w["triangles"] = scenes::TriangleCount(scene);
  // the rays need the bounds: make them before the scene moves into the BVH
  const std::vector<render::Ray> fans = MakeFanRays(scene, o.quick ? 2 : 10, 512, 114);
  const std::vector<render::Ray> random = MakeRandomRays(scene, o.quick ? 100000 : 500000, 7);
  t0 = Clock::now();
  auto rs = render::RayScene::Build(std::move(scene));
  w["build_s"] = Seconds(t0);
  w["peak_rss_gb"] = PeakRssGb();
  if (verbose)
    std::fprintf(stderr, "%s: %zu triangles, generate %.1f s, BVH %.1f s, peak RSS %.2f GB\n", name.c_str(),
                 rs->triangle_count(), w["generate_s"].get<double>(), w["build_s"].get<double>(), PeakRssGb());
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& [kind, rays, coherent] :
       {std::tuple{"coherent_fans", &fans, true}, std::tuple{"random", &random, false}}) {
    if (!o.only_workload.empty() && o.only_workload != kind) continue;
    for (int threads : {1, 2}) {
      const RayThroughput t = MeasureRays(*rs, *rays, coherent, threads, repeats);
      nlohmann::json c = ToJson(t);
      c["workload"] = kind;
      cases.push_back(c);
      worst->Take(t, name + "/" + kind + "/", threads);
      if (verbose) PrintCase(kind, threads, t);
    }
  }
  const nlohmann::json kernels = KernelRates(*rs, fans, random, o.only_workload, repeats);
  if (verbose) std::fprintf(stderr, "  kernels (Mrays/s, 1 thread): %s\n", kernels.dump().c_str());
  w["kernel_mrays_s_1t"] = kernels;
  w["cases"] = cases;
  return w;
}

// the ray benchmark over the 1 km² seabed and the harbour
nlohmann::json BenchRays(const RaysOptions& o) {
  nlohmann::json out;
  out["benchmark"] = "rays";
  Worst worst;
  nlohmann::json worlds = nlohmann::json::array();
  const int repeats = o.quick ? 1 : 5;
  for (const std::string& name : {std::string("seabed_1km2"), std::string("harbour")}) {
    if (!o.only_world.empty() && name != o.only_world) continue;
    worlds.push_back(BenchWorld(name, o, repeats, &worst));
  }
  out["worlds"] = worlds;
  out["repetitions"] = repeats;
  out["statistic"] =
      "median over the repetitions of thread-CPU-time rates and of per-repetition API/raw ratios; timing paired "
      "ping by ping (each ping of 58368 rays warmed up, then traced by the six paths back to back in a rotated "
      "order)";
  out["api_over_raw_ratio"] = worst.ratio;
  out["api_over_raw_worst_case"] = worst.where;
  out["api_over_raw_compares"] =
      "like for like: IntersectBatch / IntersectFloat with HitPrecision::kFloat (Embree's float t, no double "
      "refinement) against the same raw Embree call on the same rays; the API side also writes the full Hit "
      "(point, unit normal, material)";
  out["exact_api_over_raw_ratio"] = worst.exact;
  out["exact_api_over_raw_worst_case"] = worst.exact_where;
  out["exact_api_over_raw_compares"] =
      "the default HitPrecision::kExact (every distance refined in double against the hit triangle's plane) "
      "against the same raw Embree call on the same rays";
  out["goal_api_over_raw_ratio"] = 1.1;
  return out;
}

}  // namespace

void RegisterRaysBench(CLI::App& app, BenchContext& ctx) {
  auto o = std::make_shared<RaysOptions>();
  CLI::App* rays = app.add_subcommand("rays", "Ray throughput on the 1 km² seabed and the harbour, API vs raw Embree");
  rays->add_flag("--json", o->json, "Print one JSON object to stdout");
  rays->add_flag("--quick", o->quick, "A 2 m seabed and fewer rays (a smoke test, not the reported figures)");
  rays->add_option("--world", o->only_world, "Only this world (seabed_1km2 or harbour)");
  rays->add_option("--workload", o->only_workload, "Only this workload (coherent_fans or random)");
  rays->callback([o, &ctx] {
    const nlohmann::json r = BenchRays(*o);
    if (o->json)
      std::printf("%s\n", r.dump().c_str());
    else
      std::printf(
          "api_over_raw_ratio %.3f (kFloat, like for like; worst: %s; goal <= 1.1)\n"
          "exact_api_over_raw_ratio %.3f (kExact, the default; worst: %s)\n",
          r["api_over_raw_ratio"].get<double>(), r["api_over_raw_worst_case"].get<std::string>().c_str(),
          r["exact_api_over_raw_ratio"].get<double>(), r["exact_api_over_raw_worst_case"].get<std::string>().c_str());
    if (r["api_over_raw_ratio"].get<double>() > 1.1) ctx.exit_code = 1;
  });
}

}  // namespace seatwin::bench
