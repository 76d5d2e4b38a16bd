// seatwin-bench laser [--json] [--quick]: the laser scanner's triangulation models (ray cold and
// warm-started, cone, plane, exact-fast) on the same detected pixels, full-resolution scans on 2 threads,
// forward projection (Halley against Gauss–Newton) and image formation on an Embree wall.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench/benches.h"
#include "bench/timing.h"
#include "optics/cone_family.h"
#include "optics/stripe_cloud.h"
#include "render/ray_scene.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_scan.h"

namespace seatwin::bench {
namespace {

using namespace seatwin::optics;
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

// the ray model's per-step brackets (the fan's end rays, traced once per step, like the cone's calibration)
std::vector<RayModelBracket> Brackets(const LaserBenchSetup& s) {
  std::vector<RayModelBracket> out;
  for (const StepSheet& sh : s.sheets) out.push_back(MakeRayModelBracket(s.o.projector, sh.mirror));
  return out;
}

// the warm-started ray model along the stripe: α from the previous pixel of the same step, the probe its
// last increment; a new step (or the first pixel) starts from the cached bracket alone
struct WarmRayKernel {
  const LaserBenchSetup& s;
  const std::vector<RayModelBracket>& brackets;
  int sheet = -1;
  double prev = 0.0, probe = 0.0;
  Triangulation operator()(const LitPixel& px, const Ray3& ray) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (px.sheet != sheet) {
      sheet = px.sheet;
      prev = nan;
      probe = 1e-3;
    }
    const Triangulation t = TriangulateRayModelWarm(s.o.projector, brackets[px.sheet], ray, prev, probe);
    if (t.valid) {
      if (std::isfinite(prev)) probe = t.alpha_rad - prev;
      prev = t.alpha_rad;
    } else {
      prev = nan;
    }
    return t;
  }
};

// the ray model cold (today's baseline) and warm-started, on the precomputed camera rays
void TimeRayModels(LaserBenchSetup& s, double cone_s, nlohmann::json* j) {
  const size_t P = s.pixels.size();
  std::vector<Triangulation> cold(P), warm(P);
  long cold_evals = 0, warm_evals = 0;
  const double cold_s = MinThreadCpu(3, [&] {
    cold_evals = 0;
    for (size_t i = 0; i < P; ++i) {
      cold[i] = TriangulateRayModel(s.o.projector, s.sheets[s.pixels[i].sheet].mirror, s.rays[i], 1e-9);
      cold_evals += cold[i].evaluations;
    }
  });
  const std::vector<RayModelBracket> brackets = Brackets(s);
  const double warm_s = MinThreadCpu(3, [&] {
    warm_evals = 0;
    WarmRayKernel kernel{s, brackets};
    for (size_t i = 0; i < P; ++i) {
      warm[i] = kernel(s.pixels[i], s.rays[i]);
      warm_evals += warm[i].evaluations;
    }
  });
  double warm_vs_cold = 0.0, ray_truth = 0.0;
  for (size_t i = 0; i < P; ++i) {
    if (!cold[i].valid) continue;
    warm_vs_cold = std::max(warm_vs_cold, warm[i].valid ? (warm[i].p_C - cold[i].p_C).norm() : 1e300);
    ray_truth = std::max(ray_truth, (cold[i].p_C - s.pixels[i].truth).norm());
  }
  nlohmann::json& r = *j;
  r["ray_points_per_s"] = P / cold_s;
  r["ray_warm_points_per_s"] = P / warm_s;
  r["cone_over_cold_ray_speedup"] = cold_s / cone_s;
  r["cone_over_warm_ray_speedup"] = warm_s / cone_s;
  r["ray_mean_laser_traces"] = static_cast<double>(cold_evals) / P;
  r["ray_warm_mean_laser_traces"] = static_cast<double>(warm_evals) / P;
  r["ray_warm_vs_cold_max_mm"] = warm_vs_cold * 1e3;
  r["ray_worst_vs_truth_mm"] = ray_truth * 1e3;
}

// the exact triangulation against the cone, both timed per pixel from the pixel (camera ray included), and
// its error against the ray model converged to a 1e-13 rad bracket
void TimeExactFast(const LaserBenchSetup& s, nlohmann::json* j) {
  const size_t P = s.pixels.size();
  std::vector<Triangulation> fast(P);
  double sink = 0.0;
  long evals = 0;
  const double cone_px_s = MinThreadCpu(5, [&] {
    for (size_t i = 0; i < P; ++i) {
      const CameraRay cr = s.o.camera.PixelToWaterRay(s.pixels[i].uv);
      sink += TriangulateCone(s.sheets[s.pixels[i].sheet], cr.water).p_C.z();
    }
  });
  const double fast_px_s = MinThreadCpu(5, [&] {
    evals = 0;
    for (size_t i = 0; i < P; ++i) {
      const CameraRay cr = s.o.camera.PixelToWaterRay(s.pixels[i].uv);
      fast[i] = TriangulateExactFast(s.o.projector, s.sheets[s.pixels[i].sheet], cr.water);
      evals += fast[i].evaluations;
    }
  });
  double worst = 0.0;
  size_t invalid = 0;
  for (size_t i = 0; i < P; ++i) {
    const Triangulation conv = TriangulateRayModel(s.o.projector, s.sheets[s.pixels[i].sheet].mirror, s.rays[i], 1e-13);
    if (!conv.valid) continue;
    if (!fast[i].valid) {
      ++invalid;
      continue;
    }
    worst = std::max(worst, (fast[i].p_C - conv.p_C).norm());
  }
  nlohmann::json& r = *j;
  r["exact_fast_ray_error_mm"] = worst * 1e3;
  r["exact_fast_invalid_pixels"] = invalid;
  r["exact_fast_over_cone_time"] = fast_px_s / cone_px_s;
  r["exact_fast_points_per_s_from_pixel"] = P / fast_px_s;
  r["cone_points_per_s_from_pixel"] = P / cone_px_s;
  r["exact_fast_mean_laser_traces"] = static_cast<double>(evals) / P;
  r["cone_from_pixel_mean_z_m"] = sink / (5.0 * static_cast<double>(P));  // keeps the timed loop
}

// the three triangulation models on the same rays (least thread CPU time), and their differences
void TimeTriangulation(LaserBenchSetup& s, nlohmann::json* j) {
  const size_t P = s.pixels.size();
  const double camray_s = MinThreadCpu(3, [&] {
    for (size_t i = 0; i < P; ++i) s.rays[i] = s.o.camera.PixelToWaterRay(s.pixels[i].uv).water;
  });
  std::vector<Triangulation> tr_ray(P), tr_cone(P), tr_plane(P);
  for (size_t i = 0; i < P; ++i)
    tr_ray[i] = TriangulateRayModel(s.o.projector, s.sheets[s.pixels[i].sheet].mirror, s.rays[i], 1e-9);
  const double cone_s = MinThreadCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_cone[i] = TriangulateCone(s.sheets[s.pixels[i].sheet], s.rays[i]);
  });
  const double plane_s = MinThreadCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_plane[i] = TriangulatePlane(s.sheets[s.pixels[i].sheet], s.rays[i]);
  });
  double cone_diff = 0.0, plane_diff = 0.0, cone_truth_max = 0.0;
  size_t valid = 0;
  for (size_t i = 0; i < P; ++i) {
    if (!tr_ray[i].valid || !tr_cone[i].valid || !tr_plane[i].valid) continue;
    ++valid;
    cone_diff += (tr_cone[i].p_C - tr_ray[i].p_C).norm();
    plane_diff += (tr_plane[i].p_C - tr_ray[i].p_C).norm();
    cone_truth_max = std::max(cone_truth_max, (tr_cone[i].p_C - s.pixels[i].truth).norm());
  }
  nlohmann::json& r = *j;
  r["pixels"] = P;
  r["valid_pixels"] = valid;
  r["cone_points_per_s"] = P / cone_s;
  r["plane_points_per_s"] = P / plane_s;
  r["camera_ray_points_per_s"] = P / camray_s;
  r["plane_over_cone_speedup"] = cone_s / plane_s;
  r["cone_mean_diff_mm"] = cone_diff / valid * 1e3;
  r["plane_mean_diff_mm"] = plane_diff / valid * 1e3;
  r["cone_worst_vs_truth_mm"] = cone_truth_max * 1e3;
  TimeRayModels(s, cone_s, j);
  TimeExactFast(s, j);
}

