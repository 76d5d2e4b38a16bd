#include "eval/consistency.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "sim/assert.h"
#include "sim/parallel_for.h"

namespace seatwin::eval {

namespace {

using Index = std::uint32_t;  // a point index (maps below 2^32 points)
constexpr std::uint64_t kNoCode = std::numeric_limits<std::uint64_t>::max();

// fn(begin, end, chunk) over [0, count) in at most `threads` contiguous chunks of equal size (the last one
// shorter), chunk = begin / chunk size: the chunk index, not the thread's (a counting sort keeps per-chunk
// offsets)
template <class Fn>
void ParallelChunks(std::size_t count, int threads, const Fn& fn) {
  const std::size_t t = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1,
                                                std::max<std::size_t>(count, 1));
  const std::size_t chunk = std::max<std::size_t>((count + t - 1) / t, 1);
  sim::ParallelFor(static_cast<int>(t), count, chunk,
                   [&](int, std::size_t begin, std::size_t end) { fn(begin, end, begin / chunk); });
}

// fn(begin, end) over [0, count) in blocks handed out on demand (uneven per-item costs)
template <class Fn>
void ParallelBlocks(std::size_t count, int threads, std::size_t block, const Fn& fn) {
  sim::ParallelFor(std::max(threads, 1), count, block,
                   [&](int, std::size_t begin, std::size_t end) { fn(begin, end); });
}

// the reference's cell index std::lround(std::floor(v / cell)): an integral double below 2^63 in
// magnitude converts exactly, the rest (huge, NaN) goes through lround as there
long CellIndex(double v, double cell) {
  const double f = std::floor(v / cell);
  if (std::abs(f) < 9.0e18) return static_cast<long>(f);
  return std::lround(f);
}

// CellIndex through a multiplication by 1 / cell where that provably gives the same floor: with
// inv = fl(1/cell), q' = fl(v·inv) and q = fl(v/cell) both lie within 2.3e-16 |v/cell| of v/cell, so when
// q' is farther than 1e-15 (|q'| + 1) from every integer no integer separates them and
// floor(q) = floor(q'); otherwise (and for |q'| ≥ 2^50, NaN) the division itself
struct CellOf {
  double cell, inv;
  explicit CellOf(double c) : cell(c), inv(1.0 / c) {}
  long operator()(double v) const {
    const double q = v * inv;
    if (std::abs(q) < 0x1p50) {
      const double f = std::floor(q), frac = q - f, tol = 1e-15 * (std::abs(q) + 1.0);
      if (frac > tol && frac < 1.0 - tol) return static_cast<long>(f);
    }
    return CellIndex(v, cell);
  }
};

// the bounding box of the points, and whether every coordinate is finite
struct Bounds {
  Eigen::Vector3d lo, hi;
  bool finite = true;
};

Bounds PointBounds(const MapCloud& map, int threads) {
  const std::size_t t = static_cast<std::size_t>(std::max(threads, 1));
  std::vector<Bounds> part(t, Bounds{Eigen::Vector3d::Constant(INFINITY), Eigen::Vector3d::Constant(-INFINITY), true});
  ParallelChunks(map.p_W.size(), threads, [&](std::size_t b, std::size_t e, std::size_t w) {
    Bounds r = part[w];
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3d& p = map.p_W[i];
      r.finite = r.finite && std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
      r.lo = r.lo.cwiseMin(p), r.hi = r.hi.cwiseMax(p);
    }
    part[w] = r;
  });
  Bounds all = part[0];
  for (const Bounds& r : part)
    all.lo = all.lo.cwiseMin(r.lo), all.hi = all.hi.cwiseMax(r.hi), all.finite = all.finite && r.finite;
  return all;
}

// a · b, or kNoCode when it does not fit below kNoCode
std::uint64_t MulOrNone(std::uint64_t a, std::uint64_t b) {
  if (a == kNoCode || b == kNoCode) return kNoCode;
  if (a != 0 && b >= kNoCode / a) return kNoCode;
  return a * b;
}

// the codes of one axis: v − min (dense), or the rank among the distinct values (compressed); both
// preserve the order of v, so codes sort as the reference's signed cell indices
struct Axis {
  long min = 0;
  std::uint64_t size = 1;    // codes are [0, size); kNoCode when the span does not fit
  std::vector<long> values;  // sorted distinct values when compressed

