#include "slam/pose_graph.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <memory>

#include "sim/assert.h"
#include "slam/pose_slam.h"
#include "slam/submap.h"

namespace seatwin::slam {
namespace {

template <class T>
using Vec6 = Eigen::Matrix<T, 6, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <class T>
T Wrap(const T& a) {
  using std::atan2, std::cos, std::sin;
  return atan2(sin(a), cos(a));
}

// sim::RotationFromRpy for any scalar (R = Rz(ψ) Ry(θ) Rx(φ))
template <class T>
Mat3<T> Rot(const T& r, const T& p, const T& y) {
  using std::cos, std::sin;
  const T cr = cos(r), sr = sin(r), cp = cos(p), sp = sin(p), cy = cos(y), sy = sin(y);
  Mat3<T> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
      -sp, cp * sr, cp * cr;
  return R;
}

// ⊖a ⊕ b (sim::TailToTail) for any scalar
template <class T>
Vec6<T> TailToTailT(const T* a, const T* b) {
  using std::asin, std::atan2;
  const Mat3<T> Ra = Rot(a[3], a[4], a[5]), Rb = Rot(b[3], b[4], b[5]);
  const Eigen::Matrix<T, 3, 1> dt(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  const Eigen::Matrix<T, 3, 1> t = Ra.transpose() * dt;
  const Mat3<T> R = Ra.transpose() * Rb;
  Vec6<T> out;
  out << t, atan2(R(2, 1), R(2, 2)), -asin(R(2, 0)), atan2(R(1, 0), R(0, 0));
  return out;
}

// AugmentPose / AugmentPoseChainedHeading (slam/pose_slam.h) for any scalar
template <class T>
Vec6<T> AugmentT(const T* x, const sim::Vector6d& q, bool chained, double yaw_dr_rad) {
  using std::cos, std::sin;
  Vec6<T> y;
  for (int k = 0; k < 6; ++k) y(k) = T(q(k));
  if (!chained) {
    y(0) += x[0];
    y(1) += x[1];
    return y;
  }
  const T delta = Wrap(T(x[5] - yaw_dr_rad));
  const T c = cos(delta), s = sin(delta);
  y(0) = x[0] + c * q(0) - s * q(1);
  y(1) = x[1] + s * q(0) + c * q(1);
  y(5) = q(5) + delta;
  return y;
}

// W·U·(a ⊖ b), the angles wrapped
template <class T>
void Whitened(const Vec6<T>& a, const Vec6<T>& b, const Eigen::MatrixXd& WU, T* r) {
  Vec6<T> e = a - b;
  for (int k = 3; k < 6; ++k) e(k) = Wrap(e(k));
  for (Eigen::Index i = 0; i < WU.rows(); ++i) {
    r[i] = T(0);
    for (int k = 0; k < 6; ++k) r[i] += T(WU(i, k)) * e(k);
  }
}

struct PriorCost {
  sim::PoseVec mean;
  Eigen::MatrixXd WU;
  template <class T>
  bool operator()(const T* x, T* r) const {
    Vec6<T> xv, m;
    for (int k = 0; k < 6; ++k) xv(k) = x[k], m(k) = T(mean(k));
    Whitened(xv, m, WU, r);
    return true;
  }
};

struct AugmentationCost {
  sim::Vector6d q;
  bool chained = false;
  double yaw_dr_rad = 0.0;
  Eigen::MatrixXd WU;
  template <class T>
  bool operator()(const T* prev, const T* next, T* r) const {
    Vec6<T> xn;
    for (int k = 0; k < 6; ++k) xn(k) = next[k];
    Whitened(xn, AugmentT(prev, q, chained, yaw_dr_rad), WU, r);
    return true;
  }
};

struct RegistrationCost {
  sim::PoseVec z;
  Eigen::MatrixXd WU;
  template <class T>
  bool operator()(const T* xi, const T* xn, T* r) const {
    Vec6<T> zv;
    for (int k = 0; k < 6; ++k) zv(k) = T(z(k));
    Whitened(zv, TailToTailT(xi, xn), WU, r);
    return true;
  }
};

// the registration with the roll bias b: z = ⊖(x_i ⊕ B) ⊕ (x_n ⊕ B) = B⁻¹ ∘ (⊖x_i ⊕ x_n) ∘ B, B = roll b
struct BiasedRegistrationCost {
  sim::PoseVec z;
  Eigen::MatrixXd WU;
  template <class T>
  bool operator()(const T* xi, const T* xn, const T* b, T* r) const {
    using std::asin, std::atan2;
    const Vec6<T> q = TailToTailT(xi, xn);
    const Mat3<T> B = Rot(b[0], T(0), T(0));
    const Eigen::Matrix<T, 3, 1> t = B.transpose() * q.template head<3>();
    const Mat3<T> R = B.transpose() * Rot(q(3), q(4), q(5)) * B;
    Vec6<T> h, zv;
    h << t, atan2(R(2, 1), R(2, 2)), -asin(R(2, 0)), atan2(R(1, 0), R(0, 0));
    for (int k = 0; k < 6; ++k) zv(k) = T(z(k));
    Whitened(zv, h, WU, r);
    return true;
  }
};

struct BiasPriorCost {
  double sigma_rad = 1.0;
  template <class T>
  bool operator()(const T* b, T* r) const {
    r[0] = b[0] / T(sigma_rad);
    return true;
  }
};

// U with the roll row appended unless roll is already in its row space
Eigen::MatrixXd WithRollRow(const Eigen::MatrixXd& U) {
  Eigen::RowVectorXd roll = Eigen::RowVectorXd::Zero(6);
  roll(3) = 1.0;
  const Eigen::VectorXd coeff = U.transpose().colPivHouseholderQr().solve(roll.transpose());
  if ((U.transpose() * coeff - roll.transpose()).norm() < 1e-9) return U;
  Eigen::MatrixXd out(U.rows() + 1, 6);
  out << U, roll;
  return out;
}

// W = L⁻¹ with L Lᵀ = C (C = U R Uᵀ), returned as W·U
Eigen::MatrixXd WhitenRows(const Eigen::MatrixXd& C, const Eigen::MatrixXd& U) {
  // a tiny floor keeps exact constraints (a zero initial x–y variance) factorisable: 1e-6 m or rad
  const Eigen::MatrixXd Cs = 0.5 * (C + C.transpose()) + 1e-12 * Eigen::MatrixXd::Identity(C.rows(), C.cols());
  const Eigen::LLT<Eigen::MatrixXd> llt(Cs);
  SEATWIN_DEMAND(llt.info() == Eigen::Success);
  return llt.matrixL().solve(U);
}

}  // namespace

std::size_t PoseGraph::AddNode(const sim::PoseVec& x0) {
  x0_.push_back(x0);
  return x0_.size() - 1;
}

void PoseGraph::AddPrior(std::size_t i, const sim::Gaussian6& prior) {
  SEATWIN_DEMAND(i < nodes());
  Factor f;
  f.kind = 0;
  f.a = i;
  f.z = prior.mean;
  f.W = WhitenRows(prior.cov, Eigen::MatrixXd::Identity(6, 6));
  factors_.push_back(std::move(f));
}

void PoseGraph::AddAugmentation(std::size_t prev, std::size_t n, const sim::Gaussian6& q, bool chained,
                                double yaw_dr_prev_rad) {
  SEATWIN_DEMAND(prev != n && prev < nodes() && n < nodes());
  // the covariance of x_n given x_prev: J_q P_q J_qᵀ (J_q at the initial value of x_prev)
  sim::Matrix6d Jx, Jq;
  if (chained) {
    AugmentPoseChainedHeading(x0_[prev], yaw_dr_prev_rad, q.mean, &Jx, &Jq);
  } else {
    AugmentPose(x0_[prev], q.mean, &Jx, &Jq);
  }
  Factor f;
  f.kind = 1;
  f.a = prev;
  f.b = n;
  f.z = q.mean;
  f.chained = chained;
  f.yaw_dr_rad = yaw_dr_prev_rad;
  f.W = WhitenRows(Jq * q.cov * Jq.transpose(), Eigen::MatrixXd::Identity(6, 6));
  factors_.push_back(std::move(f));
}

void PoseGraph::AddRegistration(std::size_t i, std::size_t n, const sim::PoseVec& z, const sim::Matrix6d& R,
                                const Eigen::MatrixXd& U) {
  SEATWIN_DEMAND(i != n && i < nodes() && n < nodes() && U.cols() == 6 && U.rows() >= 1 && U.rows() <= 6);
  Factor f;
  f.kind = 2;
  f.a = i;
  f.b = n;
  f.z = z;
  f.U = U;
  f.R = R;
  f.W = WhitenRows(U * R * U.transpose(), U);
  factors_.push_back(std::move(f));
}

void PoseGraph::AddResidualBlocks(ceres::Problem* problem_ptr, std::vector<sim::PoseVec>* x_ptr, double* b,
                                  const PoseGraphConfig& config) const {
  ceres::Problem& problem = *problem_ptr;
  std::vector<sim::PoseVec>& x = *x_ptr;
  for (auto& xi : x) problem.AddParameterBlock(xi.data(), 6);
  if (config.estimate_roll_bias) {
    SEATWIN_DEMAND(config.roll_bias_sigma_rad > 0.0);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<BiasPriorCost, 1, 1>(new BiasPriorCost{config.roll_bias_sigma_rad}), nullptr,
        b);
  }
  for (const Factor& f : factors_) {
    const int d = static_cast<int>(f.W.rows());
    if (f.kind == 0) {
      auto* c = new ceres::AutoDiffCostFunction<PriorCost, ceres::DYNAMIC, 6>(new PriorCost{f.z, f.W}, d);
      problem.AddResidualBlock(c, nullptr, x[f.a].data());
    } else if (f.kind == 1) {
      auto* c = new ceres::AutoDiffCostFunction<AugmentationCost, ceres::DYNAMIC, 6, 6>(
          new AugmentationCost{f.z, f.chained, f.yaw_dr_rad, f.W}, d);
      problem.AddResidualBlock(c, nullptr, x[f.a].data(), x[f.b].data());
    } else if (!config.estimate_roll_bias) {
      auto* c = new ceres::AutoDiffCostFunction<RegistrationCost, ceres::DYNAMIC, 6, 6>(new RegistrationCost{f.z, f.W},
                                                                                        d);
      ceres::LossFunction* loss = config.huber_scale > 0.0 ? new ceres::HuberLoss(config.huber_scale) : nullptr;
      problem.AddResidualBlock(c, loss, x[f.a].data(), x[f.b].data());
    } else {
      const Eigen::MatrixXd U = WithRollRow(f.U);
      auto* c = new ceres::AutoDiffCostFunction<BiasedRegistrationCost, ceres::DYNAMIC, 6, 6, 1>(
          new BiasedRegistrationCost{f.z, WhitenRows(U * f.R * U.transpose(), U)}, static_cast<int>(U.rows()));
      ceres::LossFunction* loss = config.huber_scale > 0.0 ? new ceres::HuberLoss(config.huber_scale) : nullptr;
      problem.AddResidualBlock(c, loss, x[f.a].data(), x[f.b].data(), b);
    }
  }
}

PoseGraph::Result PoseGraph::Solve(const PoseGraphConfig& config) const {
  std::vector<sim::PoseVec> x = x0_;
  double b = 0.0;
  ceres::Problem problem;
  AddResidualBlocks(&problem, &x, &b, config);
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  if (x.size() > 60) opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = config.max_iterations;
  opt.num_threads = 1;
  opt.function_tolerance = 1e-12;
  opt.gradient_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  Result out;
  for (auto& xi : x)
    for (int k = 3; k < 6; ++k) xi(k) = sim::WrapAngle(xi(k));
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.report = summary.BriefReport();
  if (config.covariances) {
    ceres::Covariance::Options copt;
    copt.num_threads = 1;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (const auto& xi : x) blocks.emplace_back(xi.data(), xi.data());
    if (config.estimate_roll_bias) blocks.emplace_back(&b, &b);
    if (cov.Compute(blocks, &problem)) {
      if (config.estimate_roll_bias) {
        double var = 0.0;
        cov.GetCovarianceBlock(&b, &b, &var);
        out.roll_bias_sigma_rad = std::sqrt(std::max(var, 0.0));
      }
      for (const auto& xi : x) {
        sim::Matrix6d C;
        cov.GetCovarianceBlock(xi.data(), xi.data(), C.data());
        out.covariances.push_back(0.5 * (C + C.transpose()) + considered_);
      }
    }
  }
  out.roll_bias_rad = b;
  out.poses = std::move(x);
  return out;
}

PoseGraph PoseGraphOf(const PoseSlam& slam, bool with_gated) {
  PoseGraph g;
  for (std::size_t i = 0; i < slam.size(); ++i) g.AddNode(slam.dr_pose(i));
  if (slam.size() == 0) return g;
  g.AddPrior(0, slam.first_prior());
  g.SetConsideredCovariance(slam.considered_covariance());
  for (std::size_t n = 1; n < slam.size(); ++n) {
    const PoseSlam::Augmentation& a = slam.augmentation(n);
    g.AddAugmentation(n - 1, n, a.q, a.chained, a.yaw_dr_prev_rad);
  }
  for (const RegistrationRecord& r : slam.registrations())
    if (r.accepted || (with_gated && r.outcome == RegistrationOutcome::kGated))
      g.AddRegistration(r.ref_indices[0], r.new_index, r.result.q, r.R, r.U);
  return g;
}

}  // namespace seatwin::slam

