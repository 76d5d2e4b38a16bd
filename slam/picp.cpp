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

// The registration of slam/picp.h, one named step per equation of Palomer's thesis (Ch.2 §3):
//   MapNewPoints, AssociateBestCompatible, AssociateAnyCompatible    Eq (20)–(22)  map, gate, associate
//   AddPointToPointResidual                                         Eq (20)–(21)  into the sum of Eq (31)
//   NeighbourhoodPlane, AddPointToPlaneResidual                     Eq (23)–(30)  plane, virtual point
//   BuildSystem                                                     Eq (31)       the normal equations
//   SolveGaussNewton                                                Eq (32)       the step, degeneracy
//   SandwichCovariance, ResetDegenerateToGuess                      slam/picp.h   covariance, unobservables
//   TakeStep                                                        slam/picp.h   stages and termination
// RegisterWith is the loop over them.

namespace seatwin::slam {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using sim::Matrix6d;
using sim::Vector6d;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using RowVector6d = Eigen::Matrix<double, 1, 6>;

// q̂ ⊕ p and J1⊕ = [I | −[R p]× E(rpy)] of sim::CompoundPoint, with the pose's trigonometry done once for
// many points (an optimisation: R and E are per pose, not per point); J2⊕ = R
struct PointMapper {
  explicit PointMapper(const sim::PoseVec& q)
      : R(sim::RotationFromRpy(q(3), q(4), q(5))), E(sim::EulerRateToOmega(q.tail<3>())), t(q.head<3>()) {}
  Vector3d Map(const Vector3d& p, sim::Matrix36d* J1) const {
    const Vector3d Rp = R * p;
    J1->leftCols<3>().setIdentity();
    J1->rightCols<3>() = -sim::Skew(Rp) * E;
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
  if (!(robust_scale_m >= 0.0)) err << "robust_scale_m must be >= 0; ";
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
    // Eq (20) m_i = q̂ ⊕ n_i; Eq (21) without P_rj: C_i = J1⊕ P_q0 J1⊕ᵀ + J2⊕ P_ni J2⊕ᵀ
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

// Eq (22) for one pair: Associator::IsCompatible without the associator (built lazily, often never)
bool Compatible(const PointCloud& ref, std::uint32_t j, const Vector3d& m, const Matrix3d& C, double chi2) {
  const Vector3d e = ref.points[j] - m;
  if (e.squaredNorm() >= chi2 * (ref.covariances[j].trace() + C.trace())) return false;
  return e.dot((ref.covariances[j] + C).inverse() * e) < chi2;
}

// the normal equations of one iteration (Eq (31)) and the sensitivities G = Jᵀ P_ξ⁻¹ ∂ξ/∂(point) of the
// sandwich covariance (slam/picp.h)
struct System {
  Matrix6d H = Matrix6d::Zero();      // Jᵀ P_ξ⁻¹ J
  Vector6d g = Vector6d::Zero();      // Jᵀ P_ξ⁻¹ ξ
  Matrix6d M_new = Matrix6d::Zero();  // Σ G_i P_ni G_iᵀ over the new points (point residual)
  std::vector<Matrix63> G_new;        // G_i per original new point (centroid residual: summed over residuals)
  std::vector<Matrix63> G_ref;        // G_j per reference point
  std::vector<char> is_touched;
  std::vector<std::uint32_t> touched;
  double cost = 0.0;                     // Σ Mahalanobis²
  double lever2 = 0.0;                   // Σ |m_i|²
  Vector3d centroid = Vector3d::Zero();  // Σ m_i
  int residuals = 0;

  void Reset() {
    for (std::uint32_t j : touched) G_ref[j].setZero(), is_touched[j] = 0;
    touched.clear();
    H.setZero();
    g.setZero();
    M_new.setZero();
    cost = lever2 = 0.0;
    centroid.setZero();
    residuals = 0;
  }
  void AddRef(std::uint32_t j, const Matrix63& G) {
    if (!is_touched[j]) is_touched[j] = 1, touched.push_back(j);
    G_ref[j] += G;
  }
};

// what persists over the iterations of one registration
struct Workspace {
  Workspace(const PointCloud& ref, std::size_t n_new, const PicpConfig& cfg)
      : tree(ref.points),
        knn_cache(tree, n_new, static_cast<std::size_t>(cfg.plane_points),
                  static_cast<std::size_t>(cfg.plane_points) + 4),
        plane_idx(n_new),
        plane(n_new) {
    sys.G_ref.assign(ref.size(), Matrix63::Zero());
    sys.is_touched.assign(ref.size(), 0);
    if (cfg.centroid_residual) sys.G_new.assign(n_new, Matrix63::Zero());
  }
  std::vector<Vector3d> m;  // m_i = q̂ ⊕ n_i
  std::vector<Matrix3d> C;  // C_i, the gate covariance of Eq (21) without P_rj
  Associations A;           // A.best[i]: the associated reference point, −1 for none
  std::vector<std::int64_t> hint;
  std::vector<std::size_t> rest;  // the points no plane neighbour is compatible with
  std::vector<Vector3d> m_rest;
  std::vector<Matrix3d> C_rest;
  Associations rest_assoc;
  const KdTree3 tree;
  KNearestCache knn_cache;  // exact k-NN from a cached superset of k + 4 (neighbourhoods move little)
  std::vector<std::span<const std::uint32_t>> knn;
  std::vector<std::vector<std::uint32_t>> plane_idx;  // per new point: its last neighbour set, ascending
  std::vector<Plane> plane;                           // and the plane fitted to it
  System sys;
};

// Eq (22), point-to-point stage: of the compatible set A_i the r_j with the smallest d² (the previous
// iteration's answers bound the search; same result)
void AssociateBestCompatible(LazyAssociator& assoc, Workspace* w) {
  assoc.Get().Associate(w->m, w->C, &w->A, AssociationMode::kBestOnly, w->hint.empty() ? nullptr : &w->hint);
  w->hint = w->A.best;
}

// Eq (22), point-to-plane stage: only whether A_i is empty matters, so the plane neighbours are tried first
// and the search structure answers for the points none of them is compatible with
void AssociateAnyCompatible(const PointCloud& ref, LazyAssociator& assoc, double chi2, Workspace* w) {
  const std::size_t n = w->m.size();
  w->rest.clear();
  w->m_rest.clear();
  w->C_rest.clear();
  w->A.best.assign(n, -1);
  w->knn.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    w->knn[i] = w->knn_cache.Query(i, w->m[i]);
    for (const std::uint32_t j : w->knn[i])
      if (Compatible(ref, j, w->m[i], w->C[i], chi2)) {
        w->A.best[i] = j;
        break;
      }
    if (w->A.best[i] < 0) w->rest.push_back(i), w->m_rest.push_back(w->m[i]), w->C_rest.push_back(w->C[i]);
  }
  if (w->rest.empty()) return;
  assoc.Get().Associate(w->m_rest, w->C_rest, &w->rest_assoc, AssociationMode::kAnyCompatible);
  for (std::size_t k = 0; k < w->rest.size(); ++k) w->A.best[w->rest[k]] = w->rest_assoc.best[k];
}

// Eq (20)–(21) into the sum of Eq (31): e = r_j − m_i weighted by (P_rj + J2⊕ P_ni J2⊕ᵀ)⁻¹ (P_rotated_n; P_q0
// gates only, see the header); with G_n, also the sensitivities to n_i (returned) and to r_j
void AddPointToPointResidual(const PointCloud& ref, std::uint32_t j, const Vector3d& m, const sim::Matrix36d& J1,
                             const Matrix3d& R, const Matrix3d& P_rotated_n, Matrix63* G_n, System* sys) {
  const Vector3d e = ref.points[j] - m;
  const Matrix3d W = (ref.covariances[j] + P_rotated_n).inverse();
  const Matrix63 JW = J1.transpose() * W;
  sys->H += JW * J1;
  sys->g += JW * e;
  sys->cost += e.dot(W * e);
  if (G_n == nullptr) return;
  *G_n = -JW * R;
  sys->AddRef(j, JW);
}

// Eq (23)–(28): the weighted-PCA plane (slam/plane_fit.h) of the reference neighbours `near` of m_i, fitted
// in ascending index order and refitted only when the set changes (its order by distance does not change
// the plane); nullptr when there are too few neighbours or they are not flat
const Plane* NeighbourhoodPlane(const PointCloud& ref, std::span<const std::uint32_t> near, const PicpConfig& cfg,
                                std::vector<std::uint32_t>* plane_idx, Plane* plane) {
  if (static_cast<int>(near.size()) < cfg.min_plane_points) return nullptr;
  std::array<std::uint32_t, kMaxPlanePoints> sorted;
  const std::size_t K = std::min<std::size_t>(near.size(), sorted.size());
  std::copy(near.begin(), near.begin() + K, sorted.begin());
  std::sort(sorted.begin(), sorted.begin() + K);
  if (!std::equal(sorted.begin(), sorted.begin() + K, plane_idx->begin(), plane_idx->end())) {
    plane_idx->assign(sorted.begin(), sorted.begin() + K);
    FitPlane(ref, *plane_idx, cfg.plane_weights, plane);
  }
  if (!plane->valid || plane->eigenvalues(0) > cfg.max_plane_flatness * plane->eigenvalues(1)) return nullptr;
  return plane;
}

// ψ(s)/s of the Geman–McClure ρ(s) = (s²/2)/(1 + s²/c²): (c²/(c² + s²))²
double GemanMcClureWeight(double s, double c) {
  const double k = c * c / (c * c + s * s);
  return k * k;
}

// Eq (29)–(30) into the sum of Eq (31): the virtual point a_i = m_i − s ν; a_i − m_i is parallel to ν, so
// the residual is the scalar s = νᵀ(m_i − p_µ) with variance νᵀ J2⊕ P_ni J2⊕ᵀ ν + σ²_plane(m_i) (the
// header); with G_n, also the sensitivities to n_i (returned) and, through the plane fit, to its points
void AddPointToPlaneResidual(const PointCloud& ref, const Plane& pl, const std::vector<std::uint32_t>& plane_idx,
                             const Vector3d& m, const sim::Matrix36d& J1, const Matrix3d& R,
                             const Matrix3d& P_rotated_n, double robust_scale_m, Matrix63* G_n, System* sys) {
  const Vector3d& nu = pl.normal;
  const double s = pl.Distance(m);
  double w = 1.0 / (nu.dot(P_rotated_n * nu) + pl.DistanceVariance(m));
  if (robust_scale_m > 0.0) w *= GemanMcClureWeight(s, robust_scale_m);  // the IRLS weight (slam/picp.h)
  const RowVector6d J = nu.transpose() * J1;
  sys->H += w * J.transpose() * J;
  sys->g -= w * J.transpose() * s;
  sys->cost += w * s * s;
  if (G_n == nullptr) return;
  *G_n = -w * J.transpose() * (nu.transpose() * R);
  const std::vector<Eigen::RowVector3d> dr = DistanceJacobianWrtPoints(pl, ref, plane_idx, m);
  for (std::size_t k = 0; k < plane_idx.size(); ++k) sys->AddRef(plane_idx[k], -w * J.transpose() * dr[k]);
}

// the new point's part of the sandwich covariance: G_i P_ni G_iᵀ, or with the centroid residual its
// sensitivity passed through the centroid weights to the original new points (shared by neighbours)
void AddNewPointSensitivity(const PointCloud& nc, std::size_t i, const NewCloudCentroids* smooth, const Matrix63& G_n,
                            System* sys) {
  if (smooth == nullptr) {
    sys->M_new += G_n * nc.covariances[i] * G_n.transpose();
    return;
  }
  for (std::size_t k = smooth->offsets[i]; k < smooth->offsets[i + 1]; ++k)
    sys->G_new[smooth->idx[k]] += smooth->w[k] * G_n;
}

// Eq (31): the normal equations over the associated points of `nc` (the new points, or in the centroid
// point-to-plane stage their centroids `smooth`) at q̂; the sensitivities in the final pass only
void BuildSystem(const PointCloud& ref, const PointCloud& nc, const NewCloudCentroids* smooth, const sim::PoseVec& q,
                 int stage, bool final_pass, const PicpConfig& cfg, Workspace* w) {
  System& sys = w->sys;
  sys.Reset();
  const PointMapper map(q);
  for (std::size_t i = 0; i < nc.size(); ++i) {
    if (w->A.best[i] < 0) continue;
    sim::Matrix36d J1;
    map.Map(nc.points[i], &J1);
    const Matrix3d P_rotated_n = map.R * nc.covariances[i] * map.R.transpose();  // J2⊕ P_ni J2⊕ᵀ
    Matrix63 G_n;
    Matrix63* G = final_pass ? &G_n : nullptr;
    if (stage == 0) {
      const auto j = static_cast<std::uint32_t>(w->A.best[i]);
      AddPointToPointResidual(ref, j, w->m[i], J1, map.R, P_rotated_n, G, &sys);
    } else {
      const Plane* pl = NeighbourhoodPlane(ref, w->knn[i], cfg, &w->plane_idx[i], &w->plane[i]);
      if (pl == nullptr) continue;
      AddPointToPlaneResidual(ref, *pl, w->plane_idx[i], w->m[i], J1, map.R, P_rotated_n, cfg.robust_scale_m, G, &sys);
    }
    if (final_pass) AddNewPointSensitivity(nc, i, smooth, G_n, &sys);
    sys.lever2 += w->m[i].squaredNorm();
    sys.centroid += w->m[i];
    ++sys.residuals;
  }
}

// Eq (32) in the centroid twist coordinates of the header
struct GaussNewton {
  Matrix6d AD;                         // δq = AD·ξ_s: the twist basis A times D = diag(1, 1, 1, 1/L, 1/L, 1/L)
  double L = 1.0;                      // RMS distance of the mapped points from their centroid c (m)
  Vector6d lam;                        // eigenvalues of the scaled Hessian Hs = (AD)ᵀ H AD, ascending
  Matrix6d V;                          // its eigenvectors (columns)
  std::array<bool, 6> degenerate{};    // λ_k < degeneracy_ratio·λ_max
  int n_degenerate = 0;                //
  Matrix6d Hs_inv = Matrix6d::Zero();  // Hs⁻¹ outside the degenerate directions
  Matrix6d Hs_deg = Matrix6d::Zero();  // along them: 10⁶ × the least-constrained observable variance
  Vector6d delta = Vector6d::Zero();   // the Gauss–Newton step in q
};

// ξ = [δt', L·δθ'] with δm = δt' + δθ' × (m − c), a small world-frame rotation δθ' about c, as δq = AD·ξ
Matrix6d CentroidTwistBasis(const System& sys, const sim::PoseVec& q, double* L) {
  const Vector3d c = sys.centroid / sys.residuals;
  Matrix6d A = Matrix6d::Identity();
  A.block<3, 3>(0, 3) = -sim::Skew(q.head<3>() - c);
  A.block<3, 3>(3, 3) = sim::OmegaToEulerRate(q.tail<3>());  // δη = E(η)⁻¹ δθ
  *L = std::max(std::sqrt(std::max(sys.lever2 / sys.residuals - c.squaredNorm(), 0.0)), 1e-3);
  Vector6d d;
  d << 1, 1, 1, 1 / *L, 1 / *L, 1 / *L;
  return A * d.asDiagonal();
}

// the eigen-decomposition of the scaled Hessian; with the rotation held (`estimate_rotation` false) that of its
// translation block, the three rotation axes given eigenvalue 0 (unobserved by construction): ξ_rot = 0 is δq_rot = 0
void ScaledHessianEigen(const Matrix6d& Hs, bool estimate_rotation, Vector6d* lam, Matrix6d* V) {
  if (estimate_rotation) {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (Hs + Hs.transpose()));
    *lam = es.eigenvalues();
    *V = es.eigenvectors();
    return;
  }
  const Matrix3d Ht = Hs.topLeftCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> et(0.5 * (Ht + Ht.transpose()));
  lam->setZero();
  V->setZero();
  V->bottomLeftCorner<3, 3>().setIdentity();  // columns 0–2: the rotation axes
  lam->tail<3>() = et.eigenvalues();
  V->topRightCorner<3, 3>() = et.eigenvectors();
}

// Eq (32), Δ = (Jᵀ P_ξ⁻¹ J)⁻¹ Jᵀ P_ξ⁻¹ ξ, in the eigenbasis of the scaled Hessian with the degenerate
// directions left at their current value
GaussNewton SolveGaussNewton(const System& sys, const sim::PoseVec& q, double degeneracy_ratio,
                             bool estimate_rotation) {
  GaussNewton gn;
  gn.AD = CentroidTwistBasis(sys, q, &gn.L);
  const Matrix6d Hs = gn.AD.transpose() * sys.H * gn.AD;
  ScaledHessianEigen(Hs, estimate_rotation, &gn.lam, &gn.V);
  const double lmax = std::max(gn.lam(5), 1e-300);
  double lmin_observable = lmax;
  for (int k = 0; k < 6; ++k) {
    gn.degenerate[k] = gn.lam(k) < degeneracy_ratio * lmax;
    if (!gn.degenerate[k]) lmin_observable = std::min(lmin_observable, gn.lam(k));
  }
  const Vector6d gs = gn.AD.transpose() * sys.g;
  Vector6d ds = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const Vector6d v = gn.V.col(k);
    if (gn.degenerate[k]) {
      ++gn.n_degenerate;
      gn.Hs_deg += v * v.transpose() * (1e6 / lmin_observable);
      continue;
    }
    ds += v * (v.dot(gs) / gn.lam(k));
    gn.Hs_inv += v * v.transpose() / gn.lam(k);
  }
  gn.delta = gn.AD * ds;
  return gn;
}

