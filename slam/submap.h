#pragma once
/// @file
/// Submap forming (Ch.2 §2.2, Eq (7)–(19)).
///
/// The builder accumulates S_temp = {O, M, R} (Eq (7)): the DR displacements o_k (Eq (3)–(4)), the pings
/// (polar ranges δ with P_δ from the per-beam sigmas) and the mount poses r_k (from each ping's
/// p_BS_B/q_BS, so a pan-and-tilt unit's motion is included). When a closing criterion fires it forms the
/// submap S = [x, O, W, B] (Eq (19)).
///
/// ## Frame convention (resolves the Eq (8) vs Eq (43)–(49) mismatch)
/// The thesis builds the cloud in a frame I at the central ping mp *oriented like the base frame* (Eq (8):
/// q_mp = [0 0 0 φ θ ψ]), but the SLAM state of Eq (43) stores x_S = [x y z φ θ ψ] at mp *with the
/// vehicle's attitude*, and the initial guess of Eq (49) is the tail-to-tail ⊖x_Si ⊕ x_Sn of two such
/// poses. Taken literally, the guess then rotates one W-aligned cloud by the heading difference of the two
/// central pings (180° between reciprocal survey lines).
///
/// seatwin's convention: **I is the vehicle body frame at the central ping mp** (origin at the vehicle's
/// position at mp, axes of B at mp). Then
///  - `X_WI` (this struct's `x`) is exactly the Eq (43) state [x y z φ θ ψ]_mp, a true pose of I in W;
///  - points are computed as in Eq (8)–(18) in the W-aligned frame I_a at the same origin and then rotated
///    into I: p_I = R_mpᵀ·p_Ia, P_I = R_mpᵀ·P_Ia·R_mp (R_mp = R(φ θ ψ)_mp taken at its estimate);
///  - hence X_WI ⊕ p_I = p_W, and the tail-to-tail q0 = ⊖X_WI_ref ⊕ X_WI_new maps new-submap points into
///    the reference submap's I frame for any headings (tested to < 1 mm with noise-free navigation).
/// The attitude uncertainty at mp appears both in X_WI's covariance and in the points' (as in the thesis,
/// which likewise treats attitude errors as uncorrelated).
///
/// Closing criteria (Ch.2 §2.2): never below `min_size_m` travelled; always at `max_size_m`; in between
/// when the normal-occupancy histogram is filled above `normal_occupancy_fraction`; with
/// `close_on_sweep`, each completed pan-and-tilt sweep (a change of `sweep_index`) closes the submap
/// (the ping that starts the new sweep begins the next submap; size criteria are then not used).

#include <cstdint>
#include <optional>
#include <vector>

#include "sim/gaussian.h"
#include "sim/records.h"
#include "slam/boundary.h"
#include "slam/dr_ekf.h"
#include "slam/point_cloud.h"

namespace seatwin::slam {

/// Submap-forming configuration (defaults: Ch.2 Table 1, 2.5D column).
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | min_size_m | m | 30 | minimum distance travelled (horizontal, Σ‖o_k,xy‖) |
/// | max_size_m | m | 80 | maximum distance travelled |
/// | normal_occupancy_fraction | – | 0.23 | close when this fraction of histogram bins is occupied |
/// | close_on_sweep | – | false | pan-and-tilt mode: one submap per sweep |
/// | occupancy_check_every | pings | 25 | how often the histogram is evaluated once past min size |
/// | normal_cell_m | m | 3.0 | x–y cell of the local PCA normals |
/// | polar_bins, azimuth_bins | – | 3, 8 | normal histogram: tilt from vertical over [0°, 45°] (last bin open), azimuth over 360° |
/// | min_range_m | m | 0.5 | beams shorter than this are dropped |
/// | P_r | m², rad² | 0 | mount-pose covariance, on [δt, δθ] of S in B |
struct SubmapConfig {
  double min_size_m = 30.0;
  double max_size_m = 80.0;
  double normal_occupancy_fraction = 0.23;
  bool close_on_sweep = false;
  int occupancy_check_every = 25;
  double normal_cell_m = 3.0;
  int polar_bins = 3;
  int azimuth_bins = 8;
  double min_range_m = 0.5;
  sim::Matrix6d P_r = sim::Matrix6d::Zero();

