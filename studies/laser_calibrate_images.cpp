// The lab half of `seatwin laser-calibrate`: the calibration from a set's images and manifest alone
// (laser_calibrate.h; docs/laser.md §9.6). Reads nothing of the truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "optics/calib_camera_in_air.h"
#include "optics/calib_camera_viewport.h"
#include "optics/calib_laser_in_air.h"
#include "optics/calib_laser_joint.h"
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
using Vec6 = Eigen::Matrix<double, 6, 1>;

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

// wall-clock stage timer: Lap(name) stores the seconds since the previous lap under `name`
class StageTimer {
 public:
  explicit StageTimer(json* out) : out_(out) {}
  void Lap(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    (*out_)[name] = std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  json* out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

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

// corners of every listed image (in parallel: each image's detection is its own), corrected by step 1's
// detector error model when given (corner_phase_model.h (C2))
std::vector<optics::ChessboardDetection> DetectBoards(const CalibrationSet& s, const std::vector<std::string>& files,
                                                      const BoardSpec& b, int threads,
                                                      const optics::CornerPhaseModel* model = nullptr) {
  std::vector<optics::ChessboardDetection> out(files.size());
  sim::ParallelFor(threads, files.size(), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const optics::GrayImage im = optics::ReadGrayImage((s.dir / files[k]).string());
      out[k] = optics::DetectChessboardCorners(im.view(), b.corners_x, b.corners_y);
      if (model != nullptr && out[k].found)
        out[k].corners_px = optics::CorrectGridCorners(*model, out[k].corners_px, b.corners_x, b.corners_y);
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
  const auto r = optics::CalibrateCameraInAir(P_T, uv, s.nominal.camera.width_px, s.nominal.camera.height_px,
                                              {.corners_x = s.board.corners_x, .corners_y = s.board.corners_y});
  (*report)["steps"]["1_camera_in_air"] = {{"rms", r.rms_px},
                                           {"rms_uncorrected", r.rms_uncorrected_px},
                                           {"corners_corrected", r.corners_corrected},
                                           {"unit", "px"},
                                           {"views", P_T.size()},
                                           {"views_listed", files.size()}};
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

// one projection plane as located: its board's pose parameters in C (optics::PoseParameters; the plane is
// z_T = 0), where its board is in the image, and (air planes) its view for the re-solves
struct LocatedPlane {
  bool ok = false;
  Vec6 pose = Vec6::Zero();
  PixelBox board;
  optics::ChessboardView view;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  ///< air planes: own fit's
};

optics::Plane3 PlaneOf(const Vec6& pose) { return BoardPlane(optics::PoseFromParameters(pose)); }

// intrinsic i of (fx, fy, cx, cy, k1, k2, p1, p2, k3): step 1's order
double& Intrinsic(optics::PinholeIntrinsics* k, int i) {
  double* p[9] = {&k->fx_px, &k->fy_px, &k->cx_px, &k->cy_px, &k->k1, &k->k2, &k->p1, &k->p2, &k->k3};
  return *p[i];
}
double Intrinsic(optics::PinholeIntrinsics k, int i) { return Intrinsic(&k, i); }

// Ω_C of (u, v, d) about the nominal camera port's normal, in water or in air (step 3's parameters)
optics::FlatPortGeometry CameraPortOf(const CalibrationSet& s, const Eigen::Vector3d& c, bool in_air) {
  optics::LaserScannerConfig cfg = s.nominal;
  cfg.in_air = in_air;
  optics::FlatPortGeometry g = optics::MakePortGeometry(cfg.camera_port, cfg);
  Eigen::Vector3d e1, e2;
  optics::PortTiltBasis(g.normal, &e1, &e2);
  g.normal = (g.normal + c(0) * e1 + c(1) * e2).normalized();
  g.inner_offset_m = c(2);
  return g;
}

// step 3 drops a view whose rms residual is beyond this many times the median view's (optics::OutlierViews)
constexpr double kOutlierViewFactor = 5.0;

// step 3's output: the fit, its views, which view is which water plane's board
struct Step3Out {
  optics::CameraViewportResult r;
  std::vector<optics::ChessboardView> views;
  std::vector<int> plane_view;  ///< per water plane, its view (−1: board not found)
};

// step 3 (§4.1.3): Ω_C from the underwater boards and the underwater planes' boards (whose poses locate the
// planes of step 4), from the nominal port and PnP starts through step 1's intrinsics
Step3Out Step3(const CalibrationSet& s, const optics::InAirCameraCalibration& s1, int threads,
               std::vector<LocatedPlane>* water_planes, json* report) {
  const optics::PinholeIntrinsics& k = s1.intrinsics;
  const std::vector<std::string> boards = Files(Key(s.manifest, "water_boards", s.manifest_file));
  const std::vector<std::string> plane_boards = PlaneBoardFiles(s, "water_planes");
  const optics::CornerPhaseModel* model = s1.corners_corrected ? &s1.corner_model : nullptr;
  const auto found_boards = DetectBoards(s, boards, s.board, threads, model);
  const auto found_planes = DetectBoards(s, plane_boards, s.plane_board, threads, model);
  Step3Out out;
  std::vector<std::string> names;  // per view, its image
  const auto add = [&](const optics::ChessboardDetection& d, const BoardSpec& b, const std::string& file) {
    optics::ChessboardView v{d.corners_px, b.P_T, {}};
    v.X_CO_start = optics::EstimateBoardPose(k, v.P_O, v.uv_px);
    out.views.push_back(std::move(v));
    names.push_back(file);
  };
  for (size_t i = 0; i < found_boards.size(); ++i)
    if (found_boards[i].found) add(found_boards[i], s.board, boards[i]);
  out.plane_view.assign(plane_boards.size(), -1);
  for (size_t i = 0; i < found_planes.size(); ++i)
    if (found_planes[i].found) {
      out.plane_view[i] = static_cast<int>(out.views.size());
      add(found_planes[i], s.plane_board, plane_boards[i]);
    }
  if (out.views.size() < 2)
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()}, "water_boards", "≥ 2 boards found",
                          std::to_string(out.views.size()));
  const optics::FlatPortGeometry nominal = optics::MakePortGeometry(s.nominal.camera_port, s.nominal);
  out.r = optics::CalibrateCameraViewport(optics::Pinhole(k), nominal, out.views, {.pose_covariance = true});
  json rejected = json::array();
  for (std::vector<int> bad = optics::OutlierViews(out.r.view_rms_rad, kOutlierViewFactor); !bad.empty();
       bad = optics::OutlierViews(out.r.view_rms_rad, kOutlierViewFactor)) {
    const double fit_rms = out.r.rms_rad;
    for (auto v = bad.rbegin(); v != bad.rend(); ++v) {  // a wrong detection: drop the view, refit without it
      rejected.push_back({{"image", names[*v]}, {"rms_rad", out.r.view_rms_rad[*v]}, {"fit_rms_rad", fit_rms}});
      out.views.erase(out.views.begin() + *v);
      names.erase(names.begin() + *v);
      for (int& pv : out.plane_view) pv = pv == *v ? -1 : pv > *v ? pv - 1 : pv;
    }
    out.r = optics::CalibrateCameraViewport(optics::Pinhole(k), nominal, out.views, {.pose_covariance = true});
  }
  water_planes->assign(plane_boards.size(), {});
  for (size_t i = 0; i < plane_boards.size(); ++i)
    if (out.plane_view[i] >= 0) {
      LocatedPlane& p = (*water_planes)[i];
      p.ok = true;
      p.pose = optics::PoseParameters(out.r.X_CO[out.plane_view[i]]);
      p.board = BoardBox(found_planes[i], s.plane_board);
    }
  (*report)["steps"]["3_camera_viewport"] = {{"rms", out.r.rms_rad},         {"unit", "rad"},
                                             {"views", out.views.size()},    {"iterations", out.r.iterations},
                                             {"converged", out.r.converged}, {"views_rejected", rejected}};
  return out;
}

// the in-air planes located by their boards seen through the calibrated Ω_C in air (c: its (u, v, d))
std::vector<LocatedPlane> LocateInAirPlanes(const CalibrationSet& s, const optics::InAirCameraCalibration& s1,
                                            const Eigen::Vector3d& c, int threads) {
  const optics::PinholeIntrinsics& k = s1.intrinsics;
  const std::vector<std::string> files = PlaneBoardFiles(s, "in_air_planes");
  const auto found = DetectBoards(s, files, s.plane_board, threads, s1.corners_corrected ? &s1.corner_model : nullptr);
  const optics::FlatPortGeometry port_in_air = CameraPortOf(s, c, true);
  std::vector<LocatedPlane> out(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    if (!found[i].found) continue;
    LocatedPlane& p = out[i];
    p.ok = true;
    p.view = {found[i].corners_px, s.plane_board.P_T, {}};
    p.view.X_CO_start = optics::EstimateBoardPose(k, p.view.P_O, p.view.uv_px);
    p.pose = optics::PoseParameters(
        optics::EstimateBoardPoseThroughPort(optics::Pinhole(k), port_in_air, p.view, &p.covariance));
    p.board = BoardBox(found[i], s.plane_board);
  }
  return out;
}

// one stripe detection: its step, pixel, plane (index into the located planes) and its point P_C
struct StripeRecord {
  double step = 0.0;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  int plane = -1;
  Eigen::Vector3d P_C = Eigen::Vector3d::Zero();
};

// the point of a pixel: its ray through `camera` ∩ the plane; false when it has none
bool PointOf(const optics::RefractiveCamera& camera, const Eigen::Vector2d& uv, const optics::Plane3& plane,
             Eigen::Vector3d* P_C) {
  const optics::CameraRay ray = camera.PixelToWaterRay(uv);
  double t = 0.0;
  if (!ray.valid || !optics::IntersectPlane(ray.water, plane, &t)) return false;
  *P_C = ray.water.At(t);
  return true;
}

// stripe points of the listed planes: every row_stride-th row's peak (the nominal description's detector)
// outside the plane's board, its ray through `camera` ∩ the plane
std::vector<StripeRecord> StripePoints(const CalibrationSet& s, const char* key,
                                       const std::vector<LocatedPlane>& planes, const optics::RefractiveCamera& camera,
                                       int threads) {
  struct Job {
    std::string file;
    double step;
    int plane;
  };
  std::vector<Job> jobs;
  const json& list = Key(s.manifest, key, s.manifest_file);
  for (size_t i = 0; i < list.size() && i < planes.size(); ++i)
    if (planes[i].ok)
      for (const json& st : Key(list[i], "stripes", s.manifest_file))
        jobs.push_back(
            {Key(st, "image", s.manifest_file), Key(st, "step", s.manifest_file).get<double>(), static_cast<int>(i)});
  const auto detector = sensors::laser::PeakDetectorFromName(s.nominal.triangulation.detector);
  std::vector<std::vector<StripeRecord>> per(jobs.size());
  sim::ParallelFor(threads, jobs.size(), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const optics::GrayImage g = optics::ReadGrayImage((s.dir / jobs[k].file).string());
      const sensors::laser::LaserImage im{g.width, g.height, g.values};
      const LocatedPlane& plane = planes[jobs[k].plane];
      for (const Eigen::Vector2d& uv : sensors::laser::DetectStripe(
               im, detector, s.nominal.triangulation.detection_threshold_dn, {.row_stride = s.row_stride})) {
        StripeRecord r{jobs[k].step, uv, jobs[k].plane, {}};
        if (!plane.board.Contains(uv) && PointOf(camera, uv, PlaneOf(plane.pose), &r.P_C)) per[k].push_back(r);
      }
    }
  });
  std::vector<StripeRecord> out;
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

// a located refusal when the images gave too few stripe points on the planes of `key` (e.g. every stripe
// missed the planes, or no plane's board was found)
void RequireStripePoints(const CalibrationSet& s, const char* key, size_t found, size_t needed) {
  if (found < needed)
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()}, key,
                          "≥ " + std::to_string(needed) + " stripe points on the located planes",
                          std::to_string(found));
}

