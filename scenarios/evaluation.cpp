#include "scenarios/evaluation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

namespace seatwin::scenarios {

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  return m;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  // the i-th and (i+1)-th smallest values, as a full sort would place them
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(i);
  std::nth_element(v.begin(), at, v.end());
  if (i + 1 >= v.size()) return v[i];
  return v[i] * (1 - f) + *std::min_element(at + 1, v.end()) * f;
}

Eigen::Isometry3d Iso(const sim::PoseVec& X) { return sim::ToIsometry(X); }

// v ∈ [−2^(bits−1), 2^(bits−1)): representable in a packed key field of `bits` bits
bool FitsBits(long v, int bits) { return v >= -(1L << (bits - 1)) && v < (1L << (bits - 1)); }
// v + 2^(bits−1): the field value, ordered as v is
std::uint64_t Biased(long v, int bits) { return static_cast<std::uint64_t>(v + (1L << (bits - 1))); }

}  // namespace

std::optional<sim::PoseVec> InterpolatePose(const std::vector<sim::TrajectorySample>& truth, sim::TimeNs t) {
  if (truth.empty() || t < truth.front().t_ns || t > truth.back().t_ns) return std::nullopt;
  // binary search for the bracketing samples
  auto it = std::lower_bound(truth.begin(), truth.end(), t,
                             [](const sim::TrajectorySample& s, sim::TimeNs tt) { return s.t_ns < tt; });
  if (it->t_ns == t) return it->X_WB;
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Vector3d p = (1 - f) * a.X_WB.head<3>() + f * b.X_WB.head<3>();
  const Eigen::Quaterniond q = sim::ToQuaternion(a.X_WB).slerp(f, sim::ToQuaternion(b.X_WB));
  return sim::FromPositionQuaternion(p, q);
}

TrajectoryErrors EvaluateTrajectory(const std::vector<sim::TrajectorySample>& estimate,
                                    const std::vector<sim::TrajectorySample>& truth, double rpe_delta_s,
                                    bool align_se3) {
  TrajectoryErrors e;
  e.rpe_delta_s = rpe_delta_s;
  // pair each estimate with the interpolated truth
  std::vector<sim::TimeNs> t;
  std::vector<Eigen::Isometry3d> est, tru;
  for (const auto& s : estimate) {
    const auto X = InterpolatePose(truth, s.t_ns);
    if (!X) continue;
    t.push_back(s.t_ns);
    est.push_back(Iso(s.X_WB));
    tru.push_back(Iso(*X));
  }
  if (est.empty()) return e;
  // optional rigid alignment (Umeyama, no scale) of estimated positions onto true ones
  if (align_se3 && est.size() >= 3) {
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(est.size())), dst(3, static_cast<Eigen::Index>(est.size()));
    for (std::size_t i = 0; i < est.size(); ++i) {
      src.col(static_cast<Eigen::Index>(i)) = est[i].translation();
      dst.col(static_cast<Eigen::Index>(i)) = tru[i].translation();
    }
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    A.matrix() = Eigen::umeyama(src, dst, false);
    for (auto& X : est) X = A * X;
  }
  // absolute translation errors
  double sum_sq = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double d = (est[i].translation() - tru[i].translation()).norm();
    e.error_m.push_back(d);
    sum_sq += d * d;
    e.ate_mean_m += d;
    e.ate_max_m = std::max(e.ate_max_m, d);
  }
  e.t_ns = t;
  e.samples = static_cast<int>(est.size());
  e.ate_rmse_m = std::sqrt(sum_sq / e.samples);
  e.ate_mean_m /= e.samples;
  e.ate_median_m = Median(e.error_m);
  e.final_error_m = e.error_m.back();
  // relative errors over Δ: for each i, the first j with t_j ≥ t_i + Δ
  const auto delta_ns = static_cast<sim::TimeNs>(std::llround(rpe_delta_s * 1e9));
  double rpe_sq = 0;
  int rpe_n = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < est.size() && t[j] < t[i] + delta_ns) ++j;
    if (j >= est.size()) break;
    const Eigen::Isometry3d d_est = est[i].inverse() * est[j];
    const Eigen::Isometry3d d_tru = tru[i].inverse() * tru[j];
    const double d = (d_tru.inverse() * d_est).translation().norm();
    rpe_sq += d * d;
    ++rpe_n;
  }
  e.rpe_rmse_m = rpe_n ? std::sqrt(rpe_sq / rpe_n) : 0.0;
  return e;
}

