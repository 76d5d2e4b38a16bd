#include "manip/arm_calib_views.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "manip/arm_calib_residual.h"
#include "optics/calib_camera_in_air.h"
#include "render/ray_scene.h"
#include "sensors/laser/calib_images.h"
#include "sim/rng.h"

namespace seatwin::manip {
namespace {

Eigen::Vector3d BoardCentre_M(const scenes::ChessboardTarget& board) {
  return Eigen::Vector3d(0.5 * (board.InnerCornersX() - 1) * board.square_m,
                         0.5 * (board.InnerCornersY() - 1) * board.square_m, 0.0);
}

Eigen::Matrix3d AxisRotation(int axis, double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::Unit(axis)).matrix(); }

// the marker's pose X_SM drawn as MarkerViewPlanOptions says; false when the pixel's ray fails
bool DrawMarkerInCamera(const optics::RefractiveCamera& camera, const scenes::ChessboardTarget& board,
                        const MarkerViewPlanOptions& o, sim::Rng& rng, Eigen::Isometry3d* X_SM) {
  const optics::PinholeIntrinsics& k = camera.pinhole().intrinsics();
  const Eigen::Vector2d uv(k.cx_px + rng.Uniform(-1.0, 1.0) * o.image_fraction * 0.5 * k.width_px,
                           k.cy_px + rng.Uniform(-1.0, 1.0) * o.image_fraction * 0.5 * k.height_px);
  const optics::CameraRay ray = camera.PixelToWaterRay(uv);
  if (!ray.valid) return false;
  const Eigen::Vector3d centre_S = ray.water.At(rng.Uniform(o.range_min_m, o.range_max_m));
  // seen as the camera sees a board (calib_target.h, calib_images_test): z_M along the line of sight, x_M as
  // near the camera's x as that allows (then y_M is near the camera's y: the board's rows run across the image)
  const Eigen::Vector3d z = centre_S.normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z).normalized();
  Eigen::Matrix3d R0;
  R0 << x, z.cross(x), z;
  const double a = rng.Uniform(-o.board_tilt_max_rad, o.board_tilt_max_rad);
  const double b = rng.Uniform(-o.board_tilt_max_rad, o.board_tilt_max_rad);
  const double c = rng.Uniform(-o.board_roll_max_rad, o.board_roll_max_rad);
  X_SM->linear() = R0 * AxisRotation(0, a) * AxisRotation(1, b) * AxisRotation(2, c);
  X_SM->translation() = centre_S - X_SM->linear() * BoardCentre_M(board);
  return true;
}

// IK of the arm to X_Ab,Aee from a folded seed, then random seeds inside the limits
bool SolveArm(const ArmKinematics& arm, const Eigen::Isometry3d& X_AbAee, int seeds, sim::Rng& rng, JointVector* q) {
  for (int s = 0; s < seeds; ++s) {
    JointVector seed(arm.dof());
    if (s == 0) {
      seed << 0.0, 0.6, -1.4, 0.0, -0.8, 0.0;
    } else {
      for (int i = 0; i < arm.dof(); ++i) seed(i) = 0.8 * rng.Uniform(arm.limits()[i].lower, arm.limits()[i].upper);
    }
    const IkResult r = arm.InverseKinematics(X_AbAee, seed);
    if (r.converged && arm.WithinLimits(r.q)) {
      *q = r.q;
      return true;
    }
  }
  return false;
}

bool AllInImage(const std::vector<Eigen::Vector2d>& uv, const optics::PinholeIntrinsics& k, double margin_px) {
  return std::all_of(uv.begin(), uv.end(), [&](const Eigen::Vector2d& p) {
    return std::isfinite(p.x()) && std::isfinite(p.y()) && p.x() >= margin_px && p.y() >= margin_px &&
           p.x() <= k.width_px - 1 - margin_px && p.y() <= k.height_px - 1 - margin_px;
  });
}

// the marker's world (frame Ab): the arm's links at q_arm and the board at X_Ab,M = t2 t3
struct MarkerWorld {
  scenes::Scene scene;
  scenes::PlacedChessboard board;
};
MarkerWorld BuildMarkerWorld(const ScannerArmChains& chains, const scenes::ChessboardTarget& board,
                             const ScannerArmTransforms& t, const JointVector& q_arm) {
  MarkerWorld w{ArmModelScene(chains.arm(), q_arm, Eigen::Isometry3d::Identity()), {}};
  w.board = scenes::AddChessboard(&w.scene, board, chains.MarkerPose(t, q_arm), 0, "marker");
  return w;
}

