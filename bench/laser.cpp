// seatwin-bench laser [--json] [--quick]: the laser scanner's triangulation models (ray, cone, plane) on
// the same detected pixels, a full-resolution scan on 2 threads, forward projection (Halley against
// Gauss–Newton) and image formation on an Embree wall.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench/benches.h"
#include "bench/timing.h"
#include "render/ray_scene.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_scan.h"

namespace seatwin::bench {
namespace {

using namespace seatwin::sensors::laser;

// a 10 m × 10 m wall at z = z_m in front of the scanner (C = W)
scenes::Scene WallScene(double z_m) {
  scenes::Scene s;
  scenes::SceneObject wall;
  wall.name = "tank_wall";
  const float z = static_cast<float>(z_m);
  wall.mesh.vertices = {{-5.f, -5.f, z}, {5.f, -5.f, z}, {5.f, 5.f, z}, {-5.f, 5.f, z}};
  wall.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  s.objects.push_back(wall);
  return s;
}

struct LitPixel {
  int sheet = 0;
  Eigen::Vector2d uv;
  Eigen::Vector3d truth;
};

// what every part measures on: the scanner, its calibrated steps, the stripe pixels on the wall and
// their camera water rays
struct LaserBenchSetup {
  LaserScannerConfig config;
  LaserScannerOptics o = BuildOptics(config);
  double wall_z = 1.0;
  int steps = 64;
  std::vector<StepSheet> sheets;
  std::vector<LitPixel> pixels;
  std::vector<Ray3> rays;
};

// calibration of the per-step cones and planes (not part of the triangulation timings); the detected
// pixels: the stripe of each step on the wall, ~1 px apart along the stripe. @return calibration s/step
double Setup(bool quick, LaserBenchSetup* s) {
  s->steps = quick ? 16 : 64;
  const LaserScannerConfig& config = s->config;
  const SheetSampling sampling{.rays = config.triangulation.fit_rays,
                               .points_per_ray = config.triangulation.fit_points_per_ray,
                               .first_m = config.triangulation.fit_first_m,
                               .spacing_m = config.triangulation.fit_spacing_m};
  const double c0 = ThreadCpuSeconds();
  for (int k = 0; k < s->steps; ++k)
    s->sheets.push_back(CalibrateStep(s->o.projector, -1300.0 + 2600.0 * k / (s->steps - 1), sampling));
  const double calib_s = (ThreadCpuSeconds() - c0) / s->steps;
  const LaserProjector& pj = s->o.projector;
  for (int k = 0; k < s->steps; ++k) {
    const int n = 1400;
    for (int i = 0; i < n; ++i) {
      const double a = pj.alpha_begin_rad() + (pj.alpha_end_rad() - pj.alpha_begin_rad()) * (i + 0.5) / n;
      const LaserRay r = pj.Trace(a, s->sheets[k].mirror);
      double t = 0.0;
      if (!r.valid || !IntersectPlane(r.water, {Eigen::Vector3d::UnitZ(), s->wall_z}, &t)) continue;
      const Eigen::Vector3d p = r.water.At(t);
      const CameraProjection pr = s->o.camera.Project(p);
      if (pr.in_image) s->pixels.push_back({k, pr.uv_px, p});
    }
  }
  s->rays.resize(s->pixels.size());
  return calib_s;
}

// the three triangulation models on the same rays (least thread CPU time), and their differences.
// @return the thread CPU seconds per pixel of the ray model with its camera ray
double TimeTriangulation(LaserBenchSetup& s, nlohmann::json* j) {
  const size_t P = s.pixels.size();
  const double camray_s = MinThreadCpu(3, [&] {
    for (size_t i = 0; i < P; ++i) s.rays[i] = s.o.camera.PixelToWaterRay(s.pixels[i].uv).water;
  });
  std::vector<Triangulation> tr_ray(P), tr_cone(P), tr_plane(P);
  long evals = 0;
  const double ray_s = MinThreadCpu(3, [&] {
    evals = 0;
    for (size_t i = 0; i < P; ++i) {
      tr_ray[i] = TriangulateRayModel(s.o.projector, s.sheets[s.pixels[i].sheet].mirror, s.rays[i], 1e-9);
      evals += tr_ray[i].evaluations;
    }
  });
  const double cone_s = MinThreadCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_cone[i] = TriangulateCone(s.sheets[s.pixels[i].sheet], s.rays[i]);
  });
  const double plane_s = MinThreadCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_plane[i] = TriangulatePlane(s.sheets[s.pixels[i].sheet], s.rays[i]);
  });
  double cone_diff = 0.0, plane_diff = 0.0, ray_truth = 0.0, cone_truth_max = 0.0;
  size_t valid = 0;
  for (size_t i = 0; i < P; ++i) {
    if (!tr_ray[i].valid || !tr_cone[i].valid || !tr_plane[i].valid) continue;
    ++valid;
    cone_diff += (tr_cone[i].p_C - tr_ray[i].p_C).norm();
    plane_diff += (tr_plane[i].p_C - tr_ray[i].p_C).norm();
    ray_truth = std::max(ray_truth, (tr_ray[i].p_C - s.pixels[i].truth).norm());
    cone_truth_max = std::max(cone_truth_max, (tr_cone[i].p_C - s.pixels[i].truth).norm());
  }
  nlohmann::json& r = *j;
  r["pixels"] = P;
  r["valid_pixels"] = valid;
  r["ray_points_per_s"] = P / ray_s;
  r["cone_points_per_s"] = P / cone_s;
  r["plane_points_per_s"] = P / plane_s;
  r["camera_ray_points_per_s"] = P / camray_s;
  r["cone_over_ray_speedup"] = ray_s / cone_s;
  r["plane_over_ray_speedup"] = ray_s / plane_s;
  r["ray_mean_laser_traces"] = static_cast<double>(evals) / P;
  r["cone_mean_diff_mm"] = cone_diff / valid * 1e3;
  r["plane_mean_diff_mm"] = plane_diff / valid * 1e3;
  r["ray_worst_vs_truth_mm"] = ray_truth * 1e3;
  r["cone_worst_vs_truth_mm"] = cone_truth_max * 1e3;
  return (ray_s + camray_s) / P;
}

