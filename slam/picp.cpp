#include "slam/picp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <sstream>

#include "sim/assert.h"
#include "slam/kdtree.h"

namespace seatwin::slam {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using sim::Matrix6d;
using sim::Vector6d;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using RowVector6d = Eigen::Matrix<double, 1, 6>;

// the linear system of one iteration and the pieces of the sandwich covariance
struct System {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  Matrix6d M_new = Matrix6d::Zero();  // Σ G_i P_ni G_iᵀ
  std::vector<Matrix63> G_ref;        // per reference point
  std::vector<char> is_touched;
  std::vector<std::uint32_t> touched;
  double cost = 0.0;
  double lever2 = 0.0;
  Vector3d centroid = Vector3d::Zero();
  int residuals = 0;
};

// δη = E(η)⁻¹ δθ: Euler increments of a small world-frame rotation δθ
Matrix3d EulerFromWorldRotation(const Vector3d& rpy) {
  const double st = std::sin(rpy.y()), ct = std::cos(rpy.y());
  const double sp = std::sin(rpy.z()), cp = std::cos(rpy.z());
  Matrix3d E;
  E << cp * ct, -sp, 0, sp * ct, cp, 0, -st, 0, 1;
  return E.inverse();
}

// q̂ ⊕ p and J1⊕ with the trigonometry of q̂ done once: the arithmetic of sim::CompoundPoint, term by term
// (so the results are bit-identical), for many points; J2⊕ = R
struct PointMapper {
  explicit PointMapper(const sim::PoseVec& q) : R(sim::RotationFromRpy(q(3), q(4), q(5))), t(q.head<3>()) {
    // E(rpy): Euler-angle rates to the angular velocity in the parent frame
    const double cp = std::cos(q(4)), sp = std::sin(q(4));
    const double cy = std::cos(q(5)), sy = std::sin(q(5));
    E << cy * cp, -sy, 0, sy * cp, cy, 0, -sp, 0, 1;
  }
  Vector3d Map(const Vector3d& p, sim::Matrix36d* J1) const {
    const Vector3d Rp = R * p;
    Matrix3d S;
    S << 0, -Rp.z(), Rp.y(), Rp.z(), 0, -Rp.x(), -Rp.y(), Rp.x(), 0;
    J1->block<3, 3>(0, 0).setIdentity();
    J1->block<3, 3>(0, 3) = -S * E;
    return Rp + t;
  }
  Matrix3d R;
  Matrix3d E;
  Vector3d t;
};

// σ_g: median over the new points of √λ_max of the horizontal block of J1⊕ P_q0 J1⊕ᵀ
double GuessSigma(const PointCloud& nc, const sim::Gaussian6& q0) {
  if (nc.empty()) return 0.0;
  std::vector<double> s;
  s.reserve(nc.size());
  const PointMapper map(q0.mean);
  for (const auto& p : nc.points) {
    sim::Matrix36d J1;
    map.Map(p, &J1);
    const Eigen::Matrix2d C = (J1 * q0.cov * J1.transpose()).topLeftCorner<2, 2>();
    const double tr = 0.5 * C.trace(), det = C.determinant();
    s.push_back(std::sqrt(std::max(tr + std::sqrt(std::max(tr * tr - det, 0.0)), 0.0)));
  }
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  return s[s.size() / 2];
}

}  // namespace

NewCloudCentroids ComputeNewCloudCentroids(const PointCloud& nc, int k) {
  // the new cloud with every point replaced by the trace-weighted centroid of its K nearest new points
  NewCloudCentroids out;
  out.plane_points = k;
  const KdTree3 tree(nc.points);
  std::vector<std::pair<double, std::uint32_t>> near;
  out.cloud.Reserve(nc.size());
  for (std::size_t i = 0; i < nc.size(); ++i) {
    tree.KNearest(nc.points[i], static_cast<std::size_t>(k), &near);
    double W = 0.0;
    for (const auto& [d2, j] : near) W += 3.0 / std::max(nc.covariances[j].trace(), 1e-300);
    Vector3d c = Vector3d::Zero();
    Matrix3d P = Matrix3d::Zero();
    for (const auto& [d2, j] : near) {
      const double wj = 3.0 / std::max(nc.covariances[j].trace(), 1e-300) / W;
      c += wj * nc.points[j];
      P += wj * wj * nc.covariances[j];
      out.idx.push_back(j);
      out.w.push_back(wj);
    }
    out.offsets.push_back(out.idx.size());
    out.cloud.Add(c, P);
  }
  return out;
}

