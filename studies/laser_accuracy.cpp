// The laser scanner's accuracy experiments (laser_accuracy.h): render once with the truth, triangulate with
// any description, measure the prism and the wall.
#include "studies/laser_accuracy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>

#include "scenes/mesh_builders.h"
#include "scenes/tank.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_scan.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
#include "studies/plot.h"

namespace seatwin::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPrismEdgeM = 0.2, kPrismBaseAngleDeg = 58.0, kPrismLengthM = 0.082;
constexpr double kPrismApexDeg = 180.0 - 2.0 * kPrismBaseAngleDeg;
}  // namespace

std::vector<int> StepGrid::Steps() const {
  std::vector<int> s;
  for (int k = begin; k <= end; k += stride) s.push_back(k);
  return s;
}

std::vector<StripeDetection> ScanDetections(const optics::LaserScannerConfig& truth, const render::RayScene& scene,
                                            const std::vector<int>& steps, int row_stride, std::uint64_t seed,
                                            std::uint64_t image_index0, int threads) {
  const optics::LaserScannerOptics optics = optics::BuildOptics(truth);
  const sensors::laser::PeakDetector detector = sensors::laser::PeakDetectorFromName(truth.triangulation.detector);
  std::vector<std::vector<StripeDetection>> per(steps.size());
  sim::ParallelFor(threads, steps.size(), 1, [&](int, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const sensors::laser::StepImage img = sensors::laser::RenderStep(
          truth, optics, scene, Eigen::Isometry3d::Identity(), steps[i], seed, image_index0 + i,
          sensors::laser::RenderOptions{.band = true});
      for (int row = 0; row < img.height(); row += row_stride) {
        const sensors::laser::RowPeak peak = sensors::laser::DetectRowPeak(img, row, detector,
                                                                           truth.triangulation.detection_threshold_dn);
        if (!peak.valid) continue;
        const bool lit = std::isfinite(img.truth.column_px[row]);
        per[i].push_back({steps[i], Eigen::Vector2d(peak.column_px, row), lit ? img.truth.object_id[row] : -1});
      }
    }
  });
  std::vector<StripeDetection> out;
  for (auto& p : per) out.insert(out.end(), p.begin(), p.end());
  return out;
}

namespace {
// the description with the method and the scan's steps of the grid
optics::LaserScannerConfig OnGrid(const optics::LaserScannerConfig& description, const std::string& method,
                                  const StepGrid& grid) {
  optics::LaserScannerConfig c = description;
  c.triangulation.method = method;
  c.scan.step_begin = grid.begin;
  c.scan.step_end = grid.end;
  c.scan.step_stride = grid.stride;
  return c;
}
}  // namespace

DescriptionModel::DescriptionModel(const optics::LaserScannerConfig& description, const std::string& method,
                                   const StepGrid& grid)
    : optics_(optics::BuildOptics(OnGrid(description, method, grid))), method_(method), grid_(grid) {
  sheets_ = sensors::laser::CalibrateScan(OnGrid(description, method, grid), optics_);
}

std::optional<Eigen::Vector3d> DescriptionModel::Triangulate(const StripeDetection& d) const {
  const int offset = d.step - grid_.begin;
  if (offset < 0 || offset % grid_.stride != 0) return std::nullopt;
  const auto j = static_cast<std::size_t>(offset / grid_.stride);
  if (j >= sheets_.size()) return std::nullopt;
  const optics::Triangulation t = sensors::laser::TriangulatePixel(optics_, sheets_[j], d.uv_px, method_);
  if (!t.valid || !t.p_C.allFinite()) return std::nullopt;
  return t.p_C;
}

