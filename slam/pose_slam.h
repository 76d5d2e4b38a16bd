#pragma once
/// @file
/// The pose-based EKF SLAM over submap poses (Ch.2 §4, Eq (36)–(52)).
///
/// ## State (Eq (36)–(38))
/// x = [x_S0 … x_S(n−1)], one 6-vector x_Si = X_WI of submap i (the pose of its frame I, the vehicle body
/// frame at the central ping, in the dead-reckoning frame W; see slam/submap.h), **oldest first** (the
/// thesis lists the newest first; only the order differs). P is the full 6n × 6n covariance, cross terms
/// included. Submap poses are static, so prediction is the identity.
///
/// ## State augmentation (Eq (39)–(48))
/// When submap S_{n+1} closes, n q_{n+1} = N(q̂, P_q) relates the centres of S_n and S_{n+1}:
///   q1 = Σ_{k>mp_n} f1(o_k) over S_n,  q2 = f2(o_mp) + Σ_{k≤mp_{n+1}} f1(o_k) over S_{n+1},
///   f1(o) = [Δx Δy 0 0 0 0], f2(o) = [0 0 z φ θ ψ], P_q = Σ F1 P_ok F1ᵀ + F2 P_omp F2ᵀ (Eq (42)–(44)),
/// where o_k[0..1] is the horizontal DR displacement since the previous ping (the first ping of S_{n+1}
/// carries the step from the last ping of S_n). The new pose is x_Sn ⊞ q = [x + q_x, y + q_y, q_z, q_φ,
/// q_θ, q_ψ] (Eq (47)): horizontal position chained, depth and attitude absolute (they are measured by the
/// pressure sensor and the AHRS). With no updates x_S equals the DR X_WI of every submap, z and attitude
/// exactly, x–y up to the DR filter's own corrections of the stored (x_mb, y_mb) between pings (the Δ's
/// telescope otherwise; cm-level on the test surveys, 0.13 m RMS on a pan-and-tilt harbour run).
/// `augmentation_mean = kDrPoses` (the default) therefore takes the horizontal mean of q from the DR
/// poses the submaps were formed with, Δ = X_WI,n+1[x y] − X_WI,n[x y] (the DR filter's best estimate),
/// and keeps the covariance of Eq (44); kDisplacements is the literal Σ f1(o_k) of Eq (42)–(43).
/// The o_k are treated as independent, as in the thesis; DR velocity errors are
/// correlated over consecutive pings, so P_q can be optimistic: `augmentation_noise_scale` inflates the
/// horizontal part (see the tests' NEES report).
///
/// ## Matching (§4.2)
/// The new submap's B (slam/boundary.h, moved to the current estimates with `MoveBoundary`) is
/// intersected with every earlier one at least `min_index_gap` submaps older; those sharing more than
/// `overlap_fraction` are candidates. With `merge_consecutive`, runs of consecutive candidates (i, i+1, …,
/// at most `max_merge`) are joined into one reference patch in the frame I of the earliest, placing the
/// later ones with the current tail-to-tail mean ⊖x_Si ⊕ x_Sj (point covariances rotated, the relative
/// pose uncertainty not added, as in the thesis). Candidates are processed in ascending index order.
///
/// ## Registration and update (Eq (49)–(52))
/// q0 = ⊖x_Si ⊕ x_Sn with P_q0 = H P Hᵀ, H = [.. Ja .. Jc ..] (Eq (49)–(51), `sim::TailToTail`);
/// `slam::Register` (pICP, slam/picp.h) gives q̂ with covariance P_q̂. The measurement model is
/// z = ⊖x_Si ⊕ x_Sn + v, v ~ N(0, P_q̂) (Eq (52)). A result is accepted when pICP stopped before
/// `max_iterations` (converged, or degenerate but settled), when at least one direction is constrained,
/// and when the innovation passes the χ² test ν = q̂ ⊖ q̂0, νᵀ (P_q0 + P_q̂)⁻¹ ν < χ²_{d, gate_probability}
/// (d = constrained directions). Degenerate directions (pICP's `degenerate_directions`, e.g. x, y, yaw on a
/// flat seabed) are handled by `degenerate_policy`: kSubspace updates only the well-constrained subspace
/// (the eigenvectors of T P_q̂ T, T = diag(1,1,1,L,L,L), L = pICP's lever, outside the `degenerate_directions`
/// largest-variance ones), kSkip rejects the registration. The update is the standard EKF with the Joseph
/// form; angles are wrapped.
///
/// Deterministic and single-threaded; all outcomes (rejections and their reasons) are data.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/gaussian.h"
#include "sim/pose.h"
#include "sim/time.h"
#include "slam/boundary.h"
#include "slam/octree.h"
#include "slam/picp.h"
#include "slam/point_cloud.h"
#include "slam/submap.h"