std::vector<optics::InAirLaserPoint> AirPoints(const std::vector<StripeRecord>& r) {
  std::vector<optics::InAirLaserPoint> out;
  for (const StripeRecord& p : r) out.push_back({p.step, p.P_C, 0});
  return out;
}
std::vector<optics::LaserPlanePoint> WaterPoints(const std::vector<StripeRecord>& r) {
  std::vector<optics::LaserPlanePoint> out;
  for (const StripeRecord& p : r) out.push_back({p.step, p.P_C});
  return out;
}

// steps 2 and 4 alternated twice (the start), then refined jointly (calib_laser_joint.h): step 2's in-air
// light path crosses the laser port, whose tilt only step 4 sees, and step 4 needs step 2's Π and C_t_L;
// each step 4 starts from the nominal port (its tilt parameters are about the nominal normal), each step 2
// from its closed form; no covariance in the alternation (the joint problem gives it)
struct LaserSteps {
  optics::InAirLaserResult s2;
  optics::LaserViewportResult s4;
  optics::LaserJointResult joint;
};
LaserSteps SolveLaserSteps(const optics::LaserScannerConfig& nominal, const std::vector<optics::InAirLaserPoint>& p2,
                           const std::vector<optics::LaserPlanePoint>& p4, optics::LaserScannerConfig* est) {
  LaserSteps r;
  est->laser_port = nominal.laser_port;
  optics::LaserScannerConfig air = nominal;
  air.in_air = true;
  for (int pass = 0; pass < 2; ++pass) {
    air.laser_port = est->laser_port;
    r.s2 = optics::CalibrateLaserInAir(optics::BuildOptics(air).projector, p2, {.covariance = false});
    est->mirror.step_deg = r.s2.mirror.step_rad / kDeg;
    est->mirror.surface_offset_m = r.s2.mirror.surface_offset_m;
    est->mirror.X_CM = ToPoseConfig(r.s2.mirror.X_CM);
    est->laser.X_CL = ToPoseConfig(r.s2.X_CL);
    optics::LaserScannerConfig water = *est;
    water.laser_port = nominal.laser_port;
    r.s4 = optics::CalibrateLaserViewport(optics::BuildOptics(water).projector, p4, {.covariance = false});
    est->laser_port = {r.s4.port.normal, r.s4.port.inner_offset_m, r.s4.port.thickness_m, r.s4.port.n_glass};
  }
  air.laser_port = nominal.laser_port;
  optics::LaserJointInput in{.air = optics::BuildOptics(air).projector,
                             .water = optics::BuildOptics(nominal).projector,
                             .air_points = p2,
                             .water_points = p4,
                             .air_sigma_m = std::max(r.s2.sigma_hat_m, 1e-9),
                             .water_sigma_m = std::max(r.s4.sigma_hat_m, 1e-9),
                             .priors = {}};
  r.joint = optics::RefineLaserJoint(in, r.s2.parameters, r.s4.parameters.head<3>());
  est->mirror.step_deg = r.joint.mirror.step_rad / kDeg;
  est->mirror.surface_offset_m = r.joint.mirror.surface_offset_m;
  est->mirror.X_CM = ToPoseConfig(r.joint.mirror.X_CM);
  est->laser.X_CL = ToPoseConfig(r.joint.X_CL);
  const optics::FlatPortGeometry& g = r.joint.laser_port;
  est->laser_port = {g.normal, g.inner_offset_m, g.thickness_m, g.n_glass};
  return r;
}

