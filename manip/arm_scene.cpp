#include "manip/arm_scene.h"

#include <cmath>
#include <limits>

#include "scenes/mesh_builders.h"

namespace seatwin::manip {

scenes::TriangleMesh ShapeMesh(const LinkShape& shape, int segments) {
  scenes::TriangleMesh mesh;
  switch (shape.kind) {
    case ShapeKind::kBox: scenes::AppendMesh(&mesh, scenes::MakeBox(shape.size), shape.X_LS); break;
    case ShapeKind::kCylinder: {  // MakeCylinder spans z ∈ [0, length]; the URDF cylinder is centred
      const Eigen::Isometry3d X_centre(Eigen::Translation3d(0.0, 0.0, -0.5 * shape.size.z()));
      scenes::AppendMesh(&mesh, scenes::MakeCylinder(shape.size.x(), shape.size.z(), segments), shape.X_LS * X_centre);
      break;
    }
    case ShapeKind::kSphere: scenes::AppendMesh(&mesh, scenes::MakeSphere(shape.size.x(), segments), shape.X_LS); break;
  }
  return mesh;
}

ArmScene::ArmScene(const scenes::Scene& static_W, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB, int segments)
    : arm_(arm), X_WB_(X_WB), first_arm_object_(static_cast<int>(static_W.objects.size())) {
  std::vector<scenes::Scene> links;
  for (const LinkShape& shape : arm.model().shapes) {
    if (instance_segments_.empty() || instance_segments_.back() != shape.segment) {
      instance_segments_.push_back(shape.segment);
      links.emplace_back();
      links.back().materials = {scenes::Material{"arm"}};
      links.back().objects.push_back({shape.link, 0, {}});
    }
    scenes::AppendMesh(&links.back().objects.back().mesh, ShapeMesh(shape, segments));
  }
  scene_ = std::make_unique<render::PosedScene>(static_W, links);
  rays_ = std::make_unique<PosedRayScene>(*scene_, static_W, links);
}

void ArmScene::SetJoints(const JointVector& q) {
  const std::vector<Eigen::Isometry3d> X_BL = arm_.SegmentPoses(q);
  for (std::size_t k = 0; k < instance_segments_.size(); ++k) {
    scene_->SetPose(static_cast<int>(k), X_WB_ * X_BL[instance_segments_[k]]);
  }
}

Eigen::Isometry3d ScannerPose(const ArmKinematics& arm, const ArmKinematics& pan_tilt, const Eigen::Isometry3d& X_WB,
                              const JointVector& q_arm, const JointVector& q_pan_tilt) {
  return X_WB * arm.LinkPose(q_arm, pan_tilt.model().base_link) * pan_tilt.ForwardKinematics(q_pan_tilt);
}

std::vector<render::Hit> Scan(const render::PosedScene& scene, const Eigen::Isometry3d& X_WO,
                              const ScanPattern& pattern) {
  std::vector<render::Ray> rays;
  rays.reserve(static_cast<std::size_t>(pattern.rows) * pattern.cols);
  for (int r = 0; r < pattern.rows; ++r) {
    const double b = pattern.fov_y_rad * ((r + 0.5) / pattern.rows - 0.5);
    for (int c = 0; c < pattern.cols; ++c) {
      const double a = pattern.fov_x_rad * ((c + 0.5) / pattern.cols - 0.5);
      render::Ray ray;
      ray.origin_W = X_WO.translation();
      ray.dir_W = X_WO.linear() * Eigen::Vector3d(std::tan(a), std::tan(b), 1.0).normalized();
      ray.t_max_m = pattern.max_range_m;
      rays.push_back(ray);
    }
  }
  std::vector<render::Hit> hits(rays.size());
  scene.IntersectBatch(rays, hits);
  std::erase_if(hits, [](const render::Hit& h) { return !h.valid; });
  return hits;
}

namespace {

bool InsideShapeS(const LinkShape& shape, const Eigen::Vector3d& p_S, double margin_m) {
  switch (shape.kind) {
    case ShapeKind::kBox: return (p_S.cwiseAbs() - shape.size / 2).maxCoeff() <= margin_m;
    case ShapeKind::kCylinder:
      return p_S.head<2>().norm() <= shape.size.x() + margin_m && std::abs(p_S.z()) <= shape.size.z() / 2 + margin_m;
    case ShapeKind::kSphere: return p_S.norm() <= shape.size.x() + margin_m;
  }
  return false;
}

}  // namespace

bool InsideShape(const LinkShape& shape, const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& p_W, double margin_m) {
  return InsideShapeS(shape, X_WS.inverse() * p_W, margin_m);
}

bool ShapeTest::operator()(const Eigen::Vector3d& p_W) const { return InsideShapeS(*shape_, X_SW_ * p_W, margin_m_); }

Eigen::AlignedBox3d ShapeBoundsW(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m) {
  Eigen::Vector3d e_S = Eigen::Vector3d::Constant(shape.size.x() + margin_m);  // a sphere's
  if (shape.kind == ShapeKind::kBox) e_S = shape.size / 2 + Eigen::Vector3d::Constant(margin_m);
  if (shape.kind == ShapeKind::kCylinder)
    e_S = Eigen::Vector3d(shape.size.x(), shape.size.x(), shape.size.z() / 2) + Eigen::Vector3d::Constant(margin_m);
  const Eigen::Vector3d e_W = X_WS.linear().cwiseAbs() * e_S + Eigen::Vector3d::Constant(1e-6);
  return Eigen::AlignedBox3d(X_WS.translation() - e_W, X_WS.translation() + e_W);
}

Eigen::AlignedBox3d ShapeScanBox(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m,
                                 const Eigen::AlignedBox3d& clip_W) {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(shape.size.norm() + margin_m);
  const Eigen::AlignedBox3d cube =
      Eigen::AlignedBox3d(X_WS.translation() - r, X_WS.translation() + r).intersection(clip_W);
  if (cube.isEmpty()) return cube;
  const Eigen::AlignedBox3d tight = ShapeBoundsW(shape, X_WS, margin_m);
  const Eigen::Vector3d lo = tight.min().cwiseMax(cube.min()).cwiseMin(cube.max());
  const Eigen::Vector3d hi = tight.max().cwiseMax(cube.min()).cwiseMin(cube.max());
  return Eigen::AlignedBox3d(lo, hi);
}

Eigen::AlignedBox3d ShapeScanBox(const LinkShape& shape, const Eigen::Isometry3d& X_WS, double margin_m) {
  const double inf = std::numeric_limits<double>::infinity();
  return ShapeScanBox(shape, X_WS, margin_m,
                      Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf)));
}

