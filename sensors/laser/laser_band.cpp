#include "sensors/laser/laser_band.h"

#include <algorithm>

namespace seatwin::sensors::laser {

float BandImage::At(int u, int v) const {
  for (std::size_t s = row_first[v]; s < row_first[v + 1]; ++s) {
    const Segment& g = segments[s];
    if (u < g.begin) break;
    if (u < g.end) return dn[g.offset + (u - g.begin)];
  }
  return unformed_dn;
}

void BandLayoutBuilder::AddSpan(int v_lo, int v_hi, int u_lo, int u_hi) {
  u_lo = std::max(u_lo, 0);
  u_hi = std::min(u_hi, width_ - 1);
  if (u_lo > u_hi) return;
  for (int v = std::max(v_lo, 0); v <= std::min(v_hi, height_ - 1); ++v) {
    std::vector<std::pair<int, int>>& r = rows_[v];
    // consecutive deposits along the stripe overlap: grow the last span instead of adding one
    if (!r.empty() && u_lo <= r.back().second + 1 && u_hi >= r.back().first - 1) {
      r.back().first = std::min(r.back().first, u_lo);
      r.back().second = std::max(r.back().second, u_hi);
    } else {
      r.emplace_back(u_lo, u_hi);
    }
  }
}

BandImage BandLayoutBuilder::Build() {
  BandImage b;
  b.width = width_;
  b.height = height_;
  b.row_first.reserve(height_ + 1);
  std::size_t offset = 0;
  for (int v = 0; v < height_; ++v) {
    b.row_first.push_back(b.segments.size());
    std::vector<std::pair<int, int>>& r = rows_[v];
    std::sort(r.begin(), r.end());
    for (std::size_t i = 0; i < r.size();) {
      int lo = r[i].first, hi = r[i].second;
      for (++i; i < r.size() && r[i].first <= hi + 1; ++i) hi = std::max(hi, r[i].second);
      b.segments.push_back({lo, hi + 1, offset});
      offset += static_cast<std::size_t>(hi + 1 - lo);
    }
  }
  b.row_first.push_back(b.segments.size());
  b.dn.assign(offset, 0.0f);
  return b;
}

}  // namespace seatwin::sensors::laser
