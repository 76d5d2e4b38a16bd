#pragma once
/// @file
/// The scanner–arm calibration of the eight-DoF manipulator (Palomer Ch.6 §4.2, Eq 3–4, Fig 9): a chessboard
/// marker fixed on the end-effector is seen by the scanner camera on the pan-and-tilt over many arm and
/// pan-and-tilt configurations; the three constant unknown transforms are found by non-linear least squares.
///
/// Frames (the thesis's names, Fig 9): {Ab} the arm base (here the gantry head H, to which both the arm and the
/// pan-and-tilt are fixed: the gantry's own motion cancels from both chains), {Aee} the end-effector
/// (`tool_link`), {M} the marker (the board frame T of scenes/calib_target.h: origin at the first inner corner,
/// z the board normal), {Pb} the pan-and-tilt base (the pan joint's frame at pan = 0), {Pt} the tilted link
/// (`tilt_link`), {S} the scanner camera's optical frame (`scanner_optical`, the camera frame C of optics/).
/// The transforms, t_i = X_parent,child (maps child coordinates to the parent's), metres and radians:
///
///   t2 = X_Ab,Aee(q_arm)      known: the arm's forward kinematics (6-DoF chain head → tool_link)
///   t3 = X_Aee,M              unknown: the marker on the end-effector
///   t4 = X_Ab,Pb              unknown: the pan-and-tilt's mount on the gantry head
///   t5 = X_Pb,Pt(pan, tilt)   known: Rz(pan) · Trans(0, 0, −0.08) · Ry(tilt), the actuator's own geometry
///   t6 = X_Pt,S               unknown: the camera on the tilted link
///   t7 = X_S,M                per view; eliminated: the corners are predicted instead of estimating it
///
/// Eq 3 compares a marker point p_i through both chains, e_i = t2 ⊕ t3 ⊕ p_i − t4 ⊕ t5 ⊕ t6 ⊕ t7 ⊕ p_i. Here t7
/// is not estimated per view (a port-free PnP is biased by the port's magnification, calib_camera_in_air.h):
/// the residual is the same closure measured in the image, the reprojection error of corner i in view k,
///
///   r_ik = π( (t4 t5(q_pt,k) t6)⁻¹ · t2(q_arm,k) · t3 · p_i ) − ũ_ik          (Eq 3, in pixels)
///   [t3, t4, t6] = argmin Σ_k Σ_i r_ikᵀ r_ik                                (Eq 4)
///
/// with π the camera's exact projection through its flat port (optics::RefractiveCamera::Project).
/// Parameters: each unknown as a correction δ = (ω, v) ∈ R⁶ of a reference transform X₀ (the design values, or
/// the previous estimate): R = Exp(ω) R₀, p = p₀ + v (ω a rotation vector in the parent frame, rad; v metres);
/// the 18-vector is [δ3; δ4; δ6]. Covariance: σ̂² (JᵀJ)⁻¹ at the solution in the chart centred on the estimate
/// (σ̂² = Σr² / (2N − 18), the fitted pixel variance), so estimated − true is `TransformError` in that chart.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "manip/kinematics.h"
#include "optics/refractive_camera.h"
#include "scenes/calib_target.h"

namespace seatwin::manip {

using Vector18 = Eigen::Matrix<double, 18, 1>;
using Matrix18 = Eigen::Matrix<double, 18, 18>;

/// The three unknown constant transforms of Eq 4.
struct ScannerArmTransforms {
  Eigen::Isometry3d t3_AeeM = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d t4_AbPb = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d t6_PtS = Eigen::Isometry3d::Identity();
};

/// X = X₀ ⊞ δ: R = Exp(ω) R₀, p = p₀ + v, δ = (ω, v).
Eigen::Isometry3d Perturb(const Eigen::Isometry3d& X0, const Vector6& delta);

/// a ⊟ b = (Log(R_a R_bᵀ), p_a − p_b): the δ with b ⊞ δ = a.
Vector6 TransformError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// [δ3; δ4; δ6] applied to / taken between whole sets.
ScannerArmTransforms Perturb(const ScannerArmTransforms& X0, const Vector18& delta);
Vector18 TransformError(const ScannerArmTransforms& a, const ScannerArmTransforms& b);

/// The known parts of the two chains (t2, t5) from the shipped URDFs, and the design values of t4, t6.
class ScannerArmChains {
 public:
  /// Reads gantry_arm.urdf (head → tool_link) and pan_tilt.urdf (head → scanner_optical) from `model_dir`.
  /// @throws sim::InputError as LoadUrdfChain
  explicit ScannerArmChains(const std::string& model_dir);

