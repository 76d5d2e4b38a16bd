// Commands of the laser family (registered from main.cpp): `seatwin cone-study` and `seatwin bench laser`.
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sensors/laser/cone_study.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_io.h"
#include "sensors/laser/laser_scan.h"
#include "render/ray_scene.h"
#include "sim/error.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

namespace fs = std::filesystem;
using namespace seatwin::sensors::laser;

void Check(const std::string& err) {
  if (!err.empty()) throw sim::InputError({}, err);
}

nlohmann::json FitJson(const StudyFit& f) {
  return {{"gamma_deg", f.gamma_deg},         {"aperture_deg", f.aperture_deg},
          {"parameter", f.parameter},         {"plane_worst_mm", f.plane_worst_mm},
          {"plane_rms_mm", f.plane_rms_mm},   {"cone_worst_mm", f.cone_worst_mm},
          {"cone_rms_mm", f.cone_rms_mm},     {"cone_cost_mm2", f.cone_cost_mm2},
          {"cone_degenerate", f.cone_degenerate}, {"rays", f.rays},
          {"cone_sampson_worst_mm", f.cone_sampson_worst_mm}, {"cone_converged", f.cone_converged},
          {"cone_iterations", f.cone_iterations}, {"concurrent_cone_worst_mm", f.concurrent_cone_worst_mm},
          {"source_to_port_mm", f.source_to_port_m * 1e3}, {"apex_spread_mm", f.apex_spread_mm},
          {"line_miss_max_m", f.line_miss_max_m}, {"law_coefficient", f.law_coefficient}};
}

void WriteFitsCsv(const fs::path& path, const std::string& first, const std::vector<StudyFit>& fits,
                  double StudyFit::*key) {
  std::ofstream os(path);
  if (!os) throw sim::InputError({}, "cannot write " + path.string());
  os << first << ",plane_worst_mm,plane_rms_mm,cone_worst_mm,cone_rms_mm,cone_cost_mm2,cone_degenerate,rays,"
     << "cone_sampson_worst_mm,cone_converged,cone_iterations,concurrent_cone_worst_mm,source_to_port_mm,"
     << "apex_spread_mm,law_coefficient\n";
  for (const auto& f : fits)
    os << f.*key << "," << f.plane_worst_mm << "," << f.plane_rms_mm << "," << f.cone_worst_mm << ","
       << f.cone_rms_mm << "," << f.cone_cost_mm2 << "," << (f.cone_degenerate ? 1 : 0) << "," << f.rays << ","
       << f.cone_sampson_worst_mm << "," << (f.cone_converged ? 1 : 0) << "," << f.cone_iterations << ","
       << f.concurrent_cone_worst_mm << "," << f.source_to_port_m * 1e3 << "," << f.apex_spread_mm << ","
       << f.law_coefficient << "\n";
}

PlotSpec Plot(const std::string& title, const std::string& x, const std::string& y, bool log_y) {
  PlotSpec p;
  p.title = title;
  p.x_label = x;
  p.y_label = y;
  p.log_y = log_y;
  return p;
}

PlotSeries Series(const std::vector<StudyFit>& fits, double StudyFit::*x, double StudyFit::*y,
                  const std::string& label, Eigen::Vector3f rgb) {
  PlotSeries s;
  for (const auto& f : fits) {
    if (!(f.*y > 0.0)) continue;  // log axes: the exact zeros (planar sheet at γ = 0) are left out
    s.x.push_back(f.*x);
    s.y.push_back(f.*y);
  }
  s.label = label;
  s.rgb = rgb;
  return s;
}

