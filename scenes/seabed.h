#pragma once
/// @file
/// The procedural seabed: a tiled height field with fBm/ridged relief, pockmarks, a cliff (step), a
/// lava-tongue ridge, and boulders lying on it. A pure function of (config, seed).
///
/// Frame O of the generated scene: NED, origin at the sea surface above the centre of the patch, so the
/// seabed lies at z ≈ +depth_m (z is DOWN; "shallower" = smaller z). The patch spans
/// x ∈ [−extent_m.x/2, +extent_m.x/2] (north), y ∈ [−extent_m.y/2, +extent_m.y/2] (east).
///
/// Depth model, evaluated at every grid vertex (x, y):
///   z(x, y) = depth_m                                              (mean)
///           + relief_m · [(1−ρ)·fBm(x/λ, y/λ) + ρ·(2·ridged(x/λ, y/λ) − 1)]      (ρ = ridged_fraction)
///           + cliff_height_m · S(s / cliff_width_m + ½)        s = signed distance to the cliff line,
///                                                              S = smoothstep; the +s side is deeper
///           − ridge_height_m · (1 − (d/w)²)₊ · taper(a) · (0.8 + 0.4·ridged texture)
///                                                              d = distance to the ridge path, w = width/2
///           + Σ_k D_k · ½(1 + cos(π r_k / R_k)) for r_k < R_k   (pockmark k: depth D_k, diameter 2R_k)
/// So a pockmark's depth is D_k below the surrounding seabed at its centre and its diameter is where the
/// depression meets the surrounding seabed (its rim); both are measured on the mesh by the tests.
///
/// Tiling: the grid is cut into square tiles of about tile_size_m, one SceneObject per tile
/// ("tile_<i>_<j>"); tiles share their edge vertices bit for bit (same function of (x, y)), so the surface
/// is watertight. Mesh memory: 12 B per vertex + 24 B per cell, i.e. ~0.58 GB for 1 km² at 0.25 m
/// (EstimateSeabedMesh counts them; a run needs several times that: scenarios/preflight.h).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "sim/config.h"

namespace seatwin::scenes {

/// One explicitly placed pockmark (a circular depression).
struct PockmarkConfig {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< (x north, y east) in O, metres
  double diameter_m = 20.0;                            ///< rim-to-rim diameter 2R, metres, > 0
  double depth_m = 2.0;                                ///< depth below the surrounding seabed, metres, > 0

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("center_m", &center_m);
    a->Visit("diameter_m", &diameter_m, sim::Range{0.1, 1000.0});
    a->Visit("depth_m", &depth_m, sim::Range{0.001, 100.0});
  }
  bool operator==(const PockmarkConfig&) const = default;
};