std::vector<Eigen::Vector3d> TriangulateDetections(const DescriptionModel& model,
                                                   const std::vector<StripeDetection>& detections, int object_id,
                                                   int threads) {
  std::vector<std::optional<Eigen::Vector3d>> p(detections.size());
  sim::ParallelFor(threads, detections.size(), 512, [&](int, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      if (object_id < 0 || detections[i].object_id == object_id) p[i] = model.Triangulate(detections[i]);
  });
  std::vector<Eigen::Vector3d> out;
  for (const auto& q : p)
    if (q) out.push_back(*q);
  return out;
}

Eigen::Isometry3d PrismPose(int k, int count) {
  const double f = count > 1 ? static_cast<double>(k) / (count - 1) : 0.0;
  const double range_m = 0.6 + 0.6 * f;
  const double turn = (15.0 + 150.0 * f) * kDeg;              // about z_C
  const double roll = 15.0 * std::sin(2.3 * k + 0.4) * kDeg;  // about the prism's ridge (y_P)
  const double pitch = 2.0 * std::cos(1.7 * k + 0.2) * kDeg;  // about its base edge (x_P)
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.06 + 0.02 * std::sin(1.3 * k), 0.0, range_m);
  X.linear() = (Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

namespace {
// a square of side `size_m` in the z = 0 plane of the transform
scenes::TriangleMesh Square(double size_m, const Eigen::Isometry3d& X) {
  const float h = static_cast<float>(0.5 * size_m);
  scenes::TriangleMesh local;
  local.vertices = {{-h, -h, 0.f}, {h, -h, 0.f}, {h, h, 0.f}, {-h, h, 0.f}};
  local.triangles = {{0, 2, 1}, {0, 3, 2}};
  scenes::TriangleMesh out;
  scenes::AppendMesh(&out, local, X);
  return out;
}
}  // namespace

scenes::Scene PrismScene(const Eigen::Isometry3d& X_CP) {
  scenes::Scene s;
  scenes::SceneObject prism{.name = "prism", .material_id = 0, .mesh = {}};
  scenes::AppendMesh(&prism.mesh, scenes::MakeTankPrism(kPrismEdgeM, kPrismBaseAngleDeg, kPrismLengthM), X_CP);
  s.objects.push_back(prism);
  s.objects.push_back({.name = "base", .material_id = 0, .mesh = Square(1.6, X_CP)});
  return s;
}

scenes::Scene WallScene(double range_m) {
  scenes::Scene s;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, range_m);
  s.objects.push_back({.name = "wall", .material_id = 0, .mesh = Square(4.0, X)});
  return s;
}

scenes::Scene GaugeScene(double range_m) {
  scenes::Scene s;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.08 * range_m, 0, range_m);
  s.objects.push_back({.name = "base", .material_id = 0, .mesh = Square(1.6, X)});
  for (int i = 0; i < 3; ++i) {
    scenes::SceneObject g{.name = "gauge", .material_id = 0, .mesh = {}};
    const Eigen::Vector3d centre = X.translation() + Eigen::Vector3d(0.0, 0.06 * (i - 1), -0.0045);
    scenes::AppendMesh(&g.mesh, scenes::MakeBox(Eigen::Vector3d(kGaugeLengthsM[i], 0.035, 0.009)),
                       scenes::MakeTransform(centre));
    s.objects.push_back(g);
  }
  return s;
}

AccuracyOptions DefaultAccuracyOptions(bool quick, std::uint64_t seed, int threads) {
  AccuracyOptions o;
  o.seed = seed;
  o.threads = threads;
  if (quick) {
    o.prism_poses = 4;
    o.wall_ranges_m = {0.5, 1.0, 1.5};
    o.gauge_ranges_m = {0.6};
    o.gauge_step_stride = 4;
    o.grid.stride = 32;
    o.row_stride = 8;
  }
  return o;
}

