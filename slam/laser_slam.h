#pragma once
/// @file
/// Laser point-cloud SLAM (thesis Ch.5): the scans of a laser scanner, taken while the vehicle holds station,
/// as the submaps of the pose-based EKF SLAM of Ch.2 §4 (`slam::PoseSlam`, Eq (36)–(52)), registered to the
/// earlier scans by a coarse, global stage (FPFH + RANSAC, slam/coarse_registration.h) and pICP
/// (slam/picp.h) with the laser model's per-point covariances.
///
/// ## Submaps (Ch.2 Eq (7)–(18) with laser points)
/// One submap is one hold: one or a few scans, each a set of triangulated points in the scanner frame S with
/// their covariance P_S (the laser model: pixel noise through the sheet–ray intersection), each point from
/// one mirror step. The dead-reckoning filter's output at every mirror step (`DeadReckoningEkf::OnPing` at
/// the step's time stamp: the o_k of Eq (3)–(4)) gives the vehicle pose q_k of that step relative to the
/// central step mp, with covariance chained from the centre outward as in Eq (8)–(14) (the same recursion
/// as slam/submap.cpp). Frame I is the body frame at mp (slam/submap.h's convention); a point is
///   p_I = R_mpᵀ (q_k ⊕ (X_BS ⊕ p_S)),  P_I = R_mpᵀ (J1⊕ P_qk J1⊕ᵀ + J2⊕ R_BS P_S R_BSᵀ J2⊕ᵀ) R_mp,
/// so the per-point covariance is the laser model plus the navigation uncertainty during the scan. The
/// scanner's centre in I (the normals' viewpoint of the coarse stage) is X_BS's position.
///
/// ## Registration and update
/// The new submap n is added to the PoseSlam (augmentation, Eq (39)–(48)); PoseSlam's own pICP matching is
/// switched off (`min_index_gap` beyond any index) and the registrations are made here, for the earlier
/// submaps whose boundary volumes (moved to the current estimates) overlap n's by more than
/// `slam.overlap_fraction`, newest first, at most `max_candidates`:
///  1. q0 = ⊖x_Si ⊕ x_Sn with P_q0 = H P Hᵀ (Eq (49)–(51)).
///  2. Coarse stage without a guess: q_c. Used as pICP's guess N(q_c, diag(coarse_sigma)²) when it
///     succeeded and agrees with the navigation, (q_c ⊖ q0)ᵀ (P_q0 + P_c)⁻¹ (q_c ⊖ q0) < χ²_6(coarse_gate_probability);
///     otherwise pICP starts from q0.
///  3. pICP (`slam.picp`), the guess widened by the PoseSlam's guess floors for its gate. When pICP flags
///     degenerate directions after a coarse guess it is run again from q0, so that pICP leaves those
///     directions at the navigation prior (slam/picp.h, "Unobservable directions stay at the guess").
///  4. Outcomes and the constrained rows U as PoseSlam's own matching (slam/pose_slam.h: not converged — except,
///     with `settle_window` > 0, a pICP that reached its iteration limit chattering in place, each of its last
///     settle_window steps below settle_step_m and settle_step_rad: on the laser scans the point-to-plane association
///     set keeps flipping between configurations a few mm apart near the optimum, while a diverging pICP steps by
///     decimetres —,
///     degenerate policy, the subspace without the degenerate directions; x, y, z, yaw only with
///     `update_roll_pitch = false`), the measurement noise R = s·P_q̂ + diag(floor)², s =
///     `slam.registration_covariance_scale`, and `PoseSlam::ApplyRelativeMeasurement` (χ² gate, EKF update).
/// The registration floor covers pICP's bias on curved surfaces, which its independent-point covariance
/// cannot express (pipes of 6–8 cm radius sampled every ~2 cm: 6 mm and 0.15° of error, NEES ≈ 400 against its
/// covariance, tests/slam/coarse_registration_test.cpp; rotations up to 1.2° in laser_slam_test).
///
/// Reads measurements and beliefs only (never truth); deterministic and single-threaded.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/gaussian.h"
#include "sim/pose.h"
#include "sim/time.h"
#include "slam/boundary.h"
#include "slam/coarse_registration.h"
#include "slam/dr_ekf.h"
#include "slam/picp.h"
#include "slam/point_cloud.h"
#include "slam/pose_slam.h"
#include "slam/submap.h"