namespace seatwin::slam {

/// Where the horizontal mean of the augmentation step comes from (see the file comment).
enum class AugmentationMean { kDrPoses, kDisplacements };

/// What to do with registrations that pICP flags degenerate.
enum class DegeneratePolicy { kSubspace, kSkip };

/// Pose-based SLAM configuration (defaults: Ch.2 Table 1, 2.5D column).
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | overlap_fraction | – | 0.30 | B intersection (over the smaller volume) needed to register (Table 1) |
/// | overlap_min_thickness_m | m | 0.5 | depth padding of thin B (flat seabeds) |
/// | min_index_gap | – | 1 | register only with submaps at least this many older (1: the previous one too) |
/// | merge_consecutive | – | true | join runs of consecutive candidates (§4.2) |
/// | max_merge | – | 3 | at most this many patches joined |
/// | subsample | – | true | octree-subsample every cloud once when it is added (§3.4) |
/// | octree | | see slam/octree.h | subsampling parameters |
/// | picp | | see slam/picp.h | registration parameters |
/// | guess_sigma_floor_m, guess_sigma_floor_rad | m, rad | 0.2, 0.01 | added in quadrature to P_q0 for pICP's association gate only (individual compatibility needs a gate wider than the point spacing; the χ² test uses the true P_q0) |
/// | min_points | – | 50 | clouds with fewer points are not registered |
/// | gate_probability | – | 0.99 | χ² gate of the innovation q̂ ⊖ q̂0 |
/// | degenerate_policy | – | kSubspace | see the file comment |
/// | augmentation_mean | – | kDrPoses | horizontal mean of n q_{n+1}: DR pose difference or Σ o_k |
/// | augmentation_noise_scale | – | 1 | multiplies the horizontal P_q of Eq (44) (≥ 1 to compensate correlated o_k) |
/// | registration_covariance_scale | – | 1 | multiplies P_q̂ before the test and the update (pICP's covariance ignores the navigation errors shared by a submap's points and is optimistic on real submaps) |
/// | drift_sigma_fraction | – | 0 | adds (f·d)² to each horizontal axis of P_q, d the horizontal distance between the centres (unmodelled DR drift: biases) |
/// | heading_random_walk_rad_per_sqrt_s | rad/√s | 0 | the AHRS heading random walk the vehicle believes (datasheet); > 0 chains the heading (see below) |
/// | update_roll_pitch | – | true | false: registrations update x, y, z and yaw only (below) |
/// | navigation_floor | – | false | adds the submaps' own navigation covariance to P_q̂ (below) |
/// | frame_anchor | – | false | with navigation_floor, also each frame's own absolute z, roll, pitch covariance (below) |
/// | direction_gate | – | false | also gate each eigendirection of the innovation covariance (below) |
/// | max_registrations_per_submap | – | 0 | 0 = all candidates |
/// | attitude_bias_sigma_rad | rad | (0, 0) | roll, pitch bias common to all submaps, added to covariance(i) only (below) |
///
/// ### Navigation floor (`navigation_floor = true`)
/// pICP's P_q̂ treats the points as independent, but the points of a submap share the DR errors of their
/// pings relative to the centre, which shift the cloud as a whole and do not average out. With the option
/// on, the registration noise is R = s·P_q̂ + N_ref + J N_new Jᵀ, N = slam::SubmapNavigationCovariance (the
/// rigid offset those shared errors give a cloud, slam/submap.h; for a merged patch, that of its first
/// member), J = ∂(q̂ ⊕ x)/∂x at x = 0, s = registration_covariance_scale.
///
/// ### Four-DoF updates (`update_roll_pitch = false`, a deviation from Eq (52))
/// The AHRS measures roll and pitch absolutely to ~0.1° without drift, while pICP's roll and pitch on small
/// pan-and-tilt sweeps or gently sloping seabeds are its weakest estimates (degrees off on the reference
/// scenarios). With the option off, q̂ is marginalised onto S = rows x, y, z, yaw (z = S q̂, S P_q̂ Sᵀ), the
/// marginal's directions whose scaled variance exceeds pICP's degeneracy threshold (λ_min of the full scaled
/// covariance / degeneracy_ratio) are dropped, and the update and χ² test use the rest.
///
/// ### Chained heading (a deviation from Eq (47), off by default)
/// Eq (47) takes each submap's attitude as absolute, so the relative heading of two submaps is as certain
/// as two AHRS readings, however far apart in time. An AHRS heading error that random-walks (σ_rw rad/√s)
/// makes that optimistic: submaps hundreds of seconds apart disagree by σ_rw √Δt. With
/// `heading_random_walk_rad_per_sqrt_s` > 0 the augmentation chains the heading and turns the horizontal
/// step with the current heading correction δ_n = ψ_n − ψ_dr,n of S_n:
///   xy_{n+1} = xy_n + R(δ_n) Δ_dr,  ψ_{n+1} = ψ_dr,n+1 + δ_n,  var(ψ_{n+1} | ψ_n) = P_q,ψψ + σ_rw² Δt,
/// z, roll and pitch absolute as in Eq (47); Δt is the time between the two centres. A registration that
/// corrects one submap's heading then also turns the steps that follow it.
struct PoseSlamConfig {
  double overlap_fraction = 0.30;
  double overlap_min_thickness_m = 0.5;
  int min_index_gap = 1;
  bool merge_consecutive = true;
  int max_merge = 3;
  bool subsample = true;
  OctreeConfig octree;
  PicpConfig picp;
  double guess_sigma_floor_m = 0.2;
  double guess_sigma_floor_rad = 0.01;
  int min_points = 50;
  double gate_probability = 0.99;
  DegeneratePolicy degenerate_policy = DegeneratePolicy::kSubspace;
  AugmentationMean augmentation_mean = AugmentationMean::kDrPoses;
  double augmentation_noise_scale = 1.0;
  double drift_sigma_fraction = 0.0;
  double registration_covariance_scale = 1.0;
  double heading_random_walk_rad_per_sqrt_s = 0.0;
  bool update_roll_pitch = true;
  bool navigation_floor = false;
  bool frame_anchor = false;
  bool direction_gate = false;
  int max_registrations_per_submap = 0;
  /// A roll and pitch bias common to every submap (the AHRS's, which the DR cannot average; slam/dr_ekf.h),
  /// rad 1σ, treated as a considered parameter (Schmidt): not in the state, so the registrations see the
  /// relative roll and pitch without it (a common bias cancels there), but added to the roll and pitch
  /// variances `covariance(i)` reports (the absolute error of every submap is its filter error plus it).
  Eigen::Vector2d attitude_bias_sigma_rad = Eigen::Vector2d::Zero();

