#include "vehicle/physics/triangle_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seatwin::vehicle::physics {

TriangleGrid::TriangleGrid(const scenes::Scene& scene, double cell_size_m, std::int64_t max_cells)
    : scene_(&scene), cell_m_(cell_size_m) {
  // xy bounds of all vertices
  double x_lo = std::numeric_limits<double>::infinity(), y_lo = x_lo;
  double x_hi = -x_lo, y_hi = -x_lo;
  bool any = false;
  for (const auto& obj : scene.objects) {
    if (obj.mesh.triangles.empty()) continue;
    for (const auto& v : obj.mesh.vertices) {
      x_lo = std::min(x_lo, double(v.x()));
      x_hi = std::max(x_hi, double(v.x()));
      y_lo = std::min(y_lo, double(v.y()));
      y_hi = std::max(y_hi, double(v.y()));
      any = true;
    }
  }
  if (!any) return;
  // grid dimensions, the cell grown until the count fits
  x0_ = x_lo;
  y0_ = y_lo;
  auto dims = [&](double c, std::int64_t* nx, std::int64_t* ny) {
    *nx = static_cast<std::int64_t>(std::floor((x_hi - x_lo) / c)) + 1;
    *ny = static_cast<std::int64_t>(std::floor((y_hi - y_lo) / c)) + 1;
  };
  dims(cell_m_, &nx_, &ny_);
  while (nx_ * ny_ > max_cells) {
    cell_m_ *= 2.0;
    dims(cell_m_, &nx_, &ny_);
  }
  cells_.resize(static_cast<std::size_t>(nx_ * ny_));
  for (auto& c : cells_) {
    c.z_min = std::numeric_limits<float>::infinity();
    c.z_max = -std::numeric_limits<float>::infinity();
  }
  // list each triangle in the cells its xy box overlaps, extending the last run when consecutive
  const double inv = 1.0 / cell_m_;
  for (std::size_t o = 0; o < scene.objects.size(); ++o) {
    const auto& mesh = scene.objects[o].mesh;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const Eigen::Vector3f& a = mesh.vertices[tri[0]];
      const Eigen::Vector3f& b = mesh.vertices[tri[1]];
      const Eigen::Vector3f& c = mesh.vertices[tri[2]];
      const Eigen::Vector3f lo = a.cwiseMin(b).cwiseMin(c);
      const Eigen::Vector3f hi = a.cwiseMax(b).cwiseMax(c);
      const std::int64_t i0 = std::clamp<std::int64_t>(std::int64_t((lo.x() - x0_) * inv), 0, nx_ - 1);
      const std::int64_t i1 = std::clamp<std::int64_t>(std::int64_t((hi.x() - x0_) * inv), 0, nx_ - 1);
      const std::int64_t j0 = std::clamp<std::int64_t>(std::int64_t((lo.y() - y0_) * inv), 0, ny_ - 1);
      const std::int64_t j1 = std::clamp<std::int64_t>(std::int64_t((hi.y() - y0_) * inv), 0, ny_ - 1);
      for (std::int64_t j = j0; j <= j1; ++j) {
        for (std::int64_t i = i0; i <= i1; ++i) {
          GridCell& cell = cells_[static_cast<std::size_t>(j * nx_ + i)];
          const auto ti = static_cast<std::int32_t>(t);
          const auto oi = static_cast<std::int32_t>(o);
          if (!cell.runs.empty() && cell.runs.back().object == oi && cell.runs.back().end == ti) {
            cell.runs.back().end = ti + 1;
          } else {
            cell.runs.push_back({oi, ti, ti + 1});
          }
          cell.z_min = std::min(cell.z_min, lo.z());
          cell.z_max = std::max(cell.z_max, hi.z());
          ++cell.triangle_count;
        }
      }
    }
  }
  for (auto& c : cells_) c.runs.shrink_to_fit();
}

std::vector<std::int64_t> TriangleGrid::CellsOverlapping(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  std::vector<std::int64_t> out;
  if (cells_.empty()) return out;
  const double inv = 1.0 / cell_m_;
  const double fx0 = std::floor((lo.x() - x0_) * inv), fx1 = std::floor((hi.x() - x0_) * inv);
  const double fy0 = std::floor((lo.y() - y0_) * inv), fy1 = std::floor((hi.y() - y0_) * inv);
  // outside the grid entirely
  if (fx1 < 0 || fy1 < 0 || fx0 > double(nx_ - 1) || fy0 > double(ny_ - 1)) return out;
  const std::int64_t i0 = std::max<std::int64_t>(0, std::int64_t(fx0));
  const std::int64_t i1 = std::min<std::int64_t>(nx_ - 1, std::int64_t(fx1));
  const std::int64_t j0 = std::max<std::int64_t>(0, std::int64_t(fy0));
  const std::int64_t j1 = std::min<std::int64_t>(ny_ - 1, std::int64_t(fy1));
  for (std::int64_t j = j0; j <= j1; ++j) {
    for (std::int64_t i = i0; i <= i1; ++i) {
      const std::int64_t k = j * nx_ + i;
      const GridCell& c = cells_[static_cast<std::size_t>(k)];
      if (c.triangle_count == 0) continue;
      if (double(c.z_max) < lo.z() || double(c.z_min) > hi.z()) continue;
      out.push_back(k);
    }
  }
  return out;
}

}  // namespace seatwin::vehicle::physics
