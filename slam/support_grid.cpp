#include "slam/support_grid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

constexpr std::int64_t kOffset = 1 << 20;

std::int64_t Key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return ((ix + kOffset) << 42) | ((iy + kOffset) << 21) | (iz + kOffset);
}

}  // namespace

template <class Fn>
void SupportGrid::ForEachCell(const Eigen::Vector3d& c, const Eigen::Matrix3d& P, Fn&& fn) const {
  // bounding box of the ellipsoid: half-widths √(χ² P_kk)
  const Eigen::Vector3d h = (chi2_ * P.diagonal()).cwiseMax(0.0).cwiseSqrt();
  const Eigen::Vector3d lo = ((c - h) / cell_m_).array().floor(), hi = ((c + h) / cell_m_).array().floor();
  const Eigen::Matrix3d P_inv = P.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(P, Eigen::EigenvaluesOnly);
  const double lambda_min = std::max(es.eigenvalues()(0), 1e-30);
  const double half_diag = 0.5 * std::sqrt(3.0) * cell_m_;
  const double limit = std::sqrt(chi2_) + half_diag / std::sqrt(lambda_min);
  const double limit2 = limit * limit;
  for (auto ix = static_cast<std::int64_t>(lo.x()); ix <= static_cast<std::int64_t>(hi.x()); ++ix)
    for (auto iy = static_cast<std::int64_t>(lo.y()); iy <= static_cast<std::int64_t>(hi.y()); ++iy)
      for (auto iz = static_cast<std::int64_t>(lo.z()); iz <= static_cast<std::int64_t>(hi.z()); ++iz) {
        // conservative cell test at the cell centre
        const Eigen::Vector3d cc = (Eigen::Vector3d(ix, iy, iz).array() + 0.5) * cell_m_;
        const Eigen::Vector3d e = cc - c;
        if (e.dot(P_inv * e) <= limit2) fn(Key(ix, iy, iz));
      }
}

SupportGrid::SupportGrid(const std::vector<Eigen::Vector3d>& centres, const std::vector<Eigen::Matrix3d>& covs,
                         double chi2, double cell_m)
    : chi2_(chi2), cell_m_(cell_m) {
  SEATWIN_DEMAND(cell_m > 0.0 && chi2 > 0.0 && centres.size() == covs.size());
  stamp_.assign(centres.size(), 0);
  cells_.reserve(centres.size() * 4);
  // mark every reference ellipsoid
  for (std::uint32_t j = 0; j < centres.size(); ++j)
    ForEachCell(centres[j], covs[j], [&](std::int64_t key) {
      cells_[key].push_back(j);
      ++marks_;
    });
}

void SupportGrid::Candidates(const Eigen::Vector3d& m, const Eigen::Matrix3d& C,
                             std::vector<std::uint32_t>* out) const {
  out->clear();
  if (++tag_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    tag_ = 1;
  }
  ForEachCell(m, C, [&](std::int64_t key) {
    const auto it = cells_.find(key);
    if (it == cells_.end()) return;
    for (std::uint32_t j : it->second)
      if (stamp_[j] != tag_) stamp_[j] = tag_, out->push_back(j);
  });
}

}  // namespace seatwin::slam
