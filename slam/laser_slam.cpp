#include "slam/laser_slam.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <map>
#include <sstream>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

using Eigen::MatrixXd;
using sim::Matrix6d;
using sim::PoseVec;
using sim::Vector6d;

Matrix6d Sym(const Matrix6d& A) { return 0.5 * (A + A.transpose()); }

Matrix6d Diag(double a, double b, double c, double d, double e, double f) {
  Vector6d v;
  v << a, b, c, d, e, f;
  return v.asDiagonal();
}

Matrix6d DiagSigma(double sigma_m, double sigma_rad) {
  return Diag(sigma_m, sigma_m, sigma_m, sigma_rad, sigma_rad, sigma_rad).cwiseAbs2();
}

// Eq (8)–(14): the vehicle pose q_k at each step relative to the central step mp (in the W-aligned frame at
// mp), chained from the centre outward (the recursion of slam/submap.cpp)
std::vector<sim::Gaussian6> StepPoses(const std::vector<PingDisplacement>& D, std::size_t mp) {
  const std::size_t n = D.size();
  std::vector<sim::Gaussian6> Q(n, sim::Gaussian6{Vector6d::Zero(), Matrix6d::Zero()});
  const Matrix6d J1 = Diag(1, 1, 0, 0, 0, 0), J3 = Diag(0, 0, -1, 0, 0, 0);
  const Matrix6d J4 = Diag(0, 0, 1, 1, 1, 1), J5 = Diag(-1, -1, 0, 0, 0, 0);
  const Vector6d& omp = D[mp].o;
  const Matrix6d& Pmp = D[mp].P_o;
  Q[mp].mean << 0, 0, 0, omp(3), omp(4), omp(5);
  Q[mp].cov = Diag(0, 0, 0, 1, 1, 1) * Pmp * Diag(0, 0, 0, 1, 1, 1);
  for (std::size_t k = mp + 1; k < n; ++k) {
    const Vector6d& o = D[k].o;
    Q[k].mean << Q[k - 1].mean(0) + o(0), Q[k - 1].mean(1) + o(1), o(2) - omp(2), o(3), o(4), o(5);
    Q[k].cov = J1 * Q[k - 1].cov * J1.transpose() + D[k].P_o + J3 * Pmp * J3.transpose();
  }
  for (std::size_t k = mp; k-- > 0;) {
    const Vector6d& o = D[k].o;
    const Vector6d& o1 = D[k + 1].o;
    Q[k].mean << Q[k + 1].mean(0) - o1(0), Q[k + 1].mean(1) - o1(1), o(2) - omp(2), o(3), o(4), o(5);
    Q[k].cov = J1 * Q[k + 1].cov * J1.transpose() + J5 * D[k + 1].P_o * J5.transpose() + J3 * Pmp * J3.transpose() +
               J4 * D[k].P_o * J4.transpose();
  }
  for (auto& q : Q) q.cov = Sym(q.cov);
  return Q;
}

// the submap's frames from the flattened steps: O, times, mp (the central step in time), X_WI, Q
Submap HoldFrames(const std::vector<PingDisplacement>& D, std::uint64_t id) {
  Submap s;
  s.id = id;
  s.closed_by = SubmapClose::kFlush;
  s.mp = D.size() / 2;
  s.X_WI = {D[s.mp].X_WB, D[s.mp].P_X_WB};
  for (std::size_t k = 0; k < D.size(); ++k) {
    s.O.push_back({D[k].o, D[k].P_o});
    s.ping_t_ns.push_back(D[k].t_ns);
    s.ping_index.push_back(D[k].ping_index);
    if (k > 0) s.size_m += D[k].o.head<2>().norm();
  }
  s.Q = StepPoses(D, s.mp);
  return s;
}