// the covariance of slam/picp.h: Cov(q̂) = H⁻¹ (Σ_i G_i P_ni G_iᵀ + Σ_j G_j P_rj G_jᵀ) H⁻¹, in the scaled
// coordinates with the degenerate directions effectively unbounded
Matrix6d SandwichCovariance(const System& sys, const PointCloud& nc, const PointCloud& ref, const GaussNewton& gn) {
  Matrix6d M = sys.M_new;
  for (std::size_t k = 0; k < sys.G_new.size(); ++k) M += sys.G_new[k] * nc.covariances[k] * sys.G_new[k].transpose();
  for (std::uint32_t j : sys.touched) M += sys.G_ref[j] * ref.covariances[j] * sys.G_ref[j].transpose();
  const Matrix6d Ms = gn.AD.transpose() * M * gn.AD;
  const Matrix6d P = gn.AD * (gn.Hs_inv * Ms * gn.Hs_inv + gn.Hs_deg) * gn.AD.transpose();
  return 0.5 * (P + P.transpose());
}

// unobservable directions back at the guess: the degenerate part of q̂ ⊖ q̂0 (first order, scaled) removed
void ResetDegenerateToGuess(const GaussNewton& gn, const sim::PoseVec& q0, sim::PoseVec* q) {
  const Vector6d xs = gn.AD.inverse() * sim::PoseDifference(*q, q0);
  Vector6d back = Vector6d::Zero();
  for (int k = 0; k < 6; ++k)
    if (gn.degenerate[k]) back += gn.V.col(k) * gn.V.col(k).dot(xs);
  *q -= gn.AD * back;
  for (int k = 3; k < 6; ++k) (*q)(k) = sim::WrapAngle((*q)(k));
}

