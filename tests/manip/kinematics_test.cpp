// manip/urdf_chain + manip/kinematics: the URDF models against closed-form poses, KDL's Jacobians against central
// differences of the forward kinematics, and damped-least-squares IK round trips (issue 21).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "manip/kinematics.h"
#include "manip/urdf_chain.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::manip {
namespace {

ArmKinematics GantryArm() {
  return ArmKinematics(LoadUrdfChain(ModelDirectory() + "/gantry_arm.urdf", "world", "tool_link"));
}
ArmKinematics PanTilt() {
  return ArmKinematics(LoadUrdfChain(ModelDirectory() + "/pan_tilt.urdf", "head", "scanner_optical"));
}

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

JointVector RandomJoints(const ArmKinematics& arm, sim::Rng& rng, double margin) {
  JointVector q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const JointLimit& l = arm.limits()[i];
    const double m = margin * (l.upper - l.lower);
    q(i) = rng.Uniform(l.lower + m, l.upper - m);
  }
  return q;
}

/// Central differences of the forward kinematics: linear part of p, angular part Log(R(q+h) R(q−h)ᵀ) / 2h.
Jacobian6 NumericJacobian(const ArmKinematics& arm, const JointVector& q, double h) {
  Jacobian6 J(6, arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    JointVector qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    const Eigen::Isometry3d Xp = arm.ForwardKinematics(qp), Xm = arm.ForwardKinematics(qm);
    J.col(i).head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
    const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
    J.col(i).tail<3>() = dR.angle() * dR.axis() / (2 * h);
  }
  return J;
}

TEST(ManipUrdfChain, GantryArmHasEightJointsWithTheFileLimits) {
  const ArmKinematics arm = GantryArm();
  ASSERT_EQ(arm.dof(), 8);
  EXPECT_EQ(arm.model().chain.getNrOfSegments(), 9u);  // + the fixed tool mount
  EXPECT_EQ(arm.limits()[0].name, "gantry_x");
  EXPECT_DOUBLE_EQ(arm.limits()[0].upper, 3.85);
  EXPECT_DOUBLE_EQ(arm.limits()[1].upper, 2.77);
  EXPECT_DOUBLE_EQ(arm.limits()[1].velocity, 0.2);
  EXPECT_DOUBLE_EQ(arm.limits()[4].lower, -2.618);  // elbow
  EXPECT_EQ(arm.model().shapes.size(), 6u);         // head, shoulder, upper arm, forearm, wrist, tool
}

// The tool pose in closed form from the link lengths of docs/manipulation.md: head → shoulder pitch 0.20 m,
// upper arm 0.45 m, forearm 0.40 m, wrist 0.05 + 0.05 m, tool 0.10 m (so 1.05 m below the shoulder pitch axis).
TEST(ManipKinematics, GantryArmForwardKinematicsMatchesTheLinkLengths) {
  const ArmKinematics arm = GantryArm();
  JointVector q = JointVector::Zero(8);
  q << 1.2, 0.7, 0, 0, 0, 0, 0, 0;
  Eigen::Isometry3d X = arm.ForwardKinematics(q);
  EXPECT_LT((X.translation() - Eigen::Vector3d(1.2, 0.7, -1.25)).norm(), 1e-12);
  EXPECT_LT((X.linear() - Rx(M_PI)).norm(), 1e-12);  // the approach axis z_T points down

  q << 0, 0, 0, M_PI / 2, 0, 0, 0, 0;  // shoulder pitch +90°: the whole 1.05 m swings to −x
  X = arm.ForwardKinematics(q);
  EXPECT_LT((X.translation() - Eigen::Vector3d(-1.05, 0, -0.20)).norm(), 1e-12);
  EXPECT_LT((X.linear() - Ry(M_PI / 2) * Rx(M_PI)).norm(), 1e-12);

  q << 0, 0, M_PI / 2, 0, M_PI / 2, 0, 0, 0;  // yaw +90°, elbow +90°: the 0.60 m below the elbow points to −y
  X = arm.ForwardKinematics(q);
  EXPECT_LT((X.translation() - Eigen::Vector3d(0, -0.60, -0.65)).norm(), 1e-12);

  q << 0, 0, 0, 0, 0, 0, M_PI / 2, 0;  // wrist pitch +90°: the last 0.15 m (flange 0.05 + tool 0.10) to −x
  X = arm.ForwardKinematics(q);
  EXPECT_LT((X.translation() - Eigen::Vector3d(-0.15, 0, -1.10)).norm(), 1e-12);
  EXPECT_LT((arm.LinkPose(q, "wrist_pitch_link").translation() - Eigen::Vector3d(0, 0, -1.10)).norm(), 1e-12);
}

