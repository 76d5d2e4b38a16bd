#include "slam/boundary.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace seatwin::slam {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double SignedArea(const std::vector<Vector2d>& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vector2d& a = p[i];
    const Vector2d& b = p[(i + 1) % p.size()];
    s += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * s;
}

}  // namespace

double BoundaryVolume::Area() const { return polygon_xy_W.size() < 3 ? 0.0 : std::abs(SignedArea(polygon_xy_W)); }

BoundaryVolume ComputeBoundary(const std::vector<Eigen::Vector3d>& p_W) {
  if (p_W.empty()) return {};
  std::vector<Vector2d> pts;
  pts.reserve(p_W.size());
  double z_min = p_W.front().z(), z_max = p_W.front().z();
  for (const auto& p : p_W) {
    pts.emplace_back(p.x(), p.y());
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  BoundaryScratch scratch;
  return ComputeBoundaryXy(&pts, z_min, z_max, &scratch);
}

namespace {

bool LexLess(const Vector2d& a, const Vector2d& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); }

// lexicographic sort of *pts; the bucket path yields exactly std::sort's order when equivalent points are
// bitwise identical (finite, no ±0 coordinate), since the sorted sequence is then unique
void SortLex(std::vector<Vector2d>* pts, BoundaryScratch* scratch) {
  const std::size_t n = pts->size();
  auto& v = *pts;
  const auto fallback = [&] { std::sort(v.begin(), v.end(), LexLess); };
  if (n < 256) return fallback();
  double x_min = v[0].x(), x_max = v[0].x();
  bool plain = true;
  for (const auto& p : v) {
    plain = plain && std::isfinite(p.x()) && std::isfinite(p.y()) && p.x() != 0.0 && p.y() != 0.0;
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
  }
  const double span = x_max - x_min;
  if (!plain || !(span > 0.0) || !std::isfinite(span)) return fallback();
  // bucket b(x) = floor((x − x_min)·scale) is non-decreasing in x (each step rounds monotonically)
  const std::size_t nb = n / 4;
  const double scale = static_cast<double>(nb) / span;
  if (!std::isfinite(scale)) return fallback();
  const auto bucket_of = [&](double x) {
    const double t = (x - x_min) * scale;
    return t >= static_cast<double>(nb - 1) ? nb - 1 : static_cast<std::size_t>(t);
  };
  auto& start = scratch->bucket;
  start.assign(nb + 1, 0);
  for (const auto& p : v) ++start[bucket_of(p.x()) + 1];
  for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
  auto& out = scratch->sorted;
  out.resize(n);
  for (const auto& p : v) out[start[bucket_of(p.x())]++] = p;
  // start[b] is now the end of bucket b
  std::size_t begin = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t end = start[b];
    if (end - begin > 1)
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(begin), out.begin() + static_cast<std::ptrdiff_t>(end),
                LexLess);
    begin = end;
  }
  v.swap(out);
}

}  // namespace

BoundaryVolume ComputeBoundaryXy(std::vector<Vector2d>* xy, double z_min_m, double z_max_m, BoundaryScratch* scratch) {
  BoundaryVolume B;
  if (xy->empty()) return B;
  B.z_min_m = z_min_m;
  B.z_max_m = z_max_m;
  // monotone chain
  SortLex(xy, scratch);
  auto& pts = *xy;
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) {
    B.polygon_xy_W = pts;
    return B;
  }
  auto& hull = scratch->hull;
  hull.resize(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  B.polygon_xy_W.assign(hull.begin(), hull.begin() + static_cast<std::ptrdiff_t>(k - 1));
  return B;
}

double ConvexIntersectionArea(const std::vector<Vector2d>& a, const std::vector<Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  std::vector<Vector2d> out = a;
  // clip polygon a by each edge of b (b counter-clockwise)
  const bool ccw = SignedArea(b) > 0;
  for (std::size_t i = 0; i < b.size() && !out.empty(); ++i) {
    const Vector2d& e0 = b[i];
    const Vector2d& e1 = b[(i + 1) % b.size()];
    const auto inside = [&](const Vector2d& p) { return ccw ? Cross(e0, e1, p) >= 0 : Cross(e0, e1, p) <= 0; };
    std::vector<Vector2d> in = std::move(out);
    out.clear();
    for (std::size_t j = 0; j < in.size(); ++j) {
      const Vector2d& p = in[j];
      const Vector2d& q = in[(j + 1) % in.size()];
      const bool pi = inside(p), qi = inside(q);
      if (pi) out.push_back(p);
      if (pi != qi) {
        const double cp = Cross(e0, e1, p), cq = Cross(e0, e1, q);
        out.push_back(p + (q - p) * (cp / (cp - cq)));
      }
    }
  }
  return out.size() < 3 ? 0.0 : std::abs(SignedArea(out));
}

double BoundaryOverlapFraction(const BoundaryVolume& a, const BoundaryVolume& b, double min_thickness_m) {
  const auto padded = [&](const BoundaryVolume& v) {
    const double mid = 0.5 * (v.z_min_m + v.z_max_m);
    const double half = 0.5 * std::max(v.z_max_m - v.z_min_m, min_thickness_m);
    return std::pair<double, double>{mid - half, mid + half};
  };
  const auto [a0, a1] = padded(a);
  const auto [b0, b1] = padded(b);
  const double dz = std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
  const double vol_a = a.Area() * (a1 - a0), vol_b = b.Area() * (b1 - b0);
  const double v_min = std::min(vol_a, vol_b);
  if (v_min <= 0.0) return 0.0;
  return std::clamp(ConvexIntersectionArea(a.polygon_xy_W, b.polygon_xy_W) * dz / v_min, 0.0, 1.0);
}

BoundaryVolume MoveBoundary(const BoundaryVolume& B, const sim::PoseVec& X_old, const sim::PoseVec& X_new) {
  // planar rigid motion: p' = t_new + Rz(ψ_new − ψ_old)·(p − t_old)
  const double dpsi = X_new(5) - X_old(5);
  const Eigen::Rotation2Dd R(dpsi);
  BoundaryVolume out;
  for (const auto& p : B.polygon_xy_W) out.polygon_xy_W.push_back(X_new.head<2>() + R * (p - X_old.head<2>()));
  out.z_min_m = B.z_min_m + X_new(2) - X_old(2);
  out.z_max_m = B.z_max_m + X_new(2) - X_old(2);
  return out;
}

}  // namespace seatwin::slam