namespace seatwin::slam {

/// One laser scan (the in-memory form of a per-scan cloud): triangulated points in the scanner frame S.
struct LaserScan {
  std::uint64_t id = 0;
  sim::PoseVec X_BS = sim::PoseVec::Zero();  ///< the believed (nominal) mount, pose of S in B
  std::vector<sim::TimeNs> step_t_ns;        ///< time stamp of each mirror step, ascending
  PointCloud points_S;                       ///< points in S (m) with their laser-model covariance (m²)
  std::vector<std::uint32_t> point_step;     ///< mirror step of each point (index into step_t_ns)
};

/// pICP settings for laser scans of structures: planes of 16 points, degeneracy ratio 3·10⁻³ (noisy normals
/// give a lone pipe's unobservable directions ~10⁻³ of the largest eigenvalue), the point (not centroid) residual (two
/// views of a pipe sample it with different densities, so the centroid's curvature bias does not cancel).
PicpConfig LaserPicpConfig();

/// Laser-SLAM configuration.
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | slam | | see `Recommended()` | the pose-based EKF (augmentation, gates, pICP, octree subsampling) |
/// | coarse | | see slam/coarse_registration.h | the coarse stage |
/// | use_coarse | – | true | run the coarse stage |
/// | coarse_gate_probability | – | 0.999 | χ²_6 agreement of q_c with the navigation |
/// | coarse_sigma_m, coarse_sigma_rad | m, rad | 0.05, 0.035 | the coarse result's 1σ (pICP's guess) |
/// | max_candidates | – | 3 | registrations per new submap |
/// | registration_floor_m, registration_floor_rad | m, rad | 0.01, 0.01 | added to R in quadrature |
/// | min_range_m, max_range_m | m | 1.0, 10.0 | `AddHold` drops points with |p_S| outside (the light curtain near the camera) |
/// | settle_window, settle_step_m, settle_step_rad | –, m, rad | 0 (off), 0.005, 0.002 | a pICP cut at its iteration limit counts as settled when each of its last settle_window steps moved less than these (below) |
/// | point_sigma_floor_m | m | 0.003 | `AddHold` adds its square × I to each point's covariance (the stripe model's is rank one) |
/// | rotation_gate_probability | – | 0.999 | χ²_3 test of q̂'s rotation against the navigation's before the update (`RotationNis`); 0: off |
/// | velocity_bias_sigma_mps | m/s | 0 (off) | the DVL's horizontal velocity bias (1σ, constant over the run) the DR filter does not model: `AddSubmap` adds (σ_b T)² to each horizontal axis of the relative pose to the previous submap, T the time between their centres (`WithVelocityBias`) |
/// | rotation_gate_floor_rad | rad | 0.004 | added in quadrature to that test's covariance (pICP's curved-surface bias, 0.15–0.25°) |
/// | loop_candidates | – | 0 (off) | loop closures per new submap: after the newest-first candidates, the older submaps (index ≤ n − loop_min_gap, not yet a candidate) with the largest navigation overlap above `slam.overlap_fraction`, largest first (`Candidates`) |
/// | loop_min_gap | – | 2 | the smallest index gap of a loop candidate |
/// | voxel_m | m | 0 (off) | `AddHold` replaces each submap's points by their means per voxel (`VoxelMeans`), in place of PoseSlam's octree (slam.subsample is then ignored); point_sigma_floor_m is added once per mean |
/// | blend_corrections | – | true | not used here: the per-image trajectory's rule of the caller (`slam::CorrectedPoseAt`'s blend, scenarios/laser_dead_reckoning.cpp) |
struct LaserSlamConfig {
  PoseSlamConfig slam;
  CoarseRegistrationConfig coarse;
  bool use_coarse = true;
  double coarse_gate_probability = 0.999;
  double coarse_sigma_m = 0.05;
  double coarse_sigma_rad = 0.035;
  int max_candidates = 3;
  double registration_floor_m = 0.01;
  double registration_floor_rad = 0.01;
  double min_range_m = 1.0;
  double max_range_m = 10.0;
  double point_sigma_floor_m = 0.003;
  int settle_window = 0;
  double settle_step_m = 0.005;
  double settle_step_rad = 0.002;
  double velocity_bias_sigma_mps = 0.0;
  double rotation_gate_probability = 0.999;
  double rotation_gate_floor_rad = 0.004;
  int loop_candidates = 0;
  int loop_min_gap = 2;
  double voxel_m = 0.0;
  bool blend_corrections = true;