namespace seatwin::slam {

Submap RolledSubmap(const Submap& s, double b_rad, const Eigen::Vector3d& p_BS_B) {
  SEATWIN_DEMAND(s.point_ping.size() == s.points.size());
  Submap out = s;
  const Eigen::Matrix3d Rb = sim::RotationFromRpy(b_rad, 0.0, 0.0);
  // the points are q_j ⊕ p_B in the W-aligned frame I_a (slam/submap.h), then turned into I by R_mpᵀ
  const Eigen::Matrix3d R_mp = sim::RotationFromRpy(s.X_WI.mean(3), s.X_WI.mean(4), s.X_WI.mean(5));
  for (std::size_t k = 0; k < out.points.size(); ++k) {
    // ping j's beams turned by b about the body x axis through the sensor: p_B' = p_S + Rx(b)(p_B − p_S)
    const sim::PoseVec& q = s.Q[s.point_ping[k]].mean;
    const Eigen::Matrix3d R = R_mp.transpose() * sim::RotationFromRpy(q(3), q(4), q(5));  // B at ping j in I
    const Eigen::Vector3d t = R_mp.transpose() * q.head<3>();
    const Eigen::Vector3d p_B = R.transpose() * (s.points.points[k] - t);
    out.points.points[k] = R * (p_BS_B + Rb * (p_B - p_BS_B)) + t;
    const Eigen::Matrix3d M = R * Rb * R.transpose();
    out.points.covariances[k] = M * s.points.covariances[k] * M.transpose();
  }
  return out;
}

RollBiasAlternation SolveRollBiasAlternating(const PoseSlam& first, const std::vector<Submap>& submaps,
                                             const PoseSlamConfig& slam_config, const PoseGraphConfig& graph,
                                             const RollBiasAlternationConfig& config) {
  SEATWIN_DEMAND(graph.estimate_roll_bias && first.size() == submaps.size());
  RollBiasAlternation out;
  out.result = PoseGraphOf(first, /*with_gated=*/true).Solve(graph);
  out.registrations = first.registrations();
  for (std::size_t i = 0; i < first.size(); ++i) out.ekf_covariances.push_back(first.covariance(i));
  double b_rad = out.result.roll_bias_rad;  // b̂_1
  out.roll_bias_steps_rad.push_back(b_rad);
  for (int k = 0; k < config.max_rounds && std::abs(out.result.roll_bias_rad) >= config.roll_bias_tolerance_rad; ++k) {
    // re-register with the clouds turned back by b̂_k, then solve for the residual δ_k
    PoseSlam slam(slam_config);
    for (const Submap& s : submaps) slam.AddSubmap(RolledSubmap(s, b_rad, config.p_BS_B_m));
    out.result = PoseGraphOf(slam).Solve(graph);
    b_rad += out.result.roll_bias_rad;
    out.roll_bias_steps_rad.push_back(b_rad);
    out.registrations = slam.registrations();
    out.ekf_covariances.clear();
    for (std::size_t i = 0; i < slam.size(); ++i) out.ekf_covariances.push_back(slam.covariance(i));
  }
  out.result.roll_bias_rad = b_rad;
  return out;
}

}  // namespace seatwin::slam
