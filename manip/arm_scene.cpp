#include "manip/arm_scene.h"

#include <cmath>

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

bool InsideShape(const LinkShape& shape, const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& p_W, double margin_m) {
  const Eigen::Vector3d p_S = X_WS.inverse() * p_W;
  switch (shape.kind) {
    case ShapeKind::kBox: return (p_S.cwiseAbs() - shape.size / 2).maxCoeff() <= margin_m;
    case ShapeKind::kCylinder:
      return p_S.head<2>().norm() <= shape.size.x() + margin_m && std::abs(p_S.z()) <= shape.size.z() / 2 + margin_m;
    case ShapeKind::kSphere: return p_S.norm() <= shape.size.x() + margin_m;
  }
  return false;
}

std::vector<Eigen::Vector3d> RemoveArmPoints(const std::vector<render::Hit>& hits, const ArmKinematics& arm,
                                             const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m) {
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::vector<Eigen::Isometry3d> X_WS;
  for (const LinkShape& shape : arm.model().shapes) X_WS.push_back(X_WB * X_BL[shape.segment] * shape.X_LS);
  std::vector<Eigen::Vector3d> kept;
  for (const render::Hit& hit : hits) {
    bool on_arm = false;
    for (std::size_t s = 0; s < X_WS.size() && !on_arm; ++s) {
      on_arm = InsideShape(arm.model().shapes[s], X_WS[s], hit.point_W, margin_m);
    }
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
    const double reach = shape.size.norm() + grow;  // bounds |p_S| over the grown shape of any kind
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(reach);
    const Eigen::AlignedBox3d box(X_WS.translation() - r, X_WS.translation() + r);
    count += map.SetFreeWhere(box, [&](const Eigen::Vector3d& c) { return InsideShape(shape, X_WS, c, grow); });
  }
  return count;
}

std::vector<Eigen::Vector3d> UnknownNearArm(const OccupancyMap& map, const ArmKinematics& arm,
                                            const Eigen::Isometry3d& X_WB, const JointVector& q, double margin_m) {
  const std::vector<Eigen::Isometry3d> X_BL = arm.SegmentPoses(q);
  std::vector<Eigen::Vector3d> unknown;
  for (const LinkShape& shape : arm.model().shapes) {
    const Eigen::Isometry3d X_WS = X_WB * X_BL[shape.segment] * shape.X_LS;
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(shape.size.norm() + margin_m);
    const Eigen::AlignedBox3d box(X_WS.translation() - r, X_WS.translation() + r);
    for (const Eigen::Vector3d& c :
         map.UnknownVoxelsWhere(box, [&](const Eigen::Vector3d& c) { return InsideShape(shape, X_WS, c, margin_m); })) {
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