  std::string Validate() const;  ///< empty when valid
  /// The tank-structure settings: octree leaves ≤ 3 cm (the laser's density kept), LaserPicpConfig(), six-DoF
  /// updates, overlap 30 % (Ch.2 Table 1, 3D column), PoseSlam's other defaults.
  static LaserSlamConfig Recommended();
};

/// One registration of the laser SLAM.
struct LaserRegistrationRecord {
  std::size_t ref_index = 0, new_index = 0;  ///< state indices (PoseSlam order)
  double overlap_fraction = 0.0;
  bool loop_closure = false;  ///< a loop candidate (`loop_candidates`), not one of the newest-first ones
  sim::Gaussian6 q0{sim::PoseVec::Zero(), sim::Matrix6d::Zero()};  ///< the navigation's guess (Eq (49)–(51))
  CoarseRegistrationResult coarse;
  bool coarse_used = false;            ///< pICP started from the coarse result
  double coarse_nis = 0.0;             ///< its agreement statistic with q0
  bool rerun_from_navigation = false;  ///< pICP was degenerate from the coarse guess and ran again from q0
  RegistrationResult result;           ///< pICP
  RegistrationOutcome outcome = RegistrationOutcome::kTooFewPoints;
  bool accepted = false;
  int dof = 0;
  Eigen::MatrixXd U;                        ///< rows used (dof × 6)
  sim::Matrix6d R = sim::Matrix6d::Zero();  ///< measurement noise
  double nis = 0.0;
  double rotation_nis = 0.0;  ///< `RotationNis` of q̂ against q0 (0 when pICP did not settle)
  std::string reason;
};

/// Whether a pICP result may be fused (step 4 of the file comment): not when it formed too few associations, nor
/// when it reached `slam.picp.max_iterations` (kMaxIterations, or kDegenerate at the limit) unless, with
/// `settle_window` > 0, each of its last settle_window steps moved less than settle_step_m and settle_step_rad.
bool PicpSettled(const RegistrationResult& r, const LaserSlamConfig& config);

/// The submap with the displacement from the previous submap's last step to its first step (O[0], which PoseSlam's
/// augmentation sums between the two centres, Eq (42)–(43)) widened by the DVL's unmodelled velocity bias b ~ N(0, σ_b²
/// I) on each horizontal axis: P_o0,xy += (σ_b T)² I, T = t_mp − t_mp,prev (s) the time between the two centres, the
/// displacement error b·T of a constant bias. Why: the DR filter models the DVL's white noise only, and while the
/// vehicle holds station between scans its drift is the bias's (2 mm/s × 11 s = 22 mm between consecutive tank scans,
/// against a modelled 1σ of 0.7 mm; docs/laser_slam.md "The DVL bias"). Exact for consecutive submaps; the bias's
/// correlation between successive augmentations is not carried (a relative pose over several submaps gets Σ T_k², less
/// than (Σ T_k)²). @pre submap.O non-empty; t_prev_centre_ns ≤ the submap's central time.
Submap WithVelocityBias(const Submap& submap, sim::TimeNs t_prev_centre_ns, double sigma_mps);

/// The part of the DVL bias's drift between submaps i and n that the augmentation (`WithVelocityBias`) leaves out: a
/// constant bias b drifts b·(t_n − t_i) between the two centres, of variance σ_b² (Σ_k T_k)², while the state carries
/// the consecutive intervals T_k = t_k − t_{k−1} (k = i+1..n) as independent, Σ_k σ_b² T_k². The difference
///   ΔP_xy = σ_b² ((Σ_k T_k)² − Σ_k T_k²) I₂   (x, y of the relative pose; 0 for consecutive submaps)
/// is added to a registration's R between non-consecutive submaps, so that its χ² test and update see the innovation
/// covariance H P Hᵀ + R of a constant bias (isotropic in x, y: invariant to the heading between the frames).
/// @pre t_centre_ns ascending, i ≤ n < t_centre_ns.size()
sim::Matrix6d VelocityBiasCorrelation(const std::vector<sim::TimeNs>& t_centre_ns, std::size_t i, std::size_t n,
                                      double sigma_mps);

/// The rotation of a registration against the navigation's (step 4 of the file comment, before the χ² update): with
/// ν = (q̂ ⊖ q̂0)_{φθψ},  d² = νᵀ (P_q0,φθψ + P_q̂,φθψ + σ_f² I)⁻¹ ν,  σ_f = floor_rad,
/// P_q0 the navigation's relative covariance (Eq (49)–(51)) and P_q̂ pICP's own (not R: its floor of 0.57° would let a
/// 1–2° error through). Why: in the tank the DR's relative attitude between consecutive scans is good to 0.01–0.06°
/// (σ 0.02° roll and pitch, 0.06–0.08° yaw, consistent) while pICP's rotation on some hold pairs is 1–2° off (its own
/// σ 0.07°): the 6-dof χ² test with R passes those (NIS 5–16 against 16.8), and each such update tilts the map
/// (docs/laser_slam.md, "The rotation gate"). Compared with χ²_3(rotation_gate_probability).
double RotationNis(const sim::Gaussian6& q0, const RegistrationResult& r, double floor_rad);

/// The scan without the points nearer to the scanner's centre than min_range_m or farther than max_range_m (|p_S|),
/// each kept point's covariance P_S + sigma_floor_m² I. Why: in the tank scans 24–26 % of the points are false peaks
/// 0.24–0.73 m from the camera (the light curtain, fixed in S: it pulls a registration towards no motion; the true
/// points lie at 1.8–3.6 m), and the stripe model's covariance is rank one (column noise along the ray only), which
/// would give point-to-plane residuals on planes across the ray an unbounded weight (docs/laser_slam.md).
LaserScan RangeGated(const LaserScan& scan, double min_range_m, double max_range_m, double sigma_floor_m);

/// The submap with its points replaced by their means per cube of `voxel_m` (cells ⌊p_I / voxel_m⌋ in its frame I,
/// in ascending cell order): p̄ = (1/N) Σ p_i, P̄ = (1/N²) Σ P_i + σ_f² I (σ_f = `sigma_floor_m`), the point_ping of
/// the cell's middle point (in input order). Why: the laser points' own noise (1σ 4–14 mm at 3 m, mostly along the
/// ray) is as large as their spacing, so the 16-point neighbourhoods of the raw or octree-subsampled scan (the octree
/// keeps one raw point per leaf) are blobs, not planes (λ₀/λ₁ 0.44 at the median against the 0.1 a plane must
/// reach: 92 % of them are refused); a 3 cm mean of ~20 points has a third of the noise (docs/laser_slam.md). The
/// points' shared navigation errors do not average out, which the floor stands for. The boundary B is kept.
/// @pre voxel_m > 0; submap.point_ping index-aligned with its points.
Submap VoxelMeans(const Submap& submap, double voxel_m, double sigma_floor_m);

/// Forms the submap of one hold (see the file comment; `AddHold` range-gates the scans first, `RangeGated`). D[s][k] is
/// the DR output at step k of scans[s] (D[s].size() == scans[s].step_t_ns.size()); the first step of a hold carries the
/// displacement since the previous hold's last step. @pre scans non-empty, index-aligned with D, each point's step
/// valid.
Submap FormLaserSubmap(const std::vector<LaserScan>& scans, const std::vector<std::vector<PingDisplacement>>& D,
                       std::uint64_t id);

/// The estimator. Not thread-safe.
class LaserSlam {
 public:
  /// @pre config.Validate() is empty.
  explicit LaserSlam(const LaserSlamConfig& config);

