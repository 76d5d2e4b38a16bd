// The rendered half of `seatwin laser-calibrate`: the truth scanner and its calibration set (laser_calibrate.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <numbers>

#include "render/image_io.h"
#include "render/ray_scene.h"
#include "scenes/calib_target.h"
#include "sensors/laser/calib_images.h"
#include "sensors/laser/laser_image.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
#include "sim/rng.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

// a unit normal tilted from n by `tilt_rad` towards the azimuth `azimuth_rad` about n
Eigen::Vector3d Tilted(const Eigen::Vector3d& n, double tilt_rad, double azimuth_rad) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (a - a.dot(n) * n).normalized(), e2 = n.cross(e1);
  const Eigen::Vector3d axis = std::cos(azimuth_rad) * e1 + std::sin(azimuth_rad) * e2;
  return Eigen::AngleAxisd(tilt_rad, axis) * n.normalized();
}

// the board of step 1 and 3 (10 × 7 squares of 30 mm) and the board beside the laser area of a projection
// plane (10 × 7 squares of 15 mm, on a light plane reaching 1 m past it)
scenes::ChessboardTarget PlaneTarget() {
  scenes::ChessboardTarget t;
  t.square_m = 0.015;
  t.margin_m = 1.0;
  return t;
}

// board k of a set of views: base pose j = k mod 12 at `z0 + dz·j`, tilted 15–35° about both axes, shifted so the
// corners reach the image's edges (the poses of tests/sensors/laser/calib_images_test.cpp); group g = k / 12 ≥ 1
// repeats them mirrored, dz/2 farther per group: the tilt about x_T and the vertical shift reversed when g is odd,
// the tilt about y_T and the horizontal shift when g & 2 (the same corner of the image seen with the board
// leaning both ways, as a lab sweeps it; k < 12 are the poses of before)
Eigen::Isometry3d BoardPose(int k, double z0, double dz, double shift_x, double shift_y) {
  const scenes::ChessboardTarget target;
  const int j = k % 12, g = k / 12;
  const double mx = (g & 1) ? -1.0 : 1.0, my = (g & 2) ? -1.0 : 1.0;
  const double ax = mx * (j % 2 ? 1 : -1) * (15.0 + 10.0 * (j % 3)) * kDeg;
  const double ay = my * (j % 3 == 0 ? 1 : -1) * (12.0 + 5.0 * (j % 4)) * kDeg;
  const Eigen::Vector3d centre_T(0.5 * 8 * target.square_m, 0.5 * 5 * target.square_m, 0.0);
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() =
      (Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY())).matrix();
  X_WT.translation() = Eigen::Vector3d(my * shift_x * ((j % 3) - 1), mx * shift_y * (((j / 3) % 3) - 1),
                                       z0 + dz * j + 0.5 * dz * g) -
                       X_WT.linear() * centre_T;
  return X_WT;
}

// projection plane i of n at 0.45–1.0 m (in air) or 0.55–1.1 m (water), turned up to 14° from facing the camera in
// one of 5 directions (i mod 5); its board's centre on the ray (−0.18, −0.09, 1) (the image's upper left), z_T along
// the normal
Eigen::Isometry3d PlanePose(int i, int n, bool water) {
  const scenes::ChessboardTarget board = PlaneTarget();
  const double z = (water ? 0.55 : 0.45) + 0.55 * i / std::max(1, n - 1);
  const Eigen::Vector3d dirs[5] = {
      {0.1, 0.05, 1.0}, {-0.2, 0.1, 1.0}, {0.25, -0.1, 1.0}, {0.0, 0.2, 1.0}, {-0.1, -0.2, 1.0}};
  const Eigen::Vector3d normal = dirs[i % 5].normalized();
  const Eigen::Vector3d ray(-0.18, -0.09, 1.0);
  const Eigen::Vector3d centre_C = ray * (z * normal.z() / normal.dot(ray));  // on n·p = z·n_z
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix();
  const Eigen::Vector3d centre_T(0.5 * 8 * board.square_m, 0.5 * 5 * board.square_m, 0.0);
  X_WT.translation() = centre_C - X_WT.linear() * centre_T;
  return X_WT;
}

