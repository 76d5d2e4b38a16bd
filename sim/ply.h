#pragma once
/// @file
/// Binary little-endian PLY point tables (the format every point-cloud viewer reads: CloudCompare,
/// MeshLab, Open3D). A table is a vertex element with float32 columns, then float64 (`double`) columns,
/// then int32 columns; by convention the first three float (or, without floats, double) columns are
/// `x y z` in metres in the frame the file documents. The one PLY writer of seatwin.

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace seatwin::sim {

struct PlyTable {
  std::vector<std::pair<std::string, std::vector<float>>> float_columns;
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> int_columns;
  std::vector<std::pair<std::string, std::vector<double>>> double_columns;  ///< written after the floats

  /// Number of rows (all columns must have it). @pre columns consistent
  std::size_t rows() const;
  /// The float column of that name, or nullptr.
  const std::vector<float>* Float(const std::string& name) const;
  /// The int column of that name, or nullptr.
  const std::vector<std::int32_t>* Int(const std::string& name) const;
  /// The double column of that name, or nullptr.
  const std::vector<double>* Double(const std::string& name) const;
};

/// Serialises a table as binary little-endian PLY (vertex element only). `comment` lines go in the header.
std::string PlyToBinary(const PlyTable& table, const std::vector<std::string>& comments = {});

class ByteSink;

/// Writes the same bytes as PlyToBinary row by row into a sink, so a cloud of millions of points is never
/// held as columns and a string: the header first (the row count must be known), then `Row` `rows` times.
class PlyRowWriter {
 public:
  /// Writes the header. @pre at most 32 columns in all
  PlyRowWriter(ByteSink* sink, const std::vector<std::string>& float_names, const std::vector<std::string>& int_names,
               std::size_t rows, const std::vector<std::string>& comments = {});
  /// As above with float64 columns between the floats and the ints. @pre at most 32 columns in all
  PlyRowWriter(ByteSink* sink, const std::vector<std::string>& float_names,
               const std::vector<std::string>& double_names, const std::vector<std::string>& int_names,
               std::size_t rows, const std::vector<std::string>& comments = {});
  /// One row: the float columns' values, then the int columns'. @pre no double columns; sizes match the
  /// names; fewer rows than announced
  void Row(std::span<const float> f, std::span<const std::int32_t> i);
  /// One row: floats, doubles, ints. @pre sizes match the names; fewer rows than announced
  void Row(std::span<const float> f, std::span<const double> d, std::span<const std::int32_t> i);
  /// @pre every announced row was written
  void Finish() const;

 private:
  ByteSink* sink_;
  std::size_t floats_, doubles_, ints_, rows_, written_ = 0;
};

/// Reads what PlyToBinary writes (float/double/int vertex properties, binary little-endian).
/// @throws InputError naming the file for anything else or a truncated body.
PlyTable PlyFromBinary(const std::string& bytes, const std::string& file_for_errors);

}  // namespace seatwin::sim