  std::string Validate() const;  ///< empty when valid

  /// The configuration validated on the 2.5D test surveys (lawnmower, 64–256 beams, ~10 m altitude):
  /// octree leaves ≤ 1 m, augmentation_noise_scale 10 and registration_covariance_scale 100 (the DR's
  /// chained P_q and pICP's P_q̂ are each optimistic there; with these the submap-pose NEES is inside its
  /// 95 % band, see tests/slam/pose_slam_test.cpp), four-DoF updates (update_roll_pitch = false). Other
  /// fields as the defaults.
  static PoseSlamConfig Recommended25D();
  /// Pan-and-tilt 3D surveys, one submap per sweep (Ch.2 Table 1, 3D column: overlap 30 %, 1.5 m
  /// subsampling); the scales as Recommended25D, six-DoF updates (walls and sweeps constrain roll and
  /// pitch: the harbour reference scenario is better with them). Not validated on a 3D fixture yet.
  static PoseSlamConfig RecommendedPanTilt();
};

/// Outcome of one registration attempt.
enum class RegistrationOutcome {
  kAccepted,
  kTooFewPoints,       ///< a cloud had fewer than min_points (pICP not run)
  kNotConverged,       ///< pICP hit max_iterations or had too few associations
  kDegenerateSkipped,  ///< degenerate and degenerate_policy == kSkip
  kNoConstraint,       ///< every direction degenerate
  kGated,              ///< χ² test on q̂ ⊖ q̂0 failed
};

/// Name of an outcome ("accepted", "too_few_points", "not_converged", "degenerate_skipped",
/// "no_constraint", "gated").
const char* ToString(RegistrationOutcome o);

/// One registration between the new submap and an (optionally merged) earlier patch.
struct RegistrationRecord {
  std::size_t new_index = 0;             ///< state index of the new submap
  std::uint64_t new_id = 0;              ///< its Submap::id
  std::vector<std::size_t> ref_indices;  ///< merged patch members, ascending; the frame is ref_indices[0]
  std::vector<std::uint64_t> ref_ids;
  double overlap_fraction = 0.0;                                   ///< largest member overlap with the new submap
  sim::Gaussian6 q0{sim::PoseVec::Zero(), sim::Matrix6d::Zero()};  ///< Eq (49)–(51), pose of I_new in I_ref
  RegistrationResult result;                                       ///< pICP output (result.q, result.covariance)
  RegistrationOutcome outcome = RegistrationOutcome::kTooFewPoints;
  bool accepted = false;
  int dof = 0;  ///< constrained directions used in the update/test
  /// The rows of q used (dof × 6; identity when nothing is degenerate): score an update against the true
  /// relative pose as U·(q̂ ⊖ q_true) with covariance U·P_q̂·Uᵀ (×registration_covariance_scale).
  Eigen::MatrixXd U;
  double nis = 0.0;  ///< νᵀ S⁻¹ ν of the test (0 when not reached)
  double direction_nis = 0.0;
  sim::Matrix6d R = sim::Matrix6d::Zero();  ///< the measurement noise of the test and update (6 × 6, before U)  ///<
                                            ///< max_k (v_kᵀν)²/λ_k over the eigenvectors of S (with direction_gate)
  double gate = 0.0;   ///< χ²_{dof, gate_probability}
  std::string reason;  ///< human-readable explanation
};

/// χ² quantile: x with P(χ²_dof ≤ x) = p (regularised incomplete gamma, bisection; |error| < 1e-9·x).
/// @pre 0 < p < 1, dof ≥ 1.
double ChiSquareQuantile(double p, int dof);

/// n q_{n+1} between the centres of two consecutive submaps from their stored o_k (Eq (39)–(44)).
/// @pre prev.O and next.O non-empty, mp indices valid.
sim::Gaussian6 RelativeFromDisplacements(const Submap& prev, const Submap& next);

/// The augmentation operator of Eq (47): [x + q_x, y + q_y, q_z, q_φ, q_θ, q_ψ], with J_x = ∂/∂x_Sn and
/// J_q = ∂/∂q (Eq (48)).
sim::PoseVec AugmentPose(const sim::PoseVec& x_Sn, const sim::Vector6d& q, sim::Matrix6d* J_x, sim::Matrix6d* J_q);

/// The chained-heading augmentation (see "Chained heading" above): with δ = ψ(x_Sn) − yaw_dr_rad (the
/// heading correction of S_n against its dead-reckoning pose), [x + R(δ) q_xy, q_z, q_φ, q_θ, q_ψ + δ]; q's
/// horizontal part is the DR step in W. J_x = ∂/∂x_Sn, J_q = ∂/∂q. With δ = 0 it equals AugmentPose.
sim::PoseVec AugmentPoseChainedHeading(const sim::PoseVec& x_Sn, double yaw_dr_rad, const sim::Vector6d& q,
                                       sim::Matrix6d* J_x, sim::Matrix6d* J_q);

/// The measurement h(x) = ⊖x_Si ⊕ x_Sn (Eq (52)) and its 6 × 6n Jacobian (Eq (51)) over the full state.
sim::PoseVec RelativeMeasurement(const Eigen::VectorXd& x, std::size_t i, std::size_t n, Eigen::MatrixXd* H);

/// The rows U (k × 6) of q that registration `r` constrains, its `deg` degenerate directions removed (the
/// update's rule, "Registration and update" above; also the laser SLAM's, slam/laser_slam.h): all six; or
/// without the deg largest-variance directions of T P_q̂ T, T = diag(1, 1, 1, L, L, L) with L = r.lever_m;
/// with cfg.update_roll_pitch false, x, y, z and yaw only, without their marginal's directions beyond pICP's
/// degeneracy threshold. Precondition: 0 ≤ deg < 6 (deg = 6 constrains nothing: no rows).
Eigen::MatrixXd ConstrainedRows(const RegistrationResult& r, int deg, const PoseSlamConfig& cfg);

/// A DR pose X_WB (recorded at a time between the central pings of submaps a and b) moved with both submaps'
/// corrections and blended: P_a = X_WIa' ⊕ (⊖X_WIa ⊕ X_WB), P_b likewise with b (the per-submap rule of
/// `PoseSlam::CorrectedPose`), the result at position (1 − α) p_a + α p_b and attitude slerp(q_a, q_b, α),
/// α = (t − t_a)/(t_b − t_a) ∈ [0, 1] the fraction of the time between the two centres. Why: the per-submap rule moves
/// each submap's DR piece rigidly, so the trajectory steps by the difference of two neighbouring corrections at every
/// submap boundary (the relative motion across it 1.04–3.94× DR's on the clean multibeam scenarios; docs/slam.md
/// "The goals"); blended, it is continuous, equal to the submap's own correction at its centre.
/// @pre 0 ≤ alpha ≤ 1
sim::PoseVec BlendedCorrectedPose(const sim::PoseVec& X_WB_dr, const sim::PoseVec& X_WIa_dr, const sim::PoseVec& X_WIa,
                                  const sim::PoseVec& X_WIb_dr, const sim::PoseVec& X_WIb, double alpha);

/// The corrections of a trajectory's submaps, in submap order (centres ascending): each submap's central time,
/// its DR pose X_WI and its corrected pose X_WI' (the back end's estimate).
struct SubmapCorrections {
  std::vector<sim::TimeNs> t_centre_ns;
  std::vector<sim::PoseVec> X_WI_dr;
  std::vector<sim::PoseVec> X_WI;
};

/// The corrected pose of a DR pose X_WB recorded at t_ns inside submap i: with `blend`, `BlendedCorrectedPose` of the
/// two submaps whose centres bracket t (i − 1 and i before i's centre, i and i + 1 from it; at the ends submap i's
/// own), α the fraction of the time between their centres; without, submap i's own X_WI' ⊕ (⊖X_WI ⊕ X_WB).
/// @pre i < c.X_WI.size(), the three vectors of equal size
sim::PoseVec CorrectedPoseAt(const SubmapCorrections& c, std::size_t i, sim::TimeNs t_ns, const sim::PoseVec& X_WB_dr,
                             bool blend);

/// The filter. Not thread-safe.
class PoseSlam {
 public:
  /// @pre config.Validate() is empty.
  explicit PoseSlam(const PoseSlamConfig& config);

