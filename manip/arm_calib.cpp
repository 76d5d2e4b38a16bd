#include "manip/arm_calib.h"

#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/SVD>

#include "manip/urdf_chain.h"
#include "optics/calib_covariance.h"
#include "optics/calib_solve.h"

namespace seatwin::manip {
namespace {

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Eigen::Vector3d LogSo3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Eq 3 for one view: the reprojection residuals of its corners as a function of [δ3; δ4; δ6] about x0
struct ViewResidual {
  const optics::RefractiveCamera* camera;
  const std::vector<Eigen::Vector3d>* corners_M;
  ScannerArmTransforms x0;
  Eigen::Isometry3d t2, t5;
  std::vector<Eigen::Vector2d> observed_px;

  bool operator()(const double* x, double* r) const {
    const ScannerArmTransforms t = Perturb(x0, Eigen::Map<const Vector18>(x));
    const Eigen::Isometry3d X_SM = (t.t4_AbPb * t5 * t.t6_PtS).inverse() * t2 * t.t3_AeeM;
    for (std::size_t i = 0; i < observed_px.size(); ++i) {
      const optics::CameraProjection p = camera->Project(X_SM * (*corners_M)[i]);
      if (!p.valid) return false;
      r[2 * i] = p.uv_px.x() - observed_px[i].x();
      r[2 * i + 1] = p.uv_px.y() - observed_px[i].y();
    }
    return true;
  }
};

using ViewCost = ceres::NumericDiffCostFunction<ViewResidual, ceres::CENTRAL, ceres::DYNAMIC, 18>;

// the problem of Eq 4 about x0 in the parameters x (zero = x0)
void BuildProblem(ceres::Problem* problem, double* x, const ScannerArmChains& chains,
                  const optics::RefractiveCamera& camera, const std::vector<Eigen::Vector3d>& corners_M,
                  const std::vector<MarkerObservation>& observations, const ScannerArmTransforms& x0) {
  for (const MarkerObservation& o : observations) {
    auto* f = new ViewResidual{&camera, &corners_M, x0, chains.T2(o.q_arm), chains.T5(o.q_pan_tilt), o.corners_px};
    problem->AddResidualBlock(new ViewCost(f, ceres::TAKE_OWNERSHIP, 2 * static_cast<int>(o.corners_px.size())),
                              nullptr, x);
  }
}

// the Jacobian of every residual in the 18 parameters at the problem's current values, and its singular values
Eigen::VectorXd JacobianSingularValues(ceres::Problem* problem) {
  ceres::CRSMatrix crs;
  problem->Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
}

}  // namespace

Eigen::Isometry3d Perturb(const Eigen::Isometry3d& X0, const Vector6& delta) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ExpSo3(delta.head<3>()) * X0.linear();
  X.translation() = X0.translation() + delta.tail<3>();
  return X;
}

Vector6 TransformError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Vector6 d;
  d.head<3>() = LogSo3(a.linear() * b.linear().transpose());
  d.tail<3>() = a.translation() - b.translation();
  return d;
}

ScannerArmTransforms Perturb(const ScannerArmTransforms& X0, const Vector18& delta) {
  return {Perturb(X0.t3_AeeM, delta.segment<6>(0)), Perturb(X0.t4_AbPb, delta.segment<6>(6)),
          Perturb(X0.t6_PtS, delta.segment<6>(12))};
}

Vector18 TransformError(const ScannerArmTransforms& a, const ScannerArmTransforms& b) {
  Vector18 d;
  d << TransformError(a.t3_AeeM, b.t3_AeeM), TransformError(a.t4_AbPb, b.t4_AbPb), TransformError(a.t6_PtS, b.t6_PtS);
  return d;
}

