#pragma once
/// @file
/// A serial kinematic chain read from a URDF file (urdfdom) into a `KDL::Chain` built here (not by ROS's
/// kdl_parser): one KDL segment per URDF joint on the path from `base_link` to `tip_link`, each segment's tip
/// frame the joint's child link frame. Joint and velocity limits and the links' collision shapes come along.
///
/// Conversion (the URDF joint frame J sits at `origin` in the parent link frame P; the axis is given in J):
///   KDL::Joint(origin.p, R_PJ · axis_J, type),  Segment tip frame X_PC(q=0) = origin,
/// so X_PC(q) = Rot_axis(q) · origin for revolute joints (rotation about the axis line through origin.p) and
/// Trans(q · axis) · origin for prismatic ones. Units: metres, radians, m/s, rad/s.

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <kdl/chain.hpp>

namespace seatwin::manip {

/// Limits of one movable joint (prismatic: m and m/s; revolute: rad and rad/s). Continuous joints get ±π.
struct JointLimit {
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;  ///< maximum |q̇|
};

enum class ShapeKind { kBox, kCylinder, kSphere };

/// One collision primitive of a link. `size`: box full extents (x, y, z); cylinder (radius, radius, length) with
/// its axis the shape frame's z and centred on it; sphere (radius, radius, radius).
struct LinkShape {
  int segment = 0;  ///< index of the chain segment whose tip frame is the shape's link frame L
  std::string link;
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  ///< shape frame S in the link frame L
};

/// The chain from `base_link` (frame B) to `tip_link` (frame T).
struct ChainModel {
  KDL::Chain chain;
  std::string base_link;
  std::string tip_link;
  std::vector<std::string> segment_links;  ///< child link of every segment, in chain order
  std::vector<JointLimit> limits;          ///< one per movable joint, in chain (= q) order
  std::vector<LinkShape> shapes;           ///< collision shapes of the links after the base, in chain order
};

/// Reads `path` (URDF XML). Throws sim::InputError (naming the file) when the file is unreadable or not URDF,
/// a link is missing, `tip_link` does not descend from `base_link`, a joint is planar/floating, a movable joint
/// has no `<limit>` (or lower > upper, velocity <= 0), or a collision geometry is a mesh.
ChainModel LoadUrdfChain(const std::string& path, const std::string& base_link, const std::string& tip_link);

/// The same from URDF text; `source_name` names it in errors.
ChainModel ParseUrdfChain(const std::string& urdf_xml, const std::string& source_name, const std::string& base_link,
                          const std::string& tip_link);

/// The folder of the shipped models (manip/models, absolute, from the build).
std::string ModelDirectory();

}  // namespace seatwin::manip
