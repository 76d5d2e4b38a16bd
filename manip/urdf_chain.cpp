#include "manip/urdf_chain.h"

#include <fstream>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "sim/error.h"

namespace seatwin::manip {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).matrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

KDL::Frame ToKdl(const urdf::Pose& pose) {
  return KDL::Frame(KDL::Rotation::Quaternion(pose.rotation.x, pose.rotation.y, pose.rotation.z, pose.rotation.w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

/// The KDL joint of a URDF joint: origin and axis expressed in the parent link frame (file header).
KDL::Joint ToKdlJoint(const urdf::Joint& joint, const std::string& source) {
  const KDL::Frame X_PJ = ToKdl(joint.parent_to_joint_origin_transform);
  const KDL::Vector axis_P = X_PJ.M * KDL::Vector(joint.axis.x, joint.axis.y, joint.axis.z);
  switch (joint.type) {
    case urdf::Joint::FIXED: return KDL::Joint(joint.name, KDL::Joint::None);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: return KDL::Joint(joint.name, X_PJ.p, axis_P, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC: return KDL::Joint(joint.name, X_PJ.p, axis_P, KDL::Joint::TransAxis);
    default:
      throw sim::InputError({source}, "joint '" + joint.name + "' type", "fixed, revolute, continuous or prismatic",
                            "type " + std::to_string(static_cast<int>(joint.type)));
  }
}

JointLimit ReadLimit(const urdf::Joint& joint, const std::string& source) {
  JointLimit limit{joint.name, -M_PI, M_PI, 0.0};
  if (joint.type == urdf::Joint::CONTINUOUS && joint.limits) {
    limit.velocity = joint.limits->velocity;
  } else if (joint.limits) {
    limit.lower = joint.limits->lower;
    limit.upper = joint.limits->upper;
    limit.velocity = joint.limits->velocity;
  } else {
    throw sim::InputError({source}, "joint '" + joint.name + "' limit", "a <limit> element", "none");
  }
  if (!(limit.lower <= limit.upper) || !(limit.velocity > 0.0)) {
    throw sim::InputError({source}, "joint '" + joint.name + "' limit", "lower <= upper and velocity > 0",
                          std::to_string(limit.lower) + " / " + std::to_string(limit.upper) + " / " +
                              std::to_string(limit.velocity));
  }
  return limit;
}

void AppendShapes(const urdf::Link& link, int segment, const std::string& source, std::vector<LinkShape>& shapes) {
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    LinkShape shape{segment, link.name, ShapeKind::kBox, Eigen::Vector3d::Zero(), ToIsometry(collision->origin)};
    const urdf::Geometry& geometry = *collision->geometry;
    if (geometry.type == urdf::Geometry::BOX) {
      const auto& box = static_cast<const urdf::Box&>(geometry);
      shape.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
    } else if (geometry.type == urdf::Geometry::CYLINDER) {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      shape.kind = ShapeKind::kCylinder;
      shape.size = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.length);
    } else if (geometry.type == urdf::Geometry::SPHERE) {
      shape.kind = ShapeKind::kSphere;
      shape.size = Eigen::Vector3d::Constant(static_cast<const urdf::Sphere&>(geometry).radius);
    } else {
      throw sim::InputError({source}, "link '" + link.name + "' collision", "box, cylinder or sphere", "a mesh");
    }
    shapes.push_back(shape);
  }
}

/// The joints from base_link down to tip_link, base first.
std::vector<urdf::JointConstSharedPtr> JointPath(const urdf::ModelInterface& model, const std::string& source,
                                                 const std::string& base_link, const std::string& tip_link) {
  for (const std::string& name : {base_link, tip_link}) {
    if (!model.getLink(name)) throw sim::InputError({source}, "link", "a link named '" + name + "'", "none");
  }
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr link = model.getLink(tip_link); link->name != base_link;) {
    if (!link->parent_joint) {
      throw sim::InputError({source}, "links", "'" + tip_link + "' below '" + base_link + "'",
                            "'" + base_link + "' is not an ancestor");
    }
    joints.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  return {joints.rbegin(), joints.rend()};
}

}  // namespace

ChainModel ParseUrdfChain(const std::string& urdf_xml, const std::string& source_name, const std::string& base_link,
                          const std::string& tip_link) {
  console_bridge::noOutputHandler();  // urdfdom reports through console_bridge; library code never prints
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_xml);
  if (!model) throw sim::InputError({source_name}, "robot", "a URDF <robot> description", "unparseable XML");
  ChainModel out;
  out.base_link = base_link;
  out.tip_link = tip_link;
  for (const urdf::JointConstSharedPtr& joint : JointPath(*model, source_name, base_link, tip_link)) {
    const int segment = static_cast<int>(out.chain.getNrOfSegments());
    out.chain.addSegment(KDL::Segment(joint->child_link_name, ToKdlJoint(*joint, source_name),
                                      ToKdl(joint->parent_to_joint_origin_transform)));
    out.segment_links.push_back(joint->child_link_name);
    if (joint->type != urdf::Joint::FIXED) out.limits.push_back(ReadLimit(*joint, source_name));
    AppendShapes(*model->getLink(joint->child_link_name), segment, source_name, out.shapes);
  }
  return out;
}

ChainModel LoadUrdfChain(const std::string& path, const std::string& base_link, const std::string& tip_link) {
  std::ifstream in(path);
  if (!in) throw sim::InputError({path}, "file", "a readable URDF file", "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseUrdfChain(text.str(), path, base_link, tip_link);
}

std::string ModelDirectory() { return SEATWIN_MANIP_MODEL_DIR; }

}  // namespace seatwin::manip