ConsistencyMetrics EvaluateConsistency(const MapCloud& map, const ConsistencyOptions& o) {
  ConsistencyMetrics m;
  const std::size_t n = map.p_W.size();
  if (n == 0) return m;
  // 3D occupancy: #Cells (distinct cells counted on packed 64-bit keys when the indices fit 21 bits)
  {
    const auto cell3 = [&](const Eigen::Vector3d& p) {
      return std::tuple<long, long, long>{std::lround(std::floor(p.x() / o.cell_3d_m)),
                                          std::lround(std::floor(p.y() / o.cell_3d_m)),
                                          std::lround(std::floor(p.z() / o.cell_3d_m))};
    };
    std::vector<std::uint64_t> keys(n);
    bool packable = true;
    for (std::size_t i = 0; i < n && packable; ++i) {
      const auto [cx, cy, cz] = cell3(map.p_W[i]);
      packable = FitsBits(cx, 21) && FitsBits(cy, 21) && FitsBits(cz, 21);
      if (!packable) break;  // (no biased key of an out-of-range cell: it could overflow)
      keys[i] = Biased(cx, 21) << 42 | Biased(cy, 21) << 21 | Biased(cz, 21);
    }
    if (packable) {
      std::sort(keys.begin(), keys.end());
      m.cells_3d = static_cast<int>(std::unique(keys.begin(), keys.end()) - keys.begin());
    } else {
      std::vector<std::tuple<long, long, long>> cells;
      cells.reserve(n);
      for (const auto& p : map.p_W) cells.push_back(cell3(p));
      std::sort(cells.begin(), cells.end());
      m.cells_3d = static_cast<int>(std::unique(cells.begin(), cells.end()) - cells.begin());
    }
  }
  // 2D grid: cell → submap → point indices (in input order, so everything below is deterministic), as
  // one array sorted by (cell, submap, index) with the ranges of each cell and of each (cell, submap)
  struct Entry {
    long cx, cy;
    int submap;
    std::size_t index;
  };
  const auto entry = [&](std::size_t i) -> Entry {
    return {std::lround(std::floor(map.p_W[i].x() / o.cell_2d_m)), std::lround(std::floor(map.p_W[i].y() / o.cell_2d_m)),
            map.submap_id[i], i};
  };
  std::vector<Entry> entries;
  {
    // the order through one 64-bit key (cx, cy, submap, order-preserving) and the index, when they fit
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
    bool packable = n < (std::size_t{1} << 32);
    for (std::size_t i = 0; i < n && packable; ++i) {
      const Entry e = entry(i);
      packable = FitsBits(e.cx, 21) && FitsBits(e.cy, 21) && FitsBits(e.submap, 22);
      if (!packable) break;
      keys[i] = {Biased(e.cx, 21) << 43 | Biased(e.cy, 21) << 22 | Biased(e.submap, 22), static_cast<std::uint32_t>(i)};
    }
    entries.reserve(n);
    if (packable) {
      std::sort(keys.begin(), keys.end());
      for (const auto& k : keys) entries.push_back(entry(k.second));
    } else {
      keys = {};
      for (std::size_t i = 0; i < n; ++i) entries.push_back(entry(i));
      std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return std::tie(a.cx, a.cy, a.submap, a.index) < std::tie(b.cx, b.cy, b.submap, b.index);
      });
    }
  }
  struct Group {  // the points of one submap in one cell: entries[begin, end)
    int submap;
    std::size_t begin, end;
  };
  struct Cell {
    long cx, cy;
    std::size_t first_group, group_end;  // into groups
  };
  std::vector<Group> groups;
  std::vector<Cell> cells_2d;
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    while (e < n && entries[e].cx == entries[k].cx && entries[e].cy == entries[k].cy && entries[e].submap == entries[k].submap) ++e;
    if (cells_2d.empty() || cells_2d.back().cx != entries[k].cx || cells_2d.back().cy != entries[k].cy)
      cells_2d.push_back({entries[k].cx, entries[k].cy, groups.size(), groups.size()});
    groups.push_back({entries[k].submap, k, e});
    cells_2d.back().group_end = groups.size();
    k = e;
  }
  const auto find_cell = [&](long cx, long cy) -> const Cell* {
    const auto it = std::lower_bound(cells_2d.begin(), cells_2d.end(), std::pair{cx, cy},
                                     [](const Cell& c, const std::pair<long, long>& key) {
                                       return std::pair{c.cx, c.cy} < key;
                                     });
    return it != cells_2d.end() && it->cx == cx && it->cy == cy ? &*it : nullptr;
  };
  // per-cell depth std over cells seen by ≥ 2 submaps
  double std_sum = 0;
  int std_cells = 0;
  for (const Cell& c : cells_2d) {
    if (c.group_end - c.first_group < 2) continue;
    double s = 0, s2 = 0;
    int count = 0;
    for (std::size_t g = c.first_group; g < c.group_end; ++g)
      for (std::size_t k = groups[g].begin; k < groups[g].end; ++k) {
        const double z = map.p_W[entries[k].index].z();
        s += z, s2 += z * z, ++count;
      }
    const double mean = s / count;
    std_sum += std::sqrt(std::max(0.0, s2 / count - mean * mean));
    ++std_cells;
  }
  m.grid_std_mean_m = std_cells ? std_sum / std_cells : 0.0;
  if (!o.compute_cbee) return m;
  // CBEE: subsample each submap's points per cell with a fixed stride (deterministic stand-in for
  // auvlib's random subsampling), then for draw d take point (d mod count) of each submap m, its minimum
  // distance to the points of every other submap n in the 3×3 neighbourhood, and keep the maximum over
  // (m, n); the cell value is the mean over draws; CBEE is the RMS over cells with a value > 0.
  const auto subsample = [&](const Group& g, std::vector<std::size_t>* out) {
    const std::size_t size = g.end - g.begin;
    const std::size_t keep = std::min<std::size_t>(size, static_cast<std::size_t>(o.points_per_submap_cell));
    for (std::size_t s = 0; s < keep; ++s) out->push_back(entries[g.begin + s * size / keep].index);
  };
  double sum_sq = 0;
  int cells = 0;
  std::map<int, std::vector<std::size_t>> neigh;
  std::vector<std::size_t> sub_m;
  for (const Cell& c : cells_2d) {
    if (c.group_end - c.first_group < 2) continue;
    // neighbourhood points of each submap (3×3 cells), subsampled
    for (auto& [id, v] : neigh) v.clear();
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const Cell* nc = find_cell(c.cx + dx, c.cy + dy);
        if (nc == nullptr) continue;
        for (std::size_t g = nc->first_group; g < nc->group_end; ++g) subsample(groups[g], &neigh[groups[g].submap]);
      }
    double cell_sum = 0;
    for (int d = 0; d < o.draws; ++d) {
      double worst = 0;
      for (std::size_t g = c.first_group; g < c.group_end; ++g) {
        sub_m.clear();
        subsample(groups[g], &sub_m);
        const Eigen::Vector3d& p = map.p_W[sub_m[static_cast<std::size_t>(d) % sub_m.size()]];
        for (const auto& [id_n, idx_n] : neigh) {
          if (id_n == groups[g].submap || idx_n.empty()) continue;
          double best = INFINITY;
          for (std::size_t j : idx_n) best = std::min(best, (map.p_W[j] - p).norm());
          worst = std::max(worst, best);
        }
      }
      cell_sum += worst;
    }
    const double value = cell_sum / o.draws;
    if (value > 0) {
      sum_sq += value * value;
      ++cells;
    }
  }
  m.cbee_cells = cells;
  m.cbee_rms_m = cells ? std::sqrt(sum_sq / cells) : 0.0;
  return m;
}

MapToTruth EvaluateMapToTruth(const MapCloud& map, const std::function<double(const Eigen::Vector3d&)>& distance_fn) {
  MapToTruth r;
  std::vector<double> d;
  d.reserve(map.p_W.size());
  for (const auto& p : map.p_W) d.push_back(distance_fn(p));
  if (d.empty()) return r;
  r.points = static_cast<int>(d.size());
  double s = 0;
  for (double x : d) s += x;
  r.mean_m = s / static_cast<double>(d.size());
  r.median_m = Median(d);
  r.p95_m = Percentile(d, 0.95);
  return r;
}

}  // namespace seatwin::scenarios
