#pragma once
/// @file
/// The support grid of χ² ellipsoids (Ch.2 §3.5, Eq (33)–(35)).
///
/// Every reference point r_j marks the cells of a regular 3-D grid that its ellipsoid
/// E(r_j, P_rj) = {x | (x − r_j)ᵀ P_rj⁻¹ (x − r_j) ≤ χ²_{d,α}} (Eq (33)) may touch. A query point with its own
/// ellipsoid visits the cells that ellipsoid may touch and collects the reference points marked there.
///
/// Why this loses no association (the heuristic of Eq (34)–(35) is exact here): the support function of
/// E(c, P) at level χ² is h(u) = cᵀu + √χ²·√(uᵀPu), and √(uᵀAu) + √(uᵀBu) ≥ √(uᵀ(A+B)u), so the Minkowski
/// sum E(0, A) ⊕ E(0, B) contains E(0, A + B). Hence (r − n)ᵀ(A + B)⁻¹(r − n) ≤ χ² implies the two ellipsoids
/// intersect, and they share at least one cell. Cell marking is conservative (a cell is skipped only when
/// its centre's Mahalanobis distance exceeds √χ² + half-diagonal/√λ_min(P)), so the candidate set is a
/// superset of the individually compatible points, and the exact test of Eq (22) on the candidates gives
/// exactly the brute-force result. Work per point is proportional to the cells its ellipsoid covers: O(n)
/// for a cloud of fixed density.

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace seatwin::slam {

class SupportGrid {
 public:
  /// Marks the ellipsoids of the reference points (metres, m²). @pre cell_m > 0, chi2 > 0.
  SupportGrid(const std::vector<Eigen::Vector3d>& centres, const std::vector<Eigen::Matrix3d>& covariances, double chi2,
              double cell_m);

  /// Reference indices whose marked cells meet the query ellipsoid E(m, C) at level `level_chi2` (≤ 0:
  /// the grid's χ²), without repeats (unordered). A level below χ² still finds every r_j with
  /// (r_j − m)ᵀ(P_rj + C)⁻¹(r_j − m) ≤ level: the ellipsoids at that level meet, and r_j's is inside its
  /// marked χ² one. @pre level_chi2 ≤ the grid's χ².
  void Candidates(const Eigen::Vector3d& m, const Eigen::Matrix3d& C, std::vector<std::uint32_t>* out,
                  double level_chi2 = 0.0) const;

  double cell_m() const { return cell_m_; }
  std::size_t occupied_cells() const { return cell_count_; }
  std::size_t marks() const { return marks_; }

 private:
  // calls fn(ix, iy, iz) for every cell of the index box [lo, hi] that the ellipsoid E(c, P) at level chi2 may touch
  // (the conservative test above); the box is the ellipsoid's bounding box clipped to [clip_lo, clip_hi]
  template <class Fn>
  void ForEachCell(const Eigen::Vector3d& c, const Eigen::Matrix3d& P, double chi2, const Eigen::Array3i& clip_lo,
                   const Eigen::Array3i& clip_hi, Fn&& fn) const;

  double chi2_;
  double cell_m_;
  std::size_t marks_ = 0;
  std::size_t cell_count_ = 0;
  // the marked cells: a dense index box [lo_, hi_] in CSR form (cell c holds marks_of_[begin_[c], begin_[c+1])),
  // or, when that box would be too large, a hash map
  Eigen::Array3i lo_ = Eigen::Array3i::Zero(), hi_ = Eigen::Array3i::Constant(-1);
  std::vector<std::uint32_t> begin_;
  std::vector<std::uint32_t> marks_of_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
  mutable std::vector<std::uint32_t> stamp_;  // per reference point: last query tag (dedupe)
  mutable std::uint32_t tag_ = 0;
};

}  // namespace seatwin::slam
