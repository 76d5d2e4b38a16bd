#pragma once
/// @file
/// Point-to-point association by individual compatibility (Ch.2 §3.1, Eq (20)–(22)) with three
/// interchangeable search structures that give identical results: the O(n) χ²-ellipsoid support grid
/// (§3.5, `slam/support_grid.h`), a kd-tree radius search and brute force (the references).
///
/// For a new point mapped into the reference frame, m_i = q̂ ⊕ n_i, with covariance
/// C_i = J1⊕ P_q0 J1⊕ᵀ + J2⊕ P_ni J2⊕ᵀ (the last two terms of Eq (21)), the compatible set is
/// A_i = {j | d²_ij = (r_j − m_i)ᵀ (P_rj + C_i)⁻¹ (r_j − m_i) < χ²} (Eq (22)); the associated point is the j of
/// smallest d² (ties: smallest j).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "slam/point_cloud.h"

namespace seatwin::slam {

enum class AssociationMethod { kGrid, kKdTree, kBruteForce };

/// What a query needs: the full compatible sets (kFull), or only whether one compatible point exists
/// (kAnyCompatible: stops at the first one; `best` is then that point, not the nearest, and no sets are kept).
/// kBestOnly keeps `best` (the smallest d²) but stores no sets.
enum class AssociationMode { kFull, kBestOnly, kAnyCompatible };

/// Compatible sets of all queries in CSR form.
struct Associations {
  std::vector<std::uint32_t> offsets{0};  ///< set of query i is [offsets[i], offsets[i+1])
  std::vector<std::uint32_t> ref;         ///< reference indices, ascending within a set
  std::vector<double> d2;                 ///< Mahalanobis² of each entry
  std::vector<std::int64_t> best;         ///< per query: reference index of smallest d², −1 if none
  std::size_t exact_tests = 0;            ///< number of candidates tested (trace pre-check or Eq (22))

  std::size_t queries() const { return best.size(); }
  std::size_t SetSize(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// A cell size for the support grid: the larger of the median bounding half-width of the reference
/// ellipsoids and half the median bounding half-width of the query ellipsoids `C` (empty: reference only),
/// so that a reference point marks a few cells and a query visits a few tens, whatever the two scales.
double AutoGridCell(const PointCloud& ref, const std::vector<Eigen::Matrix3d>& C, double chi2);

class KdTree3;
class SupportGrid;

/// Search structure over a reference cloud; build once per registration, query every iteration.
class Associator {
 public:
  /// @param grid_cell_m support-grid cell (m); ≤ 0 picks `AutoGridCell(ref, {}, chi2)`.
  /// @pre chi2 > 0; `ref` outlives this.
  Associator(const PointCloud& ref, double chi2, AssociationMethod method, double grid_cell_m = 0.0);
  ~Associator();
  Associator(const Associator&) = delete;
  Associator& operator=(const Associator&) = delete;

  /// Compatible sets of the queries (m_i, C_i) in the reference frame.
  ///
  /// Same result as testing every reference point by Eq (22) (cheaper: candidates are skipped only by exact
  /// bounds, see association.cpp). `hint` (kBestOnly only; −1 entries: none), e.g. the previous pICP
  /// iteration's `best`, only speeds the search up: a compatible hint bounds the best d² and so the
  /// search region. @pre hint is null or holds one entry per query.
  void Associate(const std::vector<Eigen::Vector3d>& m, const std::vector<Eigen::Matrix3d>& C, Associations* out,
                 AssociationMode mode = AssociationMode::kFull, const std::vector<std::int64_t>* hint = nullptr) const;

  /// Eq (22) for one pair: reference point j against the query (m, C).
  bool IsCompatible(std::uint32_t j, const Eigen::Vector3d& m, const Eigen::Matrix3d& C) const;

  AssociationMethod method() const { return method_; }
  double grid_cell_m() const { return cell_m_; }

 private:
  const PointCloud& ref_;
  double chi2_;
  AssociationMethod method_;
  double cell_m_ = 0.0;
  double max_ref_lambda_ = 0.0;
  std::vector<double> ref_trace_;
  std::vector<double> ref_lambda_;  // upper bounds of λ_max(P_rj)
  std::unique_ptr<KdTree3> tree_;
  std::unique_ptr<SupportGrid> grid_;
};

}  // namespace seatwin::slam