/// Parameters of the seabed generator (all lengths in metres, angles in degrees).
struct SeabedConfig {
  Eigen::Vector2d extent_m{200.0, 200.0};                 ///< patch size along x (north) and y (east), > 0
  double resolution_m = 0.5;                              ///< grid spacing, > 0; ≤ 20000 cells per side
  double tile_size_m = 250.0;                             ///< tile edge (one SceneObject per tile), ≥ resolution_m
  double depth_m = 30.0;                                  ///< mean seabed depth (z in O, down positive)
  double relief_m = 1.5;                                  ///< fBm relief amplitude, ≥ 0
  double relief_wavelength_m = 60.0;                      ///< wavelength λ of the first relief octave, > 0
  int relief_octaves = 6;                                 ///< fBm octaves, 1..12
  double ridged_fraction = 0.3;                           ///< ρ, blend of ridged noise in the relief, [0, 1]
  int random_pockmarks = 4;                               ///< pockmarks placed at random inside the patch, ≥ 0
  Eigen::Vector2d pockmark_diameter_range_m{10.0, 50.0};  ///< [min, max] diameter of random pockmarks
  Eigen::Vector2d pockmark_depth_range_m{1.0, 5.0};       ///< [min, max] depth of random pockmarks
  std::vector<PockmarkConfig> pockmarks;                  ///< explicit pockmarks, in addition to the random ones
  int boulders = 30;                                      ///< boulders lying on the seabed, ≥ 0
  Eigen::Vector2d boulder_diameter_range_m{0.4, 2.5};     ///< [min, max] boulder diameter
  bool cliff = true;                                      ///< add a step (cliff) across the patch
  double cliff_height_m = 3.0;                            ///< step height (the +s side is deeper), ≥ 0
  double cliff_width_m = 1.0;                             ///< horizontal run of the step, > 0 (1 m, 3 m: 72°)
  double cliff_offset_m = 40.0;                           ///< signed distance of the cliff line from O along its normal
  double cliff_azimuth_deg = 20.0;                        ///< direction of the cliff line, from north towards east
  bool lava_ridge = true;                                 ///< add a lava-tongue ridge
  Eigen::Vector2d ridge_start_m{-70.0, -60.0};            ///< source of the tongue (x, y) in O
  double ridge_azimuth_deg = 50.0;                        ///< mean flow direction, from north towards east
  double ridge_length_m = 140.0;                          ///< length of the tongue, > 0
  double ridge_width_m = 16.0;                            ///< base width, > 0
  double ridge_height_m = 2.5;                            ///< crest height above the surroundings, ≥ 0
  double ridge_meander_m = 8.0;                           ///< lateral amplitude of the sinuous path, ≥ 0

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("extent_m", &extent_m);
    a->Visit("resolution_m", &resolution_m, sim::Range{1e-3, 1e3});
    a->Visit("tile_size_m", &tile_size_m, sim::Range{1e-3, 1e5});
    a->Visit("depth_m", &depth_m);
    a->Visit("relief_m", &relief_m, sim::Range{0.0, 1e3});
    a->Visit("relief_wavelength_m", &relief_wavelength_m, sim::Range{1e-3, 1e5});
    a->Visit("relief_octaves", &relief_octaves, sim::Range{1, 12});
    a->Visit("ridged_fraction", &ridged_fraction, sim::Range{0.0, 1.0});
    a->Visit("random_pockmarks", &random_pockmarks, sim::Range{0, 10000});
    a->Visit("pockmark_diameter_range_m", &pockmark_diameter_range_m);
    a->Visit("pockmark_depth_range_m", &pockmark_depth_range_m);
    a->Visit("pockmarks", &pockmarks);
    a->Visit("boulders", &boulders, sim::Range{0, 1000000});
    a->Visit("boulder_diameter_range_m", &boulder_diameter_range_m);
    a->Visit("cliff", &cliff);
    a->Visit("cliff_height_m", &cliff_height_m, sim::Range{0.0, 1e3});
    a->Visit("cliff_width_m", &cliff_width_m, sim::Range{1e-3, 1e3});
    a->Visit("cliff_offset_m", &cliff_offset_m);
    a->Visit("cliff_azimuth_deg", &cliff_azimuth_deg, sim::Range{-360.0, 360.0});
    a->Visit("lava_ridge", &lava_ridge);
    a->Visit("ridge_start_m", &ridge_start_m);
    a->Visit("ridge_azimuth_deg", &ridge_azimuth_deg, sim::Range{-360.0, 360.0});
    a->Visit("ridge_length_m", &ridge_length_m, sim::Range{1e-3, 1e5});
    a->Visit("ridge_width_m", &ridge_width_m, sim::Range{1e-3, 1e4});
    a->Visit("ridge_height_m", &ridge_height_m, sim::Range{0.0, 1e3});
    a->Visit("ridge_meander_m", &ridge_meander_m, sim::Range{0.0, 1e4});
  }

  /// @throws sim::InputError (key path "<key_prefix>.<field>") on values Serialize's ranges cannot
  /// express: non-positive extent, more than kMaxSeabedCellsPerSide cells per side, inverted [min, max]
  /// ranges.
  void Validate(const std::string& key_prefix = "seabed") const;
  bool operator==(const SeabedConfig&) const = default;
};

/// The most grid cells a seabed may have along one side.
inline constexpr double kMaxSeabedCellsPerSide = 20000.0;

/// The mesh GenerateSeabed builds for `config`, counted without building it (exact).
struct SeabedMeshSize {
  std::uint64_t cells = 0;      ///< grid cells (two triangles each)
  std::uint64_t vertices = 0;   ///< tiles and boulders (tile edge vertices are duplicated per tile)
  std::uint64_t triangles = 0;  ///< tiles and boulders
};
/// @pre config.Validate() passed.
SeabedMeshSize EstimateSeabedMesh(const SeabedConfig& config);

/// The seabed height field (tiles, material "sediment") and the boulders (object "boulders", material
/// "rock"), in frame O. Pure function of (config, seed).
/// @throws sim::InputError when `config.Validate()` fails.
Scene GenerateSeabed(const SeabedConfig& config, std::uint64_t seed);

/// The pockmarks a seed places (random ones first, then the explicit ones), for tests and ground truth.
std::vector<PockmarkConfig> SeabedPockmarks(const SeabedConfig& config, std::uint64_t seed);

/// The height-field depth z(x, y) in O (without boulders), metres: the function the mesh samples.
double SeabedDepth(const SeabedConfig& config, std::uint64_t seed, double x_m, double y_m);

}  // namespace seatwin::scenes