  const ArmKinematics& arm() const { return arm_; }            ///< Ab → Aee, 6 joints
  const ArmKinematics& pan_tilt() const { return pan_tilt_; }  ///< Ab → S, (pan, tilt)

  Eigen::Isometry3d T2(const JointVector& q_arm) const { return arm_.ForwardKinematics(q_arm); }
  /// t5 = t4_design⁻¹ · X_Ab,Pt(q_pt) (the actuator's geometry, independent of the mount).
  Eigen::Isometry3d T5(const JointVector& q_pan_tilt) const;

  /// t4, t6 as the URDF has them; t3 as given (the marker's design mount is not in the URDF).
  ScannerArmTransforms Design(const Eigen::Isometry3d& t3_AeeM) const;

  /// X_Ab,S = t4 t5 t6 and X_Ab,M = t2 t3 for one configuration.
  Eigen::Isometry3d CameraPose(const ScannerArmTransforms& t, const JointVector& q_pan_tilt) const;
  Eigen::Isometry3d MarkerPose(const ScannerArmTransforms& t, const JointVector& q_arm) const;

 private:
  ArmKinematics arm_;
  ArmKinematics pan_tilt_;
  Eigen::Isometry3d t4_design_;
  Eigen::Isometry3d t6_design_;
};

/// One configuration's observation: the joint readings and the marker's detected corners (pixels, in
/// scenes::ChessboardCorners_T order).
struct MarkerObservation {
  JointVector q_arm;
  JointVector q_pan_tilt;
  std::vector<Eigen::Vector2d> corners_px;
};

/// The predicted corners of Eq 3 (NaN where the projection fails).
std::vector<Eigen::Vector2d> PredictMarkerCorners(const ScannerArmChains& chains,
                                                  const optics::RefractiveCamera& camera,
                                                  const std::vector<Eigen::Vector3d>& corners_M,
                                                  const ScannerArmTransforms& t, const JointVector& q_arm,
                                                  const JointVector& q_pan_tilt);

struct ScannerArmCalibrationOptions {
  int max_iterations = 100;
};

/// The solution of Eq 4.
struct ScannerArmCalibration {
  ScannerArmTransforms estimate;
  Matrix18 covariance = Matrix18::Zero();  ///< of [δ3; δ4; δ6] at the estimate (header), σ̂²-scaled
  Vector18 sigma = Vector18::Zero();       ///< √diag(covariance)
  double rms_px = 0.0;                     ///< reprojection rms over all corners at the estimate
  double sigma2_px2 = 0.0;                 ///< σ̂²
  int observations = 0, corners = 0;
  int iterations = 0;
  bool converged = false;
  /// the rank of the Jacobian ∂r/∂δ at the estimate (singular values above 1e-7 of the largest): 18 when the
  /// configurations observe every unknown; a lower rank names a gauge of the chains (e.g. tilt never moved:
  /// a shift along and a turn about the pan axis pass from t4 to t6 unseen)
  int jacobian_rank = 0;
  double jacobian_condition = 0.0;  ///< σ_max / σ_min of that Jacobian
  bool covariance_ok = false;       ///< computed, and jacobian_rank == 18 (else the pseudo-inverse hides a gauge)
  std::string message;              ///< Ceres's brief report of the main solve
};

/// Eq 4 by Levenberg–Marquardt (Ceres, central-difference Jacobian of the exact port projection) from
/// `initial`, then the covariance at the estimate. @pre every observation has corners_M.size() corners
ScannerArmCalibration CalibrateScannerArm(const ScannerArmChains& chains, const optics::RefractiveCamera& camera,
                                          const std::vector<Eigen::Vector3d>& corners_M,
                                          const std::vector<MarkerObservation>& observations,
                                          const ScannerArmTransforms& initial,
                                          const ScannerArmCalibrationOptions& options = {});

}  // namespace seatwin::manip