// a full-resolution scan (~5 M pixels): pixel → water ray → cone on 2 threads, each on a contiguous half
// (cycling through the detected pixels); the least wall time of 3 repeats and its per-thread CPU time
void TimeFullScan(const LaserBenchSetup& s, bool quick, double ray_model_s_per_pixel, nlohmann::json* j) {
  const size_t P = s.pixels.size();
  const size_t full = quick ? 500000 : 4096ull * 1200ull;
  std::vector<double> sink(2, 0.0), cpu(2, 0.0);
  double full_s = 1e300, full_cpu_s = 0.0, full_cpu_total_s = 0.0;
  for (int rep = 0; rep < (quick ? 1 : 3); ++rep) {
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int th = 0; th < 2; ++th)
      pool.emplace_back([&, th]() {
        double acc = 0.0;
        const double c0 = ThreadCpuSeconds();
        const size_t begin = full * th / 2, end = full * (th + 1) / 2;
        size_t k = begin % P;
        for (size_t i = begin; i < end; ++i) {
          const LitPixel& px = s.pixels[k];
          if (++k == P) k = 0;
          const CameraRay cr = s.o.camera.PixelToWaterRay(px.uv);
          const Triangulation t = TriangulateCone(s.sheets[px.sheet], cr.water);
          acc += t.p_C.z();
        }
        cpu[th] = ThreadCpuSeconds() - c0;
        sink[th] = acc;
      });
    for (auto& t : pool) t.join();
    const double wall = Seconds(t0);
    if (wall < full_s) {
      full_s = wall;
      full_cpu_s = std::max(cpu[0], cpu[1]);
      full_cpu_total_s = cpu[0] + cpu[1];
    }
  }
  nlohmann::json& r = *j;
  r["full_scan_pixels"] = full;
  r["full_scan_cone_s_2t"] = full_s;
  r["full_scan_cone_s_2t_is"] =
      "wall-clock seconds, least of 3 repeats, 2 threads (inflated when other processes share the 2 cores: see "
      "load_average_1min)";
  r["full_scan_cone_thread_cpu_s"] = full_cpu_s;
  r["full_scan_cone_thread_cpu_s_is"] =
      "CPU seconds of the slower thread in that repeat: the wall time on 2 free cores";
  r["full_scan_cone_cpu_total_s"] = full_cpu_total_s;
  r["load_average_1min"] = LoadAverage();
  r["timing"] =
      "single-thread figures: least thread CPU time of 3-10 repeats; full scan: wall time and per-thread CPU time";
  r["full_scan_ray_s_2t_estimate"] = full * ray_model_s_per_pixel / 2.0;
}

