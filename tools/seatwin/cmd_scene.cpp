// Commands of the scene family (registered from main.cpp):
//   seatwin scene list
//   seatwin scene export NAME|SCENARIO.yaml|FILE.glb --out FILE.glb [--seed N]
//   seatwin scene preview NAME|SCENARIO.yaml|FILE.glb --out FILE.png [--exr FILE.exr] [--width W] [--height H]
//   seatwin bench rays [--json] [--quick]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/image_io.h"
#include "render/preview.h"
#include "render/ray_bench.h"
#include "render/ray_scene.h"
#include "scenarios/scenario.h"
#include "scenes/gltf_io.h"
#include "scenes/scene_utils.h"
#include "scenes/world_config.h"
#include "sim/diagnostics.h"
#include "sim/error.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// NAME of a built-in world, a SCENARIO.yaml (its world: section, its random_seed, glTF paths relative to
// the file), or a .glb/.gltf file
scenes::Scene LoadWorld(const std::string& name_or_file, std::uint64_t seed, sim::Diagnostics* diagnostics) {
  if (name_or_file.ends_with(".yaml") || name_or_file.ends_with(".yml")) {
    const scenarios::Scenario scenario = scenarios::LoadScenarioFile(name_or_file);
    return scenes::BuildWorld(scenario.world, scenario.random_seed, scenarios::ScenarioBaseDir(name_or_file).string(),
                              diagnostics);
  }
  if (name_or_file.ends_with(".glb") || name_or_file.ends_with(".gltf")) return scenes::ImportGltf(name_or_file, diagnostics);
  return scenes::BuildWorld(scenes::BuiltinWorld(name_or_file), seed, "", diagnostics);
}

// peak resident set of this process (VmHWM), GB; 0 when unknown
double PeakRssGb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);
  return 0.0;
}

void PrintWarnings(const sim::Diagnostics& d) {
  for (const auto& [kind, count] : d.Counts()) std::fprintf(stderr, "warning: %s ×%lld\n", kind.c_str(), static_cast<long long>(count));
}