namespace {

void AddRef(System* s, std::uint32_t j, const Matrix63& G) {
  if (!s->is_touched[j]) s->is_touched[j] = 1, s->touched.push_back(j);
  s->G_ref[j] += G;
}

}  // namespace

std::string PicpConfig::Validate() const {
  std::ostringstream err;
  if (!(chi2 > 0.0)) err << "chi2 must be > 0; ";
  if (max_iterations < 1) err << "max_iterations must be >= 1; ";
  if (!(switch_translation_m > 0.0) || !(switch_rotation_rad > 0.0)) err << "switch thresholds must be > 0; ";
  if (!(converge_translation_m > 0.0) || !(converge_rotation_rad > 0.0)) err << "converge thresholds must be > 0; ";
  if (min_associations < 6) err << "min_associations must be >= 6; ";
  if (min_plane_points < 3 || plane_points < min_plane_points) err << "need 3 <= min_plane_points <= plane_points; ";
  if (plane_points > kMaxPlanePoints) err << "plane_points must be <= " << kMaxPlanePoints << "; ";
  if (!(max_plane_flatness > 0.0)) err << "max_plane_flatness must be > 0; ";
  if (!(degeneracy_ratio > 0.0 && degeneracy_ratio < 1.0)) err << "degeneracy_ratio must be in (0, 1); ";
  if (!use_point_to_point && !use_point_to_plane) err << "at least one stage must be enabled; ";
  if (!(point_to_point_min_sigma_m >= 0.0)) err << "point_to_point_min_sigma_m must be >= 0; ";
  return err.str();
}

const char* ToString(PicpTermination t) {
  switch (t) {
    case PicpTermination::kConverged: return "converged";
    case PicpTermination::kMaxIterations: return "max_iterations";
    case PicpTermination::kTooFewAssociations: return "too_few_associations";
    case PicpTermination::kDegenerate: return "degenerate";
  }
  return "unknown";
}

void MapNewPoints(const PointCloud& nc, const sim::Gaussian6& q, std::vector<Vector3d>* m, std::vector<Matrix3d>* C) {
  m->resize(nc.size());
  C->resize(nc.size());
  const PointMapper map(q.mean);
  const Matrix3d& J2 = map.R;
  for (std::size_t i = 0; i < nc.size(); ++i) {
    // eq. (21) without P_rj: C_i = J1 P_q0 J1ᵀ + J2 P_ni J2ᵀ
    sim::Matrix36d J1;
    (*m)[i] = map.Map(nc.points[i], &J1);
    (*C)[i] = J1 * q.cov * J1.transpose() + J2 * nc.covariances[i] * J2.transpose();
  }
}

namespace {

// the association structure, built on first use (a registration that starts in point-to-plane and finds a
// compatible point among every plane neighbourhood never needs it)
class LazyAssociator {
 public:
  explicit LazyAssociator(const Associator& prebuilt) : assoc_(&prebuilt) {}
  LazyAssociator(const PointCloud& ref, const PointCloud& nc, const sim::Gaussian6& q0, const PicpConfig& cfg)
      : ref_(&ref), nc_(&nc), q0_(&q0), cfg_(&cfg) {}
  const Associator& Get() {
    if (assoc_ == nullptr) {
      double cell = cfg_->grid_cell_m;
      if (cfg_->association == AssociationMethod::kGrid && cell <= 0.0) {
        // size the grid cells from both the reference and the initial query ellipsoids
        std::vector<Vector3d> m;
        std::vector<Matrix3d> C;
        MapNewPoints(*nc_, *q0_, &m, &C);
        cell = AutoGridCell(*ref_, C, cfg_->chi2);
      }
      own_ = std::make_unique<Associator>(*ref_, cfg_->chi2, cfg_->association, cell);
      assoc_ = own_.get();
    }
    return *assoc_;
  }

