#pragma once
/// @file
/// Forward kinematics, Jacobian and inverse kinematics of a `ChainModel` (KDL's recursive solvers for the first
/// two; damped least squares of our own for the third).
///
/// Frames: B the chain's base link, T its tip link (the end-effector, or the scanner's optical frame);
/// `X_BT` maps T coordinates to B. Joint vector q in chain order (m for prismatic, rad for revolute joints).
///
/// Jacobian (geometric, reference point the origin of T, expressed in B): [v; ω] = J(q) q̇, rows 0–2 the linear
/// velocity of T's origin (m/s), rows 3–5 the angular velocity (rad/s).
///
/// IK (damped least squares; Wampler 1986, Nakamura & Hanafusa 1986), iterating from a seed:
///   e   = W [p* − p(q);  Log(R* R(q)ᵀ)]                          (IK-1: pose error, rotation as θu)
///   Δq  = (WJ)ᵀ ((WJ)(WJ)ᵀ + λ² I)⁻¹ e,  |Δq|∞ ≤ max_step          (IK-2)
///   q   ← clamp(q + Δq, limits)                                    (IK-3)
/// until the weighted position and rotation errors fall below the tolerances. W = diag(task_weights) selects
/// the task: all ones for the 6-DoF pose, (0,0,0,1,1,1) for orientation only (the pan-and-tilt).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "manip/urdf_chain.h"

namespace seatwin::manip {

using JointVector = Eigen::VectorXd;
using Jacobian6 = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct IkOptions {
  Vector6 task_weights = Vector6::Ones();  ///< W of IK-1: position x y z, rotation x y z
  double damping = 0.05;                   ///< λ of IK-2 (m)
  double max_step = 0.2;                   ///< largest |Δq_i| per iteration (m or rad)
  double position_tolerance_m = 1e-6;
  double rotation_tolerance_rad = 1e-6;
  int max_iterations = 500;
};

struct IkResult {
  JointVector q;
  bool converged = false;
  int iterations = 0;
  double position_error_m = 0.0;    ///< |W_p (p* − p)| at the end
  double rotation_error_rad = 0.0;  ///< |W_r θu| at the end
};

/// Pose error of IK-1 (unweighted): [p* − p; θu of R* Rᵀ], in B.
Vector6 PoseError(const Eigen::Isometry3d& X_BT_target, const Eigen::Isometry3d& X_BT);

class ArmKinematics {
 public:
  explicit ArmKinematics(ChainModel model);

  int dof() const { return static_cast<int>(model_.limits.size()); }
  const ChainModel& model() const { return model_; }
  const std::vector<JointLimit>& limits() const { return model_.limits; }

  /// X_BT(q). @pre q.size() == dof()
  Eigen::Isometry3d ForwardKinematics(const JointVector& q) const;

  /// X_BL(q) of every segment's child link L, in chain order.
  std::vector<Eigen::Isometry3d> SegmentPoses(const JointVector& q) const;

  /// X_BL(q) of the named link; throws std::out_of_range when it is not on the chain.
  Eigen::Isometry3d LinkPose(const JointVector& q, const std::string& link) const;

  /// J(q) (file header). @pre q.size() == dof()
  Jacobian6 Jacobian(const JointVector& q) const;

  /// IK-1..3 from q_seed towards X_BT_target.
  IkResult InverseKinematics(const Eigen::Isometry3d& X_BT_target, const JointVector& q_seed,
                             const IkOptions& options = {}) const;

  bool WithinLimits(const JointVector& q) const;
  JointVector ClampToLimits(const JointVector& q) const;
  JointVector LowerLimits() const;
  JointVector UpperLimits() const;
  JointVector VelocityLimits() const;

 private:
  ChainModel model_;
};

}  // namespace seatwin::manip