nlohmann::json ToJson(const render::RayThroughput& t) {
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

// the ray benchmark over the 1 km² seabed and the harbour
nlohmann::json BenchRays(bool quick, bool verbose, const std::string& only_world, const std::string& only_workload) {
  nlohmann::json out;
  out["benchmark"] = "rays";
  double worst = 0.0, worst_exact = 0.0;
  std::string worst_case, worst_exact_case;
  nlohmann::json worlds = nlohmann::json::array();
  const int repeats = quick ? 1 : 5;
  for (const std::string& name : {std::string("seabed_1km2"), std::string("harbour")}) {
    if (!only_world.empty() && name != only_world) continue;
    scenes::WorldConfig config = scenes::BuiltinWorld(name);
    if (quick && name == "seabed_1km2") config.objects[0].seabed->resolution_m = 2.0;
    nlohmann::json w;
    w["world"] = name;
    auto t0 = Clock::now();
    scenes::Scene scene = scenes::BuildWorld(config, 1, "", nullptr);
    w["generate_s"] = Seconds(t0);
    w["triangles"] = scenes::TriangleCount(scene);
    // the rays need the bounds: make them before the scene moves into the BVH
    const std::vector<render::Ray> fans = render::MakeFanRays(scene, quick ? 2 : 10, 512, 114);
    const std::vector<render::Ray> random = render::MakeRandomRays(scene, quick ? 100000 : 500000, 7);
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
      if (!only_workload.empty() && only_workload != kind) continue;
      for (int threads : {1, 2}) {
        const render::RayThroughput t = render::MeasureRays(*rs, *rays, coherent, threads, repeats);
        nlohmann::json c = ToJson(t);
        c["workload"] = kind;
        cases.push_back(c);
        const std::string where = name + "/" + kind + "/";
        const std::string th = "/" + std::to_string(threads) + "t";
        for (const auto& [ratio, label] : {std::pair{t.batch_ratio, "batch"}, std::pair{t.single_ratio, "single"}})
          if (ratio > worst) {
            worst = ratio;
            worst_case = where + label + th;
          }
        for (const auto& [ratio, label] :
             {std::pair{t.batch_exact_ratio, "batch"}, std::pair{t.single_exact_ratio, "single"}})
          if (ratio > worst_exact) {
            worst_exact = ratio;
            worst_exact_case = where + label + th;
          }
        if (verbose)
          std::fprintf(stderr,
                       "  %-13s %dt: batch raw %.2f API %.2f (x%.3f) exact %.2f (x%.3f) | single raw %.2f API %.2f "
                       "(x%.3f) exact %.2f (x%.3f) Mrays/s; hits %.0f%%\n",
                       kind, threads, t.raw_batch_mrays_s, t.api_batch_mrays_s, t.batch_ratio,
                       t.api_batch_exact_mrays_s, t.batch_exact_ratio, t.raw_single_mrays_s, t.api_single_mrays_s,
                       t.single_ratio, t.api_single_exact_mrays_s, t.single_exact_ratio, 100 * t.hit_fraction);
      }
    }
    // the batch kernels compared on the coherent fans, one thread (the kAuto choice)
    nlohmann::json kernels;
    for (const auto& [kname, k] : {std::pair{"single", render::BatchKernel::kSingle},
                                   std::pair{"stream_coherent", render::BatchKernel::kStream},
                                   std::pair{"packet16", render::BatchKernel::kPacket16}})
      if (only_workload.empty() || only_workload == "coherent_fans")
        kernels[kname] = render::MeasureKernel(*rs, fans, k, true, 1, repeats);
    for (const auto& [kname, k] : {std::pair{"random_single", render::BatchKernel::kSingle},
                                   std::pair{"random_stream", render::BatchKernel::kStream},
                                   std::pair{"random_packet16", render::BatchKernel::kPacket16}})
      if (only_workload.empty() || only_workload == "random")
        kernels[kname] = render::MeasureKernel(*rs, random, k, false, 1, repeats);
    if (verbose) std::fprintf(stderr, "  kernels (Mrays/s, 1 thread): %s\n", kernels.dump().c_str());
    w["kernel_mrays_s_1t"] = kernels;
    w["cases"] = cases;
    worlds.push_back(w);
  }
  out["worlds"] = worlds;
  out["repetitions"] = repeats;
  out["statistic"] =
      "median over the repetitions of thread-CPU-time rates and of per-repetition API/raw ratios; timing paired "
      "ping by ping (each ping of 58368 rays warmed up, then traced by the six paths back to back in a rotated "
      "order)";
  out["api_over_raw_ratio"] = worst;
  out["api_over_raw_worst_case"] = worst_case;
  out["api_over_raw_compares"] =
      "like for like: IntersectBatch / IntersectFloat with HitPrecision::kFloat (Embree's float t, no double "
      "refinement) against the same raw Embree call on the same rays; the API side also writes the full Hit "
      "(point, unit normal, material)";
  out["exact_api_over_raw_ratio"] = worst_exact;
  out["exact_api_over_raw_worst_case"] = worst_exact_case;
  out["exact_api_over_raw_compares"] =
      "the default HitPrecision::kExact (every distance refined in double against the hit triangle's plane) "
      "against the same raw Embree call on the same rays";
  out["goal_api_over_raw_ratio"] = 1.1;
  return out;
}

}  // namespace

void RegisterSceneCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx) {
  CLI::App* scene = app.add_subcommand("scene", "Built-in worlds: list, export to glTF, preview images");
  scene->require_subcommand(1);

  // list
  CLI::App* list = scene->add_subcommand("list", "List the built-in worlds");
  list->callback([] {
    for (const std::string& n : scenes::BuiltinWorldNames()) std::printf("%s\n", n.c_str());
  });

  // export
  auto export_name = std::make_shared<std::string>();
  auto export_out = std::make_shared<std::string>();
  auto export_seed = std::make_shared<std::uint64_t>(1);
  CLI::App* exp = scene->add_subcommand("export", "Write a world as a binary glTF (.glb)");
  exp->add_option("name", *export_name, "Built-in world name, SCENARIO.yaml (its world: and random_seed), or a .glb/.gltf")->required();
  exp->add_option("--out", *export_out, "Output .glb file")->required();
  exp->add_option("--seed", *export_seed, "Generator seed (built-in worlds)");
  exp->callback([export_name, export_out, export_seed] {
    sim::Diagnostics diagnostics;
    const scenes::Scene s = LoadWorld(*export_name, *export_seed, &diagnostics);
    scenes::ExportGlb(s, *export_out);
    std::printf("%s: %zu objects, %zu triangles -> %s\n", export_name->c_str(), s.objects.size(),
                scenes::TriangleCount(s), export_out->c_str());
    PrintWarnings(diagnostics);
  });

  // preview
  struct PreviewArgs {
    std::string name, out, exr, focus;
    int width = 480, height = 320;
    std::uint64_t seed = 1;
  };
  auto pa = std::make_shared<PreviewArgs>();
  CLI::App* prev = scene->add_subcommand("preview", "Render a world with a pinhole camera in air");
  prev->add_option("name", pa->name, "Built-in world name, SCENARIO.yaml (its world: and random_seed), or a .glb/.gltf")->required();
  prev->add_option("--out", pa->out, "Shaded image (.png, .jpg, …)")->required();
  prev->add_option("--exr", pa->exr, "Also write depth/normal/object-id layers to this OpenEXR file");
  prev->add_option("--width", pa->width, "Image width, pixels")->check(CLI::Range(8, 8192));
  prev->add_option("--height", pa->height, "Image height, pixels")->check(CLI::Range(8, 8192));
  prev->add_option("--seed", pa->seed, "Generator seed (built-in worlds)");
  prev->add_option("--focus", pa->focus,
                   "Frame only the objects whose name contains this text (default for 'tank': the test objects)");
  prev->callback([pa] {
    sim::Diagnostics diagnostics;
    scenes::Scene s = LoadWorld(pa->name, pa->seed, &diagnostics);
    // the objects to frame: --focus, or the tank's test objects (its walls would hide them)
    std::vector<int> focus;
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const std::string& n = s.objects[i].name;
      const bool pick = !pa->focus.empty() ? n.find(pa->focus) != std::string::npos
                                           : pa->name == "tank" && !n.ends_with("/floor") && !n.ends_with("/walls");
      if (pick) focus.push_back(static_cast<int>(i));
    }
    if (!pa->focus.empty() && focus.empty())
      throw sim::InputError(sim::FileLocation{}, "--focus", "a text contained in an object name", "'" + pa->focus + "'");
    // the harbour is seen from the water (north-east), the rest from the south-west
    const double azimuth_deg = pa->name == "harbour" ? 45.0 : 225.0;
    const render::PreviewCamera cam = render::FramingCamera(s, pa->width, pa->height, 60.0, focus, azimuth_deg);
    auto rs = render::RayScene::Build(std::move(s));
    const render::PreviewImage img = render::RenderPreview(*rs, cam);
    render::WritePreviewRgb(pa->out, img);
    if (!pa->exr.empty()) render::WritePreviewExr(pa->exr, img);
    std::printf("%s: %zu triangles -> %s%s%s\n", pa->name.c_str(), rs->triangle_count(), pa->out.c_str(),
                pa->exr.empty() ? "" : ", ", pa->exr.c_str());
    PrintWarnings(diagnostics);
  });

  // bench rays
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  auto only_world = std::make_shared<std::string>();
  auto only_workload = std::make_shared<std::string>();
  CLI::App* rays = bench.add_subcommand("rays", "Ray throughput on the 1 km² seabed and the harbour, API vs raw Embree");
  rays->add_flag("--json", *json, "Print one JSON object to stdout");
  rays->add_flag("--quick", *quick, "A 2 m seabed and fewer rays (a smoke test, not the reported figures)");
  rays->add_option("--world", *only_world, "Only this world (seabed_1km2 or harbour)");
  rays->add_option("--workload", *only_workload, "Only this workload (coherent_fans or random)");
  rays->callback([json, quick, only_world, only_workload, &ctx] {
    const nlohmann::json r = BenchRays(*quick, !*json, *only_world, *only_workload);
    if (*json)
      std::printf("%s\n", r.dump().c_str());
    else
      std::printf("api_over_raw_ratio %.3f (kFloat, like for like; worst: %s; goal <= 1.1)\n"
                  "exact_api_over_raw_ratio %.3f (kExact, the default; worst: %s)\n",
                  r["api_over_raw_ratio"].get<double>(), r["api_over_raw_worst_case"].get<std::string>().c_str(),
                  r["exact_api_over_raw_ratio"].get<double>(),
                  r["exact_api_over_raw_worst_case"].get<std::string>().c_str());
    if (r["api_over_raw_ratio"].get<double>() > 1.1) ctx.exit_code = 1;
  });
}

}  // namespace seatwin::tools
