#include "slam/association.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/assert.h"
#include "slam/kdtree.h"
#include "slam/support_grid.h"

namespace seatwin::slam {
namespace {

double LambdaMax(const Eigen::Matrix3d& P) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(P, Eigen::EigenvaluesOnly);
  return std::max(es.eigenvalues()(2), 0.0);
}

// the rounding allowance of the exact bounds below: a candidate is skipped only when its bound clears the
// threshold by this relative margin, far above the relative error (≈ 10·κ·ε ≤ 1e-9) of the bounds and of
// the d² of Eq (22) for the condition numbers κ ≤ kMaxCondition they are used at
constexpr double kBoundMargin = 1e-6;
constexpr double kMaxCondition = 1e6;

// eq. (22) for candidate j, the original arithmetic: false when the trace pre-check rejects it, else d² in *d2
bool ExactD2(const PointCloud& ref, const std::vector<double>& ref_trace, std::uint32_t j, const Eigen::Vector3d& m,
             const Eigen::Matrix3d& C, double trace_C, double chi2, double* d2) {
  const Eigen::Vector3d e = ref.points[j] - m;
  // exact pre-check: d² ≥ |e|²/λ_max(S) ≥ |e|²/Tr S
  if (e.squaredNorm() >= chi2 * (ref_trace[j] + trace_C)) return false;
  const Eigen::Matrix3d S = ref.covariances[j] + C;
  *d2 = e.dot(S.inverse() * e);
  return true;
}

// a lower bound of λ_min(C): det C / m₂(C), m₂ the sum of the principal 2×2 minors (= λ₀λ₁ + λ₀λ₂ + λ₁λ₂ ≥ λ₁λ₂);
// 0 when C is not safely positive definite
double LambdaMinLowerBound(const Eigen::Matrix3d& C) {
  const double m2 = C(0, 0) * C(1, 1) - C(0, 1) * C(1, 0) + C(0, 0) * C(2, 2) - C(0, 2) * C(2, 0) + C(1, 1) * C(2, 2) -
                    C(1, 2) * C(2, 1);
  const double det = C.determinant();
  return det > 0.0 && m2 > 0.0 && std::isfinite(det / m2) ? det / m2 : 0.0;
}

// eq. (22) on a list of candidates, appending the compatible ones, with the result of testing every
// candidate by ExactD2. Candidates are skipped by exact bounds: with Λ ≥ λ_max(P_rj) over the candidates,
// C ⪯ S_j = P_rj + C ⪯ C + ΛI, so  lb_j = eᵀ(C + ΛI)⁻¹e ≤ d²_j ≤ eᵀC⁻¹e ≤ ρ·lb_j,  ρ = 1 + Λ/λ_min(C). A candidate
// with lb_j above χ² cannot be compatible; in kBestOnly mode one with lb_j above ρ·min_k lb_k (or above the d²
// of a compatible `seed`) cannot be the best. `seed` (−1: none) is a compatible reference point with d² =
// seed_d2 that may be missing from `cand`.
void Test(const PointCloud& ref, const std::vector<double>& ref_trace, const std::vector<double>& ref_lambda,
          const Eigen::Vector3d& m, const Eigen::Matrix3d& C, double chi2, const std::vector<std::uint32_t>& cand,
          AssociationMode mode, std::int64_t seed, double seed_d2, std::vector<double>* lb, Associations* out) {
  const bool any = mode == AssociationMode::kAnyCompatible;
  const bool keep = mode == AssociationMode::kFull;
  std::int64_t best = seed;
  double best_d2 = seed_d2;
  const double trace_C = C.trace();
  // the per-query bound: Λ over the candidates, λ_min(C) from below, and a condition number it is safe at
  double lambda = 0.0;
  for (std::uint32_t j : cand) lambda = std::max(lambda, ref_lambda[j]);
  const double lambda_min_C = LambdaMinLowerBound(C);
  const bool bounded = !cand.empty() && lambda_min_C > 0.0 && trace_C + lambda < kMaxCondition * lambda_min_C;
  double threshold = std::numeric_limits<double>::infinity();
  if (bounded) {
    const Eigen::Matrix3d A = (C + lambda * Eigen::Matrix3d::Identity()).inverse();
    lb->resize(cand.size());
    double lb_min = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const Eigen::Vector3d e = ref.points[cand[k]] - m;
      (*lb)[k] = e.dot(A * e);
      lb_min = std::min(lb_min, (*lb)[k]);
    }
    threshold = chi2;
    if (mode == AssociationMode::kBestOnly) {
      threshold = std::min(threshold, (1.0 + lambda / lambda_min_C) * lb_min);
      if (seed >= 0) threshold = std::min(threshold, seed_d2);
    }
    threshold *= 1.0 + kBoundMargin;
  }
  for (std::size_t k = 0; k < cand.size(); ++k) {
    const std::uint32_t j = cand[k];
    ++out->exact_tests;
    // skipped: provably incompatible, or (kBestOnly) provably farther than another candidate
    if (bounded && (*lb)[k] > threshold) continue;
    double d2 = 0.0;
    if (!ExactD2(ref, ref_trace, j, m, C, trace_C, chi2, &d2)) continue;
    if (!(d2 < chi2)) continue;
    if (any) {
      best = j;
      break;
    }
    if (keep) {
      out->ref.push_back(j);
      out->d2.push_back(d2);
    }
    if (best < 0 || d2 < best_d2 || (d2 == best_d2 && j < best)) best = j, best_d2 = d2;
  }
  // the set in ascending reference order
  const std::size_t begin = out->offsets.back();
  if (out->ref.size() - begin > 1) {
    std::vector<std::pair<std::uint32_t, double>> tmp;
    for (std::size_t k = begin; k < out->ref.size(); ++k) tmp.emplace_back(out->ref[k], out->d2[k]);
    std::sort(tmp.begin(), tmp.end());
    for (std::size_t k = begin; k < out->ref.size(); ++k)
      out->ref[k] = tmp[k - begin].first, out->d2[k] = tmp[k - begin].second;
  }
  out->best.push_back(best);
  out->offsets.push_back(static_cast<std::uint32_t>(out->ref.size()));
}