 private:
  const Associator* assoc_ = nullptr;
  std::unique_ptr<Associator> own_;
  const PointCloud* ref_ = nullptr;
  const PointCloud* nc_ = nullptr;
  const sim::Gaussian6* q0_ = nullptr;
  const PicpConfig* cfg_ = nullptr;
};

// eq. (22) for one pair, the arithmetic of Associator::IsCompatible
bool Compatible(const PointCloud& ref, std::uint32_t j, const Vector3d& m, const Matrix3d& C, double chi2) {
  const Vector3d e = ref.points[j] - m;
  if (e.squaredNorm() >= chi2 * (ref.covariances[j].trace() + C.trace())) return false;
  return e.dot((ref.covariances[j] + C).inverse() * e) < chi2;
}

RegistrationResult RegisterWith(const PointCloud& ref, LazyAssociator& assoc, const PointCloud& nc_in,
                                const NewCloudCentroids* centroids, const sim::Gaussian6& q0, const PicpConfig& cfg);

}  // namespace

RegistrationResult Register(const PointCloud& ref, const PointCloud& new_cloud, const sim::Gaussian6& q0,
                            const PicpConfig& config) {
  SEATWIN_DEMAND(config.Validate().empty());
  LazyAssociator assoc(ref, new_cloud, q0, config);
  return RegisterWith(ref, assoc, new_cloud, nullptr, q0, config);
}

RegistrationResult Register(const PointCloud& ref, const PointCloud& new_cloud, const NewCloudCentroids& centroids,
                            const sim::Gaussian6& q0, const PicpConfig& config) {
  SEATWIN_DEMAND(config.Validate().empty());
  SEATWIN_DEMAND(!config.centroid_residual ||
                 (centroids.plane_points == config.plane_points && centroids.cloud.size() == new_cloud.size()));
  LazyAssociator assoc(ref, new_cloud, q0, config);
  return RegisterWith(ref, assoc, new_cloud, &centroids, q0, config);
}

RegistrationResult Register(const PointCloud& ref, const Associator& assoc, const PointCloud& nc_in,
                            const sim::Gaussian6& q0, const PicpConfig& cfg) {
  SEATWIN_DEMAND(cfg.Validate().empty());
  LazyAssociator lazy(assoc);
  return RegisterWith(ref, lazy, nc_in, nullptr, q0, cfg);
}

