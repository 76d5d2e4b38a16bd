#pragma once
/// @file
/// Calibration step 3 (Palomer Ch.6 §4.1.3): the camera viewport Ω_C = {π_C, t_C} from underwater views
/// of a chessboard, with the in-air intrinsics (step 1) known. Runs on correspondences (detected corner
/// pixel, corner on the board) from a lab's images as from rendered ones.
///
/// Frames: C the camera optical frame (projection centre at the origin), O_i the board of view i (corners at
/// P_O, z_O = 0 on the board), X_CO_i its pose. Units: metres, radians, pixels.
///
/// Unknowns: the port normal n = (n0 + u·e1 + v·e2)/|·| (n0 the nominal normal, e1, e2 a fixed basis
/// orthogonal to it: (u, v) ≈ the tilt from nominal in radians), the inner-interface offset d = n·p, the
/// thickness t (fixed at nominal unless asked), and per view X_CO_i = [Exp(w_i) | t_i].
/// Inputs: the pixel's in-air ray r_u,0 (unit, from the undistorted pinhole ray), the refractive indices.
/// Residual of one corner (the ray–point error of Fig 7), an angle in radians:
///   o1 = (d/(n·r0))·r0,  r1 = Snell(r0; n_a → n_g),  o2 = o1 + (t/(n·r1))·r1,  r2 = Snell(r1; n_g → n_w),
///   X = Exp(w_i)·P_O + t_i,   e = r2 × (X − o2) / |X − o2|                                            (V1)
/// with Snell(d; n1 → n2) = η·d + (√(1 − η²(1 − c²)) − η·c)·n, η = n1/n2, c = n·d (the normal along the
/// light). |e| = sin of the angle at o2 between the ray and the corner, ≈ pixel error / focal length.
/// Result: the least-squares estimate (Ceres LM, autodiff Jacobians) and its covariance
/// σ̂²·(JᵀJ)⁻¹ with σ̂² = 2·cost/(2·corners − free parameters) (e ⟂ r2: two degrees of freedom a corner).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "optics/flat_port.h"
#include "optics/pinhole.h"

namespace seatwin::optics {

/// One underwater chessboard view: detected corners and their board points.
struct ChessboardView {
  std::vector<Eigen::Vector2d> uv_px;                            ///< detected corner pixels (distorted image)
  std::vector<Eigen::Vector3d> P_O;                              ///< the same corners on the board, metres
  Eigen::Isometry3d X_CO_start = Eigen::Isometry3d::Identity();  ///< starting pose (e.g. a PnP)
};

struct CameraViewportOptions {
  bool estimate_thickness = false;
  int max_iterations = 200;
  bool covariance = true;        ///< the port's covariance (false: skipped, e.g. for re-solves)
  bool pose_covariance = false;  ///< also the joint covariance of (u, v, d) and every view's pose
};

/// The estimate and its covariance.
struct CameraViewportResult {
  FlatPortGeometry port;                                 ///< the estimated Ω_C (indices as given)
  std::vector<Eigen::Isometry3d> X_CO;                   ///< per view
  Eigen::Vector4d parameters = Eigen::Vector4d::Zero();  ///< (u, v, d, t) of the estimate
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  ///< of (u, v, d, t); t's row and column 0 when fixed
  /// with pose_covariance: the joint covariance of (u, v, d, then per view its pose parameters (w, t): the
  /// rotation vector of R_CO and t_CO, PoseParameters)), 3 + 6·views square (the thickness held)
  Eigen::MatrixXd covariance_with_poses;
  double sigma_hat_rad = 0.0;  ///< σ̂, the fitted residual scale per component
  double rms_rad = 0.0;        ///< rms of |e| over the corners
  int residuals = 0, iterations = 0;
  bool converged = false, covariance_ok = false;
  std::string message;
};

/// The unit in-air ray r_u,0 of a (distorted) pixel.
Eigen::Vector3d InAirRay(const Pinhole& pinhole, const Eigen::Vector2d& uv_px);

/// The basis (e1, e2) orthogonal to n0 used for the tilt parameters.
void PortTiltBasis(const Eigen::Vector3d& n0, Eigen::Vector3d* e1, Eigen::Vector3d* e2);

/// (u, v) of a unit normal n in the tilt parameters about n0: u = n·e1/n·n0, v = n·e2/n·n0.
Eigen::Vector2d PortTilt(const Eigen::Vector3d& n0, const Eigen::Vector3d& n);

/// The residual (V1) of one corner and, if asked, its Jacobians (row-major 3×4 in (u, v, d, t), 3×6 in
/// (w, t_i)), by forward-mode automatic differentiation. `port` holds the indices, n0 its normal.
void CameraViewportResidual(const FlatPortGeometry& port, const Eigen::Vector3d& r0_C, const Eigen::Vector3d& P_O,
                            const double* uvdt, const double* pose6, double* e3, double* J_port = nullptr,
                            double* J_pose = nullptr);

/// Estimates Ω_C and the board poses from `views`, starting from `nominal` and each view's X_CO_start.
/// @pre at least 2 views with ≥ 4 corners each.
/// @throws std::invalid_argument with no corner in any view (Ceres would abort the process on it).
CameraViewportResult CalibrateCameraViewport(const Pinhole& pinhole, const FlatPortGeometry& nominal,
                                             const std::vector<ChessboardView>& views,
                                             const CameraViewportOptions& options = {});

/// The pose parameters (rotation vector of R, t) of X, the parametrisation of the poses' covariances here.
Eigen::Matrix<double, 6, 1> PoseParameters(const Eigen::Isometry3d& X);
Eigen::Isometry3d PoseFromParameters(const Eigen::Matrix<double, 6, 1>& p);

/// The pose X_CO of one board seen through a *known* port (calibrated Ω_C; `port`'s outside medium
/// water or air): (V1) over its corners with the port held fixed, Ceres LM from view.X_CO_start (e.g. a
/// PnP ignoring the port). Locates a projection plane by the chessboard beside its laser area (Fig 6)
/// without the few-millimetre bias of the pinhole's PnP through the glass.
/// `covariance` (if given): of the pose parameters (PoseParameters), σ̂²·(JᵀJ)⁻¹ of the fit, the port held.
/// @pre ≥ 4 corners, not all collinear.
Eigen::Isometry3d EstimateBoardPoseThroughPort(const Pinhole& pinhole, const FlatPortGeometry& port,
                                               const ChessboardView& view,
                                               Eigen::Matrix<double, 6, 6>* covariance = nullptr);

}  // namespace seatwin::optics
