#include "manip/kinematics.h"

#include <algorithm>
#include <stdexcept>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

namespace seatwin::manip {
namespace {

KDL::JntArray ToKdl(const JointVector& q) {
  KDL::JntArray out(static_cast<unsigned>(q.size()));
  out.data = q;
  return out;
}

Eigen::Isometry3d ToEigen(const KDL::Frame& frame) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = frame.M(r, c);
    X.translation()(r) = frame.p(r);
  }
  return X;
}

/// θu with R = exp([θu]×), θ ∈ [0, π].
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

Vector6 PoseError(const Eigen::Isometry3d& X_BT_target, const Eigen::Isometry3d& X_BT) {
  Vector6 e;
  e.head<3>() = X_BT_target.translation() - X_BT.translation();
  e.tail<3>() = RotationLog(X_BT_target.linear() * X_BT.linear().transpose());
  return e;
}

ArmKinematics::ArmKinematics(ChainModel model) : model_(std::move(model)) {}

Eigen::Isometry3d ArmKinematics::ForwardKinematics(const JointVector& q) const {
  KDL::ChainFkSolverPos_recursive solver(model_.chain);
  KDL::Frame frame;
  solver.JntToCart(ToKdl(q), frame);
  return ToEigen(frame);
}

std::vector<Eigen::Isometry3d> ArmKinematics::SegmentPoses(const JointVector& q) const {
  KDL::ChainFkSolverPos_recursive solver(model_.chain);
  const KDL::JntArray q_kdl = ToKdl(q);
  std::vector<Eigen::Isometry3d> poses;
  const int segments = static_cast<int>(model_.chain.getNrOfSegments());
  poses.reserve(segments);
  for (int i = 0; i < segments; ++i) {
    KDL::Frame frame;
    solver.JntToCart(q_kdl, frame, i + 1);
    poses.push_back(ToEigen(frame));
  }
  return poses;
}

Eigen::Isometry3d ArmKinematics::LinkPose(const JointVector& q, const std::string& link) const {
  if (link == model_.base_link) return Eigen::Isometry3d::Identity();
  const auto it = std::find(model_.segment_links.begin(), model_.segment_links.end(), link);
  if (it == model_.segment_links.end()) throw std::out_of_range("manip: link '" + link + "' is not on the chain");
  KDL::ChainFkSolverPos_recursive solver(model_.chain);
  KDL::Frame frame;
  solver.JntToCart(ToKdl(q), frame, static_cast<int>(it - model_.segment_links.begin()) + 1);
  return ToEigen(frame);
}

Jacobian6 ArmKinematics::Jacobian(const JointVector& q) const {
  KDL::ChainJntToJacSolver solver(model_.chain);
  KDL::Jacobian jacobian(static_cast<unsigned>(dof()));
  solver.JntToJac(ToKdl(q), jacobian);
  return jacobian.data;
}

IkResult ArmKinematics::InverseKinematics(const Eigen::Isometry3d& X_BT_target, const JointVector& q_seed,
                                          const IkOptions& options) const {
  const auto W = options.task_weights.asDiagonal();
  IkResult result{ClampToLimits(q_seed)};
  for (;; ++result.iterations) {
    const Vector6 e = W * PoseError(X_BT_target, ForwardKinematics(result.q));  // IK-1
    result.position_error_m = e.head<3>().norm();
    result.rotation_error_rad = e.tail<3>().norm();
    result.converged = result.position_error_m <= options.position_tolerance_m &&
                       result.rotation_error_rad <= options.rotation_tolerance_rad;
    if (result.converged || result.iterations >= options.max_iterations) return result;
    const Jacobian6 J_w = W * Jacobian(result.q);
    const Eigen::Matrix<double, 6, 6> A = J_w * J_w.transpose() +
                                          options.damping * options.damping * Eigen::Matrix<double, 6, 6>::Identity();
    JointVector dq = J_w.transpose() * A.ldlt().solve(e);  // IK-2
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step) dq *= options.max_step / largest;
    result.q = ClampToLimits(result.q + dq);  // IK-3
  }
}

bool ArmKinematics::WithinLimits(const JointVector& q) const {
  return ((q - LowerLimits()).array() >= 0.0).all() && ((UpperLimits() - q).array() >= 0.0).all();
}

JointVector ArmKinematics::ClampToLimits(const JointVector& q) const {
  return q.cwiseMax(LowerLimits()).cwiseMin(UpperLimits());
}

JointVector ArmKinematics::LowerLimits() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v(i) = model_.limits[i].lower;
  return v;
}

JointVector ArmKinematics::UpperLimits() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v(i) = model_.limits[i].upper;
  return v;
}

JointVector ArmKinematics::VelocityLimits() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v(i) = model_.limits[i].velocity;
  return v;
}

}  // namespace seatwin::manip