void ReportLaserSteps(const LaserSteps& r, json* report) {
  (*report)["steps"]["2_laser_in_air"] = {{"rms", r.joint.rms_air_m},
                                          {"unit", "m"},
                                          {"points", r.s2.points},
                                          {"iterations", r.s2.iterations},
                                          {"converged", r.s2.converged}};
  (*report)["steps"]["4_laser_viewport"] = {{"rms", r.joint.rms_water_m},
                                            {"unit", "m"},
                                            {"points", r.s4.points},
                                            {"iterations", r.s4.iterations},
                                            {"converged", r.s4.converged}};
  (*report)["steps"]["2_4_joint"] = {{"rms", r.joint.sigma_hat},
                                     {"unit", "1 (residuals in units of their group's sigma)"},
                                     {"points", r.s2.points + r.s4.points},
                                     {"iterations", r.joint.iterations},
                                     {"converged", r.joint.converged}};
}

// ---- the upstream steps' errors carried into steps 2 and 4 (laser_calibrate.h: the σ's are unconditional) ----

// the upstream parameters U the stripe points depend on: step 1's 9 intrinsics, Ω_C's (u, v, d), the located
// planes' poses (the water planes', then the air planes'; 6 each)
struct Upstream {
  optics::PinholeIntrinsics k;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<Vec6> poses;
  std::vector<int> water_slot, air_slot;  ///< per plane its index in `poses` (−1: not located)
  int water_count = 0;
  int Dim() const { return 12 + 6 * static_cast<int>(poses.size()); }
  Upstream Moved(int j, double h) const {
    Upstream u = *this;
    if (j < 9)
      Intrinsic(&u.k, j) += h;
    else if (j < 12)
      u.c(j - 9) += h;
    else
      u.poses[(j - 12) / 6]((j - 12) % 6) += h;
    return u;
  }
};