namespace {
// the grid's steps within `margin` steps of those whose stripe hits object 0 (or, `gauges`, 1–3) in a
// coarse pre-pass
std::vector<int> StepsOnObject(const std::vector<StripeDetection>& coarse, const StepGrid& grid, int margin,
                               bool gauges = false) {
  int lo = grid.end, hi = grid.begin;
  for (const StripeDetection& d : coarse)
    if (gauges ? d.object_id >= 1 : d.object_id == 0) {
      lo = std::min(lo, d.step);
      hi = std::max(hi, d.step);
    }
  std::vector<int> out;
  for (int s : grid.Steps())
    if (s >= lo - margin && s <= hi + margin) out.push_back(s);
  return out;
}
}  // namespace

// the gauges at every range in water and in air, on one grid of every gauge_step_stride over the steps that
// light a gauge at some range (a pre-pass per range)
template <class Scan>
void RenderGaugeScans(const optics::LaserScannerConfig& truth, const AccuracyOptions& o, const Scan& scan,
                      AccuracyScans* s) {
  const StepGrid coarse{o.grid.begin, o.grid.end, o.grid.stride};
  int lo = o.grid.end, hi = o.grid.begin;
  std::vector<std::unique_ptr<render::RayScene>> rays;
  for (double r : o.gauge_ranges_m) {
    rays.push_back(render::RayScene::Build(GaugeScene(r)));
    const std::vector<int> on = StepsOnObject(scan(truth, *rays.back(), coarse.Steps(), o.row_stride), coarse,
                                              coarse.stride, true);
    if (on.empty()) continue;
    lo = std::min(lo, on.front());
    hi = std::max(hi, on.back());
  }
  s->gauge_grid = {lo, std::max(lo, hi), o.gauge_step_stride};
  optics::LaserScannerConfig air = truth;
  air.in_air = true;
  for (const auto& r : rays) {
    s->gauge_water.push_back(scan(truth, *r, s->gauge_grid.Steps(), o.row_stride));
    s->gauge_air.push_back(scan(air, *r, s->gauge_grid.Steps(), o.row_stride));
  }
}

AccuracyScans RenderAccuracyScans(const optics::LaserScannerConfig& truth, const AccuracyOptions& o) {
  AccuracyScans s;
  std::uint64_t image = 0;
  const auto scan = [&](const optics::LaserScannerConfig& c, const render::RayScene& rays,
                        const std::vector<int>& steps, int row_stride) {
    std::vector<StripeDetection> d = ScanDetections(c, rays, steps, row_stride, o.seed, image, o.threads);
    image += steps.size();
    return d;
  };
  // the prism: the steps that light it (a pre-pass every 4th grid step), then every grid step there
  const StepGrid coarse{o.grid.begin, o.grid.end, 4 * o.grid.stride};
  for (int k = 0; k < o.prism_poses; ++k) {
    const auto rays = render::RayScene::Build(PrismScene(PrismPose(k, o.prism_poses)));
    const auto pre = scan(truth, *rays, coarse.Steps(), 4 * o.row_stride);
    s.prism.push_back(scan(truth, *rays, StepsOnObject(pre, o.grid, coarse.stride), o.row_stride));
  }
  // the wall: every other grid step
  std::vector<int> wall_steps;
  for (int st = o.grid.begin; st <= o.grid.end; st += 2 * o.grid.stride) wall_steps.push_back(st);
  optics::LaserScannerConfig air = truth;
  air.in_air = true;
  for (double r : o.wall_ranges_m) {
    const auto rays = render::RayScene::Build(WallScene(r));
    s.wall_water.push_back(scan(truth, *rays, wall_steps, o.row_stride));
    s.wall_air.push_back(scan(air, *rays, wall_steps, o.row_stride));
  }
  RenderGaugeScans(truth, o, scan, &s);
  return s;
}

