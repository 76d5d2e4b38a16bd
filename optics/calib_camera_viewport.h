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
/// Residual of one corner: the refractive projection of the corner against the measured pixel, in the
/// measurement's own coordinates (no parameter acts on the noisy pixel: a ray–point residual from the pixel's
/// ray carries the noise through the parameter-dependent refraction and biases d by O(σ²) a corner, −1.5σ
/// over 8 views at 0.3 px). With X = Exp(w_i)·P_O + t_i, z = n·X, ρ² = |X|² − z², the layer heights
/// h = (d, t, z − d − t) and indices n_k = (n_a, n_g, n_w), the ray's Snell invariant n_a·sin θ_a = κ·ρ solves
///   g(κ) = Σ_k h_k·κ / √(n_k² − κ²ρ²) − 1 = 0                                                        (V2)
/// (the radial run of the ray through the three layers equals ρ; Newton in κ), the in-air ray is
///   r0 ∝ √(1 − κ²ρ²/n_a²)·n + (κ/n_a)·(X − z·n)                                                     (V3)
/// and, x = r0.xy / r0.z its undistorted normalised point and x_m the measured pixel's (Pinhole::FromPixel),
///   e = D·(x − x_m),  D = ∂Distort/∂x at x_m (fixed per corner)                                        (V1)
/// so e = (pixel error)/f to first order: dimensionless, ≈ the in-air angle in radians.
/// Result: the least-squares estimate (Ceres LM, autodiff Jacobians; the root κ enters by one Newton step in
/// the Jets, i.e. the implicit-function derivative) and its covariance σ̂²·(JᵀJ)⁻¹ with
/// σ̂² = 2·cost/(2·corners − free parameters).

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
  double sigma_hat_rad = 0.0;        ///< σ̂, the fitted residual scale per component (≈ pixel σ / f)
  double rms_rad = 0.0;              ///< rms of |e| over the corners (≈ rms pixel error / f)
  std::vector<double> view_rms_rad;  ///< per view, the rms of |e| over its corners at the estimate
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

/// The residual (V1) of one corner (pixel uv_px, board point P_O) and, if asked, its Jacobians (row-major
/// 2×4 in (u, v, d, t), 2×6 in (w, t_i)), by forward-mode automatic differentiation. `port` holds the
/// indices, n0 its normal. False when the corner is not beyond the port (a layer height ≤ 0).
bool CameraViewportResidual(const FlatPortGeometry& port, const Pinhole& pinhole, const Eigen::Vector2d& uv_px,
                            const Eigen::Vector3d& P_O, const double* uvdt, const double* pose6, double* e2,
                            double* J_port = nullptr, double* J_pose = nullptr);

/// Estimates Ω_C and the board poses from `views`, starting from `nominal` and each view's X_CO_start.
/// @pre at least 2 views with ≥ 4 corners each.
/// @throws std::invalid_argument with no corner in any view (Ceres would abort the process on it).
CameraViewportResult CalibrateCameraViewport(const Pinhole& pinhole, const FlatPortGeometry& nominal,
                                             const std::vector<ChessboardView>& views,
                                             const CameraViewportOptions& options = {});

/// The views whose rms residual (`view_rms_rad`) exceeds `factor` × the median view's, ascending: a wrongly
/// detected board (its corners misplaced or misordered) fits no pose, so its rms stands out while a good view's
/// is the noise's (docs/laser.md §11: good views within 1.4× of the median over 20 rendered sets, a wrong
/// detection at 22×). Empty with fewer than 3 views. @pre factor > 1
std::vector<int> OutlierViews(const std::vector<double>& view_rms_rad, double factor);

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
