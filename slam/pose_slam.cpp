#include "slam/pose_slam.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using sim::Matrix6d;
using sim::PoseVec;
using sim::Vector6d;

Index Off(std::size_t i) { return 6 * static_cast<Index>(i); }

// ln Γ(a), through lgamma_r: std::lgamma writes the global signgam, a data race when two threads call it
// (the SLAM thread and the laser's sensing: found by TSan, tests/fuzz/tsan_full.sh, docs/reliability.md)
double LogGamma(double a) {
  int sign = 0;
  return ::lgamma_r(a, &sign);
}

// regularised lower incomplete gamma P(a, x)
double LowerGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  if (x < a + 1.0) {
    // series
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-16 * std::abs(sum)) break;
    }
    return sum * std::exp(-x + a * std::log(x) - LogGamma(a));
  }
  // continued fraction for Q (Lentz)
  double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(-x + a * std::log(x) - LogGamma(a)) * h;
}

// n q_{n+1} from two o_k sequences (eq. (39)–(44))
sim::Gaussian6 Relative(const std::vector<sim::Gaussian6>& O_prev, std::size_t mp_prev,
                        const std::vector<sim::Gaussian6>& O_next, std::size_t mp_next) {
  SEATWIN_DEMAND(!O_prev.empty() && !O_next.empty() && mp_prev < O_prev.size() && mp_next < O_next.size());
  sim::Gaussian6 q{Vector6d::Zero(), Matrix6d::Zero()};
  const auto f1 = [&](const sim::Gaussian6& o) {
    q.mean.head<2>() += o.mean.head<2>();
    q.cov.topLeftCorner<2, 2>() += o.cov.topLeftCorner<2, 2>();
  };
  // eq. (42): from the centre of S_n to its last ping
  for (std::size_t k = mp_prev + 1; k < O_prev.size(); ++k) f1(O_prev[k]);
  // eq. (43): from the last ping of S_n to the centre of S_{n+1}, plus its absolute z and attitude
  for (std::size_t k = 0; k <= mp_next; ++k) f1(O_next[k]);
  q.mean.tail<4>() = O_next[mp_next].mean.tail<4>();
  q.cov.bottomRightCorner<4, 4>() = O_next[mp_next].cov.bottomRightCorner<4, 4>();
  return q;
}

Matrix6d Sym(const Matrix6d& A) { return 0.5 * (A + A.transpose()); }

// the association gate's guess: P_q0 widened by the configured floor (positive definite)
sim::Gaussian6 GateGuess(const sim::Gaussian6& q0, const PoseSlamConfig& cfg) {
  Vector6d floor;
  floor << Eigen::Vector3d::Constant(cfg.guess_sigma_floor_m), Eigen::Vector3d::Constant(cfg.guess_sigma_floor_rad);
  return {q0.mean, q0.cov + Matrix6d(floor.cwiseAbs2().asDiagonal()) + Matrix6d::Identity() * 1e-12};
}

}  // namespace

sim::PoseVec BlendedCorrectedPose(const sim::PoseVec& X_WB_dr, const sim::PoseVec& X_WIa_dr, const sim::PoseVec& X_WIa,
                                  const sim::PoseVec& X_WIb_dr, const sim::PoseVec& X_WIb, double alpha) {
  SEATWIN_DEMAND(alpha >= 0.0 && alpha <= 1.0);
  const sim::PoseVec Pa = sim::Compound(X_WIa, sim::TailToTail(X_WIa_dr, X_WB_dr));
  const sim::PoseVec Pb = sim::Compound(X_WIb, sim::TailToTail(X_WIb_dr, X_WB_dr));
  const Eigen::Vector3d p = (1.0 - alpha) * Pa.head<3>() + alpha * Pb.head<3>();
  return sim::FromPositionQuaternion(p, sim::ToQuaternion(Pa).slerp(alpha, sim::ToQuaternion(Pb)));
}