  static Axis Dense(long lo, long hi) {
    Axis a;
    a.min = lo;
    const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
    a.size = span >= kNoCode - 1 ? kNoCode : span + 1;
    return a;
  }
  static Axis Compressed(std::vector<long> v) {
    Axis a;
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    a.values = std::move(v);
    a.size = a.values.size();
    return a;
  }
  std::uint64_t Code(long v) const {
    if (values.empty()) return static_cast<std::uint64_t>(v) - static_cast<std::uint64_t>(min);
    return static_cast<std::uint64_t>(std::lower_bound(values.begin(), values.end(), v) - values.begin());
  }
  // the code of (the value of `code`) + d, d ∈ {−1, 0, 1}, when some point may have it (else kNoCode)
  std::uint64_t Step(std::uint64_t code, int d) const {
    if (d == 0) return code;
    const std::uint64_t to = d < 0 ? code - 1 : code + 1;
    if ((d < 0 && code == 0) || (d > 0 && to >= size)) return kNoCode;
    if (values.empty()) return to;
    // adjacent distinct values are neighbours only when they differ by one
    const std::uint64_t gap = d < 0 ? static_cast<std::uint64_t>(values[code]) - static_cast<std::uint64_t>(values[to])
                                    : static_cast<std::uint64_t>(values[to]) - static_cast<std::uint64_t>(values[code]);
    return gap == 1 ? to : kNoCode;
  }
};

// per-axis [min, max] of the cell indices of all points: the cells of the bounding box when every
// coordinate is finite and its cells convert exactly (floor(v / cell) is monotone in v), else a scan
template <int kAxes>
void CellRanges(const MapCloud& map, const Bounds& box, const double* cell_m, int threads, long* lo, long* hi) {
  bool from_box = box.finite;
  for (int a = 0; a < kAxes && from_box; ++a) {
    const double f0 = std::floor(box.lo[a] / cell_m[a]), f1 = std::floor(box.hi[a] / cell_m[a]);
    from_box = std::abs(f0) < 9.0e18 && std::abs(f1) < 9.0e18;
  }
  if (from_box) {
    for (int a = 0; a < kAxes; ++a) {
      const long c0 = CellIndex(box.lo[a], cell_m[a]), c1 = CellIndex(box.hi[a], cell_m[a]);
      lo[a] = std::min(c0, c1), hi[a] = std::max(c0, c1);
    }
    return;
  }
  const std::size_t n = map.p_W.size();
  // per chunk [min..., max...], neutral for a chunk that gets no points
  std::array<long, 2 * kAxes> neutral;
  for (int a = 0; a < kAxes; ++a)
    neutral[a] = std::numeric_limits<long>::max(), neutral[kAxes + a] = std::numeric_limits<long>::min();
  std::vector<std::array<long, 2 * kAxes>> part(static_cast<std::size_t>(std::max(threads, 1)), neutral);
  ParallelChunks(n, threads, [&](std::size_t b, std::size_t e, std::size_t w) {
    std::array<long, 2 * kAxes> r = neutral;
    for (std::size_t i = b; i < e; ++i)
      for (int a = 0; a < kAxes; ++a) {
        const long c = CellIndex(map.p_W[i][a], cell_m[a]);
        r[a] = std::min(r[a], c), r[kAxes + a] = std::max(r[kAxes + a], c);
      }
    part[w] = r;
  });
  for (int a = 0; a < kAxes; ++a) lo[a] = std::numeric_limits<long>::max(), hi[a] = std::numeric_limits<long>::min();
  for (std::size_t w = 0; w < part.size(); ++w)
    for (int a = 0; a < kAxes; ++a) lo[a] = std::min(lo[a], part[w][a]), hi[a] = std::max(hi[a], part[w][kAxes + a]);
}

// stable LSD radix sort on the low `bits` bits of keys (11-bit digits), carrying `payload` when given
void RadixSort(std::vector<std::uint64_t>* keys, std::vector<Index>* payload, int bits) {
  constexpr int kDigit = 11;
  const std::size_t n = keys->size();
  std::vector<std::uint64_t> k2(n);
  std::vector<Index> p2(payload ? n : 0);
  std::vector<std::size_t> count(std::size_t{1} << kDigit);
  for (int shift = 0; shift < bits; shift += kDigit) {
    // histogram of this digit, exclusive prefix, stable scatter
    std::fill(count.begin(), count.end(), 0);
    for (const std::uint64_t k : *keys) ++count[(k >> shift) & ((1u << kDigit) - 1)];
    std::size_t sum = 0;
    for (auto& c : count) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t to = count[((*keys)[i] >> shift) & ((1u << kDigit) - 1)]++;
      k2[to] = (*keys)[i];
      if (payload) p2[to] = (*payload)[i];
    }
    keys->swap(k2);
    if (payload) payload->swap(p2);
  }
}

