#include "scenes/harbour.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "scenes/mesh_builders.h"
#include "scenes/noise.h"
#include "scenes/scene_utils.h"
#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::scenes {
namespace {

constexpr double kD2r = std::numbers::pi / 180.0;
constexpr double kWallThickness = 2.0;  // metres behind the face (the land side)
constexpr double kWallEmbed = 1.0;      // the wall goes this far below the seabed

}  // namespace

double HarbourSeabedDepth(const HarbourConfig& c, std::uint64_t seed, double x_m, double y_m) {
  const double d = std::max(0.0, std::min(x_m, y_m));
  const std::uint64_t s = sim::Mix64(seed ^ sim::StreamId("harbour.seabed"));
  return c.depth_at_wall_m + std::tan(c.seabed_slope_deg * kD2r) * d + c.roughness_m * Fbm(s, x_m / 8.0, y_m / 8.0, 4);
}

Scene GenerateHarbour(const HarbourConfig& c, std::uint64_t seed) {
  const double reach_x = c.quay_length_m, reach_y = std::max(c.return_length_m, c.seabed_extent_m);
  if (std::max(reach_x, reach_y) / c.seabed_resolution_m > 20000.0)
    throw sim::InputError(sim::FileLocation{}, "harbour.seabed_resolution_m", "at most 20000 cells per side",
                          std::to_string(std::max(reach_x, reach_y) / c.seabed_resolution_m));
  Scene scene;
  scene.materials = {MakeMaterial("concrete", 0.5, -15.0), MakeMaterial("sediment", 0.3, -27.0),
                     MakeMaterial("rock", 0.25, -17.0)};
  // walls: boxes behind the faces y = 0 and x = 0, from the freeboard down into the seabed
  const double wall_bottom = c.depth_at_wall_m + c.roughness_m + kWallEmbed;
  const double wall_h = wall_bottom + c.wall_freeboard_m, wall_zc = wall_bottom - 0.5 * wall_h;
  SceneObject quay{.name = "quay_wall", .material_id = 0, .mesh = {}};
  AppendMesh(&quay.mesh, MakeBox(Eigen::Vector3d(c.quay_length_m + kWallThickness, kWallThickness, wall_h)),
             MakeTransform(Eigen::Vector3d(0.5 * (c.quay_length_m - kWallThickness), -0.5 * kWallThickness, wall_zc)));
  SceneObject ret{.name = "return_wall", .material_id = 0, .mesh = {}};
  AppendMesh(&ret.mesh, MakeBox(Eigen::Vector3d(kWallThickness, c.return_length_m, wall_h)),
             MakeTransform(Eigen::Vector3d(-0.5 * kWallThickness, 0.5 * c.return_length_m, wall_zc)));
  // seabed: from just under the walls to the reach, so the walls stand in it
  const int nx = std::max(2, static_cast<int>(std::lround((reach_x + 1.0) / c.seabed_resolution_m)) + 1);
  const int ny = std::max(2, static_cast<int>(std::lround((reach_y + 1.0) / c.seabed_resolution_m)) + 1);
  const double dx = (reach_x + 1.0) / (nx - 1), dy = (reach_y + 1.0) / (ny - 1);
  SceneObject seabed{.name = "seabed", .material_id = 1, .mesh = {}};
  seabed.mesh = MakeHeightField(-1.0, -1.0, dx, dy, nx, ny,
                                [&](double x, double y) { return HarbourSeabedDepth(c, seed, x, y); });
  // blocks: along both wall feet, 0.3–3 m from the face, random yaw and size, resting on the seabed
  SceneObject blocks{.name = "blocks", .material_id = 0, .mesh = {}};
  for (int k = 0; k < c.blocks; ++k) {
    sim::Rng rng(seed, sim::StreamId("harbour.blocks"), static_cast<std::uint64_t>(k));
    const Eigen::Vector3d size = c.block_size_m.cwiseProduct(
        Eigen::Vector3d(rng.Uniform(0.8, 1.2), rng.Uniform(0.8, 1.2), rng.Uniform(0.8, 1.2)));
    const bool main_wall = rng.Uniform() < c.quay_length_m / (c.quay_length_m + c.return_length_m);
    const double along = rng.Uniform(2.0, (main_wall ? c.quay_length_m : c.return_length_m) - 1.0);
    const double off = 0.3 + 0.5 * size.y() + rng.Uniform(0.0, 2.5);
    const double x = main_wall ? along : off, y = main_wall ? off : along;
    const double z = HarbourSeabedDepth(c, seed, x, y) - 0.5 * size.z() + 0.1;  // 10 cm sunk in
    const Eigen::Vector3d rpy(rng.Uniform(-8.0, 8.0), rng.Uniform(-8.0, 8.0), rng.Uniform(0.0, 360.0));
    AppendMesh(&blocks.mesh, MakeBox(size), MakeTransform(Eigen::Vector3d(x, y, z), rpy));
  }
  scene.objects.push_back(std::move(quay));
  scene.objects.push_back(std::move(ret));
  scene.objects.push_back(std::move(seabed));
  if (!blocks.mesh.triangles.empty()) scene.objects.push_back(std::move(blocks));
  // breakwater: trapezoidal rubble mound along x, from below the seabed to the crest, plus armour units
  if (c.breakwater) {
    SceneObject bw{.name = "breakwater", .material_id = 2, .mesh = {}};
    const double y_axis = c.breakwater_distance_m;
    const double base_z = HarbourSeabedDepth(c, seed, c.quay_length_m, y_axis) + 1.0;
    const double crest_z = -c.breakwater_crest_freeboard_m;
    const double run = (base_z - crest_z) / std::tan(c.breakwater_side_slope_deg * kD2r);
    const double hw = 0.5 * c.breakwater_crest_width_m;
    // cross-section in (y, up) counter-clockwise about +x (the extrusion direction after rotation)
    const std::vector<Eigen::Vector2d> section = {
        {-hw - run, 0.0}, {hw + run, 0.0}, {hw, base_z - crest_z}, {-hw, base_z - crest_z}};
    // MakePrism extrudes along local z; map local (u, v, w) → (−w, u, −v) (a proper rotation) so the
    // mound runs from x = quay_length_m − length to x = quay_length_m
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() << 0, 0, -1, 1, 0, 0, 0, -1, 0;
    X.translation() = Eigen::Vector3d(c.quay_length_m, y_axis, base_z);
    AppendMesh(&bw.mesh, MakePrism(section, c.breakwater_length_m), X);
    // armour cubes scattered on the crest
    const int units = static_cast<int>(c.breakwater_length_m / 2.0);
    for (int k = 0; k < units; ++k) {
      sim::Rng rng(seed, sim::StreamId("harbour.armour"), static_cast<std::uint64_t>(k));
      const double e = rng.Uniform(0.9, 1.5);
      const Eigen::Vector3d p(c.quay_length_m - c.breakwater_length_m + 1.0 + 2.0 * k + rng.Uniform(-0.4, 0.4),
                              y_axis + rng.Uniform(-hw + 0.5 * e, hw - 0.5 * e), crest_z - 0.35 * e);
      AppendMesh(&bw.mesh, MakeBox(Eigen::Vector3d::Constant(e)),
                 MakeTransform(p, Eigen::Vector3d(rng.Uniform(-30, 30), rng.Uniform(-30, 30), rng.Uniform(0, 90))));
    }
    scene.objects.push_back(std::move(bw));
  }
  return scene;
}

}  // namespace seatwin::scenes