namespace {
// the three blocks of one gauge scan, each from its own points and their steps
std::vector<GaugeMeasurement> MeasureGauges(const DescriptionModel& model, const std::vector<StripeDetection>& det,
                                            std::uint64_t seed) {
  std::vector<GaugeMeasurement> out;
  for (int id = 1; id <= 3; ++id) {
    std::vector<Eigen::Vector3d> p;
    std::vector<int> steps;
    for (const StripeDetection& d : det)
      if (d.object_id == id)
        if (const auto q = model.Triangulate(d)) {
          p.push_back(*q);
          steps.push_back(d.step);
        }
    out.push_back(MeasureGauge(p, steps, {.threshold_m = 0.002, .seed = seed}));
  }
  return out;
}

void Append(std::vector<GaugeMeasurement>* dst, const std::vector<GaugeMeasurement>& src) {
  dst->insert(dst->end(), src.begin(), src.end());
}
}  // namespace

AccuracyFigures MeasureAccuracy(const optics::LaserScannerConfig& description, const std::string& method,
                                const AccuracyScans& scans, const AccuracyOptions& o, bool full) {
  AccuracyFigures f;
  const DescriptionModel water(description, method, o.grid);
  for (std::size_t k = 0; k < scans.prism.size(); ++k) {
    const auto prism = TriangulateDetections(water, scans.prism[k], 0, o.threads);
    const auto base = TriangulateDetections(water, scans.prism[k], 1, o.threads);
    f.prism.push_back(MeasurePrism(prism, base, Eigen::Vector3d::Zero(), {.seed = o.seed + k}));
  }
  for (const auto& w : scans.wall_water)
    f.wall_water.push_back(MeasureFlatness(TriangulateDetections(water, w, 0, o.threads)));
  if (!full) return f;
  const DescriptionModel gauge_water(description, method, scans.gauge_grid);
  for (const auto& g : scans.gauge_water) Append(&f.gauge_water, MeasureGauges(gauge_water, g, o.seed));
  optics::LaserScannerConfig in_air = description;
  in_air.in_air = true;
  in_air.triangulation.cone_family.reset();  // fitted in water
  const DescriptionModel air_model(in_air, method, o.grid);
  for (const auto& w : scans.wall_air)
    f.wall_air.push_back(MeasureFlatness(TriangulateDetections(air_model, w, 0, o.threads)));
  const DescriptionModel gauge_air(in_air, method, scans.gauge_grid);
  for (const auto& g : scans.gauge_air) Append(&f.gauge_air, MeasureGauges(gauge_air, g, o.seed));
  return f;
}

namespace {
std::pair<double, double> MeanStd(const std::vector<double>& x) {
  if (x.empty()) return {0.0, 0.0};
  double m = 0.0, v = 0.0;
  for (double a : x) m += a;
  m /= x.size();
  for (double a : x) v += (a - m) * (a - m);
  return {m, x.size() > 1 ? std::sqrt(v / (x.size() - 1)) : 0.0};
}
}  // namespace

json PrismSummary(const std::vector<PrismMeasurement>& prism) {
  std::vector<double> edge, angle;
  json poses = json::array();
  for (const PrismMeasurement& m : prism) {
    poses.push_back({{"valid", m.valid},
                     {"edge_mm", m.edge_m * 1e3},
                     {"apex_angle_deg", m.apex_angle_deg},
                     {"face_points", {m.face_points[0], m.face_points[1]}},
                     {"base_points", m.base_points},
                     {"face_rms_mm", {m.face_rms_m[0] * 1e3, m.face_rms_m[1] * 1e3}}});
    if (!m.valid) continue;
    edge.push_back(std::abs(m.edge_m - kPrismEdgeM) * 1e3);
    angle.push_back(std::abs(m.apex_angle_deg - kPrismApexDeg));
  }
  const auto [em, es] = MeanStd(edge);
  const auto [am, as] = MeanStd(angle);
  return {{"edge_mean_mm", em},  {"edge_std_mm", es},          {"angle_mean_deg", am},
          {"angle_std_deg", as}, {"valid_poses", edge.size()}, {"poses", poses}};
}