  std::string Validate() const;  ///< empty when valid
};

/// Why a submap was closed.
enum class SubmapClose { kMaxSize, kNormalOccupancy, kSweepCompleted, kFlush };

/// S = [x, O, W, B] (Eq (19)).
struct Submap {
  std::uint64_t id = 0;
  sim::Gaussian6 X_WI{sim::Vector6d::Zero(), sim::Matrix6d::Zero()};  ///< x: pose of I in W (Eq (43) state)
  std::vector<sim::Gaussian6> O;       ///< the o_k of the submap's pings (Eq (3)–(4)), in ping order
  std::vector<sim::TimeNs> ping_t_ns;  ///< ping times, index-aligned with O
  std::vector<std::uint64_t> ping_index;
  std::size_t mp = 0;                     ///< index of the central ping in O
  std::vector<sim::Gaussian6> Q;          ///< q_k: vehicle pose at ping k in I_a (Eq (8)–(14)), index-aligned with O
  PointCloud points;                      ///< W: points in I with covariances (Eq (15)–(18))
  std::vector<std::uint32_t> point_ping;  ///< which ping (index into O) each point came from
  BoundaryVolume B;                       ///< in W under X_WI.mean
  double size_m = 0.0;                    ///< horizontal distance travelled
  SubmapClose closed_by = SubmapClose::kFlush;
};

/// Buffers that `FormSubmap` and the builder reuse between submaps (capacity and a cache of the sin/cos of
/// the last beam angles seen; results never depend on what they hold).
struct SubmapScratch {
  std::vector<Eigen::Vector2d> xy_W;  ///< x–y of the points in W, for the boundary
  BoundaryScratch boundary;
  std::vector<float> trig_angles_rad;  ///< the beam angles sin_beam/cos_beam were computed for
  std::vector<double> sin_beam, cos_beam;
};

/// Eq (8)–(18) on a finished S_temp: picks the central ping mp (half the distance travelled), computes q_k
/// from the centre outward, then the points. `D[k]` (the filter's output at ping k) and `M[k]` are aligned.
/// x = X_WI is the DR pose at mp with its covariance (`D[mp].X_WB`, `P_X_WB`); a pose-based SLAM may instead
/// chain submap poses from O (Eq (42)–(45)). Exposed for tests; the builder calls it. @pre !D.empty().
Submap FormSubmap(const std::vector<PingDisplacement>& D, const std::vector<sim::MbesPing>& M,
                  const SubmapConfig& config, std::uint64_t id, SubmapClose closed_by = SubmapClose::kFlush);

/// The same, bit for bit, reusing `scratch` (@pre scratch != nullptr).
Submap FormSubmap(const std::vector<PingDisplacement>& D, const std::vector<sim::MbesPing>& M,
                  const SubmapConfig& config, std::uint64_t id, SubmapClose closed_by, SubmapScratch* scratch);

/// Covariance of the rigid offset of a submap's cloud against its frame I caused by the dead-reckoning
/// errors of its pings (the navigation errors that all points of one ping share and that the per-point
/// covariances cannot express; what makes pICP's covariance optimistic on real submaps, slam/picp.h).
///
/// Each ping k moves its points by δp_k with covariance P_k = R_mpᵀ [P_qk]_pos R_mp (the position block of
/// q_k, Eq (14), in I). The rigid motion ξ = [δt', δθ] about the cloud's centroid c that best explains the
/// shifted points (linearised Kabsch, J_i = [I, −[p_i − c]×]) is ξ = A⁻¹ Σ_k G_kᵀ δp_k with A = Σ_i J_iᵀ J_i
/// and G_k = Σ_{i ∈ ping k} J_i. Along-track the δp_k are strongly correlated (a random walk from the
/// centre), so instead of averaging them as independent this takes
///   Cov(ξ) = (N² / Σ_k n_k²) · A⁻¹ (Σ_k G_kᵀ P_k G_k) A⁻¹   (n_k points in ping k, N in all),
/// whose translation block is exactly P for equal P_k (as for fully correlated equal shifts) and whose
/// rotation block is that of independent shifts scaled the same way (for isotropic P_k = σ²I: yaw variance
/// σ²·(N²/Σn_k²)·Σ_k n_k² r_k² / (Σ_i r_i²)², r the horizontal distances from c). A heuristic bound, not an
/// exact model: on the reference scenarios it brings pICP's NEES from 10²–10⁴ to 5–21
/// (`seatwin bench picp-real`). Returned as the covariance of the pose of the cloud's apparent frame in I
/// (6×6, [x y z φ θ ψ], small angles): δt_I = δt' − δθ × c. Attitude errors of the pings are not included
/// (absolute AHRS errors, bounded, not accumulated). Units m², rad². Zero for a submap without points.
/// Use: P_q̂ + SubmapNavigationCovariance(ref) + J P_new Jᵀ (J = ∂(q ⊕ x)/∂x at x = 0).
sim::Matrix6d SubmapNavigationCovariance(const Submap& s);

/// The polar-to-Cartesian g(δ) = r·[0, sin β, cos β] in S and its Jacobian J_g = ∂g/∂(r, β) (Eq (15)–(16)).
Eigen::Vector3d PolarToCartesian(double range_m, double beam_angle_rad, Eigen::Matrix<double, 3, 2>* J_g);

/// Fraction of occupied normal-histogram bins of a cloud (points in a frame whose z axis is W's down).
double NormalOccupancy(const std::vector<Eigen::Vector3d>& p, const SubmapConfig& config);

/// Accumulates pings and DR displacements and closes submaps.
class SubmapBuilder {
 public:
  /// @pre config.Validate() is empty.
  explicit SubmapBuilder(const SubmapConfig& config);