// whether the whole board (squares and margin, sampled every half square) projects `margin_px` inside the image
// and nothing (the arm) lies between it and the port: the detector needs the board whole, white border included
bool BoardInSight(const optics::RefractiveCamera& camera, const render::RayScene& scene,
                  const scenes::PlacedChessboard& placed, const Eigen::Isometry3d& X_WC, double margin_px) {
  const scenes::ChessboardTarget& b = placed.board;
  const optics::PinholeIntrinsics& k = camera.pinhole().intrinsics();
  const Eigen::Isometry3d X_CT = X_WC.inverse() * placed.X_WT;
  const double h = 0.5 * b.square_m, x0 = -b.square_m - b.margin_m, y0 = x0;
  const int nx = static_cast<int>(std::ceil((b.squares_x * b.square_m + 2 * b.margin_m) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((b.squares_y * b.square_m + 2 * b.margin_m) / h)) + 1;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector3d p_C = X_CT * Eigen::Vector3d(
                                             std::min(x0 + i * h, x0 + b.squares_x * b.square_m + 2 * b.margin_m),
                                             std::min(y0 + j * h, y0 + b.squares_y * b.square_m + 2 * b.margin_m), 0.0);
      const optics::CameraProjection pr = camera.Project(p_C);
      if (!pr.valid || !AllInImage({pr.uv_px}, k, margin_px)) return false;
      render::Ray ray;
      ray.origin_W = X_WC * pr.outer_point;
      const Eigen::Vector3d d_C = p_C - pr.outer_point;
      ray.dir_W = X_WC.linear() * d_C.normalized();
      ray.t_max_m = d_C.norm() - 1e-5;
      if (scene.Occluded(ray)) return false;
    }
  }
  return true;
}

// whether the origin of any link with a collision shape projects into the image
bool AnyLinkInImage(const ScannerArmChains& chains, const optics::RefractiveCamera& camera,
                    const Eigen::Isometry3d& X_AbS, const JointVector& q_arm) {
  const std::vector<Eigen::Isometry3d> X_AbL = chains.arm().SegmentPoses(q_arm);
  for (const LinkShape& shape : chains.arm().model().shapes) {
    const optics::CameraProjection p = camera.Project(X_AbS.inverse() * X_AbL[shape.segment].translation());
    if (p.in_image) return true;
  }
  return false;
}

// the detected corners in ChessboardCorners_T order: of the four labellings of a rectangular grid (as found,
// turned 180°, mirrored along x or along y: OpenCV cannot tell them apart), the nearest to `predicted`
std::vector<Eigen::Vector2d> OrderLike(const std::vector<Eigen::Vector2d>& found,
                                       const std::vector<Eigen::Vector2d>& predicted, int nx, int ny) {
  std::vector<Eigen::Vector2d> best;
  double best_sq = std::numeric_limits<double>::infinity();
  for (int flip = 0; flip < 4; ++flip) {
    std::vector<Eigen::Vector2d> c(found.size());
    double sq = 0.0;
    for (int b = 0; b < ny; ++b) {
      for (int a = 0; a < nx; ++a) {
        const int fa = (flip & 1) ? nx - 1 - a : a, fb = (flip & 2) ? ny - 1 - b : b;
        c[a + b * nx] = found[fa + fb * nx];
        sq += (c[a + b * nx] - predicted[a + b * nx]).squaredNorm();
      }
    }
    if (sq < best_sq) {
      best_sq = sq;
      best = std::move(c);
    }
  }
  return best;
}

}  // namespace

scenes::ChessboardTarget MarkerBoard() {
  scenes::ChessboardTarget b;
  b.squares_x = 7;
  b.squares_y = 6;
  b.square_m = 0.02;
  b.margin_m = 0.015;
  return b;
}

Eigen::Isometry3d MarkerMountDesign(const scenes::ChessboardTarget& board) {
  Eigen::Isometry3d t3 = Eigen::Isometry3d::Identity();  // the axes of Aee
  t3.translation() = Eigen::Vector3d(0.12, 0.0, -0.05) - BoardCentre_M(board);
  return t3;
}