json GaugeSummary(const std::vector<GaugeMeasurement>& gauge) {
  std::vector<double> err;
  json blocks = json::array();
  for (std::size_t i = 0; i < gauge.size(); ++i) {
    const double truth_m = kGaugeLengthsM[i % 3];
    blocks.push_back({{"valid", gauge[i].valid},
                      {"true_mm", truth_m * 1e3},
                      {"length_mm", gauge[i].length_m * 1e3},
                      {"stripes", gauge[i].stripes}});
    if (gauge[i].valid) err.push_back(std::abs(gauge[i].length_m - truth_m) * 1e3);
  }
  const auto [m, sd] = MeanStd(err);
  return {{"error_mean_mm", m}, {"error_std_mm", sd}, {"valid", err.size()}, {"blocks", blocks}};
}

json FlatnessSummary(const std::vector<Flatness>& wall, const std::vector<double>& ranges_m) {
  json out = json::array();
  for (std::size_t i = 0; i < wall.size(); ++i)
    out.push_back({{"range_m", ranges_m[i]},
                   {"points", wall[i].points},
                   {"mean_abs_mm", wall[i].mean_abs_m * 1e3},
                   {"rms_mm", wall[i].rms_m * 1e3},
                   {"max_abs_mm", wall[i].max_abs_m * 1e3}});
  return out;
}

namespace {

double WorstMaxMm(const std::vector<Flatness>& wall) {
  double w = 0.0;
  for (const Flatness& f : wall) w = std::max(w, f.max_abs_m * 1e3);
  return w;
}

double SumMeanAbsMm(const std::vector<Flatness>& wall) {
  double s = 0.0;
  for (const Flatness& f : wall) s += f.mean_abs_m * 1e3;
  return s;
}

std::ofstream OpenCsv(const fs::path& p) {
  std::ofstream os(p);
  if (!os) throw sim::InputError(sim::FileLocation{p.string()}, "cannot write " + p.string());
  return os;
}

// accuracy_wall.csv (flatness per way, medium, range), accuracy_prism.csv (per way and pose)
void WriteAccuracyCsv(const fs::path& dir, const std::vector<std::pair<std::string, AccuracyFigures>>& ways,
                      const AccuracyOptions& o) {
  std::ofstream w = OpenCsv(dir / "accuracy_wall.csv");
  w << "way,water,range_m,points,mean_abs_mm,rms_mm,max_abs_mm\n";
  for (std::size_t k = 0; k < ways.size(); ++k)
    for (int water = 1; water >= 0; --water) {
      const auto& wall = water ? ways[k].second.wall_water : ways[k].second.wall_air;
      for (std::size_t i = 0; i < wall.size(); ++i)
        w << k << "," << water << "," << o.wall_ranges_m[i] << "," << wall[i].points << "," << wall[i].mean_abs_m * 1e3
          << "," << wall[i].rms_m * 1e3 << "," << wall[i].max_abs_m * 1e3 << "\n";
    }
  std::ofstream p = OpenCsv(dir / "accuracy_prism.csv");
  p << "way,pose,valid,edge_error_mm,angle_error_deg\n";
  for (std::size_t k = 0; k < ways.size(); ++k)
    for (std::size_t i = 0; i < ways[k].second.prism.size(); ++i) {
      const PrismMeasurement& m = ways[k].second.prism[i];
      p << k << "," << i << "," << m.valid << "," << (m.edge_m - kPrismEdgeM) * 1e3 << ","
        << m.apex_angle_deg - kPrismApexDeg << "\n";
    }
}

// Fig 7.8: the water wall at 1 m (or the nearest range) with planes and with cones, the estimated calibration
void WriteFig78Csv(const fs::path& dir, const optics::LaserScannerConfig& estimate, const AccuracyScans& scans,
                   const AccuracyOptions& o) {
  std::size_t r = 0;
  for (std::size_t i = 0; i < o.wall_ranges_m.size(); ++i)
    if (std::abs(o.wall_ranges_m[i] - 1.0) < std::abs(o.wall_ranges_m[r] - 1.0)) r = i;
  for (const char* method : {"plane", "cone"}) {
    const DescriptionModel m(estimate, method, o.grid);
    const auto pts = TriangulateDetections(m, scans.wall_water[r], 0, o.threads);
    const Flatness f = MeasureFlatness(pts);
    std::ofstream os = OpenCsv(dir / (std::string("accuracy_fig78_") + method + ".csv"));
    os << "x_m,y_m,d_mm\n";
    for (std::size_t i = 0; i < pts.size(); i += 3)
      os << pts[i].x() << "," << pts[i].y() << "," << f.plane.Distance(pts[i]) * 1e3 << "\n";
  }
}

}  // namespace

