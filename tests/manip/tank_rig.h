#pragma once
// The manipulation tests' rig: the gantry arm and the pan-and-tilt from manip/models, the arm's base in the tank
// (frame W), as the short scenario places them (docs/manipulation.md §2).
#include <Eigen/Geometry>

#include "manip/kinematics.h"
#include "manip/urdf_chain.h"

namespace seatwin::manip {

inline Eigen::Isometry3d BaseInTank() { return Eigen::Isometry3d(Eigen::Translation3d(0.3, 0.35, 1.65)); }

struct TankRig {
  ArmKinematics arm{LoadUrdfChain(ModelDirectory() + "/gantry_arm.urdf", "world", "tool_link")};
  ArmKinematics pan_tilt{LoadUrdfChain(ModelDirectory() + "/pan_tilt.urdf", "head", "scanner_optical")};
};

}  // namespace seatwin::manip
