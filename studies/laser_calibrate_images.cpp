// The lab half of `seatwin laser-calibrate`: the calibration from a set's images and manifest alone
// (laser_calibrate.h; docs/laser.md §9.6). Reads nothing of the truth.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "optics/calib_camera_in_air.h"
#include "optics/calib_camera_viewport.h"
#include "optics/calib_laser_in_air.h"
#include "optics/calib_laser_viewport.h"
#include "optics/cone_family.h"
#include "sensors/laser/calib_stripes.h"
#include "sensors/laser/laser_image.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
#include "sim/pose.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string ReadText(const fs::path& p) {
  std::ifstream is(p);
  if (!is) throw sim::InputError(sim::FileLocation{p.string()}, "cannot read " + p.string());
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// the manifest's key, or an InputError naming it
const json& Key(const json& j, const std::string& key, const fs::path& file) {
  if (!j.is_object() || !j.contains(key))
    throw sim::InputError(sim::FileLocation{file.string()}, key, "a value", "nothing");
  return j.at(key);
}

struct BoardSpec {
  int corners_x = 9, corners_y = 6;
  std::vector<Eigen::Vector3d> P_T;  ///< ChessboardCorners_T order
};

BoardSpec ReadBoard(const json& j, const fs::path& file) {
  BoardSpec b{Key(j, "corners_x", file).get<int>(), Key(j, "corners_y", file).get<int>(), {}};
  const double s = Key(j, "square_m", file).get<double>();
  for (int y = 0; y < b.corners_y; ++y)
    for (int x = 0; x < b.corners_x; ++x) b.P_T.emplace_back(x * s, y * s, 0.0);
  return b;
}

// the set as the command reads it
struct CalibrationSet {
  fs::path dir, manifest_file;
  json manifest;
  optics::LaserScannerConfig nominal;
  BoardSpec board, plane_board;
  int row_stride = 10;
};

CalibrationSet ReadSet(const fs::path& dir) {
  CalibrationSet s;
  s.dir = dir;
  s.manifest_file = dir / "manifest.json";
  try {
    s.manifest = json::parse(ReadText(s.manifest_file));
  } catch (const json::exception& e) {
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()}, std::string("not JSON: ") + e.what());
  }
  const fs::path nominal = dir / Key(s.manifest, "nominal_description", s.manifest_file).get<std::string>();
  s.nominal = DescriptionFromJson(ReadText(nominal), nominal.string());
  s.board = ReadBoard(Key(s.manifest, "board", s.manifest_file), s.manifest_file);
  s.plane_board = ReadBoard(Key(s.manifest, "plane_board", s.manifest_file), s.manifest_file);
  s.row_stride = std::max(1, Key(s.manifest, "row_stride", s.manifest_file).get<int>());
  return s;
}

// corners of every listed image (in parallel: each image's detection is its own)
std::vector<optics::ChessboardDetection> DetectBoards(const CalibrationSet& s, const std::vector<std::string>& files,
                                                      const BoardSpec& b, int threads) {
  std::vector<optics::ChessboardDetection> out(files.size());
  sim::ParallelFor(threads, files.size(), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const optics::GrayImage im = optics::ReadGrayImage((s.dir / files[k]).string());
      out[k] = optics::DetectChessboardCorners(im.view(), b.corners_x, b.corners_y);
    }
  });
  return out;
}

std::vector<std::string> Files(const json& list) {
  std::vector<std::string> out;
  for (const json& f : list) out.push_back(f.get<std::string>());
  return out;
}

std::vector<std::string> PlaneBoardFiles(const CalibrationSet& s, const char* key) {
  std::vector<std::string> out;
  for (const json& p : Key(s.manifest, key, s.manifest_file)) out.push_back(Key(p, "board_image", s.manifest_file));
  return out;
}

// step 1 (§4.1.1): calibrateCamera over the in-air boards found
optics::InAirCameraCalibration Step1(const CalibrationSet& s, int threads, json* report) {
  const std::vector<std::string> files = Files(Key(s.manifest, "in_air_boards", s.manifest_file));
  const auto found = DetectBoards(s, files, s.board, threads);
  std::vector<std::vector<Eigen::Vector3d>> P_T;
  std::vector<std::vector<Eigen::Vector2d>> uv;
  for (const auto& d : found)
    if (d.found) {
      P_T.push_back(s.board.P_T);
      uv.push_back(d.corners_px);
    }
  if (P_T.size() < 3)
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()}, "in_air_boards", "≥ 3 boards found",
                          std::to_string(P_T.size()));
  const auto r = optics::CalibrateCameraInAir(P_T, uv, s.nominal.camera.width_px, s.nominal.camera.height_px);
  (*report)["steps"]["1_camera_in_air"] = {
      {"rms", r.rms_px}, {"unit", "px"}, {"views", P_T.size()}, {"views_listed", files.size()}};
  return r;
}