  /// Adds the submap of one hold (FormLaserSubmap) and registers it. Returns the records appended.
  std::size_t AddHold(const std::vector<LaserScan>& scans, const std::vector<std::vector<PingDisplacement>>& D);
  /// The same with a formed submap (its points in I with covariances, frame convention of slam/submap.h).
  std::size_t AddSubmap(const Submap& submap, const Eigen::Vector3d& viewpoint_I);

  const PoseSlam& pose_slam() const { return slam_; }
  std::size_t size() const { return slam_.size(); }
  const std::vector<LaserRegistrationRecord>& registrations() const { return records_; }
  const LaserSlamConfig& config() const { return config_; }

 private:
  /// n's candidates: up to max_candidates newest first (their count in *newest), then up to loop_candidates loops
  std::vector<std::size_t> Candidates(std::size_t n, std::vector<double>* overlap, std::size_t* newest) const;
  LaserRegistrationRecord RegisterPair(std::size_t i, std::size_t n, double overlap, bool loop);
  void Fuse(std::size_t i, std::size_t n, LaserRegistrationRecord* rec);

  LaserSlamConfig config_;
  PoseSlam slam_;
  std::vector<BoundaryVolume> B_;           ///< each submap's boundary under its DR pose
  std::vector<Eigen::Vector3d> viewpoint_;  ///< each submap's scanner centre in I
  std::vector<sim::TimeNs> t_centre_ns_;    ///< each submap's central step time
  std::vector<LaserRegistrationRecord> records_;
};

}  // namespace seatwin::slam