// wall time (least of `reps`) and per-thread CPU time of a full-resolution scan on 2 threads, each on a
// contiguous half of the pixels (cycling through the detected ones); `make_kernel()` gives each thread its
// pixel → triangulation callable
struct FullScanTime {
  double wall_s = 1e300, thread_cpu_s = 0.0, cpu_total_s = 0.0;
};

template <class MakeKernel>
FullScanTime FullScan2t(const LaserBenchSetup& s, size_t full, int reps, MakeKernel make_kernel) {
  const size_t P = s.pixels.size();
  std::vector<double> sink(2, 0.0), cpu(2, 0.0);
  FullScanTime out;
  for (int rep = 0; rep < reps; ++rep) {
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int th = 0; th < 2; ++th)
      pool.emplace_back([&, th]() {
        auto kernel = make_kernel();
        double acc = 0.0;
        const double c0 = ThreadCpuSeconds();
        const size_t begin = full * th / 2, end = full * (th + 1) / 2;
        size_t k = begin % P;
        for (size_t i = begin; i < end; ++i) {
          const LitPixel& px = s.pixels[k];
          if (++k == P) k = 0;
          acc += kernel(px, s.o.camera.PixelToWaterRay(px.uv).water).p_C.z();
        }
        cpu[th] = ThreadCpuSeconds() - c0;
        sink[th] = acc;
      });
    for (auto& t : pool) t.join();
    const double wall = Seconds(t0);
    if (wall < out.wall_s) out = {wall, std::max(cpu[0], cpu[1]), cpu[0] + cpu[1]};
  }
  return out;
}