// whether the whole stripe of `step` on the plane z_T = 0 of X_WT is inside the image, 40 px from its left and
// right edges (the fan is longer than the image is high: it spans every row; a stripe leaving the image by
// its side leaves rows without it, where a lab would not point the laser)
bool StripeInside(const optics::LaserScannerOptics& o, const Eigen::Isometry3d& X_WT, double step) {
  const optics::Plane3 plane{X_WT.linear().col(2), X_WT.linear().col(2).dot(X_WT.translation())};
  const auto& k = o.camera.pinhole().intrinsics();
  for (int i = 0; i <= 40; ++i) {
    const double a = o.projector.alpha_begin_rad() +
                     (o.projector.alpha_end_rad() - o.projector.alpha_begin_rad()) * i / 40;
    const optics::LaserRay r = o.projector.Trace(a, step);
    double t = 0.0;
    if (!r.valid || !optics::IntersectPlane(r.water, plane, &t)) continue;
    const optics::CameraProjection p = o.camera.Project(r.water.At(t));
    if (!p.valid || p.uv_px.y() < 0.0 || p.uv_px.y() > k.height_px - 1.0) continue;
    if (p.uv_px.x() < 40.0 || p.uv_px.x() > k.width_px - 41.0) return false;
  }
  return true;
}

// n mirror steps (whole numbers) spread over those of ±1375 whose stripe on the plane is inside the image
std::vector<double> PlaneSteps(const optics::LaserScannerConfig& truth, const Eigen::Isometry3d& X_WT, bool water,
                               int n) {
  optics::LaserScannerConfig c = truth;
  c.in_air = !water;
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  double lo = 1375.0, hi = -1375.0;
  for (double s = -1375.0; s <= 1375.0; s += 25.0)
    if (StripeInside(o, X_WT, s)) {
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  std::vector<double> steps;
  for (int j = 0; j < n && lo <= hi; ++j) steps.push_back(std::round(lo + (hi - lo) * j / std::max(1, n - 1)));
  return steps;
}

// one image to render: a passive view of `board` (through the port or not) or a stripe image of `step`
struct Shot {
  std::string file;
  scenes::ChessboardTarget board;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  bool in_air = false, through_port = true, stripe = false;
  double step = 0.0;
};

// the image of one shot as DN (the band of a stripe image filled with its unformed value)
sensors::laser::LaserImage RenderShot(const Shot& s, const optics::LaserScannerConfig& truth_water, std::uint64_t seed,
                                      std::uint64_t index, int threads) {
  optics::LaserScannerConfig config = truth_water;
  config.in_air = s.in_air;
  const optics::LaserScannerOptics optics = optics::BuildOptics(config);
  scenes::Scene scene;
  scene.materials = {scenes::Material{}};
  const scenes::PlacedChessboard board = scenes::AddChessboard(&scene, s.board, s.X_WT, 0);
  const auto rays = render::RayScene::Build(scene);
  const Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  if (!s.stripe)
    return sensors::laser::RenderPassiveImage(config, optics, *rays, std::span(&board, 1), X_WC,
                                              {.through_port = s.through_port, .threads = threads}, seed, index);
  const sensors::laser::StepImage im = RenderStep(config, optics, *rays, X_WC, s.step, seed, index,
                                                  sensors::laser::RenderOptions{.band = true});
  sensors::laser::LaserImage out{im.band.width, im.band.height,
                                 std::vector<float>(static_cast<size_t>(im.band.width) * im.band.height)};
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u) out.dn[static_cast<size_t>(v) * out.width + u] = im.band.At(u, v);
  return out;
}

json BoardJson(const scenes::ChessboardTarget& b) {
  return {{"corners_x", b.InnerCornersX()}, {"corners_y", b.InnerCornersY()}, {"square_m", b.square_m}};
}