// pICP ended inside a small box: each of its last `window` steps moved less than step_m and step_rad (the
// association set chattering between configurations a few mm apart rather than walking away)
bool ChatteredInPlace(const RegistrationResult& r, int window, double step_m, double step_rad) {
  if (window <= 0 || static_cast<int>(r.step_m.size()) < window) return false;
  for (std::size_t k = r.step_m.size() - static_cast<std::size_t>(window); k < r.step_m.size(); ++k)
    if (!(r.step_m[k] < step_m && r.step_rad[k] < step_rad)) return false;
  return true;
}

}  // namespace

bool PicpSettled(const RegistrationResult& r, const LaserSlamConfig& c) {
  if (r.termination == PicpTermination::kTooFewAssociations) return false;
  const bool at_limit = r.termination == PicpTermination::kMaxIterations ||
                        (r.termination == PicpTermination::kDegenerate && r.iterations >= c.slam.picp.max_iterations);
  return !at_limit || ChatteredInPlace(r, c.settle_window, c.settle_step_m, c.settle_step_rad);
}

Submap WithVelocityBias(const Submap& submap, sim::TimeNs t_prev_centre_ns, double sigma_mps) {
  SEATWIN_DEMAND(!submap.O.empty() && submap.mp < submap.ping_t_ns.size());
  Submap out = submap;
  const double T_s = 1e-9 * static_cast<double>(submap.ping_t_ns[submap.mp] - t_prev_centre_ns);
  SEATWIN_DEMAND(T_s >= 0.0);
  out.O[0].cov.topLeftCorner<2, 2>() += Eigen::Matrix2d::Identity() * (sigma_mps * T_s) * (sigma_mps * T_s);
  return out;
}

sim::Matrix6d VelocityBiasCorrelation(const std::vector<sim::TimeNs>& t_centre_ns, std::size_t i, std::size_t n,
                                      double sigma_mps) {
  SEATWIN_DEMAND(i <= n && n < t_centre_ns.size());
  double sum_s = 0.0, sum_sq_s2 = 0.0;
  for (std::size_t k = i + 1; k <= n; ++k) {
    const double T_s = 1e-9 * static_cast<double>(t_centre_ns[k] - t_centre_ns[k - 1]);
    SEATWIN_DEMAND(T_s >= 0.0);
    sum_s += T_s;
    sum_sq_s2 += T_s * T_s;
  }
  Matrix6d P = Matrix6d::Zero();
  P.topLeftCorner<2, 2>() = Eigen::Matrix2d::Identity() * sigma_mps * sigma_mps * (sum_s * sum_s - sum_sq_s2);
  return P;
}

double RotationNis(const sim::Gaussian6& q0, const RegistrationResult& r, double floor_rad) {
  const Eigen::Vector3d nu = sim::PoseDifference(r.q, q0.mean).tail<3>();
  const Eigen::Matrix3d S = q0.cov.bottomRightCorner<3, 3>() + r.covariance.bottomRightCorner<3, 3>() +
                            Eigen::Matrix3d::Identity() * (floor_rad * floor_rad);
  return nu.dot(Eigen::Matrix3d(0.5 * (S + S.transpose())).ldlt().solve(nu));
}

PicpConfig LaserPicpConfig() {
  PicpConfig c;
  c.plane_points = 16;
  c.centroid_residual = false;
  // noisy local normals give a lone pipe's unobservable directions (along and about its axis) a spurious
  // 7-9e-4 of the largest eigenvalue against >= 0.1 for its observable ones; the structure's weakest direction
  // (along its main pipes) lies at 1.6e-3-1.6e-2, so some structure registrations leave it at the prior
  // (laser_slam_test)
  c.degeneracy_ratio = 0.003;
  return c;
}