int BitsOf(std::uint64_t size) { return size <= 1 ? 0 : static_cast<int>(std::bit_width(size - 1)); }

// #Cells: distinct 3D cells, on a bitmap of the cell grid when small, else radix-sorted keys, else
// (a grid beyond 2^64 cells) the reference's tuple sort
int CountCells3d(const MapCloud& map, const Bounds& box, double cell_m, int threads) {
  const std::size_t n = map.p_W.size();
  const double cells[3] = {cell_m, cell_m, cell_m};
  long lo[3], hi[3];
  CellRanges<3>(map, box, cells, threads, lo, hi);
  const CellOf cell_of(cell_m);
  const Axis ax = Axis::Dense(lo[0], hi[0]), ay = Axis::Dense(lo[1], hi[1]), az = Axis::Dense(lo[2], hi[2]);
  const std::uint64_t total = MulOrNone(MulOrNone(ax.size, ay.size), az.size);
  const auto key = [&](const Eigen::Vector3d& p) {
    return (ax.Code(cell_of(p.x())) * ay.size + ay.Code(cell_of(p.y()))) * az.size + az.Code(cell_of(p.z()));
  };
  const std::uint64_t bitmap_budget = std::max<std::uint64_t>(std::uint64_t{1} << 26,
                                                              16 * static_cast<std::uint64_t>(n));
  if (total <= bitmap_budget) {
    // mark each point's cell (relaxed atomics: setting a bit is order-free), then count the bits
    std::vector<std::uint64_t> bits((total + 63) / 64, 0);
    ParallelChunks(n, threads, [&](std::size_t b, std::size_t e, std::size_t) {
      for (std::size_t i = b; i < e; ++i) {
        const std::uint64_t k = key(map.p_W[i]);
        const std::uint64_t mask = std::uint64_t{1} << (k & 63);
        std::atomic_ref<std::uint64_t> word(bits[k >> 6]);
        if ((word.load(std::memory_order_relaxed) & mask) == 0) word.fetch_or(mask, std::memory_order_relaxed);
      }
    });
    std::uint64_t count = 0;
    for (const std::uint64_t w : bits) count += static_cast<std::uint64_t>(std::popcount(w));
    return static_cast<int>(count);
  }
  if (total != kNoCode) {
    // the keys, radix-sorted on their significant bits, then the distinct ones counted
    std::vector<std::uint64_t> keys(n);
    ParallelChunks(n, threads, [&](std::size_t b, std::size_t e, std::size_t) {
      for (std::size_t i = b; i < e; ++i) keys[i] = key(map.p_W[i]);
    });
    RadixSort(&keys, nullptr, BitsOf(total));
    return static_cast<int>(std::unique(keys.begin(), keys.end()) - keys.begin());
  }
  std::vector<std::tuple<long, long, long>> all;
  all.reserve(n);
  for (const auto& p : map.p_W)
    all.emplace_back(CellIndex(p.x(), cell_m), CellIndex(p.y(), cell_m), CellIndex(p.z(), cell_m));
  std::sort(all.begin(), all.end());
  return static_cast<int>(std::unique(all.begin(), all.end()) - all.begin());
}

// the 2D grid: point indices sorted by (cx, cy, submap, index), with the ranges of each cell and of
// each (cell, submap) group
struct Grid2d {
  struct Group {
    int submap;
    Index begin, end;  // into order
  };
  struct Cell {
    std::uint64_t code;  // ix · ny + iy
    Index begin, end;    // into order
    Index first_group, group_end;
  };
  Axis ax, ay;
  std::vector<Index> order;
  std::vector<Cell> cells;  // in code order
  std::vector<Group> groups;
  std::vector<std::int32_t> cell_of_code;  // dense grids: the cell of each code, −1 for none

  // the cell at code offsets (dx, dy) from `c`, or nullptr
  const Cell* Neighbour(const Cell& c, int dx, int dy) const {
    const std::uint64_t ix = ax.Step(c.code / ay.size, dx), iy = ay.Step(c.code % ay.size, dy);
    if (ix == kNoCode || iy == kNoCode) return nullptr;
    const std::uint64_t code = ix * ay.size + iy;
    if (!cell_of_code.empty()) {
      const std::int32_t k = cell_of_code[code];
      return k < 0 ? nullptr : &cells[static_cast<std::size_t>(k)];
    }
    const auto it = std::lower_bound(cells.begin(), cells.end(), code,
                                     [](const Cell& a, std::uint64_t v) { return a.code < v; });
    return it != cells.end() && it->code == code ? &*it : nullptr;
  }
};