  /// Adds a closed submap (in closing order): augments the state, then registers against the overlapping
  /// earlier patches and applies the accepted updates. Returns the number of records appended.
  std::size_t AddSubmap(const Submap& submap);

  /// Applies an external relative measurement z = ⊖x_Si ⊕ x_Sn + v, v ~ N(0, R) restricted to the rows of
  /// U (m × 6, full row rank; identity for all six), with the χ² gate (and the direction gate when
  /// configured; its statistic in `direction_nis` when given). Returns the NIS; `accepted` tells whether it
  /// was applied. @pre i ≠ n < size().
  double ApplyRelativeMeasurement(std::size_t i, std::size_t n, const sim::PoseVec& z, const sim::Matrix6d& R,
                                  const Eigen::MatrixXd& U, bool* accepted, double* direction_nis = nullptr);

  std::size_t size() const { return submaps_.size(); }
  /// Corrected submap poses X_WI' (index = order of AddSubmap).
  std::vector<sim::PoseVec> poses() const;
  sim::PoseVec pose(std::size_t i) const { return x_.segment<6>(6 * static_cast<Eigen::Index>(i)); }
  /// The marginal covariance of submap i: its state block plus the considered attitude bias
  /// (PoseSlamConfig::attitude_bias_sigma_rad) on roll and pitch.
  sim::Matrix6d covariance(std::size_t i) const;
  /// The considered part of covariance(i), common to every submap and kept out of the state: diag(0, 0, 0,
  /// σ_roll², σ_pitch², 0) of PoseSlamConfig::attitude_bias_sigma_rad.
  sim::Matrix6d considered_covariance() const;
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& state_covariance() const { return P_; }
  /// A DR vehicle pose X_WB recorded during submap i, moved with the correction of its submap:
  /// X_WI' ⊕ (⊖X_WI ⊕ X_WB) (the per-ping SLAM trajectory).
  sim::PoseVec CorrectedPose(std::size_t i, const sim::PoseVec& X_WB_dr) const {
    return sim::Compound(pose(i), sim::TailToTail(dr_pose(i), X_WB_dr));
  }
  /// The DR pose the submap was formed with (Submap::X_WI.mean).
  const sim::PoseVec& dr_pose(std::size_t i) const { return submaps_[i].X_WI_dr; }
  std::uint64_t submap_id(std::size_t i) const { return submaps_[i].id; }
  /// The cloud registered for submap i (subsampled when config.subsample), in its frame I.
  const PointCloud& cloud(std::size_t i) const { return submaps_[i].cloud; }
  const std::vector<RegistrationRecord>& registrations() const { return records_; }
  const PoseSlamConfig& config() const { return config_; }