TEST(ManipKinematics, PanTiltForwardKinematicsMatchesTheMount) {
  const ArmKinematics pt = PanTilt();
  ASSERT_EQ(pt.dof(), 2);
  const double pan = 0.4, tilt = -0.3;
  const Eigen::Isometry3d X = pt.ForwardKinematics(Eigen::Vector2d(pan, tilt));
  // pan axis at (0.25, 0, −0.05) in the head, tilt 0.08 m below it, the optical centre 0.10 m below the tilt
  const Eigen::Vector3d tilt_axis(0.25, 0, -0.13);
  EXPECT_LT((X.translation() - (tilt_axis + Rz(pan) * Ry(tilt) * Eigen::Vector3d(0, 0, -0.10))).norm(), 1e-12);
  EXPECT_LT((X.linear() - Rz(pan) * Ry(tilt) * Rx(M_PI)).norm(), 1e-12);
  EXPECT_LT((X.linear().col(2) - Rz(pan) * Eigen::Vector3d(-std::sin(tilt), 0, -std::cos(tilt))).norm(), 1e-12);
}

TEST(ManipKinematics, JacobiansMatchCentralDifferences) {
  for (const ArmKinematics& arm : {GantryArm(), PanTilt()}) {
    sim::Rng rng(1, sim::StreamId("manip.jacobian"), arm.dof());
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = RandomJoints(arm, rng, 0.0);
      const Jacobian6 J = arm.Jacobian(q);
      const Jacobian6 J_num = NumericJacobian(arm, q, 1e-6);
      EXPECT_LT((J - J_num).cwiseAbs().maxCoeff(), 1e-7) << "dof " << arm.dof() << " trial " << trial;
      EXPECT_GT(J.norm(), 0.5);  // not a zero matrix matching a zero matrix
    }
  }
}

TEST(ManipKinematics, GantryArmIkRoundTripsThePoseFromAPerturbedSeed) {
  const ArmKinematics arm = GantryArm();
  sim::Rng rng(2, sim::StreamId("manip.ik"), 0);
  int converged = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const JointVector q_true = RandomJoints(arm, rng, 0.1);
    const Eigen::Isometry3d X_target = arm.ForwardKinematics(q_true);
    JointVector seed = q_true;
    for (int i = 0; i < arm.dof(); ++i) seed(i) += rng.Uniform(-0.3, 0.3);
    const IkResult ik = arm.InverseKinematics(X_target, seed);
    if (!ik.converged) continue;
    ++converged;
    EXPECT_TRUE(arm.WithinLimits(ik.q));
    const Vector6 e = PoseError(X_target, arm.ForwardKinematics(ik.q));
    EXPECT_LT(e.head<3>().norm(), 1e-6);
    EXPECT_LT(e.tail<3>().norm(), 1e-6);
  }
  EXPECT_EQ(converged, trials);
}

TEST(ManipKinematics, PanTiltOrientationIkRecoversTheJoints) {
  const ArmKinematics pt = PanTilt();
  IkOptions orientation_only;
  orientation_only.task_weights << 0, 0, 0, 1, 1, 1;
  sim::Rng rng(3, sim::StreamId("manip.ik.pan_tilt"), 0);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q_true = RandomJoints(pt, rng, 0.05);
    const IkResult ik = pt.InverseKinematics(pt.ForwardKinematics(q_true), JointVector::Zero(2), orientation_only);
    ASSERT_TRUE(ik.converged) << trial;
    EXPECT_LT((ik.q - q_true).cwiseAbs().maxCoeff(), 1e-5) << trial;  // the orientation fixes (pan, tilt)
  }
}

TEST(ManipKinematics, IkStaysInsideTheJointLimits) {
  const ArmKinematics arm = GantryArm();
  // a target 1 m beyond the gantry's X travel: unreachable, the gantry stops at its 3.85 m limit
  Eigen::Isometry3d X_target = arm.ForwardKinematics(JointVector::Zero(8));
  X_target.translation() = Eigen::Vector3d(3.85 + 1.05 + 1.0, 1.0, -0.2);
  const IkResult ik = arm.InverseKinematics(X_target, JointVector::Zero(8));
  EXPECT_FALSE(ik.converged);
  EXPECT_TRUE(arm.WithinLimits(ik.q));
  EXPECT_DOUBLE_EQ(ik.q(0), 3.85);
}

TEST(ManipUrdfChain, BadModelsAreInputErrors) {
  const std::string dir = ModelDirectory();
  EXPECT_THROW(LoadUrdfChain(dir + "/missing.urdf", "world", "tool_link"), sim::InputError);
  EXPECT_THROW(LoadUrdfChain(dir + "/gantry_arm.urdf", "world", "no_such_link"), sim::InputError);
  EXPECT_THROW(LoadUrdfChain(dir + "/gantry_arm.urdf", "tool_link", "world"), sim::InputError);  // not below
  EXPECT_THROW(ParseUrdfChain("<robot", "text", "a", "b"), sim::InputError);
  const std::string no_limit = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>)";
  try {
    ParseUrdfChain(no_limit, "inline.urdf", "a", "b");
    ADD_FAILURE() << "no InputError";
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inline.urdf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace seatwin::manip