// the shots of the set and the manifest that describes them (what a lab knows: kinds, boards, steps)
std::vector<Shot> PlanShots(const CalibrationSetSize& size, const optics::LaserScannerConfig& truth, json* manifest) {
  std::vector<Shot> shots;
  const scenes::ChessboardTarget board;
  char name[64];
  (*manifest)["in_air_boards"] = json::array();
  const auto in_air_board = [&](int k) {
    std::snprintf(name, sizeof name, "step1_board_%02d.png", k);
    shots.push_back({name, board, InAirBoardPose(k), true, false});
    (*manifest)["in_air_boards"].push_back(name);
  };
  for (int k = 0; k < std::min(size.in_air_boards, 12); ++k) in_air_board(k);
  (*manifest)["water_boards"] = json::array();
  for (int k = 0; k < size.water_boards; ++k) {
    std::snprintf(name, sizeof name, "step3_board_%02d.png", k);
    shots.push_back({name, board, BoardPose(k, 0.6, 0.05, 0.08, 0.06), false, true});
    (*manifest)["water_boards"].push_back(name);
  }
  for (const bool water : {false, true}) {
    const int n = water ? size.water_planes : size.in_air_planes;
    const char* key = water ? "water_planes" : "in_air_planes";
    (*manifest)[key] = json::array();
    for (int i = 0; i < n; ++i) {
      const Eigen::Isometry3d X_WT = PlanePose(i, n, water);
      json plane;
      std::snprintf(name, sizeof name, "step%d_plane_%02d_board.png", water ? 4 : 2, i);
      shots.push_back({name, PlaneTarget(), X_WT, !water, true});
      plane["board_image"] = name;
      plane["stripes"] = json::array();
      const std::vector<double> steps = PlaneSteps(truth, X_WT, water, size.steps_per_plane);
      for (size_t j = 0; j < steps.size(); ++j) {
        const double step = steps[j];
        std::snprintf(name, sizeof name, "step%d_plane_%02d_stripe_%02zu.png", water ? 4 : 2, i, j);
        shots.push_back({name, PlaneTarget(), X_WT, !water, true, true, step});
        plane["stripes"].push_back({{"image", name}, {"step", step}});
      }
      (*manifest)[key].push_back(plane);
    }
  }
  // the in-air boards beyond the 12 base poses last: every other image keeps its index (its noise stream) of the
  // 12-view set of before
  for (int k = 12; k < size.in_air_boards; ++k) in_air_board(k);
  return shots;
}

// a shot's wall seconds (render + write), and its thread's CPU seconds rendering and writing the PNG (the
// CPU figures do not depend on the machine's load)
struct ShotSeconds {
  double wall_s = 0.0, cpu_s = 0.0, write_cpu_s = 0.0;
};

// now: the wall clock and the calling thread's CPU clock (the ShotSeconds of a difference)
ShotSeconds Now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(),
          static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec), 0.0};
}

// {"passive_s", "stripe_s"} the summed per-image wall seconds by kind (render + write), {"passive_cpu_s",
// "stripe_cpu_s"} their render's thread CPU seconds, "png_write_cpu_s" the PNG writing's, "images"
json TimingJson(const std::vector<Shot>& shots, const std::vector<ShotSeconds>& seconds) {
  double wall[2] = {0.0, 0.0}, cpu[2] = {0.0, 0.0}, write = 0.0;
  for (size_t k = 0; k < shots.size(); ++k) {
    wall[shots[k].stripe] += seconds[k].wall_s;
    cpu[shots[k].stripe] += seconds[k].cpu_s;
    write += seconds[k].write_cpu_s;
  }
  return {{"passive_s", wall[0]},   {"stripe_s", wall[1]},      {"passive_cpu_s", cpu[0]},
          {"stripe_cpu_s", cpu[1]}, {"png_write_cpu_s", write}, {"images", shots.size()}};
}

}  // namespace

Eigen::Isometry3d InAirBoardPose(int k) { return BoardPose(k, 0.45, 0.025, 0.06, 0.05); }