ScannerArmChains::ScannerArmChains(const std::string& model_dir)
    : arm_(LoadUrdfChain(model_dir + "/gantry_arm.urdf", "head", "tool_link")),
      pan_tilt_(LoadUrdfChain(model_dir + "/pan_tilt.urdf", "head", "scanner_optical")) {
  const JointVector zero = JointVector::Zero(pan_tilt_.dof());
  t4_design_ = pan_tilt_.LinkPose(zero, "pan_link");  // the pan joint's frame at pan = 0
  t6_design_ = pan_tilt_.LinkPose(zero, "tilt_link").inverse() * pan_tilt_.ForwardKinematics(zero);
}

Eigen::Isometry3d ScannerArmChains::T5(const JointVector& q_pan_tilt) const {
  return t4_design_.inverse() * pan_tilt_.LinkPose(q_pan_tilt, "tilt_link");
}

ScannerArmTransforms ScannerArmChains::Design(const Eigen::Isometry3d& t3_AeeM) const {
  return {t3_AeeM, t4_design_, t6_design_};
}

Eigen::Isometry3d ScannerArmChains::CameraPose(const ScannerArmTransforms& t, const JointVector& q_pan_tilt) const {
  return t.t4_AbPb * T5(q_pan_tilt) * t.t6_PtS;
}

Eigen::Isometry3d ScannerArmChains::MarkerPose(const ScannerArmTransforms& t, const JointVector& q_arm) const {
  return T2(q_arm) * t.t3_AeeM;
}

std::vector<Eigen::Vector2d> PredictMarkerCorners(const ScannerArmChains& chains,
                                                  const optics::RefractiveCamera& camera,
                                                  const std::vector<Eigen::Vector3d>& corners_M,
                                                  const ScannerArmTransforms& t, const JointVector& q_arm,
                                                  const JointVector& q_pan_tilt) {
  const Eigen::Isometry3d X_SM = chains.CameraPose(t, q_pan_tilt).inverse() * chains.MarkerPose(t, q_arm);
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(corners_M.size());
  for (const Eigen::Vector3d& p_M : corners_M) {
    const optics::CameraProjection p = camera.Project(X_SM * p_M);
    uv.push_back(p.valid ? p.uv_px : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  return uv;
}

ScannerArmCalibration CalibrateScannerArm(const ScannerArmChains& chains, const optics::RefractiveCamera& camera,
                                          const std::vector<Eigen::Vector3d>& corners_M,
                                          const std::vector<MarkerObservation>& observations,
                                          const ScannerArmTransforms& initial,
                                          const ScannerArmCalibrationOptions& options) {
  ScannerArmCalibration out;
  out.observations = static_cast<int>(observations.size());
  for (const MarkerObservation& o : observations) out.corners += static_cast<int>(o.corners_px.size());
  const int dof = 2 * out.corners - 18;
  // Eq 4 about the initial values
  Vector18 x = Vector18::Zero();
  {
    ceres::Problem problem;
    BuildProblem(&problem, x.data(), chains, camera, corners_M, observations, initial);
    const optics::CalibSolveSummary s = optics::SolveCalibration(&problem, options.max_iterations, dof);
    out.iterations = s.iterations;
    out.converged = s.converged;
    out.message = s.message;
  }
  out.estimate = Perturb(initial, x);
  // the covariance in the chart centred on the estimate (δ = 0 there)
  Vector18 x_at = Vector18::Zero();
  ceres::Problem problem;
  BuildProblem(&problem, x_at.data(), chains, camera, corners_M, observations, out.estimate);
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  out.sigma2_px2 = 2.0 * cost / std::max(1, dof);
  out.rms_px = std::sqrt(2.0 * cost / std::max(1, out.corners));
  const Eigen::VectorXd sv = JacobianSingularValues(&problem);
  out.jacobian_rank = static_cast<int>((sv.array() > 1e-7 * sv(0)).count());
  out.jacobian_condition = sv(0) / sv(sv.size() - 1);
  out.covariance_ok = optics::BlockCovariance<18>(&problem, x_at.data(), out.sigma2_px2, &out.covariance) &&
                      out.jacobian_rank == 18;
  out.sigma = out.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return out;
}

}  // namespace seatwin::manip