sim::PoseVec CorrectedPoseAt(const SubmapCorrections& c, std::size_t i, sim::TimeNs t_ns, const sim::PoseVec& X_WB_dr,
                             bool blend) {
  SEATWIN_DEMAND(i < c.X_WI.size() && c.X_WI_dr.size() == c.X_WI.size() && c.t_centre_ns.size() == c.X_WI.size());
  const auto& T = c.t_centre_ns;
  std::size_t a = i, b = i;  // the submaps whose centres bracket t
  if (t_ns < T[i] && i > 0) a = i - 1;
  if (t_ns >= T[i] && i + 1 < T.size()) b = i + 1;
  if (!blend || a == b || T[b] <= T[a]) return sim::Compound(c.X_WI[i], sim::TailToTail(c.X_WI_dr[i], X_WB_dr));
  const double alpha = std::clamp(static_cast<double>(t_ns - T[a]) / static_cast<double>(T[b] - T[a]), 0.0, 1.0);
  return BlendedCorrectedPose(X_WB_dr, c.X_WI_dr[a], c.X_WI[a], c.X_WI_dr[b], c.X_WI[b], alpha);
}

// (pose_slam.h) all six rows, or without the deg largest-variance directions of T P_q̂ T (T scales rotations by L); with
// update_roll_pitch false, x, y, z and yaw only, without the directions of their marginal whose scaled variance exceeds
// pICP's degeneracy threshold (λ_min of the full scaled covariance / degeneracy_ratio)
MatrixXd ConstrainedRows(const RegistrationResult& r, int deg, const PoseSlamConfig& cfg) {
  Vector6d t;
  t << 1, 1, 1, r.lever_m, r.lever_m, r.lever_m;
  if (cfg.update_roll_pitch) {
    if (deg == 0) return MatrixXd::Identity(6, 6);
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(Sym(t.asDiagonal() * r.covariance * t.asDiagonal()));
    return es.eigenvectors().leftCols(6 - deg).transpose() * t.asDiagonal();  // eigenvalues ascending
  }
  Eigen::Matrix<double, 4, 6> S = Eigen::Matrix<double, 4, 6>::Zero();
  S(0, 0) = S(1, 1) = S(2, 2) = S(3, 5) = 1.0;
  const Eigen::Vector4d t4(1, 1, 1, r.lever_m);
  const Eigen::Matrix4d Cs4 = t4.asDiagonal() * S * r.covariance * S.transpose() * t4.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es4(0.5 * (Cs4 + Cs4.transpose()));
  int keep = 4;
  if (deg > 0) {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(Sym(t.asDiagonal() * r.covariance * t.asDiagonal()));
    const double tau = es.eigenvalues()(0) / cfg.picp.degeneracy_ratio;
    keep = 0;
    while (keep < 4 && es4.eigenvalues()(keep) <= tau) ++keep;  // ascending
  }
  return es4.eigenvectors().leftCols(keep).transpose() * t4.asDiagonal() * S;
}

namespace {

// the registration's measurement noise: pICP's covariance scaled, plus with navigation_floor the clouds'
// shared navigation errors N_ref + J N_new Jᵀ, J = ∂(q̂ ⊕ x)/∂x at 0
Matrix6d RegistrationNoise(const RegistrationResult& r, const Matrix6d& N_ref, const Matrix6d& N_new,
                           const PoseSlamConfig& cfg) {
  Matrix6d R = cfg.registration_covariance_scale * r.covariance;
  if (cfg.navigation_floor) {
    Matrix6d J1, J2;
    sim::Compound(r.q, PoseVec::Zero(), &J1, &J2);
    R += N_ref + J2 * N_new * J2.transpose();
  }
  return Sym(R);
}

}  // namespace

