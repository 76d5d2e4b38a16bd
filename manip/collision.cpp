#include "manip/collision.h"

#include <algorithm>
#include <limits>

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

namespace seatwin::manip {
namespace {

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

GeometryPtr MakeShape(const LinkShape& shape, double padding) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(shape.size.x() + 2 * padding, shape.size.y() + 2 * padding,
                                         shape.size.z() + 2 * padding);
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(shape.size.x() + padding, shape.size.z() + 2 * padding);
    case ShapeKind::kSphere: return std::make_shared<fcl::Sphered>(shape.size.x() + padding);
  }
  return nullptr;
}

bool Collide(const GeometryPtr& a, const Eigen::Isometry3d& X_Wa, const GeometryPtr& b, const Eigen::Isometry3d& X_Wb) {
  const fcl::CollisionObjectd object_a(a, fcl::Transform3d(X_Wa.matrix()));
  const fcl::CollisionObjectd object_b(b, fcl::Transform3d(X_Wb.matrix()));
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&object_a, &object_b, request, result);
  return result.isCollision();
}

double Distance(const GeometryPtr& a, const Eigen::Isometry3d& X_Wa, const GeometryPtr& b,
                const Eigen::Isometry3d& X_Wb) {
  const fcl::CollisionObjectd object_a(a, fcl::Transform3d(X_Wa.matrix()));
  const fcl::CollisionObjectd object_b(b, fcl::Transform3d(X_Wb.matrix()));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&object_a, &object_b, request, result);
  return std::max(0.0, result.min_distance);
}

}  // namespace

/// The FCL geometries: the shapes as given (self checks), grown by the padding (map checks), and the octree.
struct ArmCollisionChecker::Geometry {
  std::vector<GeometryPtr> self_shapes;
  std::vector<GeometryPtr> map_shapes;
  GeometryPtr octree;
};

ArmCollisionChecker::ArmCollisionChecker(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                                         CollisionOptions options)
    : arm_(arm), X_WB_(X_WB), options_(options), geometry_(std::make_unique<Geometry>()) {
  for (const LinkShape& shape : arm.model().shapes) {
    geometry_->self_shapes.push_back(MakeShape(shape, 0.0));
    geometry_->map_shapes.push_back(MakeShape(shape, options.padding_m));
  }
}

ArmCollisionChecker::~ArmCollisionChecker() = default;

void ArmCollisionChecker::SetObstacles(std::shared_ptr<const octomap::OcTree> tree_W) {
  geometry_->octree = tree_W ? std::make_shared<fcl::OcTreed>(tree_W) : nullptr;
}

std::vector<Eigen::Isometry3d> ArmCollisionChecker::ShapePoses(const JointVector& q) const {
  const std::vector<Eigen::Isometry3d> X_BL = arm_.SegmentPoses(q);
  std::vector<Eigen::Isometry3d> X_WS;
  for (const LinkShape& shape : arm_.model().shapes) X_WS.push_back(X_WB_ * X_BL[shape.segment] * shape.X_LS);
  return X_WS;
}

CollisionReport ArmCollisionChecker::Check(const JointVector& q) const {
  const std::vector<LinkShape>& shapes = arm_.model().shapes;
  const std::vector<Eigen::Isometry3d> X_WS = ShapePoses(q);
  CollisionReport report;
  for (std::size_t i = 0; i < shapes.size() && !report.self; ++i) {
    for (std::size_t j = i + 1; j < shapes.size() && !report.self; ++j) {
      if (shapes[j].segment - shapes[i].segment < options_.self_min_segment_gap) continue;
      report.self = Collide(geometry_->self_shapes[i], X_WS[i], geometry_->self_shapes[j], X_WS[j]);
    }
  }
  if (!geometry_->octree) return report;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    if (Collide(geometry_->map_shapes[i], X_WS[i], geometry_->octree, Eigen::Isometry3d::Identity())) {
      report.map = true;
      report.first_map_shape = static_cast<int>(i);
      break;
    }
  }
  return report;
}

struct TrueWorldChecker::Geometry {
  std::vector<GeometryPtr> arm;
  std::vector<GeometryPtr> world;
};

TrueWorldChecker::TrueWorldChecker(const ArmKinematics& arm, const Eigen::Isometry3d& X_WB,
                                   std::vector<WorldShape> world)
    : arm_(arm), X_WB_(X_WB), world_(std::move(world)), geometry_(std::make_unique<Geometry>()) {
  for (const LinkShape& shape : arm.model().shapes) geometry_->arm.push_back(MakeShape(shape, 0.0));
  for (const WorldShape& shape : world_) geometry_->world.push_back(MakeShape(shape, 0.0));
}

TrueWorldChecker::~TrueWorldChecker() = default;

TrueContact TrueWorldChecker::Check(const JointVector& q, bool with_distance) const {
  const std::vector<Eigen::Isometry3d> X_BL = arm_.SegmentPoses(q);
  TrueContact out;
  out.min_distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < geometry_->arm.size(); ++i) {
    const LinkShape& shape = arm_.model().shapes[i];
    const Eigen::Isometry3d X_WS = X_WB_ * X_BL[shape.segment] * shape.X_LS;
    for (std::size_t j = 0; j < world_.size(); ++j) {
      const bool contact = Collide(geometry_->arm[i], X_WS, geometry_->world[j], world_[j].X_LS);
      if (!contact && !with_distance) continue;
      const double d = contact ? 0.0 : Distance(geometry_->arm[i], X_WS, geometry_->world[j], world_[j].X_LS);
      out.contacts += contact;
      if (d < out.min_distance_m) {
        out.min_distance_m = d;
        out.closest_world_shape = static_cast<int>(j);
      }
    }
  }
  return out;
}

}  // namespace seatwin::manip
