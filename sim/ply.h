#pragma once
/// @file
/// Binary little-endian PLY point tables (the format every point-cloud viewer reads: CloudCompare,
/// MeshLab, Open3D). A table is a vertex element with float32 columns followed by int32 columns;
/// by convention the first three float columns are `x y z` in metres in the frame the file documents.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace seatwin::sim {

struct PlyTable {
  std::vector<std::pair<std::string, std::vector<float>>> float_columns;
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> int_columns;

  /// Number of rows (all columns must have it). @pre columns consistent
  std::size_t rows() const;
  /// The float column of that name, or nullptr.
  const std::vector<float>* Float(const std::string& name) const;
  /// The int column of that name, or nullptr.
  const std::vector<std::int32_t>* Int(const std::string& name) const;
};

/// Serialises a table as binary little-endian PLY (vertex element only). `comment` lines go in the header.
std::string PlyToBinary(const PlyTable& table, const std::vector<std::string>& comments = {});

/// Reads what PlyToBinary writes (float/int vertex properties, binary little-endian).
/// @throws InputError naming the file for anything else or a truncated body.
PlyTable PlyFromBinary(const std::string& bytes, const std::string& file_for_errors);

}  // namespace seatwin::sim