std::string PoseSlamConfig::Validate() const {
  std::ostringstream err;
  if (!(overlap_fraction > 0.0 && overlap_fraction <= 1.0)) err << "overlap_fraction must be in (0, 1]; ";
  if (!(overlap_min_thickness_m > 0.0)) err << "overlap_min_thickness_m must be > 0; ";
  if (min_index_gap < 1) err << "min_index_gap must be >= 1; ";
  if (max_merge < 1) err << "max_merge must be >= 1; ";
  if (!(guess_sigma_floor_m >= 0.0) || !(guess_sigma_floor_rad >= 0.0)) err << "guess sigma floors must be >= 0; ";
  if (min_points < 1) err << "min_points must be >= 1; ";
  if (!(gate_probability > 0.0 && gate_probability < 1.0)) err << "gate_probability must be in (0, 1); ";
  if (!(augmentation_noise_scale >= 1.0)) err << "augmentation_noise_scale must be >= 1; ";
  if (!(registration_covariance_scale >= 1.0)) err << "registration_covariance_scale must be >= 1; ";
  if (!(drift_sigma_fraction >= 0.0)) err << "drift_sigma_fraction must be >= 0; ";
  if (!(heading_random_walk_rad_per_sqrt_s >= 0.0)) err << "heading_random_walk_rad_per_sqrt_s must be >= 0; ";
  if (!(attitude_bias_sigma_rad.array() >= 0.0).all()) err << "attitude_bias_sigma_rad must be >= 0; ";
  if (max_registrations_per_submap < 0) err << "max_registrations_per_submap must be >= 0; ";
  if (subsample) {
    if (const std::string e = octree.Validate(); !e.empty()) err << "octree: " << e;
  }
  if (const std::string e = picp.Validate(); !e.empty()) err << "picp: " << e;
  return err.str();
}

PoseSlamConfig PoseSlamConfig::Recommended25D() {
  PoseSlamConfig c;
  c.subsample = true;
  c.octree.max_leaf_m = 1.0;
  c.guess_sigma_floor_m = 0.2;
  c.augmentation_noise_scale = 10.0;
  c.registration_covariance_scale = 100.0;
  c.update_roll_pitch = false;  // the AHRS's roll and pitch beat pICP's on bathymetry (see the header)
  return c;
}

PoseSlamConfig PoseSlamConfig::RecommendedPanTilt() {
  PoseSlamConfig c = Recommended25D();
  c.octree.max_leaf_m = 1.5;
  c.overlap_fraction = 0.30;
  c.update_roll_pitch = true;  // walls and sweeps constrain roll and pitch (harbour: better with them)
  return c;
}

const char* ToString(RegistrationOutcome o) {
  switch (o) {
    case RegistrationOutcome::kAccepted: return "accepted";
    case RegistrationOutcome::kTooFewPoints: return "too_few_points";
    case RegistrationOutcome::kNotConverged: return "not_converged";
    case RegistrationOutcome::kDegenerateSkipped: return "degenerate_skipped";
    case RegistrationOutcome::kNoConstraint: return "no_constraint";
    case RegistrationOutcome::kGated: return "gated";
  }
  return "unknown";
}