void RunConeStudyCommand(const std::string& out_dir) {
  fs::create_directories(out_dir);
  const fs::path dir(out_dir);
  const LaserScannerConfig config;
  const ConeStudyOptions options;
  const ConeStudy s = RunConeStudy(config, options);
  const Eigen::Vector3f red(0.84f, 0.15f, 0.16f), blue(0.12f, 0.47f, 0.71f), green(0.17f, 0.63f, 0.17f);

  // (a) fit errors against incidence
  WriteFitsCsv(dir / "cone_study_a.csv", "gamma_deg", s.a, &StudyFit::gamma_deg);
  PlotSpec pa = Plot("(a) worst fit error, 35 rays over 55 deg, 100-500 mm", "incidence between laser sheet and viewport normal (deg)", "worst distance to the fitted surface (mm)", true);
  PlotSeries thesis;
  thesis.x = {22.0, 0.0, 22.0};
  thesis.y = {0.85, 0.19, 0.19};
  thesis.line = false;
  thesis.label = "thesis: plane 0.85 at 22, cone <= 0.19";
  thesis.rgb = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
  // γ = 0 (planar, both exact to rounding) is left off the log axis
  const std::vector<StudyFit> a_oblique(s.a.begin() + (s.a.size() > 1 && s.a.front().gamma_deg == 0.0 ? 1 : 0), s.a.end());
  pa.series = {Series(a_oblique, &StudyFit::gamma_deg, &StudyFit::plane_worst_mm, "plane", red),
               Series(a_oblique, &StudyFit::gamma_deg, &StudyFit::cone_worst_mm, "elliptical cone", blue),
               Series(a_oblique, &StudyFit::gamma_deg, &StudyFit::concurrent_cone_worst_mm, "cone on the same directions from one point (control)", green),
               thesis};
  pa.legend_top_fraction = 0.45;
  Check(WritePlotPng((dir / "laser_cone_study_a.png").string(), pa));

  // (b) the 175° fan on a plane 0.5 m from the viewport, coloured by α
  {
    std::ofstream os(dir / "cone_study_b.csv");
    os << "gamma_deg,alpha_deg,u_m,v_m,valid\n";
    PlotSpec pb = Plot("(b) 175 deg fan at 0.5 m, incidence -20..20 deg", "u (m), across the stripes", "v (m), along the stripes", false);
    PlotSeries pts;
    pts.line = false;
    for (const auto& p : s.b) {
      os << p.gamma_deg << "," << p.alpha_deg << "," << p.u_m << "," << p.v_m << "," << (p.valid ? 1 : 0) << "\n";
      if (!p.valid || std::abs(p.v_m) > 3.0) continue;
      pts.x.push_back(p.u_m);
      pts.y.push_back(p.v_m);
      pts.colour_value.push_back(p.alpha_deg);
    }
    pb.series = {pts};
    pb.colour_label = "alpha (deg)";
    Check(WritePlotPng((dir / "laser_cone_study_b.png").string(), pb));
  }

  // (c) cone-fit cost against aperture at 20° incidence
  WriteFitsCsv(dir / "cone_study_c.csv", "aperture_deg", s.c, &StudyFit::aperture_deg);
  PlotSpec pc = Plot("(c) cone fit cost at 20 deg incidence", "laser aperture (deg)", "final cost 1/2 sum r^2 (mm^2)", true);
  pc.series = {Series(s.c, &StudyFit::aperture_deg, &StudyFit::cone_cost_mm2, "cone cost", blue)};
  Check(WritePlotPng((dir / "laser_cone_study_c.png").string(), pc));
  // the aperture where the cost first exceeds 10× its value at the thesis's 55°
  double cost55 = 0.0, ten_x = 0.0;
  bool monotonic = true;
  for (size_t i = 0; i < s.c.size(); ++i) {
    if (std::abs(s.c[i].aperture_deg - 55.0) < 1e-9) cost55 = s.c[i].cone_cost_mm2;
    if (i > 0 && s.c[i].cone_cost_mm2 <= s.c[i - 1].cone_cost_mm2) monotonic = false;
  }
  for (const auto& f : s.c)
    if (ten_x == 0.0 && cost55 > 0.0 && f.aperture_deg > 55.0 && f.cone_cost_mm2 > 10.0 * cost55) ten_x = f.aperture_deg;

  // (d) thickness, glass index, water index
  WriteFitsCsv(dir / "cone_study_d_thickness.csv", "thickness_m", s.d_thickness, &StudyFit::parameter);
  WriteFitsCsv(dir / "cone_study_d_glass.csv", "glass_index", s.d_glass, &StudyFit::parameter);
  WriteFitsCsv(dir / "cone_study_d_water.csv", "water_index", s.d_water, &StudyFit::parameter);
  PlotSpec pd = Plot("(d) worst errors at 20 deg incidence against viewport thickness", "viewport thickness (m)", "worst fit error (mm)", true);
  pd.series = {Series(s.d_thickness, &StudyFit::parameter, &StudyFit::plane_worst_mm, "plane", red),
               Series(s.d_thickness, &StudyFit::parameter, &StudyFit::cone_worst_mm, "elliptical cone", blue)};
  Check(WritePlotPng((dir / "laser_cone_study_d.png").string(), pd));
  WriteFitsCsv(dir / "cone_study_d_port_gap.csv", "port_gap_m", s.d_port_gap, &StudyFit::parameter);
  PlotSpec pg = Plot("(d) cone worst error at 20 deg against the source-to-port distance D", "virtual source to inner port interface D (mm)", "worst fit error (mm)", false);
  {
    PlotSeries cone;
    for (const auto& f : s.d_port_gap) {
      cone.x.push_back(f.source_to_port_m * 1e3);
      cone.y.push_back(f.cone_worst_mm);
    }
    cone.label = "elliptical cone";
    cone.rgb = blue;
    pg.series = {cone};
  }
  Check(WritePlotPng((dir / "laser_cone_study_d_gap.png").string(), pg));

  // summary json
  double plane_worst = 0.0, cone_worst = 0.0;
  bool cone_below = true;
  for (const auto& f : s.a) {
    plane_worst = std::max(plane_worst, f.plane_worst_mm);
    cone_worst = std::max(cone_worst, f.cone_worst_mm);
    if (f.gamma_deg > 5.0 && !(f.cone_worst_mm < f.plane_worst_mm)) cone_below = false;
  }
  nlohmann::json j;
  j["geometry"] = s.geometry;
  bool all_converged = true;
  double control_worst = 0.0;
  for (const auto& f : s.a) {
    all_converged = all_converged && (f.cone_degenerate || f.cone_converged);
    control_worst = std::max(control_worst, f.concurrent_cone_worst_mm);
  }
  j["a"] = {{"plane_worst_mm", plane_worst}, {"cone_worst_mm", cone_worst},
            {"cone_below_plane_above_5deg", cone_below},
            {"cone_slope_mm_per_deg", s.a_cone_slope_mm_per_deg},
            {"cone_growth_ratio_max_over_5deg", s.a_cone_growth_ratio},
            {"cone_grows_with_incidence", s.a_cone_growth_ratio > 1.5},
            {"all_cone_fits_converged", all_converged},
            {"concurrent_control_worst_mm", control_worst},
            {"law_coefficient_min", s.law_coefficient_min},
            {"law_coefficient_max", s.law_coefficient_max},
            {"cone_trend_explanation",
             "the refracted rays all cross the port-normal line through the virtual source, at heights spread "
             "over apex_spread_mm; a cone needs one apex, and its worst error is law_coefficient * apex_spread_mm * "
             "sin(incidence), so it grows linearly with incidence; with the same directions from one point (control) "
             "the cone is exact to rounding. The thesis's flat 0.19 mm is not reproduced by the exact model."},
            {"plane_at_max_incidence_mm", s.a.back().plane_worst_mm},
            {"cone_at_max_incidence_mm", s.a.back().cone_worst_mm},
            {"thesis", {{"plane_worst_mm", 0.85}, {"cone_worst_mm", 0.19}}}};
  for (const auto& f : s.a) j["a"]["fits"].push_back(FitJson(f));
  j["b"] = {{"rays", options.b_rays}, {"aperture_deg", options.b_aperture_deg},
            {"plane_distance_m", options.b_plane_distance_m}, {"points", s.b.size()}};
  j["c"] = {{"knee_aperture_deg", s.c_knee_aperture_deg},
            {"steepest_rise_aperture_deg", s.c_steepest_aperture_deg},
            {"cost_10x_of_55deg_aperture_deg", ten_x},
            {"monotonic", monotonic},
            {"thesis", {{"knee_aperture_deg", 80.0}}}};
  for (const auto& f : s.c) j["c"]["fits"].push_back(FitJson(f));
  for (const auto& f : s.d_thickness) j["d"]["thickness"].push_back(FitJson(f));
  for (const auto& f : s.d_glass) j["d"]["glass_index"].push_back(FitJson(f));
  for (const auto& f : s.d_water) j["d"]["water_index"].push_back(FitJson(f));
  for (const auto& f : s.d_port_gap) j["d"]["port_gap"].push_back(FitJson(f));
  std::ofstream(dir / "cone_study.json") << j.dump(2) << "\n";
  std::printf("cone study written to %s\n", out_dir.c_str());
  std::printf("(a) worst plane %.3f mm, worst cone %.3f mm (thesis 0.85 / 0.19); cone %.4f mm/deg, x%.1f from 5 to "
              "%.0f deg; control (rays from one point) %.1e mm; worst = k * spread * sin(gamma), k %.3f-%.3f\n",
              plane_worst, cone_worst, s.a_cone_slope_mm_per_deg, s.a_cone_growth_ratio, s.a.back().gamma_deg,
              control_worst, s.law_coefficient_min, s.law_coefficient_max);
  std::printf("(c) knee %.0f deg, steepest rise at %.1f deg, 10x the 55-deg cost at %.0f deg (thesis ~80)\n",
              s.c_knee_aperture_deg, s.c_steepest_aperture_deg, ten_x);
}