// a board's plane in C: z_T = 0 (the order of its corners, reversed or not, does not change it)
optics::Plane3 BoardPlane(const Eigen::Isometry3d& X_CT) {
  const Eigen::Vector3d n = X_CT.linear().col(2);
  return {n, n.dot(X_CT.translation())};
}

// the pixels a projection plane's board covers (its corners' box widened by two squares): no stripe there
struct PixelBox {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
  bool Contains(const Eigen::Vector2d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
};
PixelBox BoardBox(const optics::ChessboardDetection& d, const BoardSpec& b) {
  PixelBox box{d.corners_px[0], d.corners_px[0]};
  for (const auto& c : d.corners_px) {
    box.lo = box.lo.cwiseMin(c);
    box.hi = box.hi.cwiseMax(c);
  }
  const double square = std::max((box.hi.x() - box.lo.x()) / (b.corners_x - 1),
                                 (box.hi.y() - box.lo.y()) / (b.corners_y - 1));
  box.lo.array() -= 2.0 * square;
  box.hi.array() += 2.0 * square;
  return box;
}

// one projection plane as located: its plane in C and where its board is in the image
struct LocatedPlane {
  bool ok = false;
  optics::Plane3 plane_C;
  PixelBox board;
};

// step 3 (§4.1.3): Ω_C from the underwater boards and the underwater planes' boards (whose poses locate the
// planes of step 4), from the nominal port and PnP starts through step 1's intrinsics
optics::CameraViewportResult Step3(const CalibrationSet& s, const optics::PinholeIntrinsics& k, int threads,
                                   std::vector<LocatedPlane>* water_planes, json* report) {
  const std::vector<std::string> boards = Files(Key(s.manifest, "water_boards", s.manifest_file));
  const std::vector<std::string> plane_boards = PlaneBoardFiles(s, "water_planes");
  const auto found_boards = DetectBoards(s, boards, s.board, threads);
  const auto found_planes = DetectBoards(s, plane_boards, s.plane_board, threads);
  std::vector<optics::ChessboardView> views;
  const auto add = [&](const optics::ChessboardDetection& d, const BoardSpec& b) {
    optics::ChessboardView v{d.corners_px, b.P_T, {}};
    v.X_CO_start = optics::EstimateBoardPose(k, v.P_O, v.uv_px);
    views.push_back(std::move(v));
  };
  for (const auto& d : found_boards)
    if (d.found) add(d, s.board);
  std::vector<int> plane_view(plane_boards.size(), -1);
  for (size_t i = 0; i < found_planes.size(); ++i)
    if (found_planes[i].found) {
      plane_view[i] = static_cast<int>(views.size());
      add(found_planes[i], s.plane_board);
    }
  if (views.size() < 2)
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()}, "water_boards", "≥ 2 boards found",
                          std::to_string(views.size()));
  const optics::FlatPortGeometry nominal = optics::MakePortGeometry(s.nominal.camera_port, s.nominal);
  const optics::CameraViewportResult r = optics::CalibrateCameraViewport(optics::Pinhole(k), nominal, views);
  water_planes->assign(plane_boards.size(), {});
  for (size_t i = 0; i < plane_boards.size(); ++i)
    if (plane_view[i] >= 0)
      (*water_planes)[i] = {true, BoardPlane(r.X_CO[plane_view[i]]), BoardBox(found_planes[i], s.plane_board)};
  (*report)["steps"]["3_camera_viewport"] = {{"rms", r.rms_rad},
                                             {"unit", "rad"},
                                             {"views", views.size()},
                                             {"iterations", r.iterations},
                                             {"converged", r.converged}};
  return r;
}