// where the iterations are
struct Progress {
  int stage = 0;      // 0 = point-to-point, 1 = point-to-plane
  bool done = false;  // the next pass is the final one
  bool have_prev2 = false;
  sim::PoseVec q_prev2 = sim::PoseVec::Zero();  // the estimate before the previous step
};

// q̂ += Δ, then the stage switch and the convergence tests of the header (a two-cycle is converged at its
// midpoint)
void TakeStep(const Vector6d& delta, const PicpConfig& cfg, Progress* p, RegistrationResult* res) {
  const sim::PoseVec q_before = res->q;
  res->q += delta;
  for (int k = 3; k < 6; ++k) res->q(k) = sim::WrapAngle(res->q(k));
  ++res->iterations;
  (p->stage == 0 ? res->point_to_point_iterations : res->point_to_plane_iterations)++;
  const double dt = delta.head<3>().norm(), dr = delta.tail<3>().norm();
  res->step_m.push_back(dt);
  res->step_rad.push_back(dr);
  const bool small = dt < cfg.converge_translation_m && dr < cfg.converge_rotation_rad;
  if (p->stage == 0) {
    if (dt < cfg.switch_translation_m && dr < cfg.switch_rotation_rad) {
      if (cfg.use_point_to_plane) {
        p->stage = 1;
      } else if (small) {
        p->done = true;
      }
    }
  } else if (small) {
    p->done = true;
  } else if (p->have_prev2) {
    const Vector6d back = sim::PoseDifference(res->q, p->q_prev2);
    if (back.head<3>().norm() < cfg.converge_translation_m && back.tail<3>().norm() < cfg.converge_rotation_rad) {
      res->q = q_before + 0.5 * sim::PoseDifference(res->q, q_before);
      for (int k = 3; k < 6; ++k) res->q(k) = sim::WrapAngle(res->q(k));
      res->message = "two-cycle; ";
      p->done = true;
    }
  }
  p->have_prev2 = p->stage == 1 || !cfg.use_point_to_plane;
  p->q_prev2 = q_before;
}

