#pragma once
/// @file
/// A pose-graph back end over submap poses, solved with Ceres: an option beside the EKF of slam/pose_slam.h
/// (same submaps, same registrations, same augmentation model), not a part of the thesis (issue 22).
///
/// ## Variables and factors
/// Nodes x_i = X_WI of submap i in W ([x y z φ θ ψ], m and rad, the frame convention of slam/submap.h).
/// The least-squares cost is Σ_f ρ_f(‖r_f‖²) over three factor kinds, each residual whitened, r = W·e with
/// Wᵀ W = C⁻¹ (W = L⁻¹, L the Cholesky factor of the factor's covariance C):
/// - **Prior** on one node: e = x_i ⊖ x̄ (the first submap's DR pose and covariance; fixes the gauge).
/// - **Augmentation** between consecutive nodes (Eq (45)–(47), or the chained heading of pose_slam.h):
///   e = x_n ⊖ g(x_{n−1}, q̄), g = AugmentPose or AugmentPoseChainedHeading with the stored yaw_dr of
///   S_{n−1}, C = J_q P_q J_qᵀ: the EKF's augmentation read as a measurement of x_n given x_{n−1}.
/// - **Registration** between two nodes (Eq (52)): e = U (z ⊖ (⊖x_i ⊕ x_n)) on the constrained rows U
///   (d × 6) with C = U R Uᵀ, R the registration noise the EKF used; robust ρ (Huber, `huber_scale`, in
///   whitened units: ρ(s) = s for s ≤ k², 2k√s − k² beyond), so one wrong registration cannot drag the
///   graph as far as it drags the EKF. Prior and augmentation factors are plain least squares. Huber bounds
///   the pull of a wrong registration but does not reject one that contradicts a chain of registrations
///   (beyond k its cost is linear, and so is the chain's: an L1 tie); on the square loop of
///   tests/slam/pose_graph_test.cpp a 2 m wrong registration moves the poses 0.30 m instead of 0.70 m.
/// ⊖ on poses is the component difference with the angles wrapped (sim::PoseDifference), as in the EKF.
///
/// ## Multibeam roll bias (option `estimate_roll_bias`, issue 22)
/// A roll misalignment b of the multibeam mount (or a constant AHRS roll bias: the clouds see both alike)
/// rotates every ping's beams about the body x axis, so a submap's cloud, formed with the nominal mount,
/// sits in its frame I as B⁻¹·(true cloud), B = [0 0 0 b 0 0] (a roll about I's x axis: the track through
/// the central ping; exact for a straight submap with the sensor at the body origin). pICP then measures
/// z = ⊖(x_i ⊕ B) ⊕ (x_n ⊕ B) = B⁻¹ ∘ (⊖x_i ⊕ x_n) ∘ B: zero effect between parallel passes flown the same
/// way, a relative roll of 2b between opposite ones, roll and pitch between crossing ones: observable on a
/// survey with opposite or crossing lines. With the option one scalar b (prior N(0, roll_bias_sigma_rad²))
/// joins the graph, every registration factor takes this model, and its rows are U plus the roll row (the
/// 2.5D EKF leaves roll out of U). The map is then placed with x_i ⊕ B̂ (`Result::roll_bias_rad`). Not in the
/// thesis; the EKF does not have it.
///
/// ## Roll bias alternated with the registrations (`SolveRollBiasAlternating`, issue 22)
/// b̂ from one solve rests on the EKF's registrations, which were made, gated and accepted with the tilted
/// clouds (the 2.5D rows' translations pulled by the tilted swaths), and between opposite passes the bias
/// makes the EKF's gate reject them (B⁻¹ q B moves the 12 m line offset by 12 m·sin 2b in z: 0.4 m for 1°).
/// So the first solve also takes the gated registrations (`PoseGraphOf(first, true)`; Huber bounds the
/// wrong ones), and round k = 1..K re-registers with the
/// estimate: every ping's beams turned back by b̂_k about the body x axis (RolledSubmap: the model above
/// inverted ping by ping, so the residual bias of the new clouds is b − b̂_k), the PoseSlam
/// is re-run on them from the start (new registrations, new χ² gate), its graph solved for the residual
/// δ_k, and b̂_{k+1} = b̂_k + δ_k; it stops when |δ_k| < `roll_bias_tolerance_rad` or after K rounds. The
/// result is the last round's graph with roll_bias_rad = the total b̂ (the map placed with x_i ⊕ B(b̂) from
/// the original clouds is the last graph's x_i ⊕ B(δ_K) on the turned ones).
///
/// ## Solution
/// Levenberg–Marquardt (Ceres, single-threaded: deterministic), from the given initial values (the EKF's
/// or the DR poses). With `covariances` the marginal 6 × 6 covariance of every node is computed at the
/// optimum (Ceres' Covariance, the inverse of JᵀJ restricted to the node's block; robust factors enter with
/// their reweighted information).
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "sim/gaussian.h"
#include "sim/pose.h"

