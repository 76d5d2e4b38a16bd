#include "slam/submap.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <optional>

#include "test_utils/numeric_jacobian.h"
#include "tests/slam/slam_fixtures.h"

namespace seatwin::slam {
namespace {

using test::Seabed;

// a straight line at constant heading with a little roll and pitch, noise-free sensors
test::Survey Line(const Seabed& seabed, double x0, double y0, double heading, double length_m, SubmapConfig sub = {}) {
  sim::Vector6d nu;
  nu << 1.0, 0, 0, 0, 0, 0;
  const auto truth = test::IntegrateTruth(sim::MakePose(x0, y0, 10.0, 0.04, -0.03, heading), test::ConstantTwist(nu),
                                          length_m, 0.01);
  test::SurveySpec spec;
  spec.mbes.X_BS = sim::MakePose(0.3, 0.0, 0.5, 0.0, 0.0, 0.0);
  spec.submap = sub;
  return test::RunSurvey(truth, seabed, spec);
}

SubmapConfig OneSubmap() {
  SubmapConfig c;
  c.min_size_m = c.max_size_m = 1e6;
  return c;
}

TEST(Submap, PolarJacobianMatchesNumeric) {
  Eigen::Matrix<double, 3, 2> J;
  PolarToCartesian(12.0, 0.4, &J);
  const auto f = [](const Eigen::Vector2d& d) { return PolarToCartesian(d(0), d(1), nullptr); };
  EXPECT_TRUE(J.isApprox(seatwin::test::NumericJacobian<3, 2>(f, Eigen::Vector2d(12.0, 0.4)), 1e-7));
}

TEST(Submap, QCovarianceGrowsFromTheCentre) {
  // hand-made S_temp: 9 pings 1 m apart, every o_k with P_o = diag(σ²)
  std::vector<PingDisplacement> D(9);
  std::vector<sim::MbesPing> M(9);
  const double sx = 0.1, sz = 0.05;
  for (int k = 0; k < 9; ++k) {
    D[k].ping_index = M[k].ping_index = k;
    D[k].o << 1.0, 0.0, 10.0, 0, 0, 0;
    D[k].P_o = (sim::Vector6d() << sx * sx, sx * sx, sz * sz, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
    D[k].X_WB << k, 0, 10, 0, 0, 0;
  }
  const Submap s = FormSubmap(D, M, SubmapConfig{}, 0);
  ASSERT_EQ(s.mp, 4u);
  for (int k = 0; k < 9; ++k) {
    const int dk = std::abs(k - 4);
    EXPECT_NEAR(s.Q[k].mean(0), k - 4.0, 1e-12);
    EXPECT_NEAR(s.Q[k].cov(0, 0), dk * sx * sx, 1e-12) << k;
    EXPECT_NEAR(s.Q[k].cov(2, 2), dk == 0 ? 0.0 : 2 * sz * sz, 1e-12) << k;
    EXPECT_NEAR(s.Q[k].cov(5, 5), 1e-6, 1e-15);
  }
}

TEST(Submap, NadirPointCovarianceIsTheRangeVariance) {
  std::vector<PingDisplacement> D(1);
  D[0].X_WB << 0, 0, 10, 0, 0, 0.7;
  D[0].o << 0, 0, 10, 0, 0, 0.7;
  sim::MbesPing p;
  p.beam_angle_rad = {0.0f};
  p.range_m = {20.0f};
  p.valid = {1};
  p.intensity_db = {0.0f};
  p.sigma_range_m = {0.05f};
  p.sigma_angle_rad = {0.01f};
  const Submap s = FormSubmap(D, {p}, SubmapConfig{}, 0);
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_NEAR(s.points.points[0].z(), 20.0, 1e-6);
  EXPECT_NEAR(s.points.covariances[0](2, 2), 0.05 * 0.05, 1e-9);
  // across-track (y in I): r·σ_β
  EXPECT_NEAR(s.points.covariances[0](1, 1), std::pow(20.0 * 0.01, 2), 1e-6);
}

TEST(Submap, TailToTailGuessMapsReciprocalLinesBelowOneMillimetre) {
  const Seabed seabed = test::RoughSeabed(30.0);
  const test::Survey a = Line(seabed, -20, 0, 0.0, 40.0, OneSubmap());
  const test::Survey b = Line(seabed, 20, 4, M_PI, 40.0, OneSubmap());
  ASSERT_EQ(a.submaps.size(), 1u);
  ASSERT_EQ(b.submaps.size(), 1u);
  const Submap& A = a.submaps[0];
  const Submap& B = b.submaps[0];
  // the guess of Eq (49) from the states
  const sim::PoseVec q0 = sim::TailToTail(A.X_WI.mean, B.X_WI.mean);
  double worst = 0.0, literal = 0.0;
  const Eigen::Matrix3d R_B = sim::RotationFromRpy(B.X_WI.mean(3), B.X_WI.mean(4), B.X_WI.mean(5));
  for (const Eigen::Vector3d& p : B.points.points) {
    const Eigen::Vector3d p_W = sim::CompoundPoint(A.X_WI.mean, sim::CompoundPoint(q0, p));
    worst = std::max(worst, std::abs(seabed.depth(p_W.x(), p_W.y()) - p_W.z()));
    // the literal reading: clouds W-aligned (p_Ia = R_mp·p_I) but poses with the vehicle attitude
    const Eigen::Vector3d p_lit = sim::CompoundPoint(A.X_WI.mean, sim::CompoundPoint(q0, R_B * p));
    literal += (p_lit - p_W).norm() / B.points.size();
  }
  std::cout << "[report] frame convention: worst residual " << worst * 1e3 << " mm; literal reading mean offset "
            << literal << " m\n";
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(literal, 1.0);
  EXPECT_GT(B.points.size(), 4000u);
}

TEST(Submap, FlatSeabedClosesAtMaxSize) {
  SubmapConfig c;
  c.min_size_m = 10;
  c.max_size_m = 25;
  const test::Survey s = Line(test::FlatSeabed(30.0), 0, 0, 0.3, 60.0, c);
  ASSERT_GE(s.submaps.size(), 2u);
  EXPECT_EQ(s.submaps[0].closed_by, SubmapClose::kMaxSize);
  EXPECT_NEAR(s.submaps[0].size_m, 25.0, 0.6);
  // the boundary contains every point and its depth interval is the seabed's
  EXPECT_NEAR(s.submaps[0].B.z_min_m, 30.0, 1e-3);
  EXPECT_NEAR(s.submaps[0].B.z_max_m, 30.0, 1e-3);
  EXPECT_GT(s.submaps[0].B.Area(), 25.0 * 30.0);
  EXPECT_LT(NormalOccupancy(s.submaps[0].points.points, c), c.normal_occupancy_fraction);
}

TEST(Submap, RoughSeabedClosesOnNormalOccupancy) {
  SubmapConfig c;
  c.min_size_m = 10;
  c.max_size_m = 70;
  const test::Survey s = Line(test::RoughSeabed(30.0), -20, 0, 0.0, 70.0, c);
  ASSERT_GE(s.submaps.size(), 1u);
  std::cout << "[report] occupancy " << NormalOccupancy(s.submaps[0].points.points, c) << " size "
            << s.submaps[0].size_m << "\n";
  EXPECT_EQ(s.submaps[0].closed_by, SubmapClose::kNormalOccupancy);
  EXPECT_GE(s.submaps[0].size_m, 10.0);
  EXPECT_LT(s.submaps[0].size_m, 70.0);
}

TEST(Submap, EachSweepIsASubmap) {
  SubmapConfig c;
  c.close_on_sweep = true;
  SubmapBuilder b(c);
  int closed = 0;
  for (int k = 0; k < 10; ++k) {
    sim::MbesPing p;
    p.ping_index = k;
    p.sweep_index = k / 4;
    PingDisplacement d;
    d.ping_index = k;
    if (auto s = b.Add(p, d)) {
      EXPECT_EQ(s->O.size(), 4u);
      EXPECT_EQ(s->closed_by, SubmapClose::kSweepCompleted);
      ++closed;
    }
  }
  EXPECT_EQ(closed, 2);
  EXPECT_EQ(b.pending_pings(), 2u);
  EXPECT_TRUE(b.Flush().has_value());
  EXPECT_FALSE(b.Flush().has_value());
}

TEST(Boundary, OverlapOfShiftedSquares) {
  std::vector<Eigen::Vector3d> a, b;
  for (double x : {0.0, 10.0})
    for (double y : {0.0, 10.0}) {
      a.emplace_back(x, y, 20.0);
      b.emplace_back(x + 5.0, y, 20.0);
    }
  a.emplace_back(5, 5, 21);  // interior point, and depth span 1 m
  b.emplace_back(10, 5, 21);
  const BoundaryVolume A = ComputeBoundary(a), B = ComputeBoundary(b);
  EXPECT_EQ(A.polygon_xy_W.size(), 4u);
  EXPECT_NEAR(A.Area(), 100.0, 1e-9);
  EXPECT_NEAR(BoundaryOverlapFraction(A, B), 0.5, 1e-9);
  // moving B by its own pose change
  const BoundaryVolume M = MoveBoundary(A, sim::MakePose(5, 5, 0, 0, 0, 0), sim::MakePose(5, 5, 0, 0, 0, M_PI / 2));
  EXPECT_NEAR(BoundaryOverlapFraction(A, M), 1.0, 1e-9);
  const BoundaryVolume far = MoveBoundary(A, sim::PoseVec::Zero(), sim::MakePose(50, 0, 0, 0, 0, 0));
  EXPECT_EQ(BoundaryOverlapFraction(A, far), 0.0);
}

// a hand-made submap: pings along x at y = ±w, their points centred on the origin of I
Submap PingRows(const Eigen::Matrix3d& P_pos, double grow_per_ping, double tilt = 0.1) {
  Submap s;
  s.X_WI.mean = sim::MakePose(0, 0, 0, 0, 0, 0.3);
  const int pings = 11;
  for (int k = 0; k < pings; ++k) {
    sim::Gaussian6 q{sim::Vector6d::Zero(), sim::Matrix6d::Zero()};
    q.cov.topLeftCorner<3, 3>() = P_pos * (1.0 + grow_per_ping * std::abs(k - pings / 2));
    s.Q.push_back(q);
    for (double y : {-10.0, -3.0, 4.0, 9.0}) {
      s.points.Add(Eigen::Vector3d(k - pings / 2, y + 0.5, 10.0 + tilt * y), Eigen::Matrix3d::Identity() * 1e-4);
      s.point_ping.push_back(static_cast<std::uint32_t>(k));
    }
  }
  return s;
}

TEST(Submap, NavigationCovarianceOfEqualShiftsIsTheirCovariance) {
  // equal shift covariances P: the translation block is P (rotated into I)
  Eigen::Matrix3d P;
  P << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.0025;
  Submap s = PingRows(P, 0.0);
  // centre the cloud on I's origin so that the translation block is δt' itself
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : s.points.points) c += p;
  c /= static_cast<double>(s.points.size());
  for (auto& p : s.points.points) p -= c;
  const sim::Matrix6d C = SubmapNavigationCovariance(s);
  const Eigen::Matrix3d R = sim::RotationFromRpy(0, 0, 0.3);
  const Eigen::Matrix3d expected = R.transpose() * P * R;
  EXPECT_LT((C.topLeftCorner(3, 3) - expected).norm(), 1e-9) << C;
  // isotropic σ² on a level cloud (yaw decoupled from roll and pitch): the closed form in the header
  const double sig2 = 0.01;
  const Submap iso = PingRows(Eigen::Matrix3d::Identity() * sig2, 0.0, 0.0);
  double sum_r2 = 0.0, sum_nk2_rk2 = 0.0, N = 0.0, sum_n2 = 0.0;
  Eigen::Vector3d ci = Eigen::Vector3d::Zero();
  for (const auto& p : iso.points.points) ci += p;
  ci /= static_cast<double>(iso.points.size());
  std::vector<Eigen::Vector3d> ping_sum(iso.Q.size(), Eigen::Vector3d::Zero());
  std::vector<double> nk(iso.Q.size(), 0.0);
  for (std::size_t i = 0; i < iso.points.size(); ++i) {
    const Eigen::Vector3d d = iso.points.points[i] - ci;
    sum_r2 += d.head<2>().squaredNorm();
    ping_sum[iso.point_ping[i]] += d;
    nk[iso.point_ping[i]] += 1.0;
    N += 1.0;
  }
  for (std::size_t k = 0; k < nk.size(); ++k)
    sum_nk2_rk2 += ping_sum[k].head<2>().squaredNorm(), sum_n2 += nk[k] * nk[k];
  const double yaw_var = sig2 * (N * N / sum_n2) * sum_nk2_rk2 / (sum_r2 * sum_r2);
  EXPECT_NEAR(SubmapNavigationCovariance(iso)(5, 5), yaw_var, 1e-6 * yaw_var);
  // shifts growing away from the centre (a random walk) give a larger covariance
  const sim::Matrix6d G = SubmapNavigationCovariance(PingRows(P, 0.5));
  EXPECT_GT(G(0, 0), C(0, 0));
  EXPECT_GT(G(5, 5), SubmapNavigationCovariance(PingRows(P, 0.0))(5, 5));
  // nothing to offset without navigation errors
  EXPECT_EQ(SubmapNavigationCovariance(PingRows(Eigen::Matrix3d::Zero(), 0.0)), sim::Matrix6d::Zero());
}

// ---------------------------------------------------------------------------------------------------------
// Differential tests: the submap forming as it was before the per-ping hoisting, sin/cos cache and bucket
// sort (seatwin 584c578), kept verbatim as the reference; the optimised code must match it bit for bit.
namespace legacy {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using sim::Matrix6d;
using sim::Vector6d;

Matrix3d Skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Matrix6d Diag(double a, double b, double c, double d, double e, double f) {
  Vector6d v;
  v << a, b, c, d, e, f;
  return v.asDiagonal();
}

std::size_t CentralIndex(const std::vector<PingDisplacement>& D) {
  double total = 0.0;
  for (std::size_t k = 1; k < D.size(); ++k) total += D[k].o.head<2>().norm();
  double acc = 0.0;
  for (std::size_t k = 1; k < D.size(); ++k) {
    acc += D[k].o.head<2>().norm();
    if (acc >= 0.5 * total) return k;
  }
  return D.size() / 2;
}

std::vector<sim::Gaussian6> ComputeQ(const std::vector<PingDisplacement>& D, std::size_t mp) {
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
  for (auto& q : Q) q.cov = 0.5 * (q.cov + q.cov.transpose()).eval();
  return Q;
}

double Cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

BoundaryVolume ComputeBoundary(const std::vector<Vector3d>& p_W) {
  BoundaryVolume B;
  if (p_W.empty()) return B;
  std::vector<Vector2d> pts;
  pts.reserve(p_W.size());
  B.z_min_m = B.z_max_m = p_W.front().z();
  for (const auto& p : p_W) {
    pts.emplace_back(p.x(), p.y());
    B.z_min_m = std::min(B.z_min_m, p.z());
    B.z_max_m = std::max(B.z_max_m, p.z());
  }
  std::sort(pts.begin(), pts.end(),
            [](const Vector2d& a, const Vector2d& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) {
    B.polygon_xy_W = pts;
    return B;
  }
  std::vector<Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  B.polygon_xy_W = hull;
  return B;
}

Submap FormSubmap(const std::vector<PingDisplacement>& D, const std::vector<sim::MbesPing>& M, const SubmapConfig& cfg,
                  std::uint64_t id, SubmapClose closed_by) {
  Submap s;
  s.id = id;
  s.closed_by = closed_by;
  s.mp = CentralIndex(D);
  s.X_WI = {D[s.mp].X_WB, D[s.mp].P_X_WB};
  for (std::size_t k = 0; k < D.size(); ++k) {
    s.O.push_back({D[k].o, D[k].P_o});
    s.ping_t_ns.push_back(D[k].t_ns);
    s.ping_index.push_back(D[k].ping_index);
    if (k > 0) s.size_m += D[k].o.head<2>().norm();
  }
  s.Q = ComputeQ(D, s.mp);
  const Matrix3d R_mp = sim::RotationFromRpy(s.X_WI.mean(3), s.X_WI.mean(4), s.X_WI.mean(5));
  std::vector<Vector3d> p_W;
  for (std::size_t k = 0; k < M.size(); ++k) {
    const sim::MbesPing& ping = M[k];
    const Matrix3d R_BS = ping.q_BS.normalized().toRotationMatrix();
    for (std::size_t i = 0; i < ping.beam_count(); ++i) {
      if (!ping.valid[i] || ping.range_m[i] < cfg.min_range_m) continue;
      Eigen::Matrix<double, 3, 2> Jg;
      const Vector3d g = PolarToCartesian(ping.range_m[i], ping.beam_angle_rad[i], &Jg);
      const Eigen::Vector2d sig(ping.sigma_range_m[i], ping.sigma_angle_rad[i]);
      const Vector3d p_x = ping.p_BS_B + R_BS * g;
      Eigen::Matrix<double, 3, 6> Jr;
      Jr << Matrix3d::Identity(), -Skew(R_BS * g);
      const Matrix3d P_x = Jr * cfg.P_r * Jr.transpose() +
                           R_BS * Jg * sig.cwiseAbs2().asDiagonal() * Jg.transpose() * R_BS.transpose();
      sim::Matrix36d J1;
      Matrix3d J2;
      const Vector3d p_a = sim::CompoundPoint(s.Q[k].mean, p_x, &J1, &J2);
      const Matrix3d P_a = J1 * s.Q[k].cov * J1.transpose() + J2 * P_x * J2.transpose();
      const Vector3d p_I = R_mp.transpose() * p_a;
      Matrix3d P_I = R_mp.transpose() * P_a * R_mp;
      P_I = 0.5 * (P_I + P_I.transpose()).eval();
      s.points.Add(p_I, P_I);
      s.point_ping.push_back(static_cast<std::uint32_t>(k));
      p_W.push_back(sim::CompoundPoint(s.X_WI.mean, p_I));
    }
  }
  s.B = ComputeBoundary(p_W);
  return s;
}

// the builder's closing logic as it was (std::map of cells over one point array)
class Builder {
 public:
  explicit Builder(const SubmapConfig& c) : config_(c) {}
  std::optional<Submap> Add(const sim::MbesPing& ping, const PingDisplacement& d) {
    if (!D_.empty()) size_m_ += d.o.head<2>().norm();
    D_.push_back(d);
    M_.push_back(ping);
    AddOccupancyPoints();
    if (size_m_ >= config_.max_size_m) return Close(SubmapClose::kMaxSize);
    if (size_m_ >= config_.min_size_m && ++since_check_ >= config_.occupancy_check_every) {
      since_check_ = 0;
      std::vector<int> hist(1 + (config_.polar_bins - 1) * config_.azimuth_bins, 0);
      for (auto& [key, cell] : cells_) {
        if (cell.dirty) cell.bin = CellNormalBin(points_, cell.idx, config_), cell.dirty = false;
        if (cell.bin >= 0) ++hist[cell.bin];
      }
      int occupied = 0;
      for (int h : hist) occupied += h >= 2 ? 1 : 0;
      if (static_cast<double>(occupied) / static_cast<double>(hist.size()) >= config_.normal_occupancy_fraction)
        return Close(SubmapClose::kNormalOccupancy);
    }
    return std::nullopt;
  }
  std::optional<Submap> Flush() { return Close(SubmapClose::kFlush); }

 private:
  struct Cell {
    std::vector<int> idx;
    int bin = -1;
    bool dirty = false;
  };
  static int CellNormalBin(const std::vector<Vector3d>& p, const std::vector<int>& idx, const SubmapConfig& cfg) {
    if (idx.size() < 6) return -1;
    Vector3d mean = Vector3d::Zero();
    for (int i : idx) mean += p[i];
    mean /= static_cast<double>(idx.size());
    Matrix3d C = Matrix3d::Zero();
    for (int i : idx) C += (p[i] - mean) * (p[i] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Matrix3d> es(C);
    if (es.eigenvalues()(1) <= 1e-12) return -1;
    const Vector3d n = es.eigenvectors().col(0);
    const double ring = (M_PI / 4) / cfg.polar_bins;
    const double tilt = std::acos(std::min(1.0, std::abs(n.z())));
    const int pb = std::min(static_cast<int>(tilt / ring), cfg.polar_bins - 1);
    if (pb == 0) return 0;
    const Vector3d up = n.z() > 0 ? Vector3d(-n) : n;
    const double az = std::atan2(up.y(), up.x()) + M_PI;
    const int ab = std::min(static_cast<int>(az / (2 * M_PI) * cfg.azimuth_bins), cfg.azimuth_bins - 1);
    return 1 + (pb - 1) * cfg.azimuth_bins + ab;
  }
  std::optional<Submap> Close(SubmapClose why) {
    if (D_.empty()) return std::nullopt;
    Submap s = legacy::FormSubmap(D_, M_, config_, next_id_++, why);
    D_.clear();
    M_.clear();
    size_m_ = 0.0;
    since_check_ = 0;
    points_.clear();
    cells_.clear();
    return s;
  }
  void AddOccupancyPoints() {
    const std::size_t k = D_.size() - 1;
    const Vector6d& o = D_[k].o;
    if (k == 0) {
      q_ << 0, 0, 0, o(3), o(4), o(5);
    } else {
      q_ << q_(0) + o(0), q_(1) + o(1), o(2) - D_[0].o(2), o(3), o(4), o(5);
    }
    const sim::MbesPing& ping = M_[k];
    const Matrix3d R_BS = ping.q_BS.normalized().toRotationMatrix();
    const Matrix3d R = sim::RotationFromRpy(q_(3), q_(4), q_(5));
    for (std::size_t i = 0; i < ping.beam_count(); ++i) {
      if (!ping.valid[i] || ping.range_m[i] < config_.min_range_m) continue;
      const Vector3d g = PolarToCartesian(ping.range_m[i], ping.beam_angle_rad[i], nullptr);
      points_.push_back(R * (ping.p_BS_B + R_BS * g) + q_.head<3>());
      const Vector3d& p = points_.back();
      Cell& cell = cells_[{static_cast<long>(std::floor(p.x() / config_.normal_cell_m)),
                           static_cast<long>(std::floor(p.y() / config_.normal_cell_m))}];
      cell.idx.push_back(static_cast<int>(points_.size() - 1));
      cell.dirty = true;
    }
  }
  SubmapConfig config_;
  std::vector<PingDisplacement> D_;
  std::vector<sim::MbesPing> M_;
  double size_m_ = 0.0;
  std::uint64_t next_id_ = 0;
  int since_check_ = 0;
  Vector6d q_ = Vector6d::Zero();
  std::vector<Vector3d> points_;
  std::map<std::pair<long, long>, Cell> cells_;
};

}  // namespace legacy

template <class A, class B>
bool SameBits(const A& a, const B& b) {
  static_assert(sizeof(typename A::Scalar) == sizeof(typename B::Scalar));
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(typename A::Scalar) * a.size()) == 0;
}

// every field of two submaps, bit for bit
::testing::AssertionResult SameSubmap(const Submap& a, const Submap& b) {
  if (a.id != b.id || a.mp != b.mp || a.closed_by != b.closed_by || a.ping_t_ns != b.ping_t_ns ||
      a.ping_index != b.ping_index || a.point_ping != b.point_ping)
    return ::testing::AssertionFailure() << "ids, pings or point_ping differ";
  if (std::memcmp(&a.size_m, &b.size_m, sizeof(double)) != 0) return ::testing::AssertionFailure() << "size_m";
  if (!SameBits(a.X_WI.mean, b.X_WI.mean) || !SameBits(a.X_WI.cov, b.X_WI.cov))
    return ::testing::AssertionFailure() << "X_WI";
  if (a.O.size() != b.O.size() || a.Q.size() != b.Q.size()) return ::testing::AssertionFailure() << "O/Q sizes";
  for (std::size_t k = 0; k < a.Q.size(); ++k)
    if (!SameBits(a.Q[k].mean, b.Q[k].mean) || !SameBits(a.Q[k].cov, b.Q[k].cov) ||
        !SameBits(a.O[k].mean, b.O[k].mean) || !SameBits(a.O[k].cov, b.O[k].cov))
      return ::testing::AssertionFailure() << "O/Q at ping " << k;
  if (a.points.size() != b.points.size()) return ::testing::AssertionFailure() << "point counts";
  for (std::size_t i = 0; i < a.points.size(); ++i)
    if (!SameBits(a.points.points[i], b.points.points[i]) ||
        !SameBits(a.points.covariances[i], b.points.covariances[i]))
      return ::testing::AssertionFailure() << "point " << i;
  if (a.B.polygon_xy_W.size() != b.B.polygon_xy_W.size()) return ::testing::AssertionFailure() << "hull sizes";
  for (std::size_t i = 0; i < a.B.polygon_xy_W.size(); ++i)
    if (!SameBits(a.B.polygon_xy_W[i], b.B.polygon_xy_W[i])) return ::testing::AssertionFailure() << "hull " << i;
  if (std::memcmp(&a.B.z_min_m, &b.B.z_min_m, sizeof(double)) != 0 ||
      std::memcmp(&a.B.z_max_m, &b.B.z_max_m, sizeof(double)) != 0)
    return ::testing::AssertionFailure() << "depth interval";
  return ::testing::AssertionSuccess();
}

// S_temp of `pings` pings along a curved line over the rough seabed, with noisy DR-like displacements
struct STemp {
  std::vector<PingDisplacement> D;
  std::vector<sim::MbesPing> M;
};
STemp MakeSTemp(int pings, std::uint64_t seed, bool vary_angles) {
  STemp st;
  const Seabed seabed = test::RoughSeabed(25.0);
  test::MbesSpec mbes;
  mbes.X_BS = sim::MakePose(0.3, 0.05, 0.5, 0.01, -0.02, 0.03);
  sim::Rng rng(seed, sim::StreamId("submap-diff"), 0);
  sim::PoseVec X = sim::MakePose(-15, 3, 8, 0.02, -0.03, 0.4);
  for (int k = 0; k < pings; ++k) {
    PingDisplacement d;
    d.t_ns = sim::SecondsToNs(0.5 * k);
    d.ping_index = static_cast<std::uint64_t>(k);
    const sim::PoseVec X_prev = X;
    X(0) += 0.4 * std::cos(X(5));
    X(1) += 0.4 * std::sin(X(5));
    X(3) = 0.03 * std::sin(0.3 * k);
    X(4) = -0.02 + 0.01 * std::cos(0.2 * k);
    X(5) += 0.01;
    d.X_WB = X;
    d.o << X(0) - X_prev(0), X(1) - X_prev(1), X(2), X(3), X(4), X(5);
    Eigen::Matrix<double, 6, 6> A;
    for (int i = 0; i < 36; ++i) A.data()[i] = 1e-2 * rng.Normal();
    d.P_o = A * A.transpose() + sim::Matrix6d::Identity() * 1e-6;
    d.P_X_WB = d.P_o * (1.0 + k);
    st.D.push_back(d);
    if (vary_angles && k % 3 == 0) mbes.half_aperture_rad = 1.0 + 0.01 * k;
    sim::MbesPing p = test::SimulatePing(seabed, X, mbes, d.t_ns, d.ping_index, seed);
    if (k % 5 == 0) p.range_m[3] = 0.2f;  // below min_range_m
    st.M.push_back(p);
  }
  return st;
}

TEST(SubmapDifferential, FormSubmapEqualsTheReferenceBitForBit) {
  SubmapScratch scratch;  // reused across the cases, as the builder does
  for (int c = 0; c < 4; ++c) {
    const STemp st = MakeSTemp(40 + 7 * c, 11 + c, c % 2 == 1);
    SubmapConfig cfg;
    if (c >= 2) {  // a non-zero mount covariance takes the full J_r P_r J_rᵀ path
      for (int i = 0; i < 6; ++i) cfg.P_r(i, i) = 1e-4 * (i + 1);
      cfg.P_r(0, 4) = cfg.P_r(4, 0) = 2e-5;
    }
    const Submap ref = legacy::FormSubmap(st.D, st.M, cfg, 7, SubmapClose::kMaxSize);
    ASSERT_GT(ref.points.size(), 1000u);
    EXPECT_TRUE(SameSubmap(FormSubmap(st.D, st.M, cfg, 7, SubmapClose::kMaxSize, &scratch), ref)) << c;
    EXPECT_TRUE(SameSubmap(FormSubmap(st.D, st.M, cfg, 7, SubmapClose::kMaxSize), ref)) << c;
  }
}

TEST(SubmapDifferential, BoundaryEqualsTheReferenceOnAwkwardInputs) {
  sim::Rng rng(5, sim::StreamId("boundary-diff"), 0);
  for (int c = 0; c < 6; ++c) {
    std::vector<Eigen::Vector3d> p;
    const int n = c == 0 ? 10 : 3000;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d q(40.0 * rng.Uniform() - 20.0, 30.0 * rng.Uniform() - 15.0, 20.0 + rng.Normal());
      if (c == 2) q.x() = std::round(q.x());                         // many equal x: ties broken by y
      if (c == 3 && i > 0 && i % 10 == 0) q = p[i / 2];              // duplicates
      if (c == 4 && i % 7 == 0) q.y() = (i % 14 == 0) ? 0.0 : -0.0;  // ±0 coordinates: the fallback
      if (c == 5) q.y() = 0.5 * q.x() + 1e-12 * rng.Normal();        // nearly collinear
      p.push_back(q);
    }
    const BoundaryVolume a = ComputeBoundary(p), b = legacy::ComputeBoundary(p);
    ASSERT_EQ(a.polygon_xy_W.size(), b.polygon_xy_W.size()) << c;
    for (std::size_t i = 0; i < a.polygon_xy_W.size(); ++i) EXPECT_TRUE(SameBits(a.polygon_xy_W[i], b.polygon_xy_W[i]));
    EXPECT_EQ(a.z_min_m, b.z_min_m);
    EXPECT_EQ(a.z_max_m, b.z_max_m);
  }
}

TEST(SubmapDifferential, BuilderClosesAndFormsLikeTheReference) {
  // a long curved line over the rough seabed: closes on occupancy and at max size, reusing its buffers
  const STemp st = MakeSTemp(320, 3, true);
  for (const double min_size : {6.0, 15.0}) {
    SubmapConfig cfg;
    cfg.min_size_m = min_size;
    cfg.max_size_m = 30.0;
    cfg.occupancy_check_every = 5;
    SubmapBuilder builder(cfg);
    legacy::Builder reference(cfg);
    std::vector<Submap> got, want;
    for (std::size_t k = 0; k < st.D.size(); ++k) {
      if (auto s = builder.Add(st.M[k], st.D[k])) got.push_back(std::move(*s));
      if (auto s = reference.Add(st.M[k], st.D[k])) want.push_back(std::move(*s));
    }
    if (auto s = builder.Flush()) got.push_back(std::move(*s));
    if (auto s = reference.Flush()) want.push_back(std::move(*s));
    ASSERT_EQ(got.size(), want.size());
    ASSERT_GE(got.size(), 4u);
    int by_occupancy = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_TRUE(SameSubmap(got[i], want[i])) << i;
      by_occupancy += want[i].closed_by == SubmapClose::kNormalOccupancy ? 1 : 0;
    }
    EXPECT_GE(by_occupancy, 1) << min_size;
    EXPECT_LT(by_occupancy, static_cast<int>(got.size())) << min_size;
  }
}

}  // namespace
}  // namespace seatwin::slam