// forward projection: Halley on the Snell invariant vs Gauss–Newton with numeric Jacobians, and the port
// solve alone (without the pinhole), the part the two methods differ in
void TimeForwardProjection(const LaserBenchSetup& s, bool quick, nlohmann::json* j) {
  const size_t F = std::min<size_t>(s.pixels.size(), quick ? 20000 : 100000);
  int halley_max_it = 0;
  long halley_it = 0, gn_it = 0;
  double rt_max_px = 0.0, gn_vs_halley_px = 0.0;
  std::vector<Eigen::Vector2d> uv_h(F), uv_g(F);
  const double halley_s = MinThreadCpu(3, [&] {
    halley_it = 0;
    for (size_t i = 0; i < F; ++i) {
      const CameraProjection pr = s.o.camera.Project(s.pixels[i].truth);
      uv_h[i] = pr.uv_px;
      halley_max_it = std::max(halley_max_it, pr.iterations);
      halley_it += pr.iterations;
    }
  });
  const double gn_s = MinThreadCpu(3, [&] {
    gn_it = 0;
    for (size_t i = 0; i < F; ++i) {
      const CameraProjection pr = s.o.camera.ProjectGaussNewton(s.pixels[i].truth);
      uv_g[i] = pr.uv_px;
      gn_it += pr.iterations;
    }
  });
  double sink_port = 0.0;
  const FlatPort& port = s.o.camera.port();
  const double port_halley_s = MinThreadCpu(3, [&] {
    for (size_t i = 0; i < F; ++i)
      sink_port += port.ProjectInward(Eigen::Vector3d::Zero(), s.pixels[i].truth).invariant;
  });
  const double port_gn_s = MinThreadCpu(3, [&] {
    for (size_t i = 0; i < F; ++i)
      sink_port += port.ProjectInwardGaussNewton(Eigen::Vector3d::Zero(), s.pixels[i].truth).invariant;
  });
  for (size_t i = 0; i < F; ++i) {
    // pixel → water ray → point on the wall → pixel
    double t = 0.0;
    if (IntersectPlane(s.rays[i], {Eigen::Vector3d::UnitZ(), s.wall_z}, &t))
      rt_max_px = std::max(rt_max_px, (s.o.camera.Project(s.rays[i].At(t)).uv_px - s.pixels[i].uv).norm());
    gn_vs_halley_px = std::max(gn_vs_halley_px, (uv_g[i] - uv_h[i]).norm());
  }
  nlohmann::json& r = *j;
  r["fwdproj_speedup_vs_gn"] = gn_s / halley_s;
  r["fwdproj_port_only_speedup_vs_gn"] = port_gn_s / port_halley_s;
  r["fwdproj_halley_max_iterations"] = halley_max_it;
  r["fwdproj_halley_mean_iterations"] = static_cast<double>(halley_it) / F;
  r["fwdproj_gn_mean_iterations"] = static_cast<double>(gn_it) / F;
  r["fwdproj_roundtrip_max_px"] = rt_max_px;
  r["fwdproj_gn_vs_halley_max_px"] = gn_vs_halley_px;
  r["fwdproj_points_per_s"] = F / halley_s;
}

// image formation on the Embree wall: wall and process CPU time per line
void TimeImageFormation(const LaserBenchSetup& s, bool quick, nlohmann::json* j) {
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(WallScene(s.wall_z));
  const int lines = quick ? 3 : 12;
  const double p0 = ProcessCpuSeconds();
  const auto t0 = Clock::now();
  double lit = 0.0;
  int detected = 0;
  for (int k = 0; k < lines; ++k) {
    const StepImage img = RenderStep(s.config, s.o, *scene, Eigen::Isometry3d::Identity(), s.sheets[k % s.steps].step,
                                     1, k);
    lit += img.stats.in_image;
    if (k == 0)
      for (int r = 0; r < img.image.height; ++r)
        detected += DetectRowPeak(img.image, r, PeakDetector::kGaussian3, 40.0).valid;
  }
  const double render_s = Seconds(t0) / lines;
  const double render_cpu_s = (ProcessCpuSeconds() - p0) / lines;
  nlohmann::json& r = *j;
  r["image_lines_per_s"] = 1.0 / render_s;
  r["image_lines_per_cpu_s"] = 1.0 / render_cpu_s;
  r["image_rays_per_line"] = s.config.laser.rays_per_line;
  r["image_lit_pixels_per_line"] = lit / lines;
  r["detected_rows_first_line"] = detected;
}

int RunLaserBench(bool json, bool quick) {
  LaserBenchSetup s;
  const double calib_s = Setup(quick, &s);
  nlohmann::json j;
  const double ray_model_s_per_pixel = TimeTriangulation(s, &j);
  TimeFullScan(s, quick, ray_model_s_per_pixel, &j);
  TimeForwardProjection(s, quick, &j);
  TimeImageFormation(s, quick, &j);
  j["calibration_s_per_step"] = calib_s;
  j["thesis"] = {{"cone_over_ray_speedup", 4.2},
                 {"cone_mean_diff_mm", 0.05},
                 {"full_scan_cone_s", 5.0},
                 {"full_scan_ray_s", 21.0}};
  j["goals"] = {{"cone_over_ray_speedup", ">= 20"},
                {"cone_mean_diff_mm", "<= 0.05"},
                {"full_scan_cone_s_2t", "<= 0.5"},
                {"fwdproj_speedup_vs_gn", ">= 10"}};
  if (json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!it.value().is_object()) std::printf("%-32s %s\n", it.key().c_str(), it.value().dump().c_str());
  }
  return 0;
}

}  // namespace

void RegisterLaserBench(CLI::App& app, BenchContext& ctx) {
  auto* lb = app.add_subcommand("laser", "Laser scanner: triangulation models, forward projection, image formation");
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  lb->add_flag("--json", *json, "print one JSON object");
  lb->add_flag("--quick", *quick, "a smaller run (CI smoke test)");
  lb->callback([json, quick, &ctx]() { ctx.exit_code = RunLaserBench(*json, *quick); });
}

}  // namespace seatwin::bench