std::vector<MarkerConfiguration> PlanMarkerViews(const ScannerArmChains& chains, const optics::RefractiveCamera& camera,
                                                 const scenes::ChessboardTarget& board,
                                                 const ScannerArmTransforms& planning,
                                                 const MarkerViewPlanOptions& options, std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> corners_M = scenes::ChessboardCorners_T(board);
  std::vector<MarkerConfiguration> out;
  for (int cand = 0; cand < options.max_candidates && static_cast<int>(out.size()) < options.views; ++cand) {
    sim::Rng rng(seed, sim::StreamId("manip.arm_calib_views"), static_cast<std::uint64_t>(cand));
    MarkerConfiguration c;
    c.q_pan_tilt = Eigen::Vector2d(rng.Uniform(-options.pan_max_rad, options.pan_max_rad),
                                   rng.Uniform(-options.tilt_max_rad, options.tilt_max_rad));
    Eigen::Isometry3d X_SM = Eigen::Isometry3d::Identity();
    if (!DrawMarkerInCamera(camera, board, options, rng, &X_SM)) continue;
    const Eigen::Isometry3d X_AbAee = chains.CameraPose(planning, c.q_pan_tilt) * X_SM * planning.t3_AeeM.inverse();
    if (!SolveArm(chains.arm(), X_AbAee, options.ik_seeds, rng, &c.q_arm)) continue;
    const auto uv = PredictMarkerCorners(chains, camera, corners_M, planning, c.q_arm, c.q_pan_tilt);
    if (!AllInImage(uv, camera.pinhole().intrinsics(), options.edge_margin_px)) continue;
    const MarkerWorld world = BuildMarkerWorld(chains, board, planning, c.q_arm);
    const auto rays = render::RayScene::Build(world.scene);
    if (!BoardInSight(camera, *rays, world.board, chains.CameraPose(planning, c.q_pan_tilt), options.edge_margin_px))
      continue;
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<MarkerObservation> SyntheticObservations(const ScannerArmChains& chains,
                                                     const optics::RefractiveCamera& camera,
                                                     const scenes::ChessboardTarget& board,
                                                     const ScannerArmTransforms& truth,
                                                     const std::vector<MarkerConfiguration>& configurations) {
  const std::vector<Eigen::Vector3d> corners_M = scenes::ChessboardCorners_T(board);
  std::vector<MarkerObservation> out;
  for (const MarkerConfiguration& c : configurations) {
    auto uv = PredictMarkerCorners(chains, camera, corners_M, truth, c.q_arm, c.q_pan_tilt);
    if (AllInImage(uv, camera.pinhole().intrinsics(), 0.0)) out.push_back({c.q_arm, c.q_pan_tilt, std::move(uv)});
  }
  return out;
}

RenderedMarkerViews RenderMarkerObservations(const optics::LaserScannerConfig& config,
                                             const optics::LaserScannerOptics& optics, const ScannerArmChains& chains,
                                             const scenes::ChessboardTarget& board, const ScannerArmTransforms& truth,
                                             const ScannerArmTransforms& reference,
                                             const std::vector<MarkerConfiguration>& configurations,
                                             std::uint64_t seed) {
  const std::vector<Eigen::Vector3d> corners_M = scenes::ChessboardCorners_T(board);
  RenderedMarkerViews out;
  double sum_sq = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < configurations.size(); ++k) {
    const MarkerConfiguration& c = configurations[k];
    const Eigen::Isometry3d X_WC = chains.CameraPose(truth, c.q_pan_tilt);
    scenes::Scene scene;
    scene.materials = {scenes::Material{}};
    const scenes::PlacedChessboard placed = scenes::AddChessboard(&scene, board, chains.MarkerPose(truth, c.q_arm), 0);
    const sensors::laser::ProjectedCorners truth_px = sensors::laser::ProjectChessboardCorners(optics, placed, X_WC,
                                                                                               true);
    if (!truth_px.all_in_image) continue;
    const auto rays = render::RayScene::Build(scene);
    const sensors::laser::LaserImage image = sensors::laser::RenderPassiveImage(
        config, optics, *rays, std::span(&placed, 1), X_WC, sensors::laser::PassiveImaging{}, seed, k);
    ++out.rendered;
    if (AnyLinkInImage(chains, optics.camera, X_WC, c.q_arm)) ++out.arm_in_image;
    const optics::ChessboardDetection d = optics::DetectChessboardCorners({image.width, image.height, image.dn.data()},
                                                                          board.InnerCornersX(), board.InnerCornersY());
    if (!d.found || d.corners_px.size() != corners_M.size()) continue;
    const auto predicted = PredictMarkerCorners(chains, optics.camera, corners_M, reference, c.q_arm, c.q_pan_tilt);
    MarkerObservation o{c.q_arm, c.q_pan_tilt,
                        OrderLike(d.corners_px, predicted, board.InnerCornersX(), board.InnerCornersY())};
    for (std::size_t i = 0; i < corners_M.size(); ++i) {
      const double e = (o.corners_px[i] - truth_px.uv_px[i]).norm();
      sum_sq += e * e;
      ++n;
      out.corner_max_px = std::max(out.corner_max_px, e);
    }
    out.observations.push_back(std::move(o));
  }
  out.corner_rms_px = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
  return out;
}

}  // namespace seatwin::manip