Upstream MakeUpstream(const optics::PinholeIntrinsics& k, const Eigen::Vector3d& c,
                      const std::vector<LocatedPlane>& water, const std::vector<LocatedPlane>& air) {
  Upstream u{.k = k, .c = c, .poses = {}, .water_slot = {}, .air_slot = {}, .water_count = 0};
  for (const LocatedPlane& p : water) {
    u.water_slot.push_back(p.ok ? static_cast<int>(u.poses.size()) : -1);
    if (p.ok) u.poses.push_back(p.pose);
  }
  u.water_count = static_cast<int>(u.poses.size());
  for (const LocatedPlane& p : air) {
    u.air_slot.push_back(p.ok ? static_cast<int>(u.poses.size()) : -1);
    if (p.ok) u.poses.push_back(p.pose);
  }
  return u;
}

// step 3's θ3 = (u, v, d, the water planes' poses) and its covariance given step 1's intrinsics
Eigen::VectorXd Step3Theta(const optics::CameraViewportResult& r, const std::vector<int>& plane_view) {
  std::vector<double> t{r.parameters(0), r.parameters(1), r.parameters(2)};
  for (int v : plane_view)
    if (v >= 0)
      for (int i = 0; i < 6; ++i) t.push_back(optics::PoseParameters(r.X_CO[v])(i));
  return Eigen::Map<Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
}