  /// The augmentation step that added submap n ≥ 1 (Eq (45)–(47) or the chained heading): n q_n with the
  /// covariance the EKF used, and the DR heading of S_{n−1} the chained form turns by.
  struct Augmentation {
    sim::Gaussian6 q{sim::PoseVec::Zero(), sim::Matrix6d::Zero()};
    bool chained = false;
    double yaw_dr_prev_rad = 0.0;
  };
  const Augmentation& augmentation(std::size_t n) const { return submaps_[n].aug; }
  /// The first submap's DR pose and covariance (the EKF's initial state).
  const sim::Gaussian6& first_prior() const { return first_prior_; }

 private:
  struct Stored {
    std::uint64_t id = 0;
    sim::PoseVec X_WI_dr = sim::PoseVec::Zero();
    sim::TimeNs t_center_ns = 0;
    std::vector<sim::Gaussian6> O;
    std::size_t mp = 0;
    sim::Matrix6d N = sim::Matrix6d::Zero();  ///< SubmapNavigationCovariance (with navigation_floor)
    Augmentation aug;
    PointCloud cloud;
    BoundaryVolume B;
  };

  void Augment(const Submap& s);
  std::vector<std::vector<std::size_t>> Candidates(std::size_t n, std::vector<double>* overlap) const;
  PointCloud MergedCloud(const std::vector<std::size_t>& group) const;
  // `centroids`: the new cloud's pICP centroids, computed on first use and kept for the next groups
  RegistrationRecord RegisterAndUpdate(std::size_t n, const std::vector<std::size_t>& group, double overlap,
                                       std::optional<NewCloudCentroids>* centroids);

  PoseSlamConfig config_;
  std::vector<Stored> submaps_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<RegistrationRecord> records_;
  sim::Gaussian6 first_prior_{sim::PoseVec::Zero(), sim::Matrix6d::Zero()};
};

}  // namespace seatwin::slam