namespace ceres {
class Problem;
}  // namespace ceres

namespace seatwin::slam {

class PoseSlam;
struct PoseSlamConfig;
struct RegistrationRecord;
struct Submap;

/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | huber_scale | – | 3 | Huber threshold of the registration factors in whitened units (σ); ≤ 0: plain least squares |
/// | max_iterations | – | 500 | Levenberg–Marquardt iterations |
/// | covariances | – | true | compute the nodes' marginal covariances |
/// | estimate_roll_bias | – | false | add the multibeam roll bias b (see above) |
/// | roll_bias_sigma_rad | rad | 0.035 | its prior σ (2°) |
struct PoseGraphConfig {
  double huber_scale = 3.0;
  int max_iterations = 500;
  bool covariances = true;
  bool estimate_roll_bias = false;
  double roll_bias_sigma_rad = 0.035;
};

/// The graph. Not thread-safe.
class PoseGraph {
 public:
  /// A node with its initial value. Returns its index.
  std::size_t AddNode(const sim::PoseVec& x0);
  /// Prior x_i ~ N(mean, cov). @pre cov symmetric positive definite, i < nodes().
  void AddPrior(std::size_t i, const sim::Gaussian6& prior);
  /// Augmentation x_n = g(x_prev, q) + w, w ~ N(0, J_q q.cov J_qᵀ); `chained` selects
  /// AugmentPoseChainedHeading with yaw_dr_prev_rad (else AugmentPose). @pre prev ≠ n, cov positive definite.
  void AddAugmentation(std::size_t prev, std::size_t n, const sim::Gaussian6& q, bool chained, double yaw_dr_prev_rad);
  /// Registration z = ⊖x_i ⊕ x_n + v on the rows U (d × 6, full row rank), v ~ N(0, R).
  void AddRegistration(std::size_t i, std::size_t n, const sim::PoseVec& z, const sim::Matrix6d& R,
                       const Eigen::MatrixXd& U);
  /// A covariance C added to every node's reported marginal (Result::covariances), not to the problem: a
  /// parameter common to every node that the graph does not estimate (Schmidt-considered; PoseGraphOf sets the
  /// pose SLAM's considered AHRS roll/pitch bias, PoseSlam::considered_covariance). Default zero.
  void SetConsideredCovariance(const sim::Matrix6d& C) { considered_ = C; }

  struct Result {
    std::vector<sim::PoseVec> poses;
    std::vector<sim::Matrix6d> covariances;  ///< empty without config.covariances or when it failed
    int iterations = 0;
    double initial_cost = 0.0, final_cost = 0.0;  ///< Ceres' ½ Σ ρ
    bool converged = false;
    std::string report;                ///< Ceres' brief report
    double roll_bias_rad = 0.0;        ///< b̂ (estimate_roll_bias), else 0
    double roll_bias_sigma_rad = 0.0;  ///< its marginal σ (with covariances), else 0
  };
  /// Solves from the initial values. @pre every node reached by a prior or a chain of factors.
  Result Solve(const PoseGraphConfig& config = {}) const;