// the in-air planes located by their boards seen through the calibrated Ω_C in air
std::vector<LocatedPlane> LocateInAirPlanes(const CalibrationSet& s, const optics::PinholeIntrinsics& k,
                                            const optics::FlatPortGeometry& port_in_air, int threads) {
  const std::vector<std::string> files = PlaneBoardFiles(s, "in_air_planes");
  const auto found = DetectBoards(s, files, s.plane_board, threads);
  std::vector<LocatedPlane> out(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    if (!found[i].found) continue;
    optics::ChessboardView v{found[i].corners_px, s.plane_board.P_T, {}};
    v.X_CO_start = optics::EstimateBoardPose(k, v.P_O, v.uv_px);
    out[i] = {true, BoardPlane(optics::EstimateBoardPoseThroughPort(optics::Pinhole(k), port_in_air, v)),
              BoardBox(found[i], s.plane_board)};
  }
  return out;
}

// stripe points of the listed planes: every row_stride-th row's peak (the nominal description's detector)
// outside the plane's board, its ray through `camera` ∩ the plane
std::vector<optics::LaserPlanePoint> StripePoints(const CalibrationSet& s, const char* key,
                                                  const std::vector<LocatedPlane>& planes,
                                                  const optics::RefractiveCamera& camera, int threads) {
  struct Job {
    std::string file;
    double step;
    const LocatedPlane* plane;
  };
  std::vector<Job> jobs;
  const json& list = Key(s.manifest, key, s.manifest_file);
  for (size_t i = 0; i < list.size() && i < planes.size(); ++i)
    if (planes[i].ok)
      for (const json& st : Key(list[i], "stripes", s.manifest_file))
        jobs.push_back({Key(st, "image", s.manifest_file), Key(st, "step", s.manifest_file).get<double>(), &planes[i]});
  const auto detector = sensors::laser::PeakDetectorFromName(s.nominal.triangulation.detector);
  std::vector<std::vector<optics::LaserPlanePoint>> per(jobs.size());
  sim::ParallelFor(threads, jobs.size(), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const optics::GrayImage g = optics::ReadGrayImage((s.dir / jobs[k].file).string());
      const sensors::laser::LaserImage im{g.width, g.height, g.values};
      for (const Eigen::Vector2d& uv : sensors::laser::DetectStripe(
               im, detector, s.nominal.triangulation.detection_threshold_dn, {.row_stride = s.row_stride})) {
        if (jobs[k].plane->board.Contains(uv)) continue;
        const optics::CameraRay ray = camera.PixelToWaterRay(uv);
        double t = 0.0;
        if (ray.valid && optics::IntersectPlane(ray.water, jobs[k].plane->plane_C, &t))
          per[k].push_back({jobs[k].step, ray.water.At(t)});
      }
    }
  });
  std::vector<optics::LaserPlanePoint> out;
  for (const auto& p : per) out.insert(out.end(), p.begin(), p.end());
  return out;
}

sim::PoseConfig ToPoseConfig(const Eigen::Isometry3d& X) {
  return {.translation_m = X.translation(), .rpy_deg = sim::RpyFromRotation(X.linear()) / kDeg};
}

void AddParameter(json* report, const char* step, const std::string& name, double estimate, double sigma,
                  const char* unit) {
  (*report)["parameters"].push_back(
      {{"name", name}, {"step", step}, {"estimate", estimate}, {"sigma", sigma}, {"unit", unit}});
}