std::string LaserSlamConfig::Validate() const {
  std::ostringstream err;
  if (const std::string e = slam.Validate(); !e.empty()) err << "slam: " << e;
  if (const std::string e = coarse.Validate(); !e.empty()) err << "coarse: " << e;
  if (!(coarse_gate_probability > 0.0 && coarse_gate_probability < 1.0))
    err << "coarse_gate_probability must be in (0, 1); ";
  if (!(coarse_sigma_m > 0.0) || !(coarse_sigma_rad > 0.0)) err << "coarse sigmas must be > 0; ";
  if (max_candidates < 1) err << "max_candidates must be >= 1; ";
  if (loop_candidates < 0 || loop_min_gap < 2) err << "need loop_candidates >= 0 and loop_min_gap >= 2; ";
  if (!(voxel_m >= 0.0)) err << "voxel_m must be >= 0; ";
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) err << "need 0 <= min_range_m < max_range_m; ";
  if (!(registration_floor_m >= 0.0) || !(registration_floor_rad >= 0.0)) err << "registration floors must be >= 0; ";
  if (settle_window < 0 || !(settle_step_m > 0.0) || !(settle_step_rad > 0.0))
    err << "need settle_window >= 0 and settle steps > 0; ";
  if (!(velocity_bias_sigma_mps >= 0.0)) err << "velocity_bias_sigma_mps must be >= 0; ";
  if (!(rotation_gate_probability >= 0.0 && rotation_gate_probability < 1.0) || !(rotation_gate_floor_rad >= 0.0))
    err << "need rotation_gate_probability in [0, 1) and rotation_gate_floor_rad >= 0; ";
  return err.str();
}

LaserSlamConfig LaserSlamConfig::Recommended() {
  LaserSlamConfig c;
  c.slam.subsample = true;
  c.slam.octree.max_leaf_m = 0.03;
  c.slam.octree.min_leaf_m = 0.0075;
  c.slam.octree.threshold_m = 0.005;
  c.slam.picp = LaserPicpConfig();
  c.slam.overlap_fraction = 0.30;
  c.slam.guess_sigma_floor_m = 0.02;
  c.slam.guess_sigma_floor_rad = 0.005;
  c.slam.update_roll_pitch = true;
  return c;
}

Submap FormLaserSubmap(const std::vector<LaserScan>& scans, const std::vector<std::vector<PingDisplacement>>& D,
                       std::uint64_t id) {
  SEATWIN_DEMAND(!scans.empty() && scans.size() == D.size());
  std::vector<PingDisplacement> all;
  std::vector<std::size_t> first_step;  // index in `all` of each scan's step 0
  for (std::size_t s = 0; s < scans.size(); ++s) {
    SEATWIN_DEMAND(D[s].size() == scans[s].step_t_ns.size() && !D[s].empty());
    first_step.push_back(all.size());
    all.insert(all.end(), D[s].begin(), D[s].end());
  }
  Submap sm = HoldFrames(all, id);
  const Eigen::Matrix3d R_mp = sim::RotationFromRpy(sm.X_WI.mean(3), sm.X_WI.mean(4), sm.X_WI.mean(5));
  std::vector<Eigen::Vector3d> p_W;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const LaserScan& sc = scans[s];
    SEATWIN_DEMAND(sc.point_step.size() == sc.points_S.size());
    const Eigen::Matrix3d R_BS = sim::RotationFromRpy(sc.X_BS(3), sc.X_BS(4), sc.X_BS(5));
    for (std::size_t i = 0; i < sc.points_S.size(); ++i) {
      SEATWIN_DEMAND(sc.point_step[i] < sc.step_t_ns.size());
      const std::size_t k = first_step[s] + sc.point_step[i];
      // the laser point in B, then q_k ⊕ p_B in the W-aligned frame at mp (Eq (17)–(18)), then into I
      const Eigen::Vector3d p_B = sim::CompoundPoint(sc.X_BS, sc.points_S.points[i]);
      const Eigen::Matrix3d P_B = R_BS * sc.points_S.covariances[i] * R_BS.transpose();
      sim::Matrix36d J1;
      Eigen::Matrix3d J2;
      const Eigen::Vector3d p_a = sim::CompoundPoint(sm.Q[k].mean, p_B, &J1, &J2);
      const Eigen::Matrix3d P_a = J1 * sm.Q[k].cov * J1.transpose() + J2 * P_B * J2.transpose();
      const Eigen::Matrix3d P_I = R_mp.transpose() * P_a * R_mp;
      sm.points.Add(R_mp.transpose() * p_a, 0.5 * (P_I + P_I.transpose()));
      sm.point_ping.push_back(static_cast<std::uint32_t>(k));
      p_W.push_back(sim::CompoundPoint(sm.X_WI.mean, sm.points.points.back()));
    }
  }
  sm.B = ComputeBoundary(p_W);
  return sm;
}