Eigen::MatrixXd Step3Covariance(const Step3Out& s3) {
  std::vector<int> idx{0, 1, 2};
  for (int v : s3.plane_view)
    if (v >= 0)
      for (int i = 0; i < 6; ++i) idx.push_back(3 + 6 * v + i);
  const int n = static_cast<int>(idx.size());
  Eigen::MatrixXd out(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out(i, j) = s3.r.covariance_with_poses(idx[i], idx[j]);
  return out;
}

// ∂θ3/∂k: step 3 re-solved from its estimate with each intrinsic moved by ±1σ (central differences)
Eigen::MatrixXd Step3Sensitivity(const CalibrationSet& s, const Step3Out& s3, const optics::InAirCameraCalibration& s1,
                                 int threads) {
  std::vector<optics::ChessboardView> views = s3.views;
  for (size_t v = 0; v < views.size(); ++v) views[v].X_CO_start = s3.r.X_CO[v];
  const optics::FlatPortGeometry nominal = optics::MakePortGeometry(s.nominal.camera_port, s.nominal);
  const Eigen::VectorXd theta = Step3Theta(s3.r, s3.plane_view);
  Eigen::MatrixXd G(theta.size(), 9);
  sim::ParallelFor(threads, 9, 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const double h = std::sqrt(s1.covariance(i, i));
      Eigen::VectorXd t[2];
      for (int side = 0; side < 2; ++side) {
        optics::PinholeIntrinsics k = s1.intrinsics;
        Intrinsic(&k, static_cast<int>(i)) += side == 0 ? h : -h;
        t[side] = Step3Theta(optics::CalibrateCameraViewport(optics::Pinhole(k), nominal, views, {.covariance = false}),
                             s3.plane_view);
      }
      G.col(static_cast<Eigen::Index>(i)) = (t[0] - t[1]) / (2.0 * h);
    }
  });
  return G;
}

// ∂pose/∂(k, c) of one air plane: its pose re-solved with each of the 12 moved by ±1σ
Eigen::Matrix<double, 6, 12> AirPlaneSensitivity(const CalibrationSet& s, const LocatedPlane& p, const Upstream& u,
                                                 const Eigen::VectorXd& h) {
  Eigen::Matrix<double, 6, 12> G;
  optics::ChessboardView view = p.view;
  view.X_CO_start = optics::PoseFromParameters(p.pose);
  for (int j = 0; j < 12; ++j) {
    Vec6 t[2];
    for (int side = 0; side < 2; ++side) {
      const Upstream m = u.Moved(j, side == 0 ? h(j) : -h(j));
      t[side] = optics::PoseParameters(
          optics::EstimateBoardPoseThroughPort(optics::Pinhole(m.k), CameraPortOf(s, m.c, true), view));
    }
    G.col(j) = (t[0] - t[1]) / (2.0 * h(j));
  }
  return G;
}