namespace {

RegistrationResult RegisterWith(const PointCloud& ref, LazyAssociator& assoc, const PointCloud& nc_in,
                                const NewCloudCentroids* centroids_in, const sim::Gaussian6& q0,
                                const PicpConfig& cfg) {
  // the plane stage's new points: each point's neighbourhood centroid (see the header), once
  NewCloudCentroids own;
  if (cfg.centroid_residual && centroids_in == nullptr) own = ComputeNewCloudCentroids(nc_in, cfg.plane_points);
  const NewCloudCentroids& smooth = centroids_in != nullptr ? *centroids_in : own;
  std::vector<Matrix63> G_new(cfg.centroid_residual ? nc_in.size() : 0, Matrix63::Zero());
  RegistrationResult res;
  res.q = q0.mean;
  res.guess_sigma_m = GuessSigma(nc_in, q0);
  // point-to-point only from a poor guess (see the header)
  int stage = cfg.use_point_to_point && (!cfg.use_point_to_plane || res.guess_sigma_m > cfg.point_to_point_min_sigma_m)
                  ? 0
                  : 1;
  bool done = false;
  bool have_prev2 = false;
  sim::PoseVec q_prev2 = res.q;
  std::vector<Vector3d> m;
  std::vector<Matrix3d> C;
  Associations A, B;
  std::vector<std::int64_t> hint;
  std::vector<Vector3d> m_rest;
  std::vector<Matrix3d> C_rest;
  std::vector<std::size_t> rest;
  System sys;
  sys.G_ref.assign(ref.size(), Matrix63::Zero());
  sys.is_touched.assign(ref.size(), 0);
  std::vector<std::span<const std::uint32_t>> knn;
  const KdTree3 tree(ref.points);
  // the plane neighbourhoods move little between iterations: exact k-NN from a cached superset of k + 4
  KNearestCache knn_cache(tree, nc_in.size(), static_cast<std::size_t>(cfg.plane_points),
                          static_cast<std::size_t>(cfg.plane_points) + 4);
  // per new point: the plane of its last neighbour set (refitted only when the set changes)
  std::vector<std::vector<std::uint32_t>> cached_idx(nc_in.size());
  std::vector<Plane> cached_plane(nc_in.size());

  bool max_reached = false;
  for (int it = 0;; ++it) {
    // after the last step, one more pass at the final q evaluates the system and its covariance
    max_reached = !done && it >= cfg.max_iterations;
    const bool final_pass = done || max_reached;
    // map and associate (eq. (20)–(22))
    const bool centroids = stage == 1 && cfg.centroid_residual;
    const PointCloud& nc = centroids ? smooth.cloud : nc_in;
    MapNewPoints(nc, {res.q, q0.cov}, &m, &C);
    if (stage == 0) {
      // the previous iteration's nearest compatible points bound this one's search (same result)
      assoc.Get().Associate(m, C, &A, AssociationMode::kBestOnly, hint.empty() ? nullptr : &hint);
      hint = A.best;
    } else {
      // point-to-plane needs only "some compatible point": try the plane neighbours first
      m_rest.clear();
      C_rest.clear();
      rest.clear();
      A.best.assign(nc.size(), -1);
      knn.resize(nc.size());
      for (std::size_t i = 0; i < nc.size(); ++i) {
        knn[i] = knn_cache.Query(i, m[i]);
        for (const std::uint32_t j : knn[i])
          if (Compatible(ref, j, m[i], C[i], cfg.chi2)) {
            A.best[i] = j;
            break;
          }
        if (A.best[i] < 0) rest.push_back(i), m_rest.push_back(m[i]), C_rest.push_back(C[i]);
      }
      if (!rest.empty()) {
        assoc.Get().Associate(m_rest, C_rest, &B, AssociationMode::kAnyCompatible);
        for (std::size_t k = 0; k < rest.size(); ++k) A.best[rest[k]] = B.best[k];
      }
    }
    for (std::uint32_t j : sys.touched) sys.G_ref[j].setZero(), sys.is_touched[j] = 0;
    sys.touched.clear();
    sys.H.setZero();
    sys.g.setZero();
    sys.M_new.setZero();
    sys.cost = sys.lever2 = 0.0;
    sys.centroid.setZero();
    sys.residuals = 0;
    const PointMapper map(res.q);
    const Matrix3d& R = map.R;

    for (std::size_t i = 0; i < nc.size(); ++i) {
      if (A.best[i] < 0) continue;
      sim::Matrix36d J1;
      map.Map(nc.points[i], &J1);
      const Matrix3d Pn = R * nc.covariances[i] * R.transpose();
      if (stage == 0) {
        // point-to-point residual e = r_j − m_i
        const auto j = static_cast<std::uint32_t>(A.best[i]);
        const Vector3d e = ref.points[j] - m[i];
        const Matrix3d W = (ref.covariances[j] + Pn).inverse();
        const Eigen::Matrix<double, 6, 3> JW = J1.transpose() * W;
        sys.H += JW * J1;
        sys.g += JW * e;
        sys.cost += e.dot(W * e);
        if (final_pass) {
          const Matrix63 Gn = -JW * R;
          sys.M_new += Gn * nc.covariances[i] * Gn.transpose();
          AddRef(&sys, j, JW);
        }
      } else {
        // plane from the nearest reference points of an associated point (eq. (23)–(28))
        const std::span<const std::uint32_t> near = knn[i];
        if (static_cast<int>(near.size()) < cfg.min_plane_points) continue;
        // the plane depends on the neighbour set only: fitted in ascending index order, refitted when the set changes
        std::vector<std::uint32_t>& plane_idx = cached_idx[i];
        std::array<std::uint32_t, kMaxPlanePoints> sorted;
        const std::size_t K = std::min<std::size_t>(near.size(), sorted.size());
        std::copy(near.begin(), near.begin() + K, sorted.begin());
        std::sort(sorted.begin(), sorted.begin() + K);
        if (!std::equal(sorted.begin(), sorted.begin() + K, plane_idx.begin(), plane_idx.end())) {
          plane_idx.assign(sorted.begin(), sorted.begin() + K);
          FitPlane(ref, plane_idx, cfg.plane_weights, &cached_plane[i]);
        }
        const Plane& pl = cached_plane[i];
        if (!pl.valid || pl.eigenvalues(0) > cfg.max_plane_flatness * pl.eigenvalues(1)) continue;
        // virtual point a_i = m_i − s ν (eq. (29)); scalar residual along ν (eq. (30), (21))
        const Vector3d& nu = pl.normal;
        const double s = pl.Distance(m[i]);
        const double var = nu.dot(Pn * nu) + pl.DistanceVariance(m[i]);
        const double w = 1.0 / var;
        const RowVector6d J = nu.transpose() * J1;
        const double e = -s;
        sys.H += w * J.transpose() * J;
        sys.g += w * J.transpose() * e;
        sys.cost += w * s * s;
        if (final_pass) {
          const Matrix63 Gn = -w * J.transpose() * (nu.transpose() * R);
          if (centroids) {
            // through the centroid weights to the original new points (shared by neighbouring residuals)
            for (std::size_t k = smooth.offsets[i]; k < smooth.offsets[i + 1]; ++k)
              G_new[smooth.idx[k]] += smooth.w[k] * Gn;
          } else {
            sys.M_new += Gn * nc.covariances[i] * Gn.transpose();
          }
          const std::vector<Eigen::RowVector3d> dr = DistanceJacobianWrtPoints(pl, ref, plane_idx, m[i]);
          for (std::size_t k = 0; k < plane_idx.size(); ++k) AddRef(&sys, plane_idx[k], -w * J.transpose() * dr[k]);
        }
      }
      sys.lever2 += m[i].squaredNorm();
      sys.centroid += m[i];
      ++sys.residuals;
    }
    if (!final_pass) {
      res.associations.push_back(sys.residuals);
      res.stage.push_back(stage);
    }
    if (sys.residuals < cfg.min_associations) {
      res.termination = PicpTermination::kTooFewAssociations;
      res.message = "too few associations (" + std::to_string(sys.residuals) + ") in iteration " + std::to_string(it);
      return res;
    }

    // centroid twist coordinates ξ = [δt', δθ'] with δm = δt' + δθ' × (m − c): δq = A ξ
    const Vector3d c = sys.centroid / sys.residuals;
    Matrix6d A = Matrix6d::Identity();
    const Vector3d tc = res.q.head<3>() - c;
    Matrix3d S_tc;
    S_tc << 0, -tc.z(), tc.y(), tc.z(), 0, -tc.x(), -tc.y(), tc.x(), 0;
    A.block<3, 3>(0, 3) = -S_tc;
    A.block<3, 3>(3, 3) = EulerFromWorldRotation(res.q.tail<3>());
    // scaled hessian (rotations × L, the rms radius about c) and its eigen-decomposition
    const double L = std::max(std::sqrt(std::max(sys.lever2 / sys.residuals - c.squaredNorm(), 0.0)), 1e-3);
    Vector6d dvec;
    dvec << 1, 1, 1, 1 / L, 1 / L, 1 / L;
    const auto D = dvec.asDiagonal();
    const Matrix6d AD = A * D;
    const Matrix6d Hs = AD.transpose() * sys.H * AD;
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (Hs + Hs.transpose()));
    const Vector6d lam = es.eigenvalues();
    const Matrix6d V = es.eigenvectors();
    const double lmax = std::max(lam(5), 1e-300);
    // gauss–newton step (eq. (32)) outside the degenerate directions
    const Vector6d gs = AD.transpose() * sys.g;
    Vector6d ds = Vector6d::Zero();
    Matrix6d Hs_inv_nd = Matrix6d::Zero(), deg = Matrix6d::Zero();
    int n_deg = 0;
    double lmin_nd = lmax;
    for (int k = 0; k < 6; ++k)
      if (lam(k) >= cfg.degeneracy_ratio * lmax) lmin_nd = std::min(lmin_nd, lam(k));
    for (int k = 0; k < 6; ++k) {
      if (lam(k) < cfg.degeneracy_ratio * lmax) {
        // unobservable: 10⁶ × the variance of the least-constrained observable direction
        ++n_deg;
        deg += V.col(k) * V.col(k).transpose() * (1e6 / lmin_nd);
        continue;
      }
      ds += V.col(k) * (V.col(k).dot(gs) / lam(k));
      Hs_inv_nd += V.col(k) * V.col(k).transpose() / lam(k);
    }
    const Vector6d delta = AD * ds;
    if (final_pass) {
      // sandwich covariance
      Matrix6d M = sys.M_new;
      for (std::size_t k = 0; k < G_new.size(); ++k) M += G_new[k] * nc_in.covariances[k] * G_new[k].transpose();
      for (std::uint32_t j : sys.touched) M += sys.G_ref[j] * ref.covariances[j] * sys.G_ref[j].transpose();
      const Matrix6d Ms = AD.transpose() * M * AD;
      res.covariance = AD * (Hs_inv_nd * Ms * Hs_inv_nd + deg) * AD.transpose();
      res.covariance = 0.5 * (res.covariance + res.covariance.transpose()).eval();
      res.information = sys.H;
      res.hessian_eigenvalues = lam;
      res.hessian_eigenvectors = V;
      res.degenerate_directions = n_deg;
      res.lever_m = L;
      res.cost = sys.cost;
      // unobservable directions back at the guess: drop the degenerate part of q̂ ⊖ q̂0
      if (n_deg > 0 && cfg.degenerate_at_guess) {
        const Vector6d xs = AD.inverse() * sim::PoseDifference(res.q, q0.mean);
        Vector6d back = Vector6d::Zero();
        for (int k = 0; k < 6; ++k)
          if (lam(k) < cfg.degeneracy_ratio * lmax) back += V.col(k) * V.col(k).dot(xs);
        res.q -= AD * back;
        for (int k = 3; k < 6; ++k) res.q(k) = sim::WrapAngle(res.q(k));
      }
      break;
    }

    // update
    const sim::PoseVec q_before = res.q;
    res.q += delta;
    for (int k = 3; k < 6; ++k) res.q(k) = sim::WrapAngle(res.q(k));
    ++res.iterations;
    (stage == 0 ? res.point_to_point_iterations : res.point_to_plane_iterations)++;
    const double dt = delta.head<3>().norm(), dr = delta.tail<3>().norm();
    res.step_m.push_back(dt);
    res.step_rad.push_back(dr);
    const bool small = dt < cfg.converge_translation_m && dr < cfg.converge_rotation_rad;
    if (stage == 0) {
      if (dt < cfg.switch_translation_m && dr < cfg.switch_rotation_rad) {
        if (cfg.use_point_to_plane) {
          stage = 1;
        } else if (small) {
          done = true;
        }
      }
    } else if (small) {
      done = true;
    } else if (have_prev2) {
      // a two-cycle between association sets: converged at the midpoint of the cycle
      const sim::Vector6d back = sim::PoseDifference(res.q, q_prev2);
      if (back.head<3>().norm() < cfg.converge_translation_m && back.tail<3>().norm() < cfg.converge_rotation_rad) {
        res.q = q_before + 0.5 * sim::PoseDifference(res.q, q_before);
        for (int k = 3; k < 6; ++k) res.q(k) = sim::WrapAngle(res.q(k));
        res.message = "two-cycle; ";
        done = true;
      }
    }
    have_prev2 = stage == 1 || !cfg.use_point_to_plane;
    q_prev2 = q_before;
  }
  res.termination = max_reached ? PicpTermination::kMaxIterations : PicpTermination::kConverged;
  if (res.degenerate_directions > 0) res.termination = PicpTermination::kDegenerate;
  std::ostringstream msg;
  msg << res.message << ToString(res.termination) << " after " << res.iterations << " iterations ("
      << res.point_to_point_iterations << " point-to-point, " << res.point_to_plane_iterations << " point-to-plane), "
      << res.associations.back() << " associations";
  if (res.degenerate_directions > 0) msg << ", " << res.degenerate_directions << " degenerate directions";
  res.message = msg.str();
  return res;
}

}  // namespace

}  // namespace seatwin::slam
