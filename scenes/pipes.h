#pragma once
/// @file
/// A pipe-and-valve inspection structure, like the test structures placed in a tank: a rectangular loop
/// of straight pipes joined by 90° elbows, a T-junction with a vertical riser, flanged joints, a gate valve
/// with a handwheel, and supports standing on a floor plate. Deterministic; the seed only jitters the
/// handwheel angle and the support spacing by a few per cent.
///
/// Frame O: NED, origin at the structure centre on the floor plate's top face (z DOWN: the pipes lie at
/// z = −axis_height_m). The loop's long sides run along x (length_m), the short sides along y (width_m).

#include <Eigen/Core>
#include <cstdint>

#include "scenes/scene.h"
#include "sim/config.h"

namespace seatwin::scenes {

/// Parameters of the pipe structure (metres).
struct PipesConfig {
  double length_m = 4.0;           ///< loop length along x (pipe axes), > 4·bend radius
  double width_m = 2.0;            ///< loop width along y (pipe axes), > 4·bend radius
  double pipe_diameter_m = 0.2;    ///< outer diameter, > 0
  double axis_height_m = 0.7;      ///< pipe axis above the floor plate, > pipe radius
  double bend_radius_m = 0.3;      ///< elbow centre-line radius, > pipe radius
  double riser_height_m = 1.0;     ///< vertical riser above the T, > 0
  double support_spacing_m = 1.5;  ///< nominal spacing of the supports along the long sides, > 0
  bool floor_plate = true;         ///< a 0.1 m slab under the structure
  int segments = 32;               ///< facets around each pipe, 8..256

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("length_m", &length_m, sim::Range{0.1, 1e3});
    a->Visit("width_m", &width_m, sim::Range{0.1, 1e3});
    a->Visit("pipe_diameter_m", &pipe_diameter_m, sim::Range{1e-3, 10.0});
    a->Visit("axis_height_m", &axis_height_m, sim::Range{1e-3, 100.0});
    a->Visit("bend_radius_m", &bend_radius_m, sim::Range{1e-3, 100.0});
    a->Visit("riser_height_m", &riser_height_m, sim::Range{1e-3, 100.0});
    a->Visit("support_spacing_m", &support_spacing_m, sim::Range{0.05, 100.0});
    a->Visit("floor_plate", &floor_plate);
    a->Visit("segments", &segments, sim::Range{8, 256});
  }
  bool operator==(const PipesConfig&) const = default;
};

/// Objects "pipes" (straights, elbows, T, riser), "flanges", "valve" (body, stem, handwheel), "supports"
/// and, if enabled, "floor_plate", in O.
/// @throws sim::InputError when the bend radius does not fit (2·bend_radius_m ≥ width or length, or
/// bend_radius_m ≤ pipe radius).
Scene GeneratePipes(const PipesConfig& config, std::uint64_t seed);

}  // namespace seatwin::scenes