// the final pass's system into the result: covariance, information, degeneracy, termination, message
void Finish(const System& sys, const GaussNewton& gn, const PointCloud& nc, const PointCloud& ref,
            const sim::PoseVec& q0, bool max_reached, const PicpConfig& cfg, RegistrationResult* res) {
  res->covariance = SandwichCovariance(sys, nc, ref, gn);
  res->information = sys.H;
  res->hessian_eigenvalues = gn.lam;
  res->hessian_eigenvectors = gn.V;
  res->degenerate_directions = gn.n_degenerate;
  res->lever_m = gn.L;
  res->cost = sys.cost;
  const int p = cfg.estimate_rotation ? 6 : 3;
  const int n = res->associations.empty() ? 0 : res->associations.back();
  res->variance_factor = n > p ? sys.cost / static_cast<double>(n - p) : 0.0;
  if (cfg.residual_variance_factor && res->variance_factor > 1.0) res->covariance *= res->variance_factor;
  if (gn.n_degenerate > 0 && cfg.degenerate_at_guess) ResetDegenerateToGuess(gn, q0, &res->q);
  res->termination = max_reached ? PicpTermination::kMaxIterations : PicpTermination::kConverged;
  if (gn.n_degenerate > 0) res->termination = PicpTermination::kDegenerate;
  std::ostringstream msg;
  msg << res->message << ToString(res->termination) << " after " << res->iterations << " iterations ("
      << res->point_to_point_iterations << " point-to-point, " << res->point_to_plane_iterations << " point-to-plane), "
      << res->associations.back() << " associations";
  if (gn.n_degenerate > 0) msg << ", " << gn.n_degenerate << " degenerate directions";
  res->message = msg.str();
}