void ReportStep1(const optics::InAirCameraCalibration& r, json* report) {
  const auto& e = r.intrinsics;
  const double est[9] = {e.fx_px, e.fy_px, e.cx_px, e.cy_px, e.k1, e.k2, e.p1, e.p2, e.k3};
  const char* names[9] = {"fx_px", "fy_px", "cx_px", "cy_px", "k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 9; ++i)
    AddParameter(report, "1", std::string("camera.") + names[i], est[i], r.sigma(i), i < 4 ? "px" : "1");
}

void ReportPort(const char* step, const char* port, const Eigen::Vector4d& x, const Eigen::Matrix4d& cov,
                json* report) {
  const char* names[3] = {"tilt_u_rad", "tilt_v_rad", "inner_offset_m"};
  for (int i = 0; i < 3; ++i)
    AddParameter(report, step, std::string(port) + "." + names[i], x(i), std::sqrt(cov(i, i)), i < 2 ? "rad" : "m");
}

// the 12 free parameters of step 2 (calib_laser_in_air.h's order)
constexpr const char* kInAirLaserNames[12] = {"mirror.rho_rad", "mirror.delta_m",  "mirror.w_x_rad",  "mirror.w_y_rad",
                                              "mirror.w_z_rad", "mirror.axis_a_m", "mirror.axis_b_m", "laser.t_x_m",
                                              "laser.t_y_m",    "laser.t_z_m",     "laser.w_x_rad",   "laser.w_y_rad"};

// steps 2 and 4, alternated twice: step 2's in-air light path crosses the laser port, whose tilt only step 4
// sees (the nominal's would bias ρ by several σ), and step 4 needs step 2's Π and C_t_L; each step 4 starts
// from the nominal port (its tilt parameters are about the nominal normal), each step 2 from its closed form
struct LaserSteps {
  optics::InAirLaserResult s2;
  optics::LaserViewportResult s4;
};
LaserSteps SolveLaserSteps(const optics::LaserScannerConfig& nominal, const std::vector<optics::InAirLaserPoint>& p2,
                           const std::vector<optics::LaserPlanePoint>& p4, optics::LaserScannerConfig* est) {
  LaserSteps r;
  est->laser_port = nominal.laser_port;
  for (int pass = 0; pass < 2; ++pass) {
    optics::LaserScannerConfig air = nominal;
    air.in_air = true;
    air.laser_port = est->laser_port;
    r.s2 = optics::CalibrateLaserInAir(optics::BuildOptics(air).projector, p2);
    est->mirror.step_deg = r.s2.mirror.step_rad / kDeg;
    est->mirror.surface_offset_m = r.s2.mirror.surface_offset_m;
    est->mirror.X_CM = ToPoseConfig(r.s2.mirror.X_CM);
    est->laser.X_CL = ToPoseConfig(r.s2.X_CL);
    optics::LaserScannerConfig water = *est;
    water.laser_port = nominal.laser_port;
    r.s4 = optics::CalibrateLaserViewport(optics::BuildOptics(water).projector, p4);
    est->laser_port = {r.s4.port.normal, r.s4.port.inner_offset_m, r.s4.port.thickness_m, r.s4.port.n_glass};
  }
  return r;
}

void ReportLaserSteps(const LaserSteps& r, json* report) {
  const optics::InAirLaserResult& s2 = r.s2;
  (*report)["steps"]["2_laser_in_air"] = {{"rms", s2.rms_m},
                                          {"unit", "m"},
                                          {"points", s2.points},
                                          {"iterations", s2.iterations},
                                          {"converged", s2.converged}};
  for (int i = 0; i < 12; ++i)
    AddParameter(report, "2", kInAirLaserNames[i], s2.parameters(i), std::sqrt(s2.covariance(i, i)),
                 i == 0                           ? "rad/step"
                 : (i == 1 || (i >= 5 && i <= 9)) ? "m"
                                                  : "rad");
  const optics::LaserViewportResult& s4 = r.s4;
  (*report)["steps"]["4_laser_viewport"] = {{"rms", s4.rms_m},
                                            {"unit", "m"},
                                            {"points", s4.points},
                                            {"iterations", s4.iterations},
                                            {"converged", s4.converged}};
  ReportPort("4", "laser_port", s4.parameters, s4.covariance, report);
}

// the true values in the report's parametrisation
std::map<std::string, double> TrueParameters(const optics::LaserScannerConfig& nominal,
                                             const optics::LaserScannerConfig& truth) {
  std::map<std::string, double> t;
  const optics::PinholeConfig& c = truth.camera;
  const double cam[9] = {c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.k1, c.k2, c.p1, c.p2, c.k3};
  const char* names[9] = {"fx_px", "fy_px", "cx_px", "cy_px", "k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 9; ++i) t[std::string("camera.") + names[i]] = cam[i];
  const auto port = [&](const char* name, const optics::PortConfig& n0, const optics::PortConfig& p) {
    const Eigen::Vector2d uv = optics::PortTilt(n0.normal.normalized(), p.normal.normalized());
    t[std::string(name) + ".tilt_u_rad"] = uv.x();
    t[std::string(name) + ".tilt_v_rad"] = uv.y();
    t[std::string(name) + ".inner_offset_m"] = p.inner_offset_m;
  };
  port("camera_port", nominal.camera_port, truth.camera_port);
  port("laser_port", nominal.laser_port, truth.laser_port);
  optics::LaserScannerConfig nominal_air = nominal, truth_air = truth;
  nominal_air.in_air = truth_air.in_air = true;
  const optics::LaserProjector true_projector = optics::BuildOptics(truth_air).projector;
  const Eigen::Matrix<double, 13, 1> x = optics::InAirLaserParameters(optics::BuildOptics(nominal_air).projector,
                                                                      true_projector.mirror(), true_projector.X_CL());
  for (int i = 0; i < 12; ++i) t[kInAirLaserNames[i]] = x(i);
  return t;
}

}  // namespace

CalibrationFromImages CalibrateFromImages(const fs::path& images_dir, int threads) {
  const CalibrationSet s = ReadSet(images_dir);
  CalibrationFromImages out;
  json& report = out.report;
  report["parameters"] = json::array();
  optics::LaserScannerConfig& est = out.estimate;
  est = s.nominal;
  // step 1
  const optics::InAirCameraCalibration s1 = Step1(s, threads, &report);
  const optics::PinholeIntrinsics& k = s1.intrinsics;
  est.camera = {k.width_px, k.height_px, k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.k1, k.k2, k.k3, k.p1, k.p2};
  ReportStep1(s1, &report);
  // step 3 (and the underwater planes)
  std::vector<LocatedPlane> water_planes;
  const optics::CameraViewportResult s3 = Step3(s, k, threads, &water_planes, &report);
  est.camera_port = {s3.port.normal, s3.port.inner_offset_m, s3.port.thickness_m, s3.port.n_glass};
  ReportPort("3", "camera_port", s3.parameters, s3.covariance, &report);
  // the stripe points of steps 2 and 4 through the calibrated camera, in air and in water
  optics::LaserScannerConfig in_air = est;
  in_air.in_air = true;
  const optics::FlatPortGeometry air_port = optics::MakePortGeometry(in_air.camera_port, in_air);
  const std::vector<LocatedPlane> air_planes = LocateInAirPlanes(s, k, air_port, threads);
  std::vector<optics::InAirLaserPoint> p2;
  for (const auto& p : StripePoints(s, "in_air_planes", air_planes, optics::BuildOptics(in_air).camera, threads))
    p2.push_back({p.step, p.P_C, 0});
  const std::vector<optics::LaserPlanePoint> p4 = StripePoints(s, "water_planes", water_planes,
                                                               optics::BuildOptics(est).camera, threads);
  // steps 2 and 4
  const LaserSteps laser = SolveLaserSteps(s.nominal, p2, p4, &est);
  ReportLaserSteps(laser, &report);
  // step 5: the cones of the estimated scanner
  if (Key(s.manifest, "cone_family", s.manifest_file).get<bool>())
    est.triangulation.cone_family = optics::ToConeFamilyConfig(
        optics::FitConeFamily(optics::BuildOptics(est).projector, est.scan.step_begin, est.scan.step_end));
  est.Validate("estimate");
  return out;
}

json CompareWithTruth(const json& report, const optics::LaserScannerConfig& nominal,
                      const optics::LaserScannerConfig& truth) {
  const std::map<std::string, double> t = TrueParameters(nominal, truth);
  // the data-determined ones whose σ is complete (the prior-held δ, mirror roll and focal point keep their
  // priors' σ); ρ and Ω_L have σ's given the upstream steps' estimates (their errors not propagated), listed
  // apart as `conditional`
  const std::set<std::string> main{"camera.fx_px",
                                   "camera.fy_px",
                                   "camera.cx_px",
                                   "camera.cy_px",
                                   "camera_port.tilt_u_rad",
                                   "camera_port.tilt_v_rad",
                                   "camera_port.inner_offset_m",
                                   "mirror.w_y_rad",
                                   "mirror.w_z_rad",
                                   "mirror.axis_a_m",
                                   "mirror.axis_b_m",
                                   "laser.w_x_rad"};
  const std::set<std::string> conditional{"mirror.rho_rad", "laser_port.tilt_u_rad", "laser_port.tilt_v_rad",
                                          "laser_port.inner_offset_m"};
  json out = report;
  double worst = 0.0, worst_conditional = 0.0;
  for (json& p : out["parameters"]) {
    const std::string name = p["name"].get<std::string>();
    const double truth_value = t.at(name);
    const double z = (p["estimate"].get<double>() - truth_value) / p["sigma"].get<double>();
    p["true"] = truth_value;
    p["error_over_sigma"] = z;
    p["main"] = main.count(name) > 0;
    p["conditional"] = conditional.count(name) > 0;
    if (main.count(name)) worst = std::max(worst, std::abs(z));
    if (conditional.count(name)) worst_conditional = std::max(worst_conditional, std::abs(z));
  }
  out["main_worst_abs_error_over_sigma"] = worst;
  out["conditional_worst_abs_error_over_sigma"] = worst_conditional;
  out["main_within_3_sigma"] = worst <= 3.0;
  return out;
}

}  // namespace seatwin::studies
