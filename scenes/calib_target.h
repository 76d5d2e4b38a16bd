#pragma once
/// @file
/// A chessboard calibration target (Palomer Ch.6 §4.1.1, §4.1.3): a flat board with a printed albedo
/// pattern, as a scene object (its mesh, two triangles) plus the pattern a renderer evaluates at a hit.
///
/// Target frame T: origin at the first inner corner, x_T along a row of inner corners, y_T along a column,
/// z_T = x_T × y_T the board normal; the printed surface is z_T = 0, metres. Square (i, j) (i along x_T,
/// j along y_T, both from 0) covers x_T ∈ [(i − 1)·s, i·s), y_T ∈ [(j − 1)·s, j·s); it is dark when i + j is
/// even. A light margin of `margin_m` surrounds the squares (OpenCV's detector needs the white border).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "scenes/scene.h"

namespace seatwin::scenes {

/// The board's layout and its two albedos (Lambertian, at the camera's band).
struct ChessboardTarget {
  int squares_x = 10;  ///< squares along x_T (inner corners: squares_x − 1)
  int squares_y = 7;   ///< squares along y_T (inner corners: squares_y − 1)
  double square_m = 0.03;
  double margin_m = 0.03;
  double albedo_dark = 0.05;
  double albedo_light = 0.85;

  int InnerCornersX() const { return squares_x - 1; }
  int InnerCornersY() const { return squares_y - 1; }
};

/// A board placed in the world: its pose X_WT and the scene object that carries its mesh.
struct PlacedChessboard {
  ChessboardTarget board;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  int object_id = -1;  ///< index in Scene::objects
};

/// Albedo of the printed surface at p_T = (x_T, y_T); NaN outside the board (margin included).
double ChessboardAlbedo(const ChessboardTarget& board, const Eigen::Vector2d& p_T);

/// The square holding p_T, i + j·squares_x; −1 in the margin or outside the board. A square is convex, so a
/// pixel whose four corners fall in one square lies in it (renderers skip supersampling such pixels).
int ChessboardSquare(const ChessboardTarget& board, const Eigen::Vector2d& p_T);

/// The inner corners in T (z_T = 0), x_T fastest: corner (a, b) = (a·s, b·s, 0), index a + b·(squares_x − 1).
std::vector<Eigen::Vector3d> ChessboardCorners_T(const ChessboardTarget& board);

/// Appends the board's quad (in W; rays hit it from either side) to `scene` with `material_id`, and returns the
/// placement (object_id = its index). @pre material_id indexes scene->materials
PlacedChessboard AddChessboard(Scene* scene, const ChessboardTarget& board, const Eigen::Isometry3d& X_WT,
                               int material_id, const std::string& name = "chessboard");

}  // namespace seatwin::scenes
