// The map metrics of `seatwin eval` on a finished run's two maps (est/dr_map.ply, est/slam_map.ply):
// EvaluateConsistency against EvaluateConsistencyFast, and the reference map-to-truth loop against
// MapToTruthDistances, each timed in this run and compared field by field / point by point.
// Run: ./bench/eval_maps RUN_DIR [--threads N] [--repeat R] [--skip-reference] [--skip-distances]
// (RUN_DIR e.g. /tmp/pkfull from `seatwin run scenarios/reference/pockmarks_survey.yaml --out /tmp/pkfull`).
// Prints one line per measurement and a JSON object last; exit 1 when anything differs.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "eval/consistency.h"
#include "eval/map_distance.h"
#include "render/ray_scene.h"
#include "scenarios/run_eval.h"
#include "scenarios/scenario.h"
#include "scenes/world_config.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU time of the process (all threads), s: on a shared machine the steadier figure
double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// the process's peak resident set (VmHWM), MB; reset between measurements through clear_refs
double PeakRssMb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
  }
  return 0.0;
}
void ResetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// the reference map-to-truth search (the loop EvaluateEstimates ran before MapToTruthDistances), one thread
std::vector<double> ReferenceDistances(const seatwin::render::RayScene& scene,
                                       const std::vector<Eigen::Vector3d>& p_W) {
  std::vector<double> dist(p_W.size(), 50.0);
  for (std::size_t i = 0; i < p_W.size(); ++i) {
    seatwin::render::ClosestPoint cp = scene.Closest(p_W[i], 0.5);
    if (!cp.valid) cp = scene.Closest(p_W[i], 50.0);
    if (cp.valid) dist[i] = cp.distance_m;
  }
  return dist;
}