json RunAccuracyExperiments(const optics::LaserScannerConfig& estimate, const optics::LaserScannerConfig& truth,
                            std::uint64_t seed, int threads, bool quick, const fs::path& out_dir) {
  const AccuracyOptions o = DefaultAccuracyOptions(quick, seed, threads);
  const AccuracyScans scans = RenderAccuracyScans(truth, o);
  optics::LaserScannerConfig truth_desc = truth;
  truth_desc.triangulation.cone_family.reset();
  const std::vector<std::pair<std::string, AccuracyFigures>> ways = {
      {"true_cone", MeasureAccuracy(truth_desc, "cone", scans, o)},
      {"estimated_cone", MeasureAccuracy(estimate, "cone", scans, o)},
      {"estimated_plane", MeasureAccuracy(estimate, "plane", scans, o)},
      {"true_ray", MeasureAccuracy(truth_desc, "ray", scans, o, false)}};
  json acc;
  acc["ways"] = json::object();
  for (const auto& [name, f] : ways)
    acc["ways"][name] = {{"prism", PrismSummary(f.prism)},
                         {"wall_water", FlatnessSummary(f.wall_water, o.wall_ranges_m)},
                         {"wall_air", FlatnessSummary(f.wall_air, o.wall_ranges_m)},
                         {"gauge_water", GaugeSummary(f.gauge_water)},
                         {"gauge_air", GaugeSummary(f.gauge_air)},
                         {"wall_water_worst_max_mm", WorstMaxMm(f.wall_water)},
                         {"wall_air_worst_max_mm", WorstMaxMm(f.wall_air)}};
  acc["prism_poses"] = o.prism_poses;
  acc["step_stride"] = o.grid.stride;
  acc["row_stride"] = o.row_stride;
  json out;
  const json& est = acc["ways"]["estimated_cone"];
  out["prism"] = {{"edge_mean_mm", est["prism"]["edge_mean_mm"]},
                  {"edge_std_mm", est["prism"]["edge_std_mm"]},
                  {"angle_mean_deg", est["prism"]["angle_mean_deg"]},
                  {"angle_std_deg", est["prism"]["angle_std_deg"]}};
  const double true_sum = SumMeanAbsMm(ways[0].second.wall_water);
  out["ratio_estimated_over_true_wall"] = true_sum > 0.0 ? SumMeanAbsMm(ways[1].second.wall_water) / true_sum : 0.0;
  out["gauge"] = {{"water_error_mean_mm", est["gauge_water"]["error_mean_mm"]},
                  {"air_error_mean_mm", est["gauge_air"]["error_mean_mm"]}};
  out["wall"] = {{"water_worst_max_mm", est["wall_water_worst_max_mm"]},
                 {"air_worst_max_mm", est["wall_air_worst_max_mm"]},
                 {"water", est["wall_water"]},
                 {"air", est["wall_air"]}};
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    WriteAccuracyCsv(out_dir, ways, o);
    WriteFig78Csv(out_dir, estimate, scans, o);
    const std::string warning = PlotStudy("laser-accuracy", out_dir);
    if (!warning.empty()) acc["plot_warning"] = warning;
  }
  out["accuracy"] = acc;
  return out;
}

}  // namespace seatwin::studies