// Σ_U = A·Σ_ε·Aᵀ over the independent sources ε (step 1's corners: k; step 3's corners: θ3 given k; each air
// plane's board: its pose given k and Ω_C), U linear in them: k = ε1, θ3 = G3·ε1 + ε3,
// a_i = (G_i,k + G_i,c·G3_c)·ε1 + G_i,c·ε3_c + ε_i
Eigen::MatrixXd UpstreamCovariance(const CalibrationSet& s, const Upstream& u, const optics::InAirCameraCalibration& s1,
                                   const Step3Out& s3, const std::vector<LocatedPlane>& air, int threads) {
  const int n = u.Dim(), n3 = 3 + 6 * u.water_count;
  const Eigen::MatrixXd G3 = Step3Sensitivity(s, s3, s1, threads);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n), E = Eigen::MatrixXd::Zero(n, n);
  E.topLeftCorner(9, 9) = s1.covariance;
  E.block(9, 9, n3, n3) = Step3Covariance(s3);
  A.block(9, 0, n3, 9) = G3;
  Eigen::VectorXd h(12);
  for (int j = 0; j < 12; ++j) h(j) = std::sqrt(j < 9 ? s1.covariance(j, j) : E(j, j));
  for (size_t i = 0; i < air.size(); ++i) {
    if (u.air_slot[i] < 0) continue;
    const int r = 12 + 6 * u.air_slot[i];
    const Eigen::Matrix<double, 6, 12> G = AirPlaneSensitivity(s, air[i], u, h);
    A.block(r, 0, 6, 9) = G.leftCols(9) + G.rightCols(3) * G3.topRows(3);
    A.block(r, 9, 6, 3) = G.rightCols(3);
    E.block(r, r, 6, 6) = air[i].covariance;
  }
  return A * E * A.transpose();
}

// G = ∂θ/∂U = Σ_k (∂θ/∂P_k)(∂P_k/∂U) (calib_laser_joint.h's influences; ∂P_k/∂U by central differences of
// ±1σ of each U: the pixel's ray through the moved camera ∩ the moved plane)
Eigen::MatrixXd LaserSensitivity(const CalibrationSet& s, const Upstream& u, const Eigen::MatrixXd& cov_U,
                                 const std::vector<StripeRecord>& air, const std::vector<StripeRecord>& water,
                                 const optics::LaserJointResult& joint, int threads) {
  const int n = u.Dim();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(16, n);
  sim::ParallelFor(threads, static_cast<std::size_t>(n), 1, [&](int, std::size_t begin, std::size_t end) {
    for (std::size_t jj = begin; jj < end; ++jj) {
      const int j = static_cast<int>(jj);
      const double h = std::sqrt(std::max(cov_U(j, j), 0.0));
      if (!(h > 0.0)) continue;
      const Upstream m[2] = {u.Moved(j, h), u.Moved(j, -h)};
      for (const bool in_air : {true, false}) {
        const std::vector<StripeRecord>& recs = in_air ? air : water;
        const std::vector<optics::LaserJointInfluence>& infl = in_air ? joint.air_influence : joint.water_influence;
        const std::vector<int>& slot = in_air ? u.air_slot : u.water_slot;
        const optics::RefractiveCamera cam[2] = {{m[0].k, CameraPortOf(s, m[0].c, in_air)},
                                                 {m[1].k, CameraPortOf(s, m[1].c, in_air)}};
        for (size_t k = 0; k < recs.size(); ++k) {
          const int sl = slot[recs[k].plane];
          if (j >= 12 && (j - 12) / 6 != sl) continue;
          Eigen::Vector3d P[2];
          bool ok = true;
          for (int side = 0; side < 2; ++side)
            ok = ok && PointOf(cam[side], recs[k].uv, PlaneOf(m[side].poses[sl]), &P[side]);
          if (ok) G.col(j) += infl[k] * (P[0] - P[1]) / (2.0 * h);
        }
      }
    }
  });
  return G;
}