LaserSlam::LaserSlam(const LaserSlamConfig& config)
    : config_(config), slam_([&] {
        SEATWIN_DEMAND(config.Validate().empty());
        PoseSlamConfig c = config.slam;
        c.min_index_gap = INT_MAX;                      // PoseSlam's own matching off: the registrations are made here
        if (config.voxel_m > 0.0) c.subsample = false;  // AddHold's voxel means replace the octree
        return c;
      }()) {}

LaserScan RangeGated(const LaserScan& scan, double min_range_m, double max_range_m, double sigma_floor_m) {
  LaserScan out = scan;
  out.points_S = PointCloud{};
  out.point_step.clear();
  for (std::size_t i = 0; i < scan.points_S.size(); ++i) {
    const double r = scan.points_S.points[i].norm();
    if (r < min_range_m || r > max_range_m) continue;
    out.points_S.Add(scan.points_S.points[i],
                     scan.points_S.covariances[i] + Eigen::Matrix3d::Identity() * (sigma_floor_m * sigma_floor_m));
    out.point_step.push_back(scan.point_step[i]);
  }
  return out;
}

Submap VoxelMeans(const Submap& submap, double voxel_m, double sigma_floor_m) {
  SEATWIN_DEMAND(voxel_m > 0.0 && submap.point_ping.size() == submap.points.size());
  std::map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>> cells;
  for (std::size_t i = 0; i < submap.points.size(); ++i) {
    const Eigen::Vector3d& p = submap.points.points[i];
    cells[{static_cast<std::int64_t>(std::floor(p.x() / voxel_m)),
           static_cast<std::int64_t>(std::floor(p.y() / voxel_m)),
           static_cast<std::int64_t>(std::floor(p.z() / voxel_m))}]
        .push_back(static_cast<std::uint32_t>(i));
  }
  Submap out = submap;
  out.points = PointCloud{};
  out.point_ping.clear();
  out.points.Reserve(cells.size());
  for (const auto& [cell, idx] : cells) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    for (const std::uint32_t i : idx) p += submap.points.points[i], P += submap.points.covariances[i];
    const double n = static_cast<double>(idx.size());
    out.points.Add(p / n, P / (n * n) + Eigen::Matrix3d::Identity() * (sigma_floor_m * sigma_floor_m));
    out.point_ping.push_back(submap.point_ping[idx[idx.size() / 2]]);
  }
  return out;
}

std::size_t LaserSlam::AddHold(const std::vector<LaserScan>& scans,
                               const std::vector<std::vector<PingDisplacement>>& D) {
  const Eigen::Vector3d viewpoint_I = scans.front().X_BS.head<3>();
  const bool means = config_.voxel_m > 0.0;  // the floor once per mean, not per raw point
  std::vector<LaserScan> gated;
  for (const LaserScan& s : scans)
    gated.push_back(RangeGated(s, config_.min_range_m, config_.max_range_m, means ? 0.0 : config_.point_sigma_floor_m));
  Submap sm = FormLaserSubmap(gated, D, static_cast<std::uint64_t>(size()));
  if (means) sm = VoxelMeans(sm, config_.voxel_m, config_.point_sigma_floor_m);
  return AddSubmap(sm, viewpoint_I);
}