// the axes of the 2D grid: dense offsets from the smallest cell, or (spans beyond 2^64 cells) the ranks of
// the distinct values (at most n each, so n² < 2^64 codes)
void GridAxes(const MapCloud& map, const Bounds& box, double cell_m, int threads, Grid2d* g) {
  const std::size_t n = map.p_W.size();
  const double cells2[2] = {cell_m, cell_m};
  long lo[2], hi[2];
  CellRanges<2>(map, box, cells2, threads, lo, hi);
  g->ax = Axis::Dense(lo[0], hi[0]);
  g->ay = Axis::Dense(lo[1], hi[1]);
  if (MulOrNone(g->ax.size, g->ay.size) != kNoCode) return;
  std::vector<long> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = CellIndex(map.p_W[i].x(), cell_m);
  g->ax = Axis::Compressed(std::move(v));
  v.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) v[i] = CellIndex(map.p_W[i].y(), cell_m);
  g->ay = Axis::Compressed(std::move(v));
}

// dense grids: a counting sort by cell, stable (per-chunk histograms over contiguous chunks, offsets in
// (code, chunk) order, each chunk scattered in index order); the cells and cell_of_code
template <class Code>
void CountingSortByCell(const MapCloud& map, std::uint64_t total, const Code& code, int t, Grid2d* g) {
  const std::size_t n = map.p_W.size();
  std::vector<std::uint32_t> codes(n);
  const std::size_t chunks = std::min<std::size_t>(static_cast<std::size_t>(t), std::max<std::size_t>(n, 1));
  std::vector<std::vector<Index>> offset(chunks, std::vector<Index>(total, 0));
  ParallelChunks(n, t, [&](std::size_t b, std::size_t e, std::size_t w) {
    for (std::size_t i = b; i < e; ++i) {
      codes[i] = static_cast<std::uint32_t>(code(map.p_W[i]));
      ++offset[w][codes[i]];
    }
  });
  g->cell_of_code.assign(total, -1);
  Index sum = 0;
  for (std::uint64_t c = 0; c < total; ++c) {
    const Index begin = sum;
    for (auto& o : offset) sum += std::exchange(o[c], sum);
    if (sum > begin) {
      g->cell_of_code[c] = static_cast<std::int32_t>(g->cells.size());
      g->cells.push_back({c, begin, sum, 0, 0});
    }
  }
  ParallelChunks(n, t, [&](std::size_t b, std::size_t e, std::size_t w) {
    for (std::size_t i = b; i < e; ++i) g->order[offset[w][codes[i]]++] = static_cast<Index>(i);
  });
}

// sparse grids: (code, index) radix-sorted on the code's significant bits (stable: index order kept)
template <class Code>
void RadixSortByCell(const MapCloud& map, std::uint64_t total, const Code& code, int t, Grid2d* g) {
  const std::size_t n = map.p_W.size();
  std::vector<std::uint64_t> codes(n);
  ParallelChunks(n, t, [&](std::size_t b, std::size_t e, std::size_t) {
    for (std::size_t i = b; i < e; ++i) codes[i] = code(map.p_W[i]), g->order[i] = static_cast<Index>(i);
  });
  RadixSort(&codes, &g->order, BitsOf(total));
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k + 1;
    while (e < n && codes[e] == codes[k]) ++e;
    g->cells.push_back({codes[k], static_cast<Index>(k), static_cast<Index>(e), 0, 0});
    k = e;
  }
}

// inside each cell: the points by submap (stable, so each group keeps index order), then the groups
void GroupBySubmap(const MapCloud& map, int t, Grid2d* g) {
  std::vector<Index> group_count(g->cells.size());
  ParallelBlocks(g->cells.size(), t, 512, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      const auto first = g->order.begin() + g->cells[c].begin, last = g->order.begin() + g->cells[c].end;
      const auto by_submap = [&](Index i, Index j) { return map.submap_id[i] < map.submap_id[j]; };
      if (!std::is_sorted(first, last, by_submap)) std::stable_sort(first, last, by_submap);
      Index count = 1;
      for (auto it = first + 1; it < last; ++it) count += map.submap_id[*it] != map.submap_id[*(it - 1)];
      group_count[c] = count;
    }
  });
  Index sum = 0;
  for (std::size_t c = 0; c < g->cells.size(); ++c) {
    g->cells[c].first_group = sum;
    sum += group_count[c];
    g->cells[c].group_end = sum;
  }
  g->groups.resize(sum);
  ParallelBlocks(g->cells.size(), t, 512, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      Index out = g->cells[c].first_group;
      for (Index k = g->cells[c].begin; k < g->cells[c].end;) {
        Index e2 = k + 1;
        const int id = map.submap_id[g->order[k]];
        while (e2 < g->cells[c].end && map.submap_id[g->order[e2]] == id) ++e2;
        g->groups[out++] = {id, k, e2};
        k = e2;
      }
    }
  });
}

