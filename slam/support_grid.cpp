#include "slam/support_grid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/assert.h"

namespace seatwin::slam {
namespace {

constexpr std::int64_t kOffset = 1 << 20;
constexpr std::size_t kMaxDenseCells = std::size_t{1} << 22;  // 16 MB of offsets at most

std::int64_t Key(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return ((ix + kOffset) << 42) | ((iy + kOffset) << 21) | (iz + kOffset);
}

}  // namespace

template <class Fn>
void SupportGrid::ForEachCell(const Eigen::Vector3d& c, const Eigen::Matrix3d& P, double chi2,
                              const Eigen::Array3i& clip_lo, const Eigen::Array3i& clip_hi, Fn&& fn) const {
  // bounding box of the ellipsoid: half-widths √(χ² P_kk)
  const Eigen::Vector3d h = (chi2 * P.diagonal()).cwiseMax(0.0).cwiseSqrt();
  const Eigen::Vector3d lo = ((c - h) / cell_m_).array().floor(), hi = ((c + h) / cell_m_).array().floor();
  const auto clamp = [](double v, int a, int b) {
    return static_cast<std::int64_t>(std::clamp(v, static_cast<double>(a) - 1.0, static_cast<double>(b) + 1.0));
  };
  const std::int64_t x0 = std::max<std::int64_t>(clamp(lo.x(), clip_lo.x(), clip_hi.x()), clip_lo.x());
  const std::int64_t x1 = std::min<std::int64_t>(clamp(hi.x(), clip_lo.x(), clip_hi.x()), clip_hi.x());
  const std::int64_t y0 = std::max<std::int64_t>(clamp(lo.y(), clip_lo.y(), clip_hi.y()), clip_lo.y());
  const std::int64_t y1 = std::min<std::int64_t>(clamp(hi.y(), clip_lo.y(), clip_hi.y()), clip_hi.y());
  const std::int64_t z0 = std::max<std::int64_t>(clamp(lo.z(), clip_lo.z(), clip_hi.z()), clip_lo.z());
  const std::int64_t z1 = std::min<std::int64_t>(clamp(hi.z(), clip_lo.z(), clip_hi.z()), clip_hi.z());
  if (x0 > x1 || y0 > y1 || z0 > z1) return;
  const Eigen::Matrix3d P_inv = P.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(P, Eigen::EigenvaluesOnly);
  const double lambda_min = std::max(es.eigenvalues()(0), 1e-30);
  const double half_diag = 0.5 * std::sqrt(3.0) * cell_m_;
  const double limit = std::sqrt(chi2) + half_diag / std::sqrt(lambda_min);
  const double limit2 = limit * limit;
  for (std::int64_t ix = x0; ix <= x1; ++ix)
    for (std::int64_t iy = y0; iy <= y1; ++iy)
      for (std::int64_t iz = z0; iz <= z1; ++iz) {
        // conservative cell test at the cell centre
        const Eigen::Vector3d cc =
            (Eigen::Vector3d(static_cast<double>(ix), static_cast<double>(iy), static_cast<double>(iz)).array() + 0.5) *
            cell_m_;
        const Eigen::Vector3d e = cc - c;
        if (e.dot(P_inv * e) <= limit2) fn(ix, iy, iz);
      }
}

SupportGrid::SupportGrid(const std::vector<Eigen::Vector3d>& centres, const std::vector<Eigen::Matrix3d>& covs,
                         double chi2, double cell_m)
    : chi2_(chi2), cell_m_(cell_m) {
  SEATWIN_DEMAND(cell_m > 0.0 && chi2 > 0.0 && centres.size() == covs.size());
  stamp_.assign(centres.size(), 0);
  // mark every reference ellipsoid (cells within ±2²⁰ of the origin, as the keys allow)
  const Eigen::Array3i any_lo = Eigen::Array3i::Constant(-static_cast<int>(kOffset) + 1);
  const Eigen::Array3i any_hi = Eigen::Array3i::Constant(static_cast<int>(kOffset) - 1);
  std::vector<std::pair<std::int64_t, std::uint32_t>> marks;
  marks.reserve(centres.size() * 4);
  Eigen::Array3i lo = Eigen::Array3i::Constant(std::numeric_limits<int>::max());
  Eigen::Array3i hi = Eigen::Array3i::Constant(std::numeric_limits<int>::min());
  for (std::uint32_t j = 0; j < centres.size(); ++j)
    ForEachCell(centres[j], covs[j], chi2_, any_lo, any_hi, [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
      const Eigen::Array3i i(static_cast<int>(ix), static_cast<int>(iy), static_cast<int>(iz));
      lo = lo.min(i), hi = hi.max(i);
      marks.emplace_back(Key(ix, iy, iz), j);
    });
  marks_ = marks.size();
  if (marks.empty()) return;
  const Eigen::Array<std::int64_t, 3, 1> n = (hi - lo).cast<std::int64_t>() + 1;
  const double dense = static_cast<double>(n(0)) * static_cast<double>(n(1)) * static_cast<double>(n(2));
  if (dense <= static_cast<double>(kMaxDenseCells)) {
    // dense box: cell index ((ix − lo)·ny + (iy − lo))·nz + (iz − lo); marks of a cell in marking order
    lo_ = lo, hi_ = hi;
    const auto index = [&](std::int64_t key) {
      const std::int64_t ix = (key >> 42) - kOffset, iy = ((key >> 21) & ((1 << 21) - 1)) - kOffset,
                         iz = (key & ((1 << 21) - 1)) - kOffset;
      return static_cast<std::size_t>(((ix - lo.x()) * n(1) + (iy - lo.y())) * n(2) + (iz - lo.z()));
    };
    begin_.assign(static_cast<std::size_t>(dense) + 1, 0);
    for (const auto& [key, j] : marks) ++begin_[index(key) + 1];
    for (std::size_t c = 0; c + 1 < begin_.size(); ++c) {
      cell_count_ += begin_[c + 1] > 0 ? 1 : 0;
      begin_[c + 1] += begin_[c];
    }
    marks_of_.resize(marks.size());
    std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
    for (const auto& [key, j] : marks) marks_of_[fill[index(key)]++] = j;
  } else {
    cells_.reserve(centres.size() * 4);
    for (const auto& [key, j] : marks) cells_[key].push_back(j);
    cell_count_ = cells_.size();
    lo_ = lo, hi_ = hi;
  }
}

void SupportGrid::Candidates(const Eigen::Vector3d& m, const Eigen::Matrix3d& C, std::vector<std::uint32_t>* out,
                             double level_chi2) const {
  out->clear();
  const double level = level_chi2 > 0.0 ? std::min(level_chi2, chi2_) : chi2_;
  if (marks_ == 0) return;
  if (++tag_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    tag_ = 1;
  }
  const auto take = [&](const std::uint32_t* b, const std::uint32_t* e) {
    for (; b != e; ++b)
      if (stamp_[*b] != tag_) stamp_[*b] = tag_, out->push_back(*b);
  };
  // only cells inside the marked box can hold marks
  if (!begin_.empty()) {
    const std::int64_t ny = hi_.y() - lo_.y() + 1, nz = hi_.z() - lo_.z() + 1;
    ForEachCell(m, C, level, lo_, hi_, [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
      const auto c = static_cast<std::size_t>(((ix - lo_.x()) * ny + (iy - lo_.y())) * nz + (iz - lo_.z()));
      take(marks_of_.data() + begin_[c], marks_of_.data() + begin_[c + 1]);
    });
  } else {
    ForEachCell(m, C, level, lo_, hi_, [&](std::int64_t ix, std::int64_t iy, std::int64_t iz) {
      const auto it = cells_.find(Key(ix, iy, iz));
      if (it != cells_.end()) take(it->second.data(), it->second.data() + it->second.size());
    });
  }
}

}  // namespace seatwin::slam
