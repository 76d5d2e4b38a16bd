#pragma once
/// @file
/// The band image of one mirror step (docs/laser.md §5.1): only the pixels that can change what the row-peak
/// detector finds are formed — per row a few column segments around the predicted stripe, the pixels where the
/// light curtain could reach the detection threshold, and the row's two 16-px ends the detector takes its
/// background from. Every other pixel holds no laser light at all (the stripe's Gaussian deposits stop at
/// ⌈3σ⌉) and a curtain provably below the threshold, so it is background only.
///
/// A formed pixel has exactly the value the full image has there: the same deposits in the same order, and
/// the same noise draws (each pixel's noise is Rng(seed, PixelStream(image_index), v·W + u)).

#include <cstddef>
#include <utility>
#include <vector>

namespace seatwin::sensors::laser {

/// A formed band: per row v the sorted, disjoint column segments [begin, end) whose values sit row-major in
/// `dn` from `offset` on. Frame: pixel (u, v) = (column, row) of the camera image.
struct BandImage {
  struct Segment {
    int begin = 0, end = 0;  ///< columns [begin, end)
    std::size_t offset = 0;  ///< index of column `begin` in dn
  };
  int width = 0, height = 0;
  float unformed_dn = 0.0f;            ///< the expected DN of an unformed pixel (ambient light, no noise)
  std::vector<std::size_t> row_first;  ///< segments of row v: [row_first[v], row_first[v + 1])
  std::vector<Segment> segments;
  std::vector<float> dn;

  /// The formed value at (u, v), or `unformed_dn`.
  float At(int u, int v) const;
  std::size_t formed_pixels() const { return dn.size(); }
};

/// Collects per-row column spans (inclusive, any order, overlapping) and builds the layout: clipped to the
/// image, sorted and merged.
class BandLayoutBuilder {
 public:
  BandLayoutBuilder(int width, int height) : width_(width), height_(height), rows_(height) {}
  /// Columns [u_lo, u_hi] of rows [v_lo, v_hi] (clipped to the image).
  void AddSpan(int v_lo, int v_hi, int u_lo, int u_hi);
  /// Every pixel of the image.
  void AddAll() { AddSpan(0, height_ - 1, 0, width_ - 1); }
  /// The layout with `dn` sized (zeros); sorts the collected spans in place.
  BandImage Build();

 private:
  int width_, height_;
  std::vector<std::vector<std::pair<int, int>>> rows_;
};

}  // namespace seatwin::sensors::laser