optics::LaserScannerConfig QuickNominalScanner() {
  optics::LaserScannerConfig c;
  c.camera.width_px = 960;
  c.camera.height_px = 600;
  c.camera.fx_px = c.camera.fy_px = 950.0;
  c.camera.cx_px = 479.5;
  c.camera.cy_px = 299.5;
  return c;
}

CalibrationSetSize QuickCalibrationSet() {
  return {.in_air_boards = 7,
          .in_air_planes = 4,
          .water_boards = 5,
          .water_planes = 4,
          .steps_per_plane = 4,
          .row_stride = 20,
          .cone_family = false};
}

optics::LaserScannerConfig TruthScanner(const optics::LaserScannerConfig& nominal, std::uint64_t seed) {
  sim::Rng rng(seed, sim::StreamId("laser_calibrate.truth"), 0);
  optics::LaserScannerConfig t = nominal;
  const auto pm = [&rng](double a) { return rng.Uniform(-a, a); };
  for (optics::PortConfig* port : {&t.camera_port, &t.laser_port}) {
    const double tilt = rng.Uniform(1.0, 3.0) * kDeg, azimuth = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    port->normal = Tilted(port->normal.normalized(), tilt, azimuth);
    port->inner_offset_m += pm(0.005);
  }
  t.camera_port.inner_offset_m = std::max(t.camera_port.inner_offset_m, 0.006);  // the centre stays inside
  t.camera.fx_px *= 1.0 + pm(0.005);
  t.camera.fy_px *= 1.0 + pm(0.005);
  t.camera.cx_px += pm(3.0);
  t.camera.cy_px += pm(3.0);
  t.mirror.step_deg *= 1.0 + pm(0.005);
  t.mirror.surface_offset_m += pm(0.0005);
  t.mirror.X_CM.rpy_deg += Eigen::Vector3d(pm(1.0), pm(1.0), pm(1.0));
  t.mirror.X_CM.translation_m += Eigen::Vector3d(0.0, pm(0.003), pm(0.003));
  t.laser.X_CL.translation_m += Eigen::Vector3d(pm(0.003), pm(0.003), pm(0.003));
  t.Validate("truth");
  return t;
}

json RenderCalibrationSet(const optics::LaserScannerConfig& nominal, const optics::LaserScannerConfig& truth,
                          const CalibrationSetSize& size, std::uint64_t seed, const fs::path& images_dir, int threads) {
  fs::create_directories(images_dir);
  json manifest;
  manifest["format"] = "seatwin laser calibration set 1";
  manifest["nominal_description"] = "nominal.json";
  manifest["pixel_unit"] = "16-bit PNG holding the ADC's DN";
  manifest["board"] = BoardJson(scenes::ChessboardTarget{});
  manifest["plane_board"] = BoardJson(PlaneTarget());
  manifest["row_stride"] = size.row_stride;
  manifest["cone_family"] = size.cone_family;
  const std::vector<Shot> shots = PlanShots(size, truth, &manifest);
  // one image per worker at a time (each image's randomness is its own stream: any thread count)
  std::vector<ShotSeconds> seconds(shots.size());
  sim::ParallelFor(threads, shots.size(), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const ShotSeconds t0 = Now();
      const sensors::laser::LaserImage im = RenderShot(shots[k], truth, seed, k, 1);
      const ShotSeconds t1 = Now();
      render::WriteScaledImage((images_dir / shots[k].file).string(), im.width, im.height, 1, im.dn.data(), 65535.0f,
                               true);
      const ShotSeconds t2 = Now();
      seconds[k] = {t2.wall_s - t0.wall_s, t1.cpu_s - t0.cpu_s, t2.cpu_s - t1.cpu_s};
    }
  });
  WriteFileAtomically(images_dir / "nominal.json", DescriptionToJson(nominal));
  WriteFileAtomically(images_dir / "manifest.json", manifest.dump(2) + "\n");  // last: the set is complete
  return TimingJson(shots, seconds);
}

}  // namespace seatwin::studies
