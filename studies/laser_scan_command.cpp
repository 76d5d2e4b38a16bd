// seatwin-study laser-scan [--out DIR] [--lines N] [--noise] [--description FILE] [--method M] [--velocity VX VY VZ]
// [--turn-rate D] [--rate-hz F] [--compensate]: the laser scanner's demo scan of a flat tank wall with a
// ball in front: the PLY cloud with truth columns, the first images (EXR, PNG), the wall triangulated with
// cones and with planes (CSV and figures, plot_study.py laser-wall), and the point errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "render/ray_scene.h"
#include "scenes/mesh_builders.h"
#include "sensors/laser/laser_io.h"
#include "sensors/laser/laser_scan.h"
#include "sim/error.h"
#include "studies/commands.h"
#include "studies/laser_calibrate.h"
#include "studies/plot.h"

namespace seatwin::studies {
namespace {

namespace fs = std::filesystem;
using namespace seatwin::optics;
using namespace seatwin::sensors::laser;

void Check(const std::string& err) {
  if (!err.empty()) throw sim::InputError({}, err);
}

// the platform's motion during the scan: constant velocity and turn rate from the scan's start
struct DemoMotion {
  std::vector<double> velocity_m_s{0.0, 0.0, 0.0};  ///< in C at the scan's start (= W of the demo)
  double turn_rate_deg_s = 0.0;                     ///< about y_C (the stripe direction)
  double camera_rate_hz = 0.0;                      ///< 0: the config's 250 Hz
  bool compensate = false;
};

struct DemoOptions {
  std::string out = "laser-scan";
  int lines = 64;
  bool noise = false;
  std::string method = "cone";
  std::string
      description;  ///< a scanner description (JSON or YAML: `seatwin laser-calibrate`'s calib/); empty: the default
  DemoMotion motion;
};

// a 10 m × 10 m wall at z = 1 m in front of the scanner (C = W), and a ball of 8 cm radius before it
scenes::Scene TankWallWithBall() {
  scenes::Scene s;
  scenes::SceneObject wall;
  wall.name = "tank_wall";
  wall.mesh.vertices = {{-5.f, -5.f, 1.f}, {5.f, -5.f, 1.f}, {5.f, 5.f, 1.f}, {-5.f, 5.f, 1.f}};
  wall.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  s.objects.push_back(wall);
  scenes::SceneObject ball;
  ball.name = "ball";
  scenes::AppendMesh(&ball.mesh, scenes::MakeSphere(0.08, 48), scenes::MakeTransform({0.05, 0.05, 0.8}));
  s.objects.push_back(ball);
  return s;
}

// cf. Fig 7.8: every 7th point on the wall triangulated again with `method`, placed as the scan placed
// it (the line's own pose with compensation, else the start pose), as a CSV for the figure; prints the
// mean |z − wall| over the wall and on the top/bottom eighths of the image
template <class Pose>
void WallDeviation(const fs::path& dir, const char* method, const ScanResult& scan, const LaserScannerConfig& config,
                   const LaserScannerOptics& o, const std::vector<StepSheet>& sheets, const Pose& X_WC_at,
                   bool compensate) {
  const fs::path csv = dir / (std::string("laser_wall_") + method + ".csv");
  std::ofstream os(csv);
  if (!os) throw sim::InputError(sim::FileLocation{csv.string()}, "cannot write " + csv.string());
  os << "x_m,y_m,z_minus_wall_mm\n";
  double all = 0.0, edge = 0.0;
  int n_all = 0, n_edge = 0;
  for (size_t i = 0; i < scan.points.size(); i += 7) {
    const ScanPoint& p = scan.points[i];
    if (p.object_id != 0) continue;
    const Triangulation t = TriangulatePixel(o, sheets[p.line], p.uv_px, method);
    if (!t.valid) continue;
    const Eigen::Vector3d p_W = X_WC_at(compensate ? p.time_s : 0.0) * t.p_C;
    const double dev = std::abs(p_W.z() - 1.0);
    all += dev;
    ++n_all;
    if (std::abs(p.uv_px.y() - config.camera.cy_px) > 0.375 * config.camera.height_px) {
      edge += dev;
      ++n_edge;
    }
    os << p_W.x() << "," << p_W.y() << "," << (p_W.z() - 1.0) * 1e3 << "\n";
  }
  std::printf("%-5s: mean |z - wall| %.4f mm over the wall, %.4f mm on the top/bottom eighths of the image\n", method,
              n_all ? all / n_all * 1e3 : 0.0, n_edge ? edge / n_edge * 1e3 : 0.0);
}

// point errors against the lit points, over the rows whose detection found the true stripe (|column
// error| < 1 px: a row crossing the ball's silhouette shows two stripe pieces and the detector keeps one)
void PrintPointErrors(const ScanResult& scan, const LaserScannerConfig& config, const DemoMotion& motion,
                      const fs::path& ply) {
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
  std::printf("platform: velocity (%g, %g, %g) m/s, turn %g deg/s, scan %.3f s at %g Hz, motion %s\n",
              motion.velocity_m_s[0], motion.velocity_m_s[1], motion.velocity_m_s[2], motion.turn_rate_deg_s,
              duration_s, config.scan.camera_rate_hz,
              motion.compensate ? "compensated (each line with its own pose)" : "not compensated (start pose)");
  std::printf(
      "%d lines, %zu points (%d rows missed, %d rows with the other stripe piece detected), |p - truth| "
      "mean %.4f mm, max %.4f mm, mean |column error| %.4f px -> %s\n",
      scan.lines, scan.points.size(), scan.rows_missed, ambiguous, n ? err / n * 1e3 : 0.0, err_max * 1e3,
      n ? col / n : 0.0, ply.string().c_str());
}

void RunLaserScanDemo(const DemoOptions& d) {
  fs::create_directories(d.out);
  const fs::path dir(d.out);
  LaserScannerConfig config;
  if (!d.description.empty()) {
    std::ifstream is(d.description);
    if (!is) throw sim::InputError(sim::FileLocation{d.description}, "cannot read " + d.description);
    std::stringstream text;
    text << is.rdbuf();
    config = DescriptionFromJson(text.str(), d.description);
  }
  config.imaging.noise = d.noise;
  if (d.motion.camera_rate_hz > 0.0) config.scan.camera_rate_hz = d.motion.camera_rate_hz;
  config.triangulation.method = d.method;
  config.scan.step_stride = std::max(1, (config.scan.step_end - config.scan.step_begin) / (d.lines - 1));
  config.Validate();
  const LaserScannerOptics o = BuildOptics(config);
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(TankWallWithBall());
  const std::vector<StepSheet> sheets = CalibrateScan(config, o);
  ScanOptions options;
  options.keep_images = 2;
  options.compensate_motion = d.motion.compensate;
  const Eigen::Vector3d v(d.motion.velocity_m_s[0], d.motion.velocity_m_s[1], d.motion.velocity_m_s[2]);
  const double turn_rad_s = d.motion.turn_rate_deg_s * std::numbers::pi / 180.0;
  auto X_WC_at = [v, turn_rad_s](double t) {
    return Eigen::Isometry3d(Eigen::Translation3d(v * t) * Eigen::AngleAxisd(turn_rad_s * t, Eigen::Vector3d::UnitY()));
  };
  const ScanResult scan = RunScan(config, o, sheets, *scene, X_WC_at, options);
  Check(WriteScanPly((dir / "scan.ply").string(), scan));
  const float white = static_cast<float>(std::pow(2.0, config.imaging.adc_bits) - 1.0);
  for (size_t k = 0; k < scan.images.size(); ++k)
    WriteLaserImage((dir / ("laser_image_" + std::to_string(k))).string(), scan.images[k].image, white);
  for (const char* m : {"cone", "plane"}) WallDeviation(dir, m, scan, config, o, sheets, X_WC_at, d.motion.compensate);
  WarnIfNotPlotted(PlotStudy("laser-wall", dir));
  PrintPointErrors(scan, config, d.motion, dir / "scan.ply");
}

}  // namespace

void RegisterLaserScan(CLI::App& app) {
  auto* demo = app.add_subcommand("laser-scan",
                                  "Scan a flat tank wall with a ball in front: PLY cloud with truth "
                                  "columns, first images as EXR and PNG");
  auto d = std::make_shared<DemoOptions>();
  demo->add_option("--out", d->out, "output directory");
  demo->add_option("--lines", d->lines, "number of mirror steps over the default scan range")
      ->check(CLI::Range(2, 100000));
  demo->add_flag("--noise", d->noise, "speckle, shot and read noise on");
  demo->add_option("--description", d->description,
                   "the scanner description to scan with (JSON, e.g. laser-calibrate's calib/laser_scanner.json)")
      ->check(CLI::ExistingFile);
  demo->add_option("--method", d->method, "triangulation: cone, plane or ray")
      ->check(CLI::IsMember({"cone", "plane", "ray"}));
  demo->add_option("--velocity", d->motion.velocity_m_s,
                   "platform velocity VX VY VZ in m/s, in the camera frame at the scan's start")
      ->expected(3);
  demo->add_option("--turn-rate", d->motion.turn_rate_deg_s, "platform turn rate about the camera's y axis, deg/s");
  demo->add_option("--rate-hz", d->motion.camera_rate_hz, "camera rate, one image per line (default 250 Hz)")
      ->check(CLI::Range(1e-3, 1e5));
  demo->add_flag("--compensate", d->motion.compensate, "place each line with its own pose (motion compensation)");
  demo->callback([d]() { RunLaserScanDemo(*d); });
}

}  // namespace seatwin::studies