bool Same(const seatwin::eval::ConsistencyMetrics& a, const seatwin::eval::ConsistencyMetrics& b) {
  return a.cbee_rms_m == b.cbee_rms_m && a.cbee_cells == b.cbee_cells && a.cells_3d == b.cells_3d &&
         a.grid_std_mean_m == b.grid_std_mean_m;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace seatwin;
  std::string run_dir = "/tmp/pkfull";
  int threads = 2, repeat = 3;
  bool reference = true, distances = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--skip-reference")
      reference = false;
    else if (a == "--skip-distances")
      distances = false;
    else if (a.rfind("--benchmark", 0) == 0)
      continue;  // Google Benchmark flags (tools/run-benchmarks.sh)
    else
      run_dir = a;
  }
  // the maps come from a full run: without one there is nothing to time (make bench runs every bench/ exe)
  if (!std::filesystem::is_directory(std::filesystem::path(run_dir) / "est")) {
    std::printf(
        "eval_maps: no run directory at %s (make one with `seatwin run "
        "scenarios/reference/pockmarks_survey.yaml --out %s --threads 2`); skipped\n",
        run_dir.c_str(), run_dir.c_str());
    return 0;
  }
  // the maps and the true surface, as `seatwin eval` loads them
  auto t0 = Clock::now();
  const scenarios::EstimatorOutputs est = scenarios::LoadEstimates(run_dir);
  const double load_s = Seconds(t0);
  const scenarios::Scenario scenario = scenarios::LoadScenarioFile(std::filesystem::path(run_dir) /
                                                                   "scenario.resolved.yaml");
  const scenes::Scene scene = scenes::BuildWorld(scenario.world, scenario.random_seed, "", nullptr);
  const std::unique_ptr<render::RayScene> rays = render::RayScene::Build(scene);
  const bool bathymetric = !(scenario.sensors.mbes && scenario.sensors.mbes->model.pan_tilt.enabled);
  eval::ConsistencyOptions options;
  options.compute_cbee = bathymetric;
  std::printf("run %s: maps loaded in %.2f s, threads %d, repeat %d (medians)\n", run_dir.c_str(), load_s, threads,
              repeat);
  bool all_same = true;
  std::string json = "{\"run_dir\": \"" + run_dir + "\", \"threads\": " + std::to_string(threads);
  for (const auto& [name, map] : {std::pair{"dr", &est.dr_map}, std::pair{"slam", &est.slam_map}}) {
    if (map->p_W.empty()) continue;
    // consistency: reference once (it is slow), fast at 1 and `threads` threads
    eval::ConsistencyMetrics ref{};
    double ref_s = 0, ref_mb = 0, ref_cpu = 0;
    if (reference) {
      ResetPeakRss();
      const double base_mb = PeakRssMb();
      t0 = Clock::now();
      const double c0 = CpuSeconds();
      ref = eval::EvaluateConsistency(*map, options);
      ref_s = Seconds(t0), ref_cpu = CpuSeconds() - c0;
      ref_mb = PeakRssMb() - base_mb;
    }
    std::vector<double> fast1, fastn, fast1_cpu;
    double fast_mb = 0;
    eval::ConsistencyMetrics fast{};
    for (int r = 0; r < repeat; ++r) {
      ResetPeakRss();
      const double base_mb = PeakRssMb();
      t0 = Clock::now();
      const double c0 = CpuSeconds();
      fast = eval::EvaluateConsistencyFast(*map, options, 1);
      fast1.push_back(Seconds(t0)), fast1_cpu.push_back(CpuSeconds() - c0);
      fast_mb = std::max(fast_mb, PeakRssMb() - base_mb);
      if (reference && !Same(fast, ref)) all_same = false;
      t0 = Clock::now();
      fast = eval::EvaluateConsistencyFast(*map, options, threads);
      fastn.push_back(Seconds(t0));
      if (reference && !Same(fast, ref)) all_same = false;
    }
    std::printf(
        "%s map, %zu points: consistency reference %.3f s wall %.3f s cpu (+%.0f MB peak), fast %.3f s wall %.3f s cpu"
        " at 1 thread (+%.0f MB), %.3f s wall at %d; cbee %.17g cells %d cells_3d %d grid_std %.17g; identical: %s\n",
        name, map->p_W.size(), ref_s, ref_cpu, ref_mb, Median(fast1), Median(fast1_cpu), fast_mb, Median(fastn),
        threads, fast.cbee_rms_m, fast.cbee_cells, fast.cells_3d, fast.grid_std_mean_m,
        reference ? (Same(fast, ref) ? "yes" : "NO") : "not checked");
    // map to truth: the two fixed radii against the neighbour radius, at 1 and `threads` threads
    std::vector<double> two1, nb1, nbn, two1_cpu, nb1_cpu;
    bool same_d = true;
    for (int r = 0; r < (distances ? repeat : 0); ++r) {
      t0 = Clock::now();
      double c0 = CpuSeconds();
      const std::vector<double> a = ReferenceDistances(*rays, map->p_W);
      two1.push_back(Seconds(t0)), two1_cpu.push_back(CpuSeconds() - c0);
      t0 = Clock::now();
      c0 = CpuSeconds();
      const std::vector<double> b = eval::MapToTruthDistances(*rays, map->p_W, 1);
      nb1.push_back(Seconds(t0)), nb1_cpu.push_back(CpuSeconds() - c0);
      t0 = Clock::now();
      const std::vector<double> d = eval::MapToTruthDistances(*rays, map->p_W, threads);
      nbn.push_back(Seconds(t0));
      same_d = same_d && a == b && a == d;
    }
    all_same = all_same && same_d;
    if (!distances) two1 = nb1 = nbn = two1_cpu = nb1_cpu = {0.0};
    std::printf(
        "%s map: map-to-truth reference loop %.3f s wall %.3f s cpu at 1 thread; MapToTruthDistances"
        " %.3f s wall %.3f s cpu at 1 thread, %.3f s wall at %d; identical: %s\n",
        name, Median(two1), Median(two1_cpu), Median(nb1), Median(nb1_cpu), Median(nbn), threads,
        same_d ? "yes" : "NO");
    char buf[1024];
    std::snprintf(
        buf, sizeof buf,
        ", \"%s\": {\"points\": %zu, \"consistency_reference_s\": %.4f, \"consistency_reference_peak_mb\": %.1f, "
        "\"consistency_reference_cpu_s\": %.4f, \"consistency_fast_1t_s\": %.4f, \"consistency_fast_1t_cpu_s\": %.4f, "
        "\"consistency_fast_nt_s\": %.4f, \"consistency_fast_peak_mb\": %.1f, "
        "\"map_to_truth_reference_1t_s\": %.4f, \"map_to_truth_reference_1t_cpu_s\": %.4f, "
        "\"map_to_truth_fast_1t_s\": %.4f, "
        "\"map_to_truth_fast_1t_cpu_s\": %.4f, \"map_to_truth_fast_nt_s\": %.4f}",
        name, map->p_W.size(), ref_s, ref_mb, ref_cpu, Median(fast1), Median(fast1_cpu), Median(fastn), fast_mb,
        Median(two1), Median(two1_cpu), Median(nb1), Median(nb1_cpu), Median(nbn));
    json += buf;
  }
  json += std::string(", \"identical\": ") + (all_same ? "true" : "false") + "}";
  std::printf("%s\n", json.c_str());
  return all_same ? 0 : 1;
}