// a full-resolution scan (~5 M pixels): pixel → water ray → cone, and the same with the ray model, cold and
// warm-started, measured
void TimeFullScan(const LaserBenchSetup& s, bool quick, nlohmann::json* j) {
  const size_t full = quick ? 500000 : 4096ull * 1200ull;
  const int reps = quick ? 1 : 3;
  const FullScanTime cone = FullScan2t(s, full, reps, [&] {
    return [&](const LitPixel& px, const Ray3& ray) { return TriangulateCone(s.sheets[px.sheet], ray); };
  });
  const FullScanTime cold = FullScan2t(s, full, reps, [&] {
    return [&](const LitPixel& px, const Ray3& ray) {
      return TriangulateRayModel(s.o.projector, s.sheets[px.sheet].mirror, ray, 1e-9);
    };
  });
  const std::vector<RayModelBracket> brackets = Brackets(s);
  const FullScanTime warm = FullScan2t(s, full, reps, [&] { return WarmRayKernel{s, brackets}; });
  nlohmann::json& r = *j;
  r["full_scan_pixels"] = full;
  r["full_scan_cone_s_2t"] = cone.wall_s;
  r["full_scan_cone_s_2t_is"] =
      "wall-clock seconds, least of 3 repeats, 2 threads (inflated when other processes share the 2 cores: see "
      "load_average_1min)";
  r["full_scan_cone_thread_cpu_s"] = cone.thread_cpu_s;
  r["full_scan_cone_thread_cpu_s_is"] =
      "CPU seconds of the slower thread in that repeat: the wall time on 2 free cores";
  r["full_scan_cone_cpu_total_s"] = cone.cpu_total_s;
  r["full_scan_ray_s_2t"] = cold.wall_s;
  r["full_scan_ray_thread_cpu_s"] = cold.thread_cpu_s;
  r["full_scan_warm_ray_s_2t"] = warm.wall_s;
  r["full_scan_warm_ray_thread_cpu_s"] = warm.thread_cpu_s;
  r["load_average_1min"] = LoadAverage();
  r["timing"] =
      "single-thread figures: least thread CPU time of 3-10 repeats; full scan: wall time and per-thread CPU time";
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

// the default scanner on a 1280 × 1024 camera (the same horizontal field of view), 2048 fan rays
LaserScannerConfig Camera1280x1024() {
  LaserScannerConfig c;
  const double f = 1280.0 / c.camera.width_px;
  c.camera.width_px = 1280;
  c.camera.height_px = 1024;
  c.camera.fx_px *= f;
  c.camera.fy_px *= f;
  c.camera.cx_px = 639.5;
  c.camera.cy_px = 511.5;
  return c;
}

// one step with `images: off` (the vehicle sensor's path): the band formed and the detector run on every row,
// least thread CPU time over the steps of a scan, against the same step formed in full; the wall at 2.5 m
void TimeBandStep(bool quick, nlohmann::json* j) {
  const LaserScannerConfig c = Camera1280x1024();
  const LaserScannerOptics o = BuildOptics(c);
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(WallScene(2.5));
  const PeakDetector det = PeakDetectorFromName(c.triangulation.detector);
  const int steps = quick ? 4 : 16;
  int detected = 0;
  size_t formed = 0;
  auto step_of = [&](int k) { return -1000.0 + 2000.0 * k / (steps - 1); };
  auto run = [&](bool band, int k) {
    const StepImage img = RenderStep(c, o, *scene, Eigen::Isometry3d::Identity(), step_of(k), 1, k, {.band = band});
    for (int r = 0; r < img.height(); ++r)
      detected += DetectRowPeak(img, r, det, c.triangulation.detection_threshold_dn).valid;
    formed += img.band.formed_pixels();
  };
  double band_s = 0.0;
  for (int k = 0; k < steps; ++k) band_s += MinThreadCpu(quick ? 1 : 3, [&] { run(true, k); });
  const int band_detected = detected;
  detected = 0;
  const int full_steps = quick ? 1 : 3;
  double full_s = 0.0;
  for (int k = 0; k < full_steps; ++k) full_s += MinThreadCpu(1, [&] { run(false, k * (steps / full_steps)); });
  nlohmann::json& r = *j;
  r["band_step_ms"] = band_s / steps * 1e3;
  r["band_step_ms_is"] =
      "thread CPU ms of one step at 1280x1024, 2048 fan rays, wall at 2.5 m: band formed and detected on every row "
      "(least of 3 repeats, mean over the scan's steps)";
  r["band_formed_fraction"] = static_cast<double>(formed) / (static_cast<double>(steps) * 1280.0 * 1024.0) /
                              (quick ? 1.0 : 3.0);
  r["band_detected_rows_per_step"] = static_cast<double>(band_detected) / steps / (quick ? 1.0 : 3.0);
  r["full_step_ms"] = full_s / full_steps * 1e3;
  r["band_over_full_speedup"] = (full_s / full_steps) / (band_s / steps);
}

// the recorded pixels of one scan (the steps of c.scan) at 1280 × 1024 on a wall at 2.5 m: per step the fan's rays
// inside the image (found by 2048 rays over the aperture), then 4096 rays over that part, at most one detection per
// image row (as the row detector gives)
std::vector<sim::LaserStripes> ScanStripes(const LaserScannerConfig& c, const LaserScannerOptics& o) {
  std::vector<sim::LaserStripes> out;
  const LaserProjector& pj = o.projector;
  auto pixel = [&](double a, const MirrorAtStep& mirror, Eigen::Vector2d* uv) {
    const LaserRay r = pj.Trace(a, mirror);
    double t = 0.0;
    if (!r.valid || !IntersectPlane(r.water, {Eigen::Vector3d::UnitZ(), 2.5}, &t)) return false;
    const CameraProjection pr = o.camera.Project(r.water.At(t));
    *uv = pr.uv_px;
    return pr.in_image;
  };
  for (int step = c.scan.step_begin; step <= c.scan.step_end; step += c.scan.step_stride) {
    const MirrorAtStep mirror = pj.Mirror(step);
    double a0 = pj.alpha_end_rad(), a1 = pj.alpha_begin_rad();
    Eigen::Vector2d uv;
    for (int i = 0; i <= 2048; ++i) {
      const double a = pj.alpha_begin_rad() + (pj.alpha_end_rad() - pj.alpha_begin_rad()) * i / 2048;
      if (pixel(a, mirror, &uv)) a0 = std::min(a0, a), a1 = std::max(a1, a);
    }
    sim::LaserStripes rec;
    rec.image_index = out.size();
    rec.step = step;
    std::vector<bool> row_taken(static_cast<std::size_t>(c.camera.height_px), false);
    for (int i = 0; a1 > a0 && i <= 4096; ++i) {
      const int row = pixel(a0 + (a1 - a0) * i / 4096, mirror, &uv) ? static_cast<int>(std::lround(uv.y())) : -1;
      if (row < 0 || row >= c.camera.height_px || row_taken[static_cast<std::size_t>(row)]) continue;
      row_taken[static_cast<std::size_t>(row)] = true;
      rec.u_px.push_back(static_cast<float>(uv.x()));
      rec.v_px.push_back(static_cast<float>(row));
      rec.intensity_dn.push_back(200.f);
    }
    out.push_back(std::move(rec));
  }
  return out;
}

void ReportConeFamily(nlohmann::json* j, double family_s, std::size_t family_points) {
  (*j)["scan500_cone_family_triangulate_s"] = family_s;
  (*j)["scan500_cone_family_triangulate_s_is"] =
      "the same with a calibrated description's cone family (triangulation.cone_family: the sheets from the family, "
      "no per-step fit)";
  (*j)["scan500_cone_family_points"] = family_points;
}

// issue 19: one scan of 500 steps at 1280 × 1024 triangulated (seatwin slam's path, optics/stripe_cloud.h: the model
// built from the description, per-step sheet fits included, then every pixel through the cone with its covariance)
// on one thread; the baseline in the same run: the exact ray model on the same pixels without any setup
void TimeScan500(bool quick, nlohmann::json* j) {
  LaserScannerConfig c = Camera1280x1024();
  // 500 steps −800..1196 (every 4th; quick: 50 steps every 40th): the stripe inside the image on the wall at 2.5 m
  c.scan.step_stride = quick ? 40 : 4;
  c.scan.step_begin = -800;
  c.scan.step_end = c.scan.step_begin + c.scan.step_stride * (quick ? 49 : 499);
  const LaserScannerOptics o = BuildOptics(c);
  const std::vector<sim::LaserStripes> records = ScanStripes(c, o);
  std::size_t points = 0, pixels = 0;
  const double total_s = MinThreadCpu(quick ? 1 : 3, [&] {
    const StripeTriangulator model(c, Eigen::Vector2d(0.2, 0.2));
    points = TriangulateScans(model, records, 1).at(0).size();
  });
  const double setup_s = MinThreadCpu(quick ? 1 : 3,
                                      [&] { const StripeTriangulator model(c, Eigen::Vector2d(0.2, 0.2)); });
  double sink = 0.0;
  const double exact_s = MinThreadCpu(1, [&] {
    for (const sim::LaserStripes& rec : records) {
      const MirrorAtStep mirror = o.projector.Mirror(rec.step);
      for (std::size_t i = 0; i < rec.pixel_count(); ++i) {
        const Ray3 ray = o.camera.PixelToWaterRay(Eigen::Vector2d(rec.u_px[i], rec.v_px[i])).water;
        sink += TriangulateRayModel(o.projector, mirror, ray, 1e-9).p_C.z();
      }
    }
  });
  // the same with a calibrated description (its cone family, as laser-calibrate writes it: no per-step fit)
  LaserScannerConfig cf = c;
  cf.triangulation.cone_family = ToConeFamilyConfig(FitConeFamily(o.projector, c.scan.step_begin, c.scan.step_end));
  std::size_t family_points = 0;
  const double family_s = MinThreadCpu(quick ? 1 : 3, [&] {
    const StripeTriangulator model(cf, Eigen::Vector2d(0.2, 0.2));
    family_points = TriangulateScans(model, records, 1).at(0).size();
  });
  for (const sim::LaserStripes& rec : records) pixels += rec.pixel_count();
  ReportConeFamily(j, family_s, family_points);
  nlohmann::json& r = *j;
  r["scan500_steps"] = records.size();
  r["scan500_pixels"] = pixels;
  r["scan500_points"] = points;
  r["scan500_triangulate_s"] = total_s;
  r["scan500_triangulate_s_is"] =
      "thread CPU s, least of 3: StripeTriangulator built from the description (per-step cone and plane fits) and "
      "TriangulateScans of the scan's pixels on 1 thread, each point with its covariance (seatwin slam's path)";
  r["scan500_setup_s"] = setup_s;
  r["scan500_baseline_exact_ray_s"] = exact_s;
  r["scan500_baseline_exact_ray_s_is"] =
      "thread CPU s in the same run: the exact ray model (cold) on the same pixels, "
      "no setup, no covariance";
  r["scan500_speedup_vs_exact_ray"] = exact_s / total_s;
  r["scan500_checksum"] = sink;
}

int RunLaserBench(bool json, bool quick) {
  LaserBenchSetup s;
  const double calib_s = Setup(quick, &s);
  nlohmann::json j;
  TimeTriangulation(s, &j);
  TimeFullScan(s, quick, &j);
  TimeForwardProjection(s, quick, &j);
  TimeImageFormation(s, quick, &j);
  TimeBandStep(quick, &j);
  TimeScan500(quick, &j);
  j["calibration_s_per_step"] = calib_s;
  j["thesis"] = {{"cone_over_cold_ray_speedup", 4.2},
                 {"cone_mean_diff_mm", 0.05},
                 {"full_scan_cone_s", 5.0},
                 {"full_scan_ray_s", 21.0}};
  j["goals"] = {{"cone_over_cold_ray_speedup", ">= 20"},
                {"exact_fast_ray_error_mm", "<= 1e-3"},
                {"exact_fast_over_cone_time", "<= 3"},
                {"cone_mean_diff_mm", "<= 0.05"},
                {"full_scan_cone_s_2t", "<= 0.5"},
                {"fwdproj_speedup_vs_gn", ">= 10"},
                {"band_step_ms", "<= 2"},
                {"scan500_triangulate_s", "<= 1"}};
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
