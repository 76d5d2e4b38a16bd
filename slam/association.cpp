#include "slam/association.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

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

// eq. (22) on a list of candidates, appending the compatible ones
void Test(const PointCloud& ref, const std::vector<double>& ref_trace, const Eigen::Vector3d& m,
          const Eigen::Matrix3d& C, double chi2, const std::vector<std::uint32_t>& cand, bool any, bool keep,
          Associations* out) {
  std::int64_t best = -1;
  double best_d2 = 0.0;
  const double trace_C = C.trace();
  for (std::uint32_t j : cand) {
    const Eigen::Vector3d e = ref.points[j] - m;
    // exact pre-check: d² ≥ |e|²/λ_max(S) ≥ |e|²/Tr S
    if (e.squaredNorm() >= chi2 * (ref_trace[j] + trace_C)) {
      ++out->exact_tests;
      continue;
    }
    const Eigen::Matrix3d S = ref.covariances[j] + C;
    const double d2 = e.dot(S.inverse() * e);
    ++out->exact_tests;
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
    for (std::size_t k = begin; k < out->ref.size(); ++k) out->ref[k] = tmp[k - begin].first, out->d2[k] = tmp[k - begin].second;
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
  for (const auto& P : ref.covariances) max_ref_lambda_ = std::max(max_ref_lambda_, LambdaMax(P));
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
                           Associations* out, AssociationMode mode) const {
  const bool any = mode == AssociationMode::kAnyCompatible;
  const bool keep = mode == AssociationMode::kFull;
  SEATWIN_DEMAND(m.size() == C.size());
  *out = Associations{};
  out->best.reserve(m.size());
  out->offsets.reserve(m.size() + 1);
  std::vector<std::uint32_t> cand;
  std::vector<std::uint32_t> all;
  if (method_ == AssociationMethod::kBruteForce) {
    all.resize(ref_.size());
    for (std::uint32_t j = 0; j < all.size(); ++j) all[j] = j;
  }
  for (std::size_t i = 0; i < m.size(); ++i) {
    switch (method_) {
      case AssociationMethod::kBruteForce:
        Test(ref_, ref_trace_, m[i], C[i], chi2_, all, any, keep, out);
        break;
      case AssociationMethod::kKdTree: {
        // |e|² ≤ χ²·λ_max(P_r + C) ≤ χ²·(max λ_max(P_r) + λ_max(C))
        cand.clear();
        tree_->RadiusSearch(m[i], std::sqrt(chi2_ * (max_ref_lambda_ + LambdaMax(C[i]))), &cand);
        Test(ref_, ref_trace_, m[i], C[i], chi2_, cand, any, keep, out);
        break;
      }
      case AssociationMethod::kGrid:
        grid_->Candidates(m[i], C[i], &cand);
        Test(ref_, ref_trace_, m[i], C[i], chi2_, cand, any, keep, out);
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
