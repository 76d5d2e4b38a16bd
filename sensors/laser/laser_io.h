#pragma once
/// @file
/// File output of the laser scanner: float images (EXR) and 8/16-bit images (PNG) through OpenImageIO,
/// simple line/scatter plots rendered to PNG (the cone study's figures), and binary PLY clouds.
/// Errors are returned as a message (empty on success); nothing is printed.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace seatwin::sensors::laser {

/// Writes a float image (row-major, `channels` interleaved) as EXR. @return "" or an error message.
std::string WriteExr(const std::string& path, int width, int height, int channels, const float* data);

/// Writes a float image as PNG, mapping [0, white] linearly to the full 8-bit (or 16-bit) range.
std::string WritePng(const std::string& path, int width, int height, int channels, const float* data,
                     float white, bool sixteen_bit = false);

/// One data series of a plot.
struct PlotSeries {
  std::vector<double> x, y;
  std::vector<double> colour_value;  ///< optional per point: coloured through a blue–yellow map
  Eigen::Vector3f rgb{0.12f, 0.47f, 0.71f};
  bool line = true;     ///< polyline (else markers only)
  bool markers = true;
  std::string label;
};

/// A 2-D plot with axes, ticks, title and a legend.
struct PlotSpec {
  std::string title, x_label, y_label;
  bool log_y = false;
  int width_px = 960, height_px = 640;
  std::vector<PlotSeries> series;
  std::string colour_label;  ///< legend text of the colour map, when a series has colour values
  double legend_top_fraction = 0.0;  ///< where the legend starts, as a fraction of the plot area's height
};

/// Renders and writes a plot as PNG.
std::string WritePlotPng(const std::string& path, const PlotSpec& plot);

/// A column of a PLY vertex element.
struct PlyColumn {
  std::string name;
  bool is_int = false;          ///< int32, else float64
  std::vector<double> values;   ///< one per vertex
};

/// Writes a binary little-endian PLY with one vertex element made of the given columns.
/// @pre all columns have the same length.
std::string WritePly(const std::string& path, const std::vector<PlyColumn>& columns,
                     const std::string& comment = "");

}  // namespace seatwin::sensors::laser