Grid2d BuildGrid2d(const MapCloud& map, const Bounds& box, double cell_m, int threads) {
  const int t = std::max(threads, 1);
  Grid2d g;
  GridAxes(map, box, cell_m, threads, &g);
  const CellOf cell_of(cell_m);
  const std::uint64_t total = g.ax.size * g.ay.size;
  const auto code = [&](const Eigen::Vector3d& p) {
    return g.ax.Code(cell_of(p.x())) * g.ay.size + g.ay.Code(cell_of(p.y()));
  };
  const std::uint64_t dense_budget = std::max<std::uint64_t>(std::uint64_t{1} << 22, map.p_W.size() / 2);
  g.order.resize(map.p_W.size());
  if (total <= dense_budget)
    CountingSortByCell(map, total, code, t, &g);
  else
    RadixSortByCell(map, total, code, t, &g);
  GroupBySubmap(map, t, &g);
  return g;
}

// per-thread scratch of the CBEE of one cell: the subsampled neighbourhood points, by submap
struct CbeeScratch {
  struct Set {
    int submap;
    std::size_t begin, end;  // into points
  };
  std::vector<std::pair<int, Index>> members;  // (submap, group) of the 3×3 neighbourhood
  std::vector<Eigen::Vector3d> points;
  std::vector<Set> sets;
};

// the CBEE value of one cell seen by ≥ 2 submaps (the reference's cell_sum / draws)
double CellCbee(const MapCloud& map, const Grid2d& g, const Grid2d::Cell& c, const ConsistencyOptions& o,
                CbeeScratch* s) {
  const auto keep_of = [&](const Grid2d::Group& grp) {
    return std::min<std::size_t>(grp.end - grp.begin, static_cast<std::size_t>(o.points_per_submap_cell));
  };
  // the neighbourhood's groups, by submap (stable: the centre cell's first, whose points are likely the
  // closest, so that the scans below stop early)
  static constexpr int kOffsets[9][2] = {{0, 0}, {-1, -1}, {-1, 0}, {-1, 1}, {0, -1}, {0, 1}, {1, -1}, {1, 0}, {1, 1}};
  s->members.clear();
  for (const auto& [dx, dy] : kOffsets) {
    const Grid2d::Cell* nc = g.Neighbour(c, dx, dy);
    if (nc == nullptr) continue;
    for (Index k = nc->first_group; k < nc->group_end; ++k) s->members.emplace_back(g.groups[k].submap, k);
  }
  std::stable_sort(s->members.begin(), s->members.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  // their subsamples (fixed stride), one contiguous set of points per submap
  s->points.clear();
  s->sets.clear();
  for (std::size_t k = 0; k < s->members.size(); ++k) {
    if (k == 0 || s->members[k].first != s->members[k - 1].first)
      s->sets.push_back({s->members[k].first, s->points.size(), 0});
    const Grid2d::Group& grp = g.groups[s->members[k].second];
    const std::size_t size = grp.end - grp.begin, keep = keep_of(grp);
    for (std::size_t j = 0; j < keep; ++j) s->points.push_back(map.p_W[g.order[grp.begin + j * size / keep]]);
    s->sets.back().end = s->points.size();
  }
  // per draw: the largest over (m, n) of the smallest squared distance, one square root at the end; the
  // pair that gave the largest in the previous draw goes first (a large maximum early stops more scans)
  double cell_sum = 0;
  std::size_t lead_group = c.first_group, lead_set = s->sets.size();
  for (int d = 0; d < o.draws; ++d) {
    double worst_sq = 0;
    std::size_t worst_group = lead_group, worst_set = lead_set;
    const auto pair = [&](std::size_t k, std::size_t si) {
      const Grid2d::Group& grp = g.groups[k];
      const CbeeScratch::Set& set = s->sets[si];
      if (set.submap == grp.submap) return;
      const std::size_t size = grp.end - grp.begin, keep = keep_of(grp);
      const Eigen::Vector3d& p = map.p_W[g.order[grp.begin + (static_cast<std::size_t>(d) % keep) * size / keep]];
      double best_sq = INFINITY;
      for (std::size_t j = set.begin; j < set.end; ++j) {
        const double sq = (s->points[j] - p).squaredNorm();
        if (sq < best_sq) {
          best_sq = sq;
          if (best_sq <= worst_sq) return;  // this pair can no longer raise the maximum
        }
      }
      if (worst_sq < best_sq) worst_sq = best_sq, worst_group = k, worst_set = si;
    };
    if (lead_set < s->sets.size()) pair(lead_group, lead_set);
    for (std::size_t k = c.first_group; k < c.group_end; ++k)
      for (std::size_t si = 0; si < s->sets.size(); ++si)
        if (k != lead_group || si != lead_set) pair(k, si);
    cell_sum += std::sqrt(worst_sq);
    lead_group = worst_group, lead_set = worst_set;
  }
  return cell_sum / o.draws;
}

}  // namespace