int RunLaserBench(bool json, bool quick);
// the platform's motion during a laser-scan demo: constant velocity and turn rate from the scan's start
struct DemoMotion {
  std::vector<double> velocity_m_s{0.0, 0.0, 0.0};  ///< in C at the scan's start (= W of the demo)
  double turn_rate_deg_s = 0.0;                      ///< about y_C (the stripe direction)
  double camera_rate_hz = 0.0;                       ///< 0: the config's 250 Hz
  bool compensate = false;
};

void RunLaserScanDemo(const std::string& out_dir, int lines, bool noise, const std::string& method,
                      const DemoMotion& motion);

}  // namespace

void RegisterLaserCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx) {
  auto* study = app.add_subcommand("cone-study", "Plane vs elliptical-cone limits of the refracted laser sheet "
                                                 "(Palomer Ch.7 §7.2.1, Figs 7.5-7.7)");
  auto out = std::make_shared<std::string>("cone-study");
  study->add_option("--out", *out, "output directory (CSV, PNG, cone_study.json)");
  study->callback([out]() { RunConeStudyCommand(*out); });

  auto* demo = app.add_subcommand("laser-scan", "Scan a flat tank wall with a ball in front: PLY cloud with truth "
                                               "columns, first images as EXR and PNG");
  auto demo_out = std::make_shared<std::string>("laser-scan");
  auto demo_lines = std::make_shared<int>(64);
  auto demo_noise = std::make_shared<bool>(false);
  auto demo_method = std::make_shared<std::string>("cone");
  demo->add_option("--out", *demo_out, "output directory");
  demo->add_option("--lines", *demo_lines, "number of mirror steps over the default scan range")->check(CLI::Range(2, 100000));
  demo->add_flag("--noise", *demo_noise, "speckle, shot and read noise on");
  demo->add_option("--method", *demo_method, "triangulation: cone, plane or ray")->check(CLI::IsMember({"cone", "plane", "ray"}));
  auto motion = std::make_shared<DemoMotion>();
  demo->add_option("--velocity", motion->velocity_m_s, "platform velocity VX VY VZ in m/s, in the camera frame at the scan's start")
      ->expected(3);
  demo->add_option("--turn-rate", motion->turn_rate_deg_s, "platform turn rate about the camera's y axis, deg/s");
  demo->add_option("--rate-hz", motion->camera_rate_hz, "camera rate, one image per line (default 250 Hz)")
      ->check(CLI::Range(1e-3, 1e5));
  demo->add_flag("--compensate", motion->compensate, "place each line with its own pose (motion compensation)");
  demo->callback([=]() { RunLaserScanDemo(*demo_out, *demo_lines, *demo_noise, *demo_method, *motion); });

  auto* lb = bench.add_subcommand("laser", "Laser scanner: triangulation models, forward projection, image formation");
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  lb->add_flag("--json", *json, "print one JSON object");
  lb->add_flag("--quick", *quick, "a smaller run (CI smoke test)");
  lb->callback([json, quick, &ctx]() { ctx.exit_code = RunLaserBench(*json, *quick); });
}

}  // namespace seatwin::tools