std::size_t LaserSlam::AddSubmap(const Submap& submap, const Eigen::Vector3d& viewpoint_I) {
  const sim::TimeNs t_centre_ns = submap.ping_t_ns.at(submap.mp);
  if (config_.velocity_bias_sigma_mps > 0.0 && !t_centre_ns_.empty())
    slam_.AddSubmap(WithVelocityBias(submap, t_centre_ns_.back(), config_.velocity_bias_sigma_mps));
  else
    slam_.AddSubmap(submap);  // augmentation only (Eq (39)–(48))
  t_centre_ns_.push_back(t_centre_ns);
  B_.push_back(submap.B);
  viewpoint_.push_back(viewpoint_I);
  const std::size_t n = size() - 1;
  std::vector<double> overlap;
  std::size_t newest = 0;
  const std::vector<std::size_t> cand = Candidates(n, &overlap, &newest);
  for (std::size_t c = 0; c < cand.size(); ++c) records_.push_back(RegisterPair(cand[c], n, overlap[c], c >= newest));
  return cand.size();
}

std::vector<std::size_t> LaserSlam::Candidates(std::size_t n, std::vector<double>* overlap, std::size_t* newest) const {
  // earlier submaps whose boundaries, moved to the current estimates, overlap n's; newest first
  const BoundaryVolume Bn = MoveBoundary(B_[n], slam_.dr_pose(n), slam_.pose(n));
  std::vector<double> f(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    f[i] = BoundaryOverlapFraction(MoveBoundary(B_[i], slam_.dr_pose(i), slam_.pose(i)), Bn,
                                   config_.slam.overlap_min_thickness_m);
  std::vector<std::size_t> out;
  overlap->clear();
  for (std::size_t i = n; i-- > 0 && static_cast<int>(out.size()) < config_.max_candidates;)
    if (f[i] > config_.slam.overlap_fraction) out.push_back(i);
  *newest = out.size();
  // loop closures: the older submaps not yet chosen, largest overlap first (ties: the older one)
  std::vector<std::size_t> loop;
  for (std::size_t i = 0; i + static_cast<std::size_t>(config_.loop_min_gap) <= n; ++i)
    if (f[i] > config_.slam.overlap_fraction && std::find(out.begin(), out.end(), i) == out.end()) loop.push_back(i);
  std::stable_sort(loop.begin(), loop.end(), [&](std::size_t a, std::size_t b) { return f[a] > f[b]; });
  if (loop.size() > static_cast<std::size_t>(config_.loop_candidates)) loop.resize(config_.loop_candidates);
  out.insert(out.end(), loop.begin(), loop.end());
  for (std::size_t i : out) overlap->push_back(f[i]);
  return out;
}

LaserRegistrationRecord LaserSlam::RegisterPair(std::size_t i, std::size_t n, double overlap, bool loop) {
  LaserRegistrationRecord rec;
  rec.ref_index = i;
  rec.new_index = n;
  rec.overlap_fraction = overlap;
  rec.loop_closure = loop;
  MatrixXd H;
  rec.q0.mean = RelativeMeasurement(slam_.state(), i, n, &H);  // Eq (49)–(51)
  rec.q0.cov = Sym(H * slam_.state_covariance() * H.transpose());
  const PointCloud& ref = slam_.cloud(i);
  const PointCloud& nc = slam_.cloud(n);
  const PoseSlamConfig& sc = config_.slam;
  if (static_cast<int>(ref.size()) < sc.min_points || static_cast<int>(nc.size()) < sc.min_points) {
    rec.outcome = RegistrationOutcome::kTooFewPoints;
    rec.reason = "too few points";
    return rec;
  }
  // the coarse stage, kept when it agrees with the navigation
  const Matrix6d P_c = DiagSigma(config_.coarse_sigma_m, config_.coarse_sigma_rad);
  if (config_.use_coarse) {
    rec.coarse = CoarseRegister(ref.points, viewpoint_[i], nc.points, viewpoint_[n], config_.coarse);
    if (rec.coarse.success) {
      const Vector6d nu = sim::PoseDifference(rec.coarse.q, rec.q0.mean);
      rec.coarse_nis = nu.dot(Matrix6d(rec.q0.cov + P_c).ldlt().solve(nu));
      rec.coarse_used = rec.coarse_nis < ChiSquareQuantile(config_.coarse_gate_probability, 6);
    }
  }
  const Matrix6d floor = DiagSigma(sc.guess_sigma_floor_m, sc.guess_sigma_floor_rad) + Matrix6d::Identity() * 1e-12;
  const sim::Gaussian6 nav_guess{rec.q0.mean, rec.q0.cov + floor};
  rec.result = rec.coarse_used ? slam::Register(ref, nc, sim::Gaussian6{rec.coarse.q, P_c + floor}, sc.picp)
                               : slam::Register(ref, nc, nav_guess, sc.picp);
  if (rec.coarse_used && rec.result.termination == PicpTermination::kDegenerate) {
    rec.rerun_from_navigation = true;  // the unobservable directions at the navigation prior, not at q_c
    rec.result = slam::Register(ref, nc, nav_guess, sc.picp);
  }
  Fuse(i, n, &rec);
  return rec;
}

void LaserSlam::Fuse(std::size_t i, std::size_t n, LaserRegistrationRecord* rec) {
  const RegistrationResult& r = rec->result;
  const PoseSlamConfig& sc = config_.slam;
  if (!PicpSettled(r, config_)) {
    rec->outcome = RegistrationOutcome::kNotConverged;
    rec->reason = r.message;
    return;
  }
  rec->rotation_nis = RotationNis(rec->q0, r, config_.rotation_gate_floor_rad);
  if (config_.rotation_gate_probability > 0.0 &&
      !(rec->rotation_nis < ChiSquareQuantile(config_.rotation_gate_probability, 3))) {
    rec->outcome = RegistrationOutcome::kGated;
    rec->reason = "rotation gated: " + std::to_string(rec->rotation_nis) + " against the navigation; " + r.message;
    return;
  }
  const int deg = r.termination == PicpTermination::kDegenerate ? r.degenerate_directions : 0;
  if (deg > 0 && sc.degenerate_policy == DegeneratePolicy::kSkip) {
    rec->outcome = RegistrationOutcome::kDegenerateSkipped;
    rec->reason = r.message;
    return;
  }
  rec->U = deg >= 6 ? MatrixXd(0, 6) : ConstrainedRows(r, deg, sc);
  if (rec->U.rows() == 0) {
    rec->outcome = RegistrationOutcome::kNoConstraint;
    rec->reason = "no constrained direction; " + r.message;
    return;
  }
  rec->dof = static_cast<int>(rec->U.rows());
  rec->R = Sym(sc.registration_covariance_scale * r.covariance +
               DiagSigma(config_.registration_floor_m, config_.registration_floor_rad));
  if (config_.velocity_bias_sigma_mps > 0.0 && n > i + 1)  // the bias's drift the state does not correlate
    rec->R += VelocityBiasCorrelation(t_centre_ns_, i, n, config_.velocity_bias_sigma_mps);
  bool ok = false;
  rec->nis = slam_.ApplyRelativeMeasurement(i, n, r.q, rec->R, rec->U, &ok);
  rec->accepted = ok;
  rec->outcome = ok ? RegistrationOutcome::kAccepted : RegistrationOutcome::kGated;
  std::ostringstream msg;
  msg << (ok ? "accepted" : "gated") << ": NIS " << rec->nis << " (" << rec->dof << " dof; coarse "
      << (rec->coarse_used ? "used" : "not used") << "); " << r.message;
  rec->reason = msg.str();
}

}  // namespace seatwin::slam
