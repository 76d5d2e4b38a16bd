#pragma once
/// @file
/// A harbour corner: two vertical quay walls meeting at a right angle, a sloping seabed in front of them,
/// concrete blocks fallen along the wall foot, and an optional rubble-mound breakwater. Pure function of
/// (config, seed).
///
/// Frame O: NED, origin at the sea surface at the inner corner of the quay. The main wall face is the plane
/// y = 0 for x ∈ [0, quay_length_m] (water on +y), the return wall face the plane x = 0 for
/// y ∈ [0, return_length_m] (water on +x); walls rise wall_freeboard_m above the surface (z < 0).
/// Seabed depth: z = depth_at_wall_m + tan(seabed_slope_deg) · min(x, y) + roughness, for x, y ≥ 0 (the
/// distance to the nearest wall), i.e. deepening away from the walls for a positive slope.

#include <Eigen/Core>
#include <cstdint>

#include "scenes/scene.h"
#include "sim/config.h"

namespace seatwin::scenes {

/// Parameters of the harbour generator (metres, degrees).
struct HarbourConfig {
  double quay_length_m = 60.0;                  ///< main wall length along x, > 0
  double return_length_m = 40.0;                ///< return wall length along y, > 0
  double wall_freeboard_m = 2.0;                ///< wall top above the surface, ≥ 0
  double depth_at_wall_m = 10.0;                ///< seabed depth at the wall foot, > 0
  double seabed_slope_deg = 4.0;                ///< slope away from the walls (positive: deeper), (−45, 45)
  double seabed_extent_m = 70.0;                ///< seabed reach in front of the walls, > 0
  double seabed_resolution_m = 0.5;             ///< seabed grid spacing, > 0
  double roughness_m = 0.15;                    ///< fBm seabed roughness amplitude, ≥ 0
  int blocks = 14;                              ///< concrete blocks along the wall foot, ≥ 0
  Eigen::Vector3d block_size_m{1.6, 1.0, 0.8};  ///< nominal block size (±20% per block)
  bool breakwater = true;                       ///< add a breakwater parallel to the main wall
  double breakwater_distance_m = 55.0;          ///< its axis at y = distance, > 0
  double breakwater_length_m = 45.0;            ///< along x, starting at x = quay_length_m − length
  double breakwater_crest_width_m = 4.0;
  double breakwater_crest_freeboard_m = 1.5;  ///< crest above the surface
  double breakwater_side_slope_deg = 35.0;    ///< angle of repose of the armour, (10, 80)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("quay_length_m", &quay_length_m, sim::Range{0.1, 1e4});
    a->Visit("return_length_m", &return_length_m, sim::Range{0.1, 1e4});
    a->Visit("wall_freeboard_m", &wall_freeboard_m, sim::Range{0.0, 100.0});
    a->Visit("depth_at_wall_m", &depth_at_wall_m, sim::Range{0.1, 1e3});
    a->Visit("seabed_slope_deg", &seabed_slope_deg, sim::Range{-45.0, 45.0});
    a->Visit("seabed_extent_m", &seabed_extent_m, sim::Range{0.1, 1e4});
    a->Visit("seabed_resolution_m", &seabed_resolution_m, sim::Range{1e-3, 1e2});
    a->Visit("roughness_m", &roughness_m, sim::Range{0.0, 100.0});
    a->Visit("blocks", &blocks, sim::Range{0, 100000});
    a->Visit("block_size_m", &block_size_m);
    a->Visit("breakwater", &breakwater);
    a->Visit("breakwater_distance_m", &breakwater_distance_m, sim::Range{0.1, 1e4});
    a->Visit("breakwater_length_m", &breakwater_length_m, sim::Range{0.1, 1e4});
    a->Visit("breakwater_crest_width_m", &breakwater_crest_width_m, sim::Range{0.1, 1e3});
    a->Visit("breakwater_crest_freeboard_m", &breakwater_crest_freeboard_m, sim::Range{-100.0, 100.0});
    a->Visit("breakwater_side_slope_deg", &breakwater_side_slope_deg, sim::Range{10.0, 80.0});
  }
  bool operator==(const HarbourConfig&) const = default;
};

/// Objects "quay_wall", "return_wall", "seabed", "blocks", "breakwater" in O.
/// @throws sim::InputError when the seabed grid would exceed 20000 cells per side.
Scene GenerateHarbour(const HarbourConfig& config, std::uint64_t seed);

/// The seabed depth z(x, y) in O the harbour mesh samples (metres).
double HarbourSeabedDepth(const HarbourConfig& config, std::uint64_t seed, double x_m, double y_m);

}  // namespace seatwin::scenes
