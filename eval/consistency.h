#pragma once
/// @file
/// Map consistency at full-survey size (and, at the end, the consistency of one registration's noise): the metrics of
/// `EvaluateConsistency` (eval/evaluation.h, definitions in docs/metrics.md: #Cells, per-cell depth std, CBEE) computed
/// with counting sorts and per-cell parallelism, bit-identical to it.
///
/// Frames and units: points in W (NED), metres; cells are ⌊x / cell⌋ per axis exactly as the reference
/// computes them (the same division, floor and lround), so every point falls in the same cell.

#include <optional>

#include "eval/evaluation.h"
#include "sim/pose.h"
#include "slam/pose_slam.h"

namespace seatwin::eval {

/// The same `ConsistencyMetrics` as `EvaluateConsistency(map, options)`, every field `==`, for any
/// `threads`. How it stays identical: cells and (cell, submap) groups come out in the reference's
/// (cx, cy, submap, index) order (a stable counting sort by cell, then a stable sort by submap inside a
/// cell); the per-cell depth std and CBEE values are computed into one slot per cell and summed in cell
/// order afterwards; inside a cell every sum runs in the reference's order. CBEE's minima and maxima are
/// taken on squared distances with one square root at the end (√ is monotone and correctly rounded, so
/// √min s = min √s exactly), and a neighbour submap's scan stops once its minimum cannot raise the draw's
/// maximum (order-free min/max: the same value).
///
/// Memory beyond the map: two 32-bit words per point (cell code, sorted index) plus, per thread, one
/// 32-bit count per cell of a 2D grid of at most max(2^22, n/2) cells (a sparser grid is radix-sorted on
/// 64-bit codes instead); the 3D count uses a bitmap of at most max(2^26, 16 n) bits (else a radix sort
/// of 64-bit keys, else the reference's tuple sort for grids beyond 2^64 cells). 24.4 M points: +186 MB
/// (the reference: +1117 MB), 3.9× less CPU (bench/eval_maps).
/// @pre map.submap_id.size() == map.p_W.size(); options.points_per_submap_cell ≥ 1 when CBEE is computed
/// with options.draws ≥ 1 (the reference divides by zero otherwise). threads < 1 is taken as 1. Maps of
/// 2^32 points or more are handed to `EvaluateConsistency` itself.
ConsistencyMetrics EvaluateConsistencyFast(const MapCloud& map, const ConsistencyOptions& options, int threads);

/// The NEES of one registration with the noise the SLAM's χ² test and update used (`RegistrationRecord::R`:
/// pICP's covariance × registration_covariance_scale, plus the navigation floor and frame anchor when on),
/// against the true relative pose q_true = ⊖X_true(I_ref) ⊕ X_true(I_new) of its two frames:
///   e = q̂ ⊖ q_true (sim::PoseDifference: angles wrapped),  u = U e,  NEES = uᵀ (U R Uᵀ)⁻¹ u,
/// on the d = dof rows U the update used. χ²_d when R is honest (docs/metrics.md, `slam.registration_nees_*`);
/// `slam.picp_nees_*` is the same with pICP's own covariance in place of R.
/// nullopt when the record has no such rows (U not dof × 6, dof < 1) or U R Uᵀ is not positive definite
/// (R not recorded: a dataset written before R was).
std::optional<double> RegistrationNoiseNees(const slam::RegistrationRecord& r, const sim::PoseVec& q_true);

}  // namespace seatwin::eval