// the iterations of the header: map, gate and associate, build and solve the weighted least squares, step
RegistrationResult RegisterWith(const PointCloud& ref, LazyAssociator& assoc, const PointCloud& nc_in,
                                const NewCloudCentroids* centroids_in, const sim::Gaussian6& q0,
                                const PicpConfig& cfg) {
  // the plane stage's new points: each point's neighbourhood centroid (see the header), once
  NewCloudCentroids own;
  if (cfg.centroid_residual && centroids_in == nullptr) own = ComputeNewCloudCentroids(nc_in, cfg.plane_points);
  const NewCloudCentroids& smooth = centroids_in != nullptr ? *centroids_in : own;
  Workspace w(ref, nc_in.size(), cfg);
  RegistrationResult res;
  res.q = q0.mean;
  res.guess_sigma_m = GuessSigma(nc_in, q0);
  Progress p;
  // point-to-point only from a poor guess (see the header)
  const bool poor_guess = !cfg.use_point_to_plane || res.guess_sigma_m > cfg.point_to_point_min_sigma_m;
  p.stage = cfg.use_point_to_point && poor_guess ? 0 : 1;
  p.q_prev2 = res.q;
  for (int it = 0;; ++it) {
    // after the last step, one more pass at the final q̂ evaluates the system and its covariance
    const bool max_reached = !p.done && it >= cfg.max_iterations;
    const bool final_pass = p.done || max_reached;
    const bool centroids = p.stage == 1 && cfg.centroid_residual;
    const PointCloud& nc = centroids ? smooth.cloud : nc_in;
    MapNewPoints(nc, {res.q, q0.cov}, &w.m, &w.C);  // Eq (20)–(21)
    if (p.stage == 0) {
      AssociateBestCompatible(assoc, &w);  // Eq (22)
    } else {
      AssociateAnyCompatible(ref, assoc, cfg.chi2, &w);
    }
    BuildSystem(ref, nc, centroids ? &smooth : nullptr, res.q, p.stage, final_pass, cfg, &w);  // Eq (20)–(31)
    if (!final_pass) res.associations.push_back(w.sys.residuals), res.stage.push_back(p.stage);
    if (w.sys.residuals < cfg.min_associations) {
      res.termination = PicpTermination::kTooFewAssociations;
      res.message = "too few associations (" + std::to_string(w.sys.residuals) + ") in iteration " + std::to_string(it);
      return res;
    }
    const GaussNewton gn = SolveGaussNewton(w.sys, res.q, cfg.degeneracy_ratio, cfg.estimate_rotation);  // Eq (32)
    if (final_pass) {
      Finish(w.sys, gn, nc_in, ref, q0.mean, max_reached, cfg, &res);
      return res;
    }
    TakeStep(gn.delta, cfg, &p, &res);
  }
}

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

}  // namespace seatwin::slam