ConsistencyMetrics EvaluateConsistencyFast(const MapCloud& map, const ConsistencyOptions& o, int threads) {
  ConsistencyMetrics m;
  const std::size_t n = map.p_W.size();
  SEATWIN_DEMAND(map.submap_id.size() == n);
  if (n == 0) return m;
  if (n >= (std::size_t{1} << 32)) return EvaluateConsistency(map, o);
  SEATWIN_DEMAND(!o.compute_cbee || o.draws < 1 || o.points_per_submap_cell >= 1);
  const int t = std::max(threads, 1);
  // 3D occupancy: #Cells
  const Bounds box = PointBounds(map, t);
  m.cells_3d = CountCells3d(map, box, o.cell_3d_m, t);
  // 2D grid, then per cell seen by ≥ 2 submaps its depth std and CBEE value, each in its own slot
  const Grid2d g = BuildGrid2d(map, box, o.cell_2d_m, t);
  std::vector<double> std_m(g.cells.size(), 0.0), cbee_m(g.cells.size(), 0.0);
  ParallelBlocks(g.cells.size(), t, 64, [&](std::size_t b, std::size_t e) {
    CbeeScratch scratch;
    for (std::size_t k = b; k < e; ++k) {
      const Grid2d::Cell& c = g.cells[k];
      if (c.group_end - c.first_group < 2) continue;
      // depth std over the cell's points in (submap, index) order
      double s = 0, s2 = 0;
      int count = 0;
      for (Index i = c.begin; i < c.end; ++i) {
        const double z = map.p_W[g.order[i]].z();
        s += z, s2 += z * z, ++count;
      }
      const double mean = s / count;
      std_m[k] = std::sqrt(std::max(0.0, s2 / count - mean * mean));
      if (o.compute_cbee) cbee_m[k] = CellCbee(map, g, c, o, &scratch);
    }
  });
  // sums in cell order, as the reference adds them
  double std_sum = 0;
  int std_cells = 0;
  for (std::size_t k = 0; k < g.cells.size(); ++k) {
    if (g.cells[k].group_end - g.cells[k].first_group < 2) continue;
    std_sum += std_m[k];
    ++std_cells;
  }
  m.grid_std_mean_m = std_cells ? std_sum / std_cells : 0.0;
  if (!o.compute_cbee) return m;
  double sum_sq = 0;
  int cells = 0;
  for (std::size_t k = 0; k < g.cells.size(); ++k) {
    if (g.cells[k].group_end - g.cells[k].first_group < 2) continue;
    const double value = cbee_m[k];
    if (value > 0) {
      sum_sq += value * value;
      ++cells;
    }
  }
  m.cbee_cells = cells;
  m.cbee_rms_m = cells ? std::sqrt(sum_sq / cells) : 0.0;
  return m;
}

std::optional<double> RegistrationNoiseNees(const slam::RegistrationRecord& r, const sim::PoseVec& q_true) {
  if (r.dof < 1 || r.U.rows() != r.dof || r.U.cols() != 6) return std::nullopt;
  const Eigen::VectorXd u = r.U * sim::PoseDifference(r.result.q, q_true);  // u = U (q̂ ⊖ q_true)
  const Eigen::MatrixXd S = r.U * r.R * r.U.transpose();                    // U R Uᵀ
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const double nees = u.dot(llt.solve(u));
  if (!std::isfinite(nees)) return std::nullopt;
  return nees;
}

}  // namespace seatwin::eval