namespace seatwin::tools {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// cpu time of the calling thread: the single-thread timings are immune to other processes' load
double ThreadCpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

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

double LoadAverage() {
  double l = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = 0.0;
    std::fclose(f);
  }
  return l;
}

// the least thread-cpu time of `reps` runs of f (the usual guard against interference)
template <class F>
double MinCpu(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double c0 = ThreadCpu();
    f();
    best = std::min(best, ThreadCpu() - c0);
  }
  return best;
}

struct LitPixel {
  int sheet = 0;
  Eigen::Vector2d uv;
  Eigen::Vector3d truth;
};

void RunLaserScanDemo(const std::string& out_dir, int lines, bool noise, const std::string& method,
                      const DemoMotion& motion) {
  fs::create_directories(out_dir);
  LaserScannerConfig config;
  config.imaging.noise = noise;
  if (motion.camera_rate_hz > 0.0) config.scan.camera_rate_hz = motion.camera_rate_hz;
  config.triangulation.method = method;
  config.scan.step_stride = std::max(1, (config.scan.step_end - config.scan.step_begin) / (lines - 1));
  config.Validate();
  const LaserScannerOptics o = BuildOptics(config);
  scenes::Scene world = WallScene(1.0);
  // a ball in front of the wall (icosphere-free: a latitude–longitude mesh)
  scenes::SceneObject ball;
  ball.name = "ball";
  const int nu = 48, nv = 24;
  const Eigen::Vector3f c(0.05f, 0.05f, 0.8f);
  const float r = 0.08f;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const float th = 3.14159265f * j / nv, ph = 2.0f * 3.14159265f * i / nu;
      ball.mesh.vertices.push_back(c + r * Eigen::Vector3f(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i, b = j * nu + (i + 1) % nu, cc = a + nu, d = b + nu;
      ball.mesh.triangles.push_back({a, cc, b});
      ball.mesh.triangles.push_back({b, cc, d});
    }
  world.objects.push_back(ball);
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(world);
  const std::vector<StepSheet> sheets = CalibrateScan(config, o);
  ScanOptions options;
  options.keep_images = 2;
  options.compensate_motion = motion.compensate;
  const Eigen::Vector3d v(motion.velocity_m_s[0], motion.velocity_m_s[1], motion.velocity_m_s[2]);
  const double turn_rad_s = motion.turn_rate_deg_s * 3.14159265358979323846 / 180.0;
  auto X_WC_at = [v, turn_rad_s](double t) {
    return Eigen::Isometry3d(Eigen::Translation3d(v * t) * Eigen::AngleAxisd(turn_rad_s * t, Eigen::Vector3d::UnitY()));
  };
  const ScanResult scan = RunScan(config, o, sheets, *scene, X_WC_at, options);
  const fs::path dir(out_dir);
  Check(WriteScanPly((dir / "scan.ply").string(), scan));
  const float white = static_cast<float>(std::pow(2.0, config.imaging.adc_bits) - 1.0);
  for (size_t k = 0; k < scan.images.size(); ++k) {
    const LaserImage& im = scan.images[k].image;
    const std::string stem = "laser_image_" + std::to_string(k);
    Check(WriteExr((dir / (stem + ".exr")).string(), im.width, im.height, 1, im.dn.data()));
    Check(WritePng((dir / (stem + ".png")).string(), im.width, im.height, 1, im.dn.data(), white));
  }
  // cf. Fig 7.8: the wall's points coloured by their distance to the wall, cone vs plane on the same pixels
  for (const char* m : {"cone", "plane"}) {
    double all = 0.0, edge = 0.0;
    int n_all = 0, n_edge = 0;
    PlotSeries pts;
    pts.line = false;
    pts.markers = true;
    for (size_t i = 0; i < scan.points.size(); i += 7) {
      const ScanPoint& p = scan.points[i];
      if (p.object_id != 0) continue;
      const Triangulation t = TriangulatePixel(o, sheets[p.line], p.uv_px, m);
      if (!t.valid) continue;
      // placed as the scan placed it: the line's own pose with compensation, else the start pose
      const Eigen::Vector3d p_W = X_WC_at(motion.compensate ? p.time_s : 0.0) * t.p_C;
      const double dev = std::abs(p_W.z() - 1.0);
      all += dev;
      ++n_all;
      if (std::abs(p.uv_px.y() - config.camera.cy_px) > 0.375 * config.camera.height_px) {
        edge += dev;
        ++n_edge;
      }
      pts.x.push_back(p_W.x());
      pts.y.push_back(-p_W.y());
      pts.colour_value.push_back((p_W.z() - 1.0) * 1e3);
    }
    PlotSpec plot = Plot(std::string("tank wall at 1 m triangulated with ") + m + "s", "x (m)", "-y (m)", false);
    plot.series = {pts};
    plot.colour_label = "z - wall (mm)";
    Check(WritePlotPng((dir / (std::string("laser_wall_") + m + ".png")).string(), plot));
    std::printf("%-5s: mean |z - wall| %.4f mm over the wall, %.4f mm on the top/bottom eighths of the image\n", m,
                n_all ? all / n_all * 1e3 : 0.0, n_edge ? edge / n_edge * 1e3 : 0.0);
  }
  // point errors against the lit points, over the rows whose detection found the true stripe (|column
  // error| < 1 px: a row crossing the ball's silhouette shows two stripe pieces and the detector keeps one)
  double err = 0.0, err_max = 0.0, col = 0.0;
  int n = 0, ambiguous = 0;
  for (const ScanPoint& p : scan.points)
    if (std::isfinite(p.column_error_px)) {
      if (std::abs(p.column_error_px) >= 1.0) {
        ++ambiguous;
        continue;
      }
      err += (p.p_W - p.truth_W).norm();
      err_max = std::max(err_max, (p.p_W - p.truth_W).norm());
      col += std::abs(p.column_error_px);
      ++n;
    }
  const double duration_s = (scan.lines - 1) / config.scan.camera_rate_hz;
  std::printf("platform: velocity (%g, %g, %g) m/s, turn %g deg/s, scan %.3f s at %g Hz, motion %s\n", v.x(), v.y(),
              v.z(), motion.turn_rate_deg_s, duration_s, config.scan.camera_rate_hz,
              motion.compensate ? "compensated (each line with its own pose)" : "not compensated (start pose)");
  std::printf("%d lines, %zu points (%d rows missed, %d rows with the other stripe piece detected), |p - truth| "
              "mean %.4f mm, max %.4f mm, mean |column error| %.4f px -> %s\n",
              scan.lines, scan.points.size(), scan.rows_missed, ambiguous, n ? err / n * 1e3 : 0.0, err_max * 1e3,
              n ? col / n : 0.0, (dir / "scan.ply").string().c_str());
}

int RunLaserBench(bool json, bool quick) {
  const LaserScannerConfig config;
  const LaserScannerOptics o = BuildOptics(config);
  const double wall_z = 1.0;
  const int steps = quick ? 16 : 64;
  // calibration of the per-step cones and planes (not part of the triangulation timings)
  std::vector<StepSheet> sheets;
  const SheetSampling sampling{.rays = config.triangulation.fit_rays,
                               .points_per_ray = config.triangulation.fit_points_per_ray,
                               .first_m = config.triangulation.fit_first_m,
                               .spacing_m = config.triangulation.fit_spacing_m};
  double c0 = ThreadCpu();
  for (int k = 0; k < steps; ++k) sheets.push_back(CalibrateStep(o.projector, -1300.0 + 2600.0 * k / (steps - 1), sampling));
  const double calib_s = (ThreadCpu() - c0) / steps;

  // the detected pixels: the stripe of each step on the wall, ~1 px apart along the stripe
  std::vector<LitPixel> pixels;
  for (int k = 0; k < steps; ++k) {
    const int n = 1400;
    for (int i = 0; i < n; ++i) {
      const double a = o.projector.alpha_begin_rad() + (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad()) * (i + 0.5) / n;
      const LaserRay r = o.projector.Trace(a, sheets[k].mirror);
      double t = 0.0;
      if (!r.valid || !IntersectPlane(r.water, {Eigen::Vector3d::UnitZ(), wall_z}, &t)) continue;
      const Eigen::Vector3d p = r.water.At(t);
      const CameraProjection pr = o.camera.Project(p);
      if (pr.in_image) pixels.push_back({k, pr.uv_px, p});
    }
  }
  const size_t P = pixels.size();
  // camera water rays, shared by the three models
  std::vector<Ray3> rays(P);
  const double camray_s = MinCpu(3, [&] {
    for (size_t i = 0; i < P; ++i) rays[i] = o.camera.PixelToWaterRay(pixels[i].uv).water;
  });

  // the three triangulation models on the same rays
  std::vector<Triangulation> tr_ray(P), tr_cone(P), tr_plane(P);
  long evals = 0;
  const double ray_s = MinCpu(3, [&] {
    evals = 0;
    for (size_t i = 0; i < P; ++i) {
      tr_ray[i] = TriangulateRayModel(o.projector, sheets[pixels[i].sheet].mirror, rays[i], 1e-9);
      evals += tr_ray[i].evaluations;
    }
  });
  const double cone_s = MinCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_cone[i] = TriangulateCone(sheets[pixels[i].sheet], rays[i]);
  });
  const double plane_s = MinCpu(10, [&] {
    for (size_t i = 0; i < P; ++i) tr_plane[i] = TriangulatePlane(sheets[pixels[i].sheet], rays[i]);
  });
  double cone_diff = 0.0, plane_diff = 0.0, ray_truth = 0.0, cone_truth_max = 0.0;
  size_t valid = 0;
  for (size_t i = 0; i < P; ++i) {
    if (!tr_ray[i].valid || !tr_cone[i].valid || !tr_plane[i].valid) continue;
    ++valid;
    cone_diff += (tr_cone[i].p_C - tr_ray[i].p_C).norm();
    plane_diff += (tr_plane[i].p_C - tr_ray[i].p_C).norm();
    ray_truth = std::max(ray_truth, (tr_ray[i].p_C - pixels[i].truth).norm());
    cone_truth_max = std::max(cone_truth_max, (tr_cone[i].p_C - pixels[i].truth).norm());
  }

  // a full-resolution scan (~5 M pixels): pixel → water ray → cone on 2 threads, each on a contiguous half
  // (cycling through the detected pixels); the least wall time of 3 repeats and its per-thread CPU time
  const size_t full = quick ? 500000 : 4096ull * 1200ull;
  std::vector<double> sink(2, 0.0), cpu(2, 0.0);
  double full_s = 1e300, full_cpu_s = 0.0, full_cpu_total_s = 0.0;
  for (int rep = 0; rep < (quick ? 1 : 3); ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int th = 0; th < 2; ++th)
      pool.emplace_back([&, th]() {
        double acc = 0.0;
        const double c0 = ThreadCpu();
        const size_t begin = full * th / 2, end = full * (th + 1) / 2;
        size_t k = begin % P;
        for (size_t i = begin; i < end; ++i) {
          const LitPixel& px = pixels[k];
          if (++k == P) k = 0;
          const CameraRay cr = o.camera.PixelToWaterRay(px.uv);
          const Triangulation t = TriangulateCone(sheets[px.sheet], cr.water);
          acc += t.p_C.z();
        }
        cpu[th] = ThreadCpu() - c0;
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

  // forward projection: Halley on the Snell invariant vs Gauss–Newton with numeric Jacobians
  const size_t F = std::min<size_t>(P, quick ? 20000 : 100000);
  int halley_max_it = 0;
  long halley_it = 0;
  long gn_it = 0;
  double rt_max_px = 0.0, gn_vs_halley_px = 0.0;
  std::vector<Eigen::Vector2d> uv_h(F), uv_g(F);
  const double halley_s = MinCpu(3, [&] {
    halley_it = 0;
    for (size_t i = 0; i < F; ++i) {
      const CameraProjection pr = o.camera.Project(pixels[i].truth);
      uv_h[i] = pr.uv_px;
      halley_max_it = std::max(halley_max_it, pr.iterations);
      halley_it += pr.iterations;
    }
  });
  const double gn_s = MinCpu(3, [&] {
    gn_it = 0;
    for (size_t i = 0; i < F; ++i) {
      const CameraProjection pr = o.camera.ProjectGaussNewton(pixels[i].truth);
      uv_g[i] = pr.uv_px;
      gn_it += pr.iterations;
    }
  });
  // the port solve alone (without the pinhole), the part the two methods differ in
  double sink_port = 0.0;
  const FlatPort& port = o.camera.port();
  const double port_halley_s = MinCpu(3, [&] {
    for (size_t i = 0; i < F; ++i) sink_port += port.ProjectInward(Eigen::Vector3d::Zero(), pixels[i].truth).invariant;
  });
  const double port_gn_s = MinCpu(3, [&] {
    for (size_t i = 0; i < F; ++i)
      sink_port += port.ProjectInwardGaussNewton(Eigen::Vector3d::Zero(), pixels[i].truth).invariant;
  });
  for (size_t i = 0; i < F; ++i) {
    // pixel → water ray → point on the wall → pixel
    double t = 0.0;
    if (IntersectPlane(rays[i], {Eigen::Vector3d::UnitZ(), wall_z}, &t))
      rt_max_px = std::max(rt_max_px, (o.camera.Project(rays[i].At(t)).uv_px - pixels[i].uv).norm());
    gn_vs_halley_px = std::max(gn_vs_halley_px, (uv_g[i] - uv_h[i]).norm());
  }

  // image formation on the Embree wall
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(WallScene(wall_z));
  const int lines = quick ? 3 : 12;
  timespec p0{}, p1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &p0);
  const auto t0 = std::chrono::steady_clock::now();
  double lit = 0.0;
  int detected = 0;
  for (int k = 0; k < lines; ++k) {
    const StepImage img = RenderStep(config, o, *scene, Eigen::Isometry3d::Identity(), sheets[k % steps].step, 1, k);
    lit += img.stats.in_image;
    if (k == 0)
      for (int r = 0; r < img.image.height; ++r) detected += DetectRowPeak(img.image, r, PeakDetector::kGaussian3, 40.0).valid;
  }
  const double render_s = Seconds(t0) / lines;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &p1);
  const double render_cpu_s = ((p1.tv_sec - p0.tv_sec) + 1e-9 * (p1.tv_nsec - p0.tv_nsec)) / lines;

  nlohmann::json j;
  j["pixels"] = P;
  j["valid_pixels"] = valid;
  j["ray_points_per_s"] = P / ray_s;
  j["cone_points_per_s"] = P / cone_s;
  j["plane_points_per_s"] = P / plane_s;
  j["camera_ray_points_per_s"] = P / camray_s;
  j["cone_over_ray_speedup"] = ray_s / cone_s;
  j["plane_over_ray_speedup"] = ray_s / plane_s;
  j["ray_mean_laser_traces"] = static_cast<double>(evals) / P;
  j["cone_mean_diff_mm"] = cone_diff / valid * 1e3;
  j["plane_mean_diff_mm"] = plane_diff / valid * 1e3;
  j["ray_worst_vs_truth_mm"] = ray_truth * 1e3;
  j["cone_worst_vs_truth_mm"] = cone_truth_max * 1e3;
  j["full_scan_pixels"] = full;
  j["full_scan_cone_s_2t"] = full_s;
  j["full_scan_cone_s_2t_is"] = "wall-clock seconds, least of 3 repeats, 2 threads (inflated when other processes share the 2 cores: see load_average_1min)";
  j["full_scan_cone_thread_cpu_s"] = full_cpu_s;
  j["full_scan_cone_thread_cpu_s_is"] = "CPU seconds of the slower thread in that repeat: the wall time on 2 free cores";
  j["full_scan_cone_cpu_total_s"] = full_cpu_total_s;
  j["load_average_1min"] = LoadAverage();
  j["timing"] = "single-thread figures: least thread CPU time of 3-10 repeats; full scan: wall time and per-thread CPU time";
  j["full_scan_ray_s_2t_estimate"] = full * (ray_s + camray_s) / P / 2.0;
  j["fwdproj_speedup_vs_gn"] = gn_s / halley_s;
  j["fwdproj_port_only_speedup_vs_gn"] = port_gn_s / port_halley_s;
  j["fwdproj_halley_max_iterations"] = halley_max_it;
  j["fwdproj_halley_mean_iterations"] = static_cast<double>(halley_it) / F;
  j["fwdproj_gn_mean_iterations"] = static_cast<double>(gn_it) / F;
  j["fwdproj_roundtrip_max_px"] = rt_max_px;
  j["fwdproj_gn_vs_halley_max_px"] = gn_vs_halley_px;
  j["fwdproj_points_per_s"] = F / halley_s;
  j["image_lines_per_s"] = 1.0 / render_s;
  j["image_lines_per_cpu_s"] = 1.0 / render_cpu_s;
  j["image_rays_per_line"] = config.laser.rays_per_line;
  j["image_lit_pixels_per_line"] = lit / lines;
  j["detected_rows_first_line"] = detected;
  j["calibration_s_per_step"] = calib_s;
  j["thesis"] = {{"cone_over_ray_speedup", 4.2}, {"cone_mean_diff_mm", 0.05}, {"full_scan_cone_s", 5.0},
                 {"full_scan_ray_s", 21.0}};
  j["goals"] = {{"cone_over_ray_speedup", ">= 20"}, {"cone_mean_diff_mm", "<= 0.05"},
                {"full_scan_cone_s_2t", "<= 0.5"}, {"fwdproj_speedup_vs_gn", ">= 10"}};
  if (json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!it.value().is_object()) std::printf("%-32s %s\n", it.key().c_str(), it.value().dump().c_str());
  }
  return 0;
}

}  // namespace
}  // namespace seatwin::tools