double MedianHalfWidth(const std::vector<Eigen::Matrix3d>& P, double chi2) {
  if (P.empty()) return 0.0;
  std::vector<double> w;
  w.reserve(P.size());
  for (const auto& c : P) w.push_back(std::sqrt(chi2 * std::max(c.diagonal().maxCoeff(), 0.0)));
  std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
  return w[w.size() / 2];
}

}  // namespace

double AutoGridCell(const PointCloud& ref, const std::vector<Eigen::Matrix3d>& C, double chi2) {
  const double c = std::max(MedianHalfWidth(ref.covariances, chi2), 0.5 * MedianHalfWidth(C, chi2));
  return c > 0.0 ? std::max(c, 1e-3) : 1.0;
}

Associator::Associator(const PointCloud& ref, double chi2, AssociationMethod method, double grid_cell_m)
    : ref_(ref), chi2_(chi2), method_(method) {
  SEATWIN_DEMAND(chi2 > 0.0);
  // per point an upper bound of λ_max (the smaller of the trace and the Gershgorin bound); the exact
  // λ_max only where it may raise the maximum (the computed one exceeds the bound by rounding at most)
  ref_lambda_.reserve(ref.size());
  for (std::size_t j = 0; j < ref.size(); ++j) {
    const Eigen::Matrix3d& P = ref.covariances[j];
    const double gershgorin = P.cwiseAbs().rowwise().sum().maxCoeff();
    ref_lambda_.push_back(std::min(P.trace(), gershgorin));
    if (!(ref_lambda_.back() * (1.0 + 1e-9) <= max_ref_lambda_))
      max_ref_lambda_ = std::max(max_ref_lambda_, LambdaMax(P));
  }
  ref_trace_.reserve(ref.size());
  for (const auto& P : ref.covariances) ref_trace_.push_back(P.trace());
  if (method == AssociationMethod::kKdTree) tree_ = std::make_unique<KdTree3>(ref.points);
  if (method == AssociationMethod::kGrid) {
    cell_m_ = grid_cell_m > 0.0 ? grid_cell_m : AutoGridCell(ref, {}, chi2);
    grid_ = std::make_unique<SupportGrid>(ref.points, ref.covariances, chi2, cell_m_);
  }
}

Associator::~Associator() = default;

void Associator::Associate(const std::vector<Eigen::Vector3d>& m, const std::vector<Eigen::Matrix3d>& C,
                           Associations* out, AssociationMode mode, const std::vector<std::int64_t>* hint) const {
  SEATWIN_DEMAND(m.size() == C.size());
  SEATWIN_DEMAND(hint == nullptr || hint->size() == m.size());
  *out = Associations{};
  out->best.reserve(m.size());
  out->offsets.reserve(m.size() + 1);
  std::vector<std::uint32_t> cand;
  std::vector<std::uint32_t> all;
  std::vector<double> lb;
  if (method_ == AssociationMethod::kBruteForce) {
    all.resize(ref_.size());
    for (std::uint32_t j = 0; j < all.size(); ++j) all[j] = j;
  }
  for (std::size_t i = 0; i < m.size(); ++i) {
    // a compatible hint bounds the best d² (kBestOnly): only points at most that far need be searched
    std::int64_t seed = -1;
    double seed_d2 = 0.0;
    if (mode == AssociationMode::kBestOnly && hint != nullptr && (*hint)[i] >= 0 &&
        static_cast<std::size_t>((*hint)[i]) < ref_.size()) {
      const auto h = static_cast<std::uint32_t>((*hint)[i]);
      double d2 = 0.0;
      if (ExactD2(ref_, ref_trace_, h, m[i], C[i], C[i].trace(), chi2_, &d2) && d2 < chi2_) seed = h, seed_d2 = d2;
    }
    const double level = seed >= 0 ? std::min(chi2_, seed_d2 * (1.0 + kBoundMargin)) : chi2_;
    switch (method_) {
      case AssociationMethod::kBruteForce:
        Test(ref_, ref_trace_, ref_lambda_, m[i], C[i], chi2_, all, mode, seed, seed_d2, &lb, out);
        break;
      case AssociationMethod::kKdTree: {
        // |e|² ≤ d²·λ_max(P_r + C) ≤ d²·(max λ_max(P_r) + λ_max(C)), d² < level
        cand.clear();
        tree_->RadiusSearch(m[i], std::sqrt(level * (max_ref_lambda_ + LambdaMax(C[i]))), &cand);
        Test(ref_, ref_trace_, ref_lambda_, m[i], C[i], chi2_, cand, mode, seed, seed_d2, &lb, out);
        break;
      }
      case AssociationMethod::kGrid:
        grid_->Candidates(m[i], C[i], &cand, level);
        Test(ref_, ref_trace_, ref_lambda_, m[i], C[i], chi2_, cand, mode, seed, seed_d2, &lb, out);
        break;
    }
  }
}

bool Associator::IsCompatible(std::uint32_t j, const Eigen::Vector3d& m, const Eigen::Matrix3d& C) const {
  const Eigen::Vector3d e = ref_.points[j] - m;
  if (e.squaredNorm() >= chi2_ * (ref_trace_[j] + C.trace())) return false;
  return e.dot((ref_.covariances[j] + C).inverse() * e) < chi2_;
}

}  // namespace seatwin::slam