std::vector<Eigen::Vector3d> RemoveArmPoints(const std::vector<render::Hit>& hits, const ArmKinematics& arm,
                                             const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m) {
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::vector<Eigen::Isometry3d> X_WS;
  for (const LinkShape& shape : arm.model().shapes) X_WS.push_back(X_WB * X_BL[shape.segment] * shape.X_LS);
  std::vector<Eigen::Vector3d> kept;
  std::vector<ShapeTest> inside;
  for (std::size_t s = 0; s < X_WS.size(); ++s) inside.emplace_back(arm.model().shapes[s], X_WS[s], margin_m);
  for (const render::Hit& hit : hits) {
    bool on_arm = false;
    for (std::size_t s = 0; s < inside.size() && !on_arm; ++s) on_arm = inside[s](hit.point_W);
    if (!on_arm) kept.push_back(hit.point_W);
  }
  return kept;
}

std::size_t ClearArmVolume(OccupancyMap& map, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                           const JointVector& q) {
  const double grow = 0.87 * map.resolution_m();
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::size_t count = 0;
  for (const LinkShape& shape : arm.model().shapes) {
    const Eigen::Isometry3d X_WS = X_WB * X_BL[shape.segment] * shape.X_LS;
    count += map.SetFreeWhere(ShapeScanBox(shape, X_WS, grow), ShapeTest(shape, X_WS, grow));
  }
  return count;
}

std::vector<Eigen::Vector3d> UnknownNearArm(const OccupancyMap& map, const ArmKinematics& arm,
                                            const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m) {
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::vector<Eigen::Vector3d> unknown;
  for (const LinkShape& shape : arm.model().shapes) {
    const Eigen::Isometry3d X_WS = X_WB * X_BL[shape.segment] * shape.X_LS;
    for (const Eigen::Vector3d& c :
         map.UnknownVoxelsWhere(ShapeScanBox(shape, X_WS, margin_m), ShapeTest(shape, X_WS, margin_m))) {
      unknown.push_back(c);
    }
  }
  return unknown;
}

std::size_t MapScan(OccupancyMap& map, const render::PosedScene& scene, const Eigen::Isometry3d& X_WO,
                    const ScanPattern& pattern, const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                    const JointVector& q, double margin_m) {
  const std::vector<Eigen::Vector3d> points = RemoveArmPoints(Scan(scene, X_WO, pattern), arm, X_WB, q, margin_m);
  map.InsertScan(X_WO.translation(), points, pattern.max_range_m);
  ClearArmVolume(map, arm, X_WB, q);
  return points.size();
}

}  // namespace seatwin::manip