  /// Adds one ping with the DR filter's displacement at that ping (`DeadReckoningEkf::OnPing`). Returns
  /// the closed submap when a criterion fires. @pre d.ping_index == ping.ping_index.
  std::optional<Submap> Add(const sim::MbesPing& ping, const PingDisplacement& d);

  /// Closes whatever is pending (end of the mission); nothing if empty.
  std::optional<Submap> Flush();

  std::size_t pending_pings() const { return m_count_; }
  double pending_size_m() const { return size_m_; }

 private:
  std::optional<Submap> Close(SubmapClose why);
  void AddOccupancyPoints();
  void PushPing(const sim::MbesPing& ping);

  // the normal-occupancy check, kept incrementally: mean-only points in the W-aligned frame of the first
  // ping, grouped by x–y cell (each cell keeps its points in arrival order); a cell's bin is refitted only
  // when it gained points. Cells and the open-addressing table over their keys are reused across submaps.
  struct OccupancyCell {
    long cx = 0, cy = 0;
    std::vector<Eigen::Vector3d> p;
    int bin = -1;
    bool dirty = false;
  };
  OccupancyCell& OccupancyCellAt(long cx, long cy);
  void ClearOccupancy();
  sim::Vector6d occ_q_ = sim::Vector6d::Zero();
  std::vector<OccupancyCell> occ_cells_;  // the first occ_cell_count_ are in use
  std::size_t occ_cell_count_ = 0;
  std::vector<std::int32_t> occ_slots_;  // cell index per slot, −1 when empty (size a power of 2)
  std::size_t occ_last_ = 0;             // cell of the previous point (most points share their neighbour's)

  SubmapConfig config_;
  SubmapScratch scratch_;
  std::vector<PingDisplacement> D_;
  std::vector<sim::MbesPing> M_;  // the first m_count_ are the pending pings (the rest are reusable storage)
  std::size_t m_count_ = 0;
  double size_m_ = 0.0;
  std::uint64_t next_id_ = 0;
  int since_check_ = 0;
};

}  // namespace seatwin::slam