// the report's parameters: every estimate with its unconditional σ (from cov_V, V = (U, θ)) and, for steps 3,
// 2 and 4, the σ given the upstream estimates; the main parameters' covariance for the NEES
void ReportParameters(const optics::InAirCameraCalibration& s1, const Step3Out& s3, const Upstream& u,
                      const LaserSteps& laser, const Eigen::MatrixXd& cov_V, json* report) {
  const int n = u.Dim();
  const auto sd = [&](int i) { return std::sqrt(std::max(cov_V(i, i), 0.0)); };
  const char* cam[9] = {"fx_px", "fy_px", "cx_px", "cy_px", "k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 9; ++i)
    AddParameter(report, "1", std::string("camera.") + cam[i], Intrinsic(s1.intrinsics, i), sd(i), i < 4 ? "px" : "1");
  const char* port[3] = {"tilt_u_rad", "tilt_v_rad", "inner_offset_m"};
  for (int i = 0; i < 3; ++i) {
    AddParameter(report, "3", std::string("camera_port.") + port[i], u.c(i), sd(9 + i), i < 2 ? "rad" : "m");
    (*report)["parameters"].back()["sigma_given_upstream"] = std::sqrt(s3.r.covariance(i, i));
  }
  const optics::LaserJointResult& j = laser.joint;
  for (int i = 0; i < 15; ++i) {
    const int t = i < 12 ? i : i + 1;  // θ index (12: the fixed turn about z_L)
    const std::string name = i < 12 ? kInAirLaserParameterNames[i] : std::string("laser_port.") + port[i - 12];
    const char* unit = i == 0 ? "rad/step" : (i == 1 || (i >= 5 && i <= 9) || i == 14) ? "m" : "rad";
    AddParameter(report, i < 12 ? "2" : "4", name, j.parameters(t), sd(n + t), unit);
    (*report)["parameters"].back()["sigma_given_upstream"] = std::sqrt(std::max(j.covariance(t, t), 0.0));
  }
  const std::vector<std::pair<std::string, int>> main{{"camera.fx_px", 0},
                                                      {"camera.fy_px", 1},
                                                      {"camera_port.tilt_u_rad", 9},
                                                      {"camera_port.tilt_v_rad", 10},
                                                      {"camera_port.inner_offset_m", 11},
                                                      {"laser_port.tilt_u_rad", n + 13},
                                                      {"laser_port.tilt_v_rad", n + 14},
                                                      {"laser_port.inner_offset_m", n + 15},
                                                      {"laser.t_x_m", n + 7},
                                                      {"laser.t_y_m", n + 8},
                                                      {"laser.t_z_m", n + 9},
                                                      {"mirror.rho_rad", n}};
  json names = json::array(), matrix = json::array();
  for (const auto& [name, a] : main) {
    names.push_back(name);
    json row = json::array();
    for (const auto& [other, b] : main) row.push_back(cov_V(a, b));
    matrix.push_back(row);
  }
  (*report)["main_covariance"] = {{"names", names}, {"matrix", matrix}};
}

Eigen::MatrixXd JointCovariance(const Eigen::MatrixXd& cov_U, const Eigen::MatrixXd& G,
                                const optics::LaserJointMatrix& given_U) {
  const Eigen::Index n = cov_U.rows();
  Eigen::MatrixXd V(n + 16, n + 16);
  const Eigen::MatrixXd GC = G * cov_U;
  V.topLeftCorner(n, n) = cov_U;
  V.bottomLeftCorner(16, n) = GC;
  V.topRightCorner(n, 16) = GC.transpose();
  V.bottomRightCorner(16, 16) = GC * G.transpose() + given_U;
  return V;
}

}  // namespace

// step 5's check (issue 20): the family's extra triangulation error against per-step cones of the estimated
// scanner (the description's own per-step fit settings) on 14 steps between the knots, at the scan's ends and
// both sides of the planar step; and the time to set a full scan's model up from the description (timing)
void ReportConeFamily(const optics::LaserScannerConfig& est, const optics::ConeFamily& family,
                      const optics::LaserProjector& projector, json* report, json* timing) {
  const optics::TriangulationConfig& t = est.triangulation;
  const optics::SheetSampling sa{.rays = t.fit_rays,
                                 .points_per_ray = t.fit_points_per_ray,
                                 .first_m = t.fit_first_m,
                                 .spacing_m = t.fit_spacing_m};
  const double s0 = est.scan.step_begin, s1 = est.scan.step_end;
  std::vector<double> steps;
  for (const double f :
       {0.0, 0.031, 0.135, 0.278, 0.409, 0.4865, 0.4993, 0.5004, 0.5033, 0.548, 0.675, 0.819, 0.941, 1.0})
    steps.push_back(std::round(s0 + (s1 - s0) * f));
  const optics::ConeFamilyError e = optics::ConeFamilyExtraError(family, projector, steps, sa);
  const auto t0 = std::chrono::steady_clock::now();
  const auto sheets = optics::ConeFamilySheets(
      optics::FromConeFamilyConfig(*t.cone_family, est.laser_port.normal.normalized()), projector, est.scan.step_begin,
      est.scan.step_end);
  (*timing)["cone_family_setup_ms"] =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  (*timing)["cone_family_setup_steps"] = sheets.size();
  (*report)["cone_family_extra_mm"] = e.extra_mm;
  (*report)["cone_family"] = {{"extra_mm", e.extra_mm},
                              {"family_mean_mm", e.family_mean_mm},
                              {"per_step_mean_mm", e.per_step_mean_mm},
                              {"family_worst_mm", e.family_worst_mm},
                              {"points", e.points},
                              {"family_lost", e.family_lost},
                              {"fit_rms_m", family.rms_m},
                              {"fit_iterations", family.iterations},
                              {"fit_converged", family.converged},
                              {"steps", steps}};
}

