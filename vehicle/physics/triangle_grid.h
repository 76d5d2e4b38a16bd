#pragma once
/// @file
/// A uniform horizontal grid over a scene's triangles, so that the collision world (collision_world.h)
/// only turns the triangles near the vehicle into Bullet shapes.
///
/// Frame: W (NED, metres). Cell (i, j) covers x ∈ [x0 + i·c, x0 + (i+1)·c), y likewise. A triangle is listed
/// in every cell its xy bounding box overlaps. Each cell stores its triangles as runs of consecutive
/// indices (object, first, last+1): a generated height-field mesh, whose triangles are ordered row by row,
/// costs a few runs per cell instead of one index per triangle (the 1 km² seabed fits in megabytes).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "scenes/scene.h"

namespace seatwin::vehicle::physics {

/// A run of consecutive triangles [begin, end) of one scene object.
struct TriangleRun {
  std::int32_t object = 0;
  std::int32_t begin = 0;
  std::int32_t end = 0;
};

/// One grid cell: its triangle runs and their vertical extent.
struct GridCell {
  std::vector<TriangleRun> runs;
  float z_min = 0.0f;  ///< smallest vertex z of the listed triangles (W, m)
  float z_max = 0.0f;  ///< largest vertex z
  std::int64_t triangle_count = 0;
};

/// The grid (immutable after construction).
class TriangleGrid {
 public:
  /// Indexes every triangle of `scene`. The cell size is raised as needed so that there are at most
  /// `max_cells` cells. The scene must outlive the grid (triangles are referenced, not copied).
  /// @pre cell_size_m > 0
  TriangleGrid(const scenes::Scene& scene, double cell_size_m, std::int64_t max_cells = 4'000'000);

  /// Linear indices of the non-empty cells overlapping the box [lo, hi] (W, m) in xy whose z extent
  /// overlaps [lo.z, hi.z].
  std::vector<std::int64_t> CellsOverlapping(const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W) const;

  const GridCell& cell(std::int64_t index) const { return cells_[static_cast<std::size_t>(index)]; }
  const scenes::Scene& scene() const { return *scene_; }
  double cell_size_m() const { return cell_m_; }
  std::int64_t cell_count() const { return static_cast<std::int64_t>(cells_.size()); }
  bool empty() const { return cells_.empty(); }

 private:
  const scenes::Scene* scene_;
  double cell_m_ = 1.0;
  double x0_ = 0.0, y0_ = 0.0;
  std::int64_t nx_ = 0, ny_ = 0;
  std::vector<GridCell> cells_;
};

}  // namespace seatwin::vehicle::physics