  std::size_t nodes() const { return x0_.size(); }
  const sim::PoseVec& initial(std::size_t i) const { return x0_[i]; }

 private:
  struct Factor {
    int kind = 0;  // 0 prior, 1 augmentation, 2 registration
    std::size_t a = 0, b = 0;
    sim::PoseVec z = sim::PoseVec::Zero();
    Eigen::MatrixXd U, W;                     // rows used, whitening
    sim::Matrix6d R = sim::Matrix6d::Zero();  // a registration's noise (the roll row's whitening)
    bool chained = false;
    double yaw_dr_rad = 0.0;
  };
  // every factor into `problem` over the node values x (and the roll bias b with estimate_roll_bias)
  void AddResidualBlocks(ceres::Problem* problem, std::vector<sim::PoseVec>* x, double* b,
                         const PoseGraphConfig& config) const;
  std::vector<sim::PoseVec> x0_;
  std::vector<Factor> factors_;
  sim::Matrix6d considered_ = sim::Matrix6d::Zero();
};

/// The graph of a finished PoseSlam run: node i = submap i (initial value: its DR pose), the prior of the
/// first submap, every augmentation step the EKF made and every accepted registration with the noise the
/// EKF used (RegistrationRecord::R); `with_gated`: also the registrations the EKF's χ² gate rejected (pICP
/// converged, the test reached: a model the EKF lacks, like the roll bias, can explain them). Its considered
/// covariance is the pose SLAM's (PoseSlam::considered_covariance), so its marginals are comparable with covariance(i).
PoseGraph PoseGraphOf(const PoseSlam& slam, bool with_gated = false);

/// A submap with each ping's beams turned by b about the body x axis through the sensor (p_BS_B, m, in B):
/// a point p (in I) of ping j, T_j = the vehicle at ping j in I (Q[j], in the W-aligned I_a, turned by
/// R_mpᵀ, R_mp = the rotation of X_WI), p_B = T_j⁻¹·p, becomes T_j·(p_S + Rx(b)(p_B − p_S)); its covariance
/// turns with M = R_j Rx(b) R_jᵀ. (On a straight submap with
/// the sensor at B this is the frame roll of "Multibeam roll bias" above; it is exact through turns too.)
/// @pre point_ping index-aligned with the points.
Submap RolledSubmap(const Submap& s, double b_rad, const Eigen::Vector3d& p_BS_B = Eigen::Vector3d::Zero());

/// The roll bias alternated with the registrations (see "Roll bias alternated" above).
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | max_rounds | – | 3 | re-registrations K (0: one solve on the first PoseSlam's registrations) |
/// | roll_bias_tolerance_rad | rad | 1e-4 | stop when the residual |δ_k| is below it (0.006°) |
/// | p_BS_B_m | m | 0 | the multibeam's position in B (the axis the beams are turned about) |
struct RollBiasAlternationConfig {
  int max_rounds = 3;
  double roll_bias_tolerance_rad = 1e-4;
  Eigen::Vector3d p_BS_B_m = Eigen::Vector3d::Zero();
};
struct RollBiasAlternation {
  PoseGraph::Result result;                       ///< the last round's graph, roll_bias_rad = the total b̂
  std::vector<RegistrationRecord> registrations;  ///< the last PoseSlam's (the first's when no round ran)
  std::vector<sim::Matrix6d> ekf_covariances;     ///< the last PoseSlam's covariance(i)
  std::vector<double> roll_bias_steps_rad;        ///< b̂ after each solve: b̂_1 (the first), b̂_2, …
};
/// @pre `first` ran on `submaps` (in order) with `slam_config`; graph.estimate_roll_bias.
RollBiasAlternation SolveRollBiasAlternating(const PoseSlam& first, const std::vector<Submap>& submaps,
                                             const PoseSlamConfig& slam_config, const PoseGraphConfig& graph,
                                             const RollBiasAlternationConfig& config = {});

}  // namespace seatwin::slam
