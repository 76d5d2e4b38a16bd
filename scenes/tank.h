#pragma once
/// @file
/// The water tank with the thesis's test objects (Palomer, Ch.7 §5.1 and the laser-scanner accuracy
/// experiments): a triangular prism (two 58° angles 200 mm apart and a 64° apex; Fig. 11), calibrated gauge
/// blocks of 20/50/100 mm, a 100 mm propeller, an amphora, and a flat wall panel.
///
/// Frame O: NED, origin on the water surface at the tank centre; the floor is the plane z = depth_m (z DOWN),
/// the walls are vertical at x = ±size_m.x/2 and y = ±size_m.y/2 (inner faces). Every object's pose is
/// given in O; the defaults stand them on the floor in a row along +x near the centre.
///
/// Prism geometry: its cross-section is the triangle with base 200 mm (edge_m) and base angles 58°
/// (apex 64°), height = edge/2 · tan 58° = 160.0 mm, extruded by length_m (82 mm, the other dimension of
/// Fig. 11). Its local frame P: x along the base edge (centre at 0), z up out of the base... stated in NED
/// after the pose: by default the base lies on the floor and the ridge points up (−z).
/// Gauge blocks: rectangular 35 × 9 mm cross-section (ISO 3650 blocks above 10 mm), lengths 20/50/100 mm,
/// lying on their 35 mm face. Propeller: 3 blades on a 20 mm hub, tip diameter 100 mm, on a post.
/// Amphora: a 0.6 m surface of revolution lying on its side. Panel: 1 × 1 m, 20 mm thick, vertical.

#include <Eigen/Core>
#include <cstdint>

#include "scenes/scene.h"
#include "sim/config.h"

namespace seatwin::scenes {

/// Parameters of the tank world (metres, degrees).
struct TankConfig {
  Eigen::Vector3d size_m{16.0, 8.0, 5.0};  ///< inner length (x), width (y), depth (z) of the tank
  double wall_thickness_m = 0.3;           ///< > 0
  double prism_edge_m = 0.2;               ///< base edge between the two base angles, > 0
  double prism_base_angle_deg = 58.0;      ///< the two equal base angles, (0, 90)
  double prism_length_m = 0.082;           ///< extrusion length, > 0
  bool prism = true, gauge_blocks = true, propeller = true, amphora = true, panel = true;
  sim::PoseConfig X_O_prism{Eigen::Vector3d(0.0, 0.0, 5.0), Eigen::Vector3d::Zero()};
  sim::PoseConfig X_O_gauges{Eigen::Vector3d(0.5, 0.0, 5.0), Eigen::Vector3d::Zero()};
  sim::PoseConfig X_O_propeller{Eigen::Vector3d(-0.5, 0.0, 5.0), Eigen::Vector3d::Zero()};
  sim::PoseConfig X_O_amphora{Eigen::Vector3d(0.0, 1.0, 5.0), Eigen::Vector3d::Zero()};
  sim::PoseConfig X_O_panel{Eigen::Vector3d(1.5, 0.0, 5.0), Eigen::Vector3d::Zero()};

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("size_m", &size_m);
    a->Visit("wall_thickness_m", &wall_thickness_m, sim::Range{1e-3, 10.0});
    a->Visit("prism_edge_m", &prism_edge_m, sim::Range{1e-3, 10.0});
    a->Visit("prism_base_angle_deg", &prism_base_angle_deg, sim::Range{1.0, 89.0});
    a->Visit("prism_length_m", &prism_length_m, sim::Range{1e-3, 10.0});
    a->Visit("prism", &prism);
    a->Visit("gauge_blocks", &gauge_blocks);
    a->Visit("propeller", &propeller);
    a->Visit("amphora", &amphora);
    a->Visit("panel", &panel);
    a->Visit("X_O_prism", &X_O_prism);
    a->Visit("X_O_gauges", &X_O_gauges);
    a->Visit("X_O_propeller", &X_O_propeller);
    a->Visit("X_O_amphora", &X_O_amphora);
    a->Visit("X_O_panel", &X_O_panel);
  }
  bool operator==(const TankConfig&) const = default;
};

/// The tank shell ("floor", "walls") and its enabled test objects ("prism", "gauge_20mm", "gauge_50mm",
/// "gauge_100mm", "propeller", "amphora", "panel"), in O. Deterministic; `seed` is unused (no randomness).
/// @throws sim::InputError for a non-positive size.
Scene GenerateTank(const TankConfig& config, std::uint64_t seed);

/// The prism alone in its local frame P: base edge along x from −edge/2 to +edge/2 at z = 0, apex at
/// z = −height (NED up), extruded along y from −length/2 to +length/2.
TriangleMesh MakeTankPrism(double edge_m, double base_angle_deg, double length_m);

}  // namespace seatwin::scenes
