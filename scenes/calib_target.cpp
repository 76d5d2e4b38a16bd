#include "scenes/calib_target.h"

#include <cmath>
#include <limits>

namespace seatwin::scenes {

double ChessboardAlbedo(const ChessboardTarget& b, const Eigen::Vector2d& p_T) {
  const double s = b.square_m;
  const double x0 = -s - b.margin_m, x1 = (b.squares_x - 1) * s + b.margin_m;
  const double y0 = -s - b.margin_m, y1 = (b.squares_y - 1) * s + b.margin_m;
  if (!(p_T.x() >= x0 && p_T.x() <= x1 && p_T.y() >= y0 && p_T.y() <= y1))
    return std::numeric_limits<double>::quiet_NaN();
  const int i = static_cast<int>(std::floor(p_T.x() / s)) + 1;
  const int j = static_cast<int>(std::floor(p_T.y() / s)) + 1;
  if (i < 0 || j < 0 || i >= b.squares_x || j >= b.squares_y) return b.albedo_light;  // margin
  return (i + j) % 2 == 0 ? b.albedo_dark : b.albedo_light;
}

int ChessboardSquare(const ChessboardTarget& b, const Eigen::Vector2d& p_T) {
  const double i = std::floor(p_T.x() / b.square_m) + 1.0, j = std::floor(p_T.y() / b.square_m) + 1.0;
  if (!(i >= 0.0 && j >= 0.0 && i < b.squares_x && j < b.squares_y)) return -1;
  return static_cast<int>(i) + static_cast<int>(j) * b.squares_x;
}

std::vector<Eigen::Vector3d> ChessboardCorners_T(const ChessboardTarget& b) {
  std::vector<Eigen::Vector3d> c;
  c.reserve(static_cast<size_t>(b.InnerCornersX()) * b.InnerCornersY());
  for (int y = 0; y < b.InnerCornersY(); ++y)
    for (int x = 0; x < b.InnerCornersX(); ++x) c.emplace_back(x * b.square_m, y * b.square_m, 0.0);
  return c;
}

PlacedChessboard AddChessboard(Scene* scene, const ChessboardTarget& b, const Eigen::Isometry3d& X_WT, int material_id,
                               const std::string& name) {
  const double s = b.square_m;
  const double x0 = -s - b.margin_m, x1 = (b.squares_x - 1) * s + b.margin_m;
  const double y0 = -s - b.margin_m, y1 = (b.squares_y - 1) * s + b.margin_m;
  SceneObject o;
  o.name = name;
  o.material_id = material_id;
  for (const Eigen::Vector2d& q :
       {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)})
    o.mesh.vertices.push_back((X_WT * Eigen::Vector3d(q.x(), q.y(), 0.0)).cast<float>());
  o.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  scene->objects.push_back(std::move(o));
  return PlacedChessboard{b, X_WT, static_cast<int>(scene->objects.size()) - 1};
}

}  // namespace seatwin::scenes