double ChiSquareQuantile(double p, int dof) {
  SEATWIN_DEMAND(p > 0.0 && p < 1.0 && dof >= 1);
  const double a = 0.5 * dof;
  double lo = 0.0, hi = std::max(10.0, 4.0 * dof);
  while (LowerGammaP(a, 0.5 * hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double m = 0.5 * (lo + hi);
    (LowerGammaP(a, 0.5 * m) < p ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

sim::Gaussian6 RelativeFromDisplacements(const Submap& prev, const Submap& next) {
  return Relative(prev.O, prev.mp, next.O, next.mp);
}

PoseVec AugmentPose(const PoseVec& x, const Vector6d& q, Matrix6d* J_x, Matrix6d* J_q) {
  PoseVec y = q;
  y(0) += x(0);
  y(1) += x(1);
  for (int k = 3; k < 6; ++k) y(k) = sim::WrapAngle(y(k));
  if (J_x != nullptr) {
    J_x->setZero();
    (*J_x)(0, 0) = (*J_x)(1, 1) = 1.0;
  }
  if (J_q != nullptr) J_q->setIdentity();
  return y;
}

PoseVec AugmentPoseChainedHeading(const PoseVec& x, double yaw_dr_rad, const Vector6d& q, Matrix6d* J_x,
                                  Matrix6d* J_q) {
  const double delta = sim::WrapAngle(x(5) - yaw_dr_rad);
  const double c = std::cos(delta), sn = std::sin(delta);
  const Eigen::Vector2d d = q.head<2>();
  PoseVec y = q;
  y(0) = x(0) + c * d.x() - sn * d.y();
  y(1) = x(1) + sn * d.x() + c * d.y();
  y(5) = sim::WrapAngle(q(5) + delta);
  for (int k = 3; k < 5; ++k) y(k) = sim::WrapAngle(y(k));
  if (J_x != nullptr) {
    J_x->setZero();
    (*J_x)(0, 0) = (*J_x)(1, 1) = (*J_x)(5, 5) = 1.0;
    (*J_x)(0, 5) = -sn * d.x() - c * d.y();
    (*J_x)(1, 5) = c * d.x() - sn * d.y();
  }
  if (J_q != nullptr) {
    J_q->setIdentity();
    (*J_q)(0, 0) = c, (*J_q)(0, 1) = -sn, (*J_q)(1, 0) = sn, (*J_q)(1, 1) = c;
  }
  return y;
}

PoseVec RelativeMeasurement(const VectorXd& x, std::size_t i, std::size_t n, MatrixXd* H) {
  Matrix6d Ja, Jc;
  const PoseVec h = sim::TailToTail(x.segment<6>(Off(i)), x.segment<6>(Off(n)), &Ja, &Jc);
  if (H != nullptr) {
    *H = MatrixXd::Zero(6, x.size());
    H->block<6, 6>(0, Off(i)) = Ja;
    H->block<6, 6>(0, Off(n)) = Jc;
  }
  return h;
}

PoseSlam::PoseSlam(const PoseSlamConfig& config) : config_(config) { SEATWIN_DEMAND(config_.Validate().empty()); }

std::vector<PoseVec> PoseSlam::poses() const {
  std::vector<PoseVec> out;
  for (std::size_t i = 0; i < size(); ++i) out.push_back(pose(i));
  return out;
}

Matrix6d PoseSlam::considered_covariance() const {
  Matrix6d C = Matrix6d::Zero();
  C(3, 3) = config_.attitude_bias_sigma_rad.x() * config_.attitude_bias_sigma_rad.x();
  C(4, 4) = config_.attitude_bias_sigma_rad.y() * config_.attitude_bias_sigma_rad.y();
  return C;
}

Matrix6d PoseSlam::covariance(std::size_t i) const { return P_.block<6, 6>(Off(i), Off(i)) + considered_covariance(); }

void PoseSlam::Augment(const Submap& s) {
  Stored st;
  st.id = s.id;
  st.X_WI_dr = s.X_WI.mean;
  st.t_center_ns = s.ping_t_ns.empty() ? 0 : s.ping_t_ns[s.mp];
  if (config_.navigation_floor) {
    st.N = SubmapNavigationCovariance(s);
    // the frame's own absolute z, roll, pitch errors at the central ping, which its cloud does not share
    // (the central ping's own filter errors, P_o at mp: a constant AHRS bias is common to the cloud and
    // its frame and is not among them, slam/dr_ekf.h)
    if (config_.frame_anchor && !s.O.empty()) st.N.block<3, 3>(2, 2) += s.O[s.mp].cov.block<3, 3>(2, 2);
  }
  st.O = s.O;
  st.mp = s.mp;
  st.B = s.B;
  st.cloud = config_.subsample ? OctreeSubsample(s.points, config_.octree) : s.points;
  const Index n = x_.size();
  if (submaps_.empty()) {
    // the first submap: its DR pose and covariance
    x_ = s.X_WI.mean;
    P_ = Sym(s.X_WI.cov);
    // roll and pitch without the DR's AHRS-bias term (slam/dr_ekf.h): that bias is common to every submap
    // and enters covariance(i) as a considered parameter (attitude_bias_sigma_rad), not the state
    if (!s.O.empty()) P_(3, 3) = s.O[s.mp].cov(3, 3), P_(4, 4) = s.O[s.mp].cov(4, 4);
    first_prior_ = {s.X_WI.mean, Sym(s.X_WI.cov)};
  } else {
    // eq. (45)–(46): x_{n+1} = x_n ⊞ n q_{n+1}
    const Stored& prev = submaps_.back();
    sim::Gaussian6 q = Relative(prev.O, prev.mp, st.O, st.mp);
    if (config_.augmentation_mean == AugmentationMean::kDrPoses) {
      q.mean.head<2>() = st.X_WI_dr.head<2>() - prev.X_WI_dr.head<2>();
      q.mean.tail<4>() = st.X_WI_dr.tail<4>();
    }
    q.cov.topLeftCorner<2, 2>() *= config_.augmentation_noise_scale;
    const double sd = config_.drift_sigma_fraction * q.mean.head<2>().norm();
    q.cov.topLeftCorner<2, 2>() += Eigen::Matrix2d::Identity() * sd * sd;
    Matrix6d Jx, Jq;
    PoseVec xn;
    if (config_.heading_random_walk_rad_per_sqrt_s > 0.0) {
      // chained heading: the step turned by S_n's heading correction, the heading random walk added
      xn = AugmentPoseChainedHeading(x_.tail<6>(), prev.X_WI_dr(5), q.mean, &Jx, &Jq);
      const double dt_s = 1e-9 * static_cast<double>(std::max<sim::TimeNs>(0, st.t_center_ns - prev.t_center_ns));
      const double rw = config_.heading_random_walk_rad_per_sqrt_s;
      q.cov(5, 5) += rw * rw * dt_s;
      st.aug.chained = true;
    } else {
      xn = AugmentPose(x_.tail<6>(), q.mean, &Jx, &Jq);
    }
    st.aug.q = q;
    st.aug.yaw_dr_prev_rad = prev.X_WI_dr(5);
    VectorXd x(n + 6);
    x << x_, xn;
    MatrixXd P = MatrixXd::Zero(n + 6, n + 6);
    P.topLeftCorner(n, n) = P_;
    const MatrixXd cross = Jx * P_.bottomRows(6);  // 6 × n: cov(x_{n+1}, x)
    P.bottomLeftCorner(6, n) = cross;
    P.topRightCorner(n, 6) = cross.transpose();
    P.bottomRightCorner<6, 6>() = Sym(Jx * P_.bottomRightCorner<6, 6>() * Jx.transpose() + Jq * q.cov * Jq.transpose());
    x_ = std::move(x);
    P_ = std::move(P);
  }
  submaps_.push_back(std::move(st));
}

std::vector<std::vector<std::size_t>> PoseSlam::Candidates(std::size_t n, std::vector<double>* overlap) const {
  // overlapping earlier submaps, B moved to the current estimates
  const BoundaryVolume Bn = MoveBoundary(submaps_[n].B, submaps_[n].X_WI_dr, pose(n));
  std::vector<std::size_t> hit;
  std::vector<double> frac;
  for (std::size_t i = 0; i + static_cast<std::size_t>(config_.min_index_gap) <= n; ++i) {
    const BoundaryVolume Bi = MoveBoundary(submaps_[i].B, submaps_[i].X_WI_dr, pose(i));
    const double f = BoundaryOverlapFraction(Bi, Bn, config_.overlap_min_thickness_m);
    if (f > config_.overlap_fraction) {
      hit.push_back(i);
      frac.push_back(f);
    }
  }
  // runs of consecutive indices, at most max_merge long
  std::vector<std::vector<std::size_t>> groups;
  overlap->clear();
  for (std::size_t k = 0; k < hit.size(); ++k) {
    const bool extend = config_.merge_consecutive && !groups.empty() && hit[k] == groups.back().back() + 1 &&
                        static_cast<int>(groups.back().size()) < config_.max_merge;
    if (extend) {
      groups.back().push_back(hit[k]);
      overlap->back() = std::max(overlap->back(), frac[k]);
    } else {
      groups.push_back({hit[k]});
      overlap->push_back(frac[k]);
    }
  }
  return groups;
}

PointCloud PoseSlam::MergedCloud(const std::vector<std::size_t>& group) const {
  PointCloud out = submaps_[group[0]].cloud;
  for (std::size_t k = 1; k < group.size(); ++k) {
    // members placed in I of the earliest with the current tail-to-tail mean
    const PoseVec q = sim::TailToTail(pose(group[0]), pose(group[k]));
    const Eigen::Matrix3d R = sim::RotationFromRpy(q(3), q(4), q(5));
    const PointCloud& c = submaps_[group[k]].cloud;
    for (std::size_t j = 0; j < c.size(); ++j)
      out.Add(sim::CompoundPoint(q, c.points[j]), R * c.covariances[j] * R.transpose());
  }
  return out;
}

double PoseSlam::ApplyRelativeMeasurement(std::size_t i, std::size_t n, const PoseVec& z, const Matrix6d& R,
                                          const MatrixXd& U, bool* accepted, double* direction_nis) {
  SEATWIN_DEMAND(i != n && i < size() && n < size() && U.cols() == 6 && U.rows() >= 1 && U.rows() <= 6);
  MatrixXd H6;
  const PoseVec h = RelativeMeasurement(x_, i, n, &H6);
  // innovation in the constrained rows
  const VectorXd nu = U * sim::PoseDifference(z, h);
  const MatrixXd H = U * H6;
  const MatrixXd Rm = U * R * U.transpose();
  MatrixXd S = H * P_ * H.transpose() + Rm;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LDLT<MatrixXd> ldlt(S);
  const double nis = nu.dot(ldlt.solve(nu));
  const double gate = ChiSquareQuantile(config_.gate_probability, static_cast<int>(U.rows()));
  *accepted = std::isfinite(nis) && nis < gate;
  if (config_.direction_gate) {
    // each eigendirection of S against χ²_1 (see the header)
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(S);
    const VectorXd w = es.eigenvectors().transpose() * nu;
    const double worst = (w.array().square() / es.eigenvalues().array().max(1e-300)).maxCoeff();
    if (direction_nis != nullptr) *direction_nis = worst;
    *accepted = *accepted && worst < ChiSquareQuantile(config_.gate_probability, 1);
  }
  if (!*accepted) return nis;
  // ekf update, joseph form
  const MatrixXd PHt = P_ * H.transpose();
  const MatrixXd K = ldlt.solve(PHt.transpose()).transpose();
  x_ += K * nu;
  for (std::size_t j = 0; j < size(); ++j)
    for (int k = 3; k < 6; ++k) x_(Off(j) + k) = sim::WrapAngle(x_(Off(j) + k));
  const MatrixXd IKH = MatrixXd::Identity(x_.size(), x_.size()) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * Rm * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return nis;
}

RegistrationRecord PoseSlam::RegisterAndUpdate(std::size_t n, const std::vector<std::size_t>& group, double overlap,
                                               std::optional<NewCloudCentroids>* centroids) {
  RegistrationRecord rec;
  rec.new_index = n;
  rec.new_id = submaps_[n].id;
  rec.ref_indices = group;
  for (std::size_t g : group) rec.ref_ids.push_back(submaps_[g].id);
  rec.overlap_fraction = overlap;
  const std::size_t i = group[0];
  // eq. (49)–(51): tail-to-tail guess from the current state
  MatrixXd H;
  rec.q0.mean = RelativeMeasurement(x_, i, n, &H);
  rec.q0.cov = Sym(H * P_ * H.transpose());
  const PointCloud ref = MergedCloud(group);
  const PointCloud& nc = submaps_[n].cloud;
  if (static_cast<int>(ref.size()) < config_.min_points || static_cast<int>(nc.size()) < config_.min_points) {
    rec.outcome = RegistrationOutcome::kTooFewPoints;
    rec.reason = "too few points (" + std::to_string(ref.size()) + " ref, " + std::to_string(nc.size()) + " new)";
    return rec;
  }
  const sim::Gaussian6 q0 = GateGuess(rec.q0, config_);
  // the new cloud's centroids depend on it alone: once for all the groups it is registered with
  if (config_.picp.centroid_residual && !centroids->has_value())
    centroids->emplace(ComputeNewCloudCentroids(nc, config_.picp.plane_points));
  rec.result = config_.picp.centroid_residual ? Register(ref, nc, **centroids, q0, config_.picp)
                                              : Register(ref, nc, q0, config_.picp);
  const RegistrationResult& r = rec.result;
  const bool settled = r.iterations < config_.picp.max_iterations;
  if (r.termination == PicpTermination::kTooFewAssociations || r.termination == PicpTermination::kMaxIterations ||
      (r.termination == PicpTermination::kDegenerate && !settled)) {
    rec.outcome = RegistrationOutcome::kNotConverged;
    rec.reason = r.message;
    return rec;
  }
  const int deg = r.termination == PicpTermination::kDegenerate ? r.degenerate_directions : 0;
  if (deg > 0 && config_.degenerate_policy == DegeneratePolicy::kSkip) {
    rec.outcome = RegistrationOutcome::kDegenerateSkipped;
    rec.reason = r.message;
    return rec;
  }
  if (deg >= 6) {
    rec.outcome = RegistrationOutcome::kNoConstraint;
    rec.reason = r.message;
    return rec;
  }
  const MatrixXd U = ConstrainedRows(r, deg, config_);
  if (U.rows() == 0) {
    rec.outcome = RegistrationOutcome::kNoConstraint;
    rec.reason = "no constrained direction among x, y, z, yaw; " + r.message;
    return rec;
  }
  rec.dof = static_cast<int>(U.rows());
  rec.U = U;
  rec.gate = ChiSquareQuantile(config_.gate_probability, rec.dof);
  bool ok = false;
  const Matrix6d R = RegistrationNoise(r, submaps_[i].N, submaps_[n].N, config_);
  rec.R = R;
  rec.nis = ApplyRelativeMeasurement(i, n, r.q, R, U, &ok, &rec.direction_nis);
  rec.accepted = ok;
  rec.outcome = ok ? RegistrationOutcome::kAccepted : RegistrationOutcome::kGated;
  std::ostringstream msg;
  msg << (ok ? "accepted" : "gated") << ": NIS " << rec.nis << " vs " << rec.gate << " (" << rec.dof << " dof); "
      << r.message;
  rec.reason = msg.str();
  return rec;
}

std::size_t PoseSlam::AddSubmap(const Submap& submap) {
  // 1 prediction/augmentation
  Augment(submap);
  const std::size_t n = size() - 1;
  // 2 overlapping (merged) patches, 3 registration and update for each
  std::vector<double> overlap;
  const std::vector<std::vector<std::size_t>> groups = Candidates(n, &overlap);
  std::size_t added = 0;
  std::optional<NewCloudCentroids> centroids;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (config_.max_registrations_per_submap > 0 && static_cast<int>(added) >= config_.max_registrations_per_submap)
      break;
    records_.push_back(RegisterAndUpdate(n, groups[g], overlap[g], &centroids));
    ++added;
  }
  return added;
}

}  // namespace seatwin::slam