namespace {

CalibrationFromImages CalibrateSet(const CalibrationSet& s, int threads) {
  CalibrationFromImages out;
  StageTimer timer(&out.timing);
  json& report = out.report;
  report["parameters"] = json::array();
  optics::LaserScannerConfig& est = out.estimate;
  est = s.nominal;
  // step 1
  const optics::InAirCameraCalibration s1 = Step1(s, threads, &report);
  const optics::PinholeIntrinsics& k = s1.intrinsics;
  est.camera = {k.width_px, k.height_px, k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.k1, k.k2, k.k3, k.p1, k.p2};
  timer.Lap("step1_s");
  // step 3 (and the underwater planes)
  std::vector<LocatedPlane> water_planes;
  const Step3Out s3 = Step3(s, s1, threads, &water_planes, &report);
  est.camera_port = {s3.r.port.normal, s3.r.port.inner_offset_m, s3.r.port.thickness_m, s3.r.port.n_glass};
  const Eigen::Vector3d c = s3.r.parameters.head<3>();
  timer.Lap("step3_s");
  // the stripe points of steps 2 and 4 through the calibrated camera, in air and in water
  const std::vector<LocatedPlane> air_planes = LocateInAirPlanes(s, s1, c, threads);
  const optics::RefractiveCamera air_camera(k, CameraPortOf(s, c, true)), water_camera(k, CameraPortOf(s, c, false));
  const std::vector<StripeRecord> air = StripePoints(s, "in_air_planes", air_planes, air_camera, threads);
  const std::vector<StripeRecord> water = StripePoints(s, "water_planes", water_planes, water_camera, threads);
  timer.Lap("stripe_points_s");
  // steps 2 and 4: Π and C_t_L (12 parameters) and Ω_L (3) need more stripe points than unknowns
  RequireStripePoints(s, "in_air_planes", air.size(), 40);
  RequireStripePoints(s, "water_planes", water.size(), 20);
  const LaserSteps laser = SolveLaserSteps(s.nominal, AirPoints(air), WaterPoints(water), &est);
  ReportLaserSteps(laser, &report);
  timer.Lap("steps_2_4_s");
  // the covariance of everything, the upstream steps' errors carried through
  const Upstream u = MakeUpstream(k, c, water_planes, air_planes);
  const Eigen::MatrixXd cov_U = UpstreamCovariance(s, u, s1, s3, air_planes, threads);
  const Eigen::MatrixXd G = LaserSensitivity(s, u, cov_U, air, water, laser.joint, threads);
  ReportParameters(s1, s3, u, laser, JointCovariance(cov_U, G, laser.joint.covariance), &report);
  timer.Lap("covariance_s");
  // step 5: the cones of the estimated scanner
  if (Key(s.manifest, "cone_family", s.manifest_file).get<bool>()) {
    const optics::LaserScannerOptics o = optics::BuildOptics(est);
    const optics::ConeFamily family = optics::FitConeFamily(o.projector, est.scan.step_begin, est.scan.step_end);
    est.triangulation.cone_family = optics::ToConeFamilyConfig(family);
    timer.Lap("step5_cones_s");
    ReportConeFamily(est, family, o.projector, &report, &out.timing);
  }
  est.Validate("estimate");
  return out;
}

}  // namespace

CalibrationFromImages CalibrateFromImages(const fs::path& images_dir, int threads) {
  const CalibrationSet s = ReadSet(images_dir);
  try {
    return CalibrateSet(s, threads);
  } catch (const std::invalid_argument& e) {  // a step left with nothing to fit (optics' preconditions)
    throw sim::InputError(sim::FileLocation{s.manifest_file.string()},
                          std::string("the images leave a calibration step nothing to fit: ") + e.what());
  }
}

}  // namespace seatwin::studies