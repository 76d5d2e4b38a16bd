#include "scenes/seabed.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "scenes/mesh_builders.h"
#include "scenes/noise.h"
#include "scenes/scene_utils.h"
#include "sim/dataset.h"  // FormatDouble
#include "sim/error.h"
#include "sim/rng.h"

namespace seatwin::scenes {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kD2r = kPi / 180.0;

double SmoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

struct Segment {
  Eigen::Vector2d a, b;
  double along0_m;  // path length at a
};

// everything z(x, y) needs, drawn once from the seed
struct SeabedModel {
  const SeabedConfig* cfg;
  std::uint64_t relief_seed, ridge_seed;
  std::vector<PockmarkConfig> pockmarks;
  std::vector<Segment> ridge;
  Eigen::Vector2d cliff_normal;  // unit, horizontal
};

SeabedModel MakeModel(const SeabedConfig& cfg, std::uint64_t seed) {
  SeabedModel m;
  m.cfg = &cfg;
  m.relief_seed = sim::Mix64(seed ^ sim::StreamId("seabed.relief"));
  m.ridge_seed = sim::Mix64(seed ^ sim::StreamId("seabed.ridge"));
  m.pockmarks = SeabedPockmarks(cfg, seed);
  // cliff line direction u = (cos az, sin az); its normal (the deeper side) is u rotated +90° about down
  const double caz = cfg.cliff_azimuth_deg * kD2r;
  m.cliff_normal = Eigen::Vector2d(-std::sin(caz), std::cos(caz));
  // a sinuous path: 64 segments along the azimuth, lateral offset = meander · sin(2π a / (L/2) + φ)
  if (cfg.lava_ridge) {
    sim::Rng rng(seed, sim::StreamId("seabed.ridge_path"), 0);
    const double phase = rng.Uniform(0.0, 2 * kPi);
    const double az = cfg.ridge_azimuth_deg * kD2r;
    const Eigen::Vector2d u(std::cos(az), std::sin(az)), n(-u.y(), u.x());
    constexpr int kSegments = 64;
    Eigen::Vector2d prev = cfg.ridge_start_m + cfg.ridge_meander_m * std::sin(phase) * n;
    double along = 0.0;
    for (int k = 1; k <= kSegments; ++k) {
      const double a = cfg.ridge_length_m * k / kSegments;
      const Eigen::Vector2d p = cfg.ridge_start_m + a * u +
                                cfg.ridge_meander_m * std::sin(2 * kPi * a / (0.5 * cfg.ridge_length_m) + phase) * n;
      m.ridge.push_back(Segment{prev, p, along});
      along += (p - prev).norm();
      prev = p;
    }
  }
  return m;
}

// the features near a tile: pockmarks and ridge segments whose influence overlaps it
struct LocalFeatures {
  std::vector<const PockmarkConfig*> pockmarks;
  std::vector<const Segment*> ridge;
  double ridge_total_m = 1.0;
};

LocalFeatures Near(const SeabedModel& m, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  LocalFeatures f;
  for (const auto& p : m.pockmarks) {
    const double r = 0.5 * p.diameter_m;
    if (p.center_m.x() + r >= lo.x() && p.center_m.x() - r <= hi.x() && p.center_m.y() + r >= lo.y() &&
        p.center_m.y() - r <= hi.y())
      f.pockmarks.push_back(&p);
  }
  const double w = 0.5 * m.cfg->ridge_width_m;
  for (const auto& s : m.ridge) {
    const Eigen::Vector2d smin = s.a.cwiseMin(s.b).array() - w, smax = s.a.cwiseMax(s.b).array() + w;
    if (smax.x() >= lo.x() && smin.x() <= hi.x() && smax.y() >= lo.y() && smin.y() <= hi.y()) f.ridge.push_back(&s);
  }
  if (!m.ridge.empty()) f.ridge_total_m = m.ridge.back().along0_m + (m.ridge.back().b - m.ridge.back().a).norm();
  return f;
}

double Depth(const SeabedModel& m, const LocalFeatures& f, double x, double y) {
  const SeabedConfig& c = *m.cfg;
  double z = c.depth_m;
  // relief: fBm blended with ridged noise
  if (c.relief_m > 0.0) {
    const double u = x / c.relief_wavelength_m, v = y / c.relief_wavelength_m;
    double r = (1.0 - c.ridged_fraction) * Fbm(m.relief_seed, u, v, c.relief_octaves);
    if (c.ridged_fraction > 0.0)
      r += c.ridged_fraction * (2.0 * Ridged(m.relief_seed ^ 0x5555ull, u, v, c.relief_octaves) - 1.0);
    z += c.relief_m * r;
  }
  // cliff: smooth step across the line, deeper on the +normal side
  if (c.cliff && c.cliff_height_m > 0.0) {
    const double s = m.cliff_normal.dot(Eigen::Vector2d(x, y)) - c.cliff_offset_m;
    z += c.cliff_height_m * SmoothStep(s / c.cliff_width_m + 0.5);
  }
  // lava tongue: parabolic cross-section about the nearest path point, tapered at source and front
  if (!f.ridge.empty() && c.ridge_height_m > 0.0) {
    const Eigen::Vector2d p(x, y);
    double best_d2 = std::numeric_limits<double>::infinity(), best_along = 0.0;
    for (const Segment* s : f.ridge) {
      const Eigen::Vector2d ab = s->b - s->a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - s->a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d2 = (s->a + t * ab - p).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best_along = s->along0_m + t * std::sqrt(len2);
      }
    }
    const double w = 0.5 * c.ridge_width_m;
    const double q = 1.0 - best_d2 / (w * w);
    if (q > 0.0) {
      const double a = best_along / f.ridge_total_m;
      const double taper = SmoothStep(a / 0.1) * SmoothStep((1.0 - a) / 0.08);
      const double texture = 0.8 + 0.4 * Ridged(m.ridge_seed, x / 6.0, y / 6.0, 3);
      z -= c.ridge_height_m * q * taper * texture;
    }
  }
  // pockmarks: raised-cosine bowls
  for (const PockmarkConfig* pm : f.pockmarks) {
    const double r = (Eigen::Vector2d(x, y) - pm->center_m).norm(), R = 0.5 * pm->diameter_m;
    if (r < R) z += pm->depth_m * 0.5 * (1.0 + std::cos(kPi * r / R));
  }
  return z;
}

[[noreturn]] void Fail(const std::string& prefix, const std::string& key, const std::string& expected,
                       const std::string& found) {
  throw sim::InputError(sim::FileLocation{}, prefix + "." + key, expected, found);
}

std::string Pair(double a, double b) {
  std::string s = "[";
  s += sim::FormatDouble(a);
  s += ", ";
  s += sim::FormatDouble(b);
  s += "]";
  return s;
}

void CheckRange(const std::string& prefix, const std::string& key, const Eigen::Vector2d& r, double lo) {
  if (!(r.x() >= lo && r.y() >= r.x()))
    Fail(prefix, key, "[min, max] with min >= " + std::to_string(lo), Pair(r.x(), r.y()));
}

// the grid as GenerateSeabed cuts it
struct Grid {
  int nx = 1, ny = 1, tile_cells = 1, tiles_x = 1, tiles_y = 1;
};
Grid GridOf(const SeabedConfig& c) {
  Grid g;
  g.nx = std::max(1, static_cast<int>(std::lround(c.extent_m.x() / c.resolution_m)));
  g.ny = std::max(1, static_cast<int>(std::lround(c.extent_m.y() / c.resolution_m)));
  g.tile_cells = std::max(1, static_cast<int>(std::lround(c.tile_size_m / c.resolution_m)));
  g.tiles_x = (g.nx + g.tile_cells - 1) / g.tile_cells;
  g.tiles_y = (g.ny + g.tile_cells - 1) / g.tile_cells;
  return g;
}

constexpr int kBoulderSegments = 14;

// a lumpy boulder: an ellipsoid of semi-axes (a, b, c) with radial noise, centred on the origin
TriangleMesh MakeBoulder(std::uint64_t seed, double a, double b, double c) {
  TriangleMesh m = MakeSphere(1.0, kBoulderSegments);
  for (auto& v : m.vertices) {
    const Eigen::Vector3d p = v.cast<double>();
    const double bump = 1.0 + 0.18 * GradientNoise(seed, 1.7 * p.x() + 2.3 * p.z(), 1.7 * p.y() - 1.1 * p.z());
    v = Eigen::Vector3d(a * p.x() * bump, b * p.y() * bump, c * p.z() * bump).cast<float>();
  }
  return m;
}

}  // namespace

void SeabedConfig::Validate(const std::string& p) const {
  if (!(extent_m.x() > 0 && extent_m.y() > 0)) Fail(p, "extent_m", "positive sizes", Pair(extent_m.x(), extent_m.y()));
  if (!(resolution_m > 0)) Fail(p, "resolution_m", "> 0", std::to_string(resolution_m));
  if (extent_m.maxCoeff() / resolution_m > kMaxSeabedCellsPerSide)
    Fail(p, "resolution_m", "at most 20000 cells per side",
         sim::FormatDouble(extent_m.maxCoeff() / resolution_m) + " cells along " +
             (extent_m.x() >= extent_m.y() ? "x" : "y") + " (extent_m " + Pair(extent_m.x(), extent_m.y()) + " at " +
             sim::FormatDouble(resolution_m) + " m)");
  if (!(tile_size_m >= resolution_m)) Fail(p, "tile_size_m", ">= resolution_m", std::to_string(tile_size_m));
  if (!(relief_wavelength_m > 0)) Fail(p, "relief_wavelength_m", "> 0", std::to_string(relief_wavelength_m));
  CheckRange(p, "pockmark_diameter_range_m", pockmark_diameter_range_m, 1e-3);
  CheckRange(p, "pockmark_depth_range_m", pockmark_depth_range_m, 0.0);
  CheckRange(p, "boulder_diameter_range_m", boulder_diameter_range_m, 1e-3);
  if (!(cliff_width_m > 0)) Fail(p, "cliff_width_m", "> 0", std::to_string(cliff_width_m));
  if (!(ridge_width_m > 0)) Fail(p, "ridge_width_m", "> 0", std::to_string(ridge_width_m));
  if (!(ridge_length_m > 0)) Fail(p, "ridge_length_m", "> 0", std::to_string(ridge_length_m));
  for (std::size_t i = 0; i < pockmarks.size(); ++i)
    if (!(pockmarks[i].diameter_m > 0 && pockmarks[i].depth_m > 0))
      Fail(p, "pockmarks[" + std::to_string(i) + "]", "diameter_m > 0 and depth_m > 0", "a non-positive value");
}

SeabedMeshSize EstimateSeabedMesh(const SeabedConfig& config) {
  const Grid g = GridOf(config);
  SeabedMeshSize s;
  s.cells = static_cast<std::uint64_t>(g.nx) * static_cast<std::uint64_t>(g.ny);
  // every tile has (its cells + 1) vertices per side: Σ over tiles = (nx + tiles_x) · (ny + tiles_y)
  s.vertices = static_cast<std::uint64_t>(g.nx + g.tiles_x) * static_cast<std::uint64_t>(g.ny + g.tiles_y);
  s.triangles = 2 * s.cells;
  if (config.boulders > 0) {
    const TriangleMesh boulder = MakeSphere(1.0, kBoulderSegments);
    s.vertices += static_cast<std::uint64_t>(config.boulders) * boulder.vertices.size();
    s.triangles += static_cast<std::uint64_t>(config.boulders) * boulder.triangles.size();
  }
  return s;
}

std::vector<PockmarkConfig> SeabedPockmarks(const SeabedConfig& config, std::uint64_t seed) {
  std::vector<PockmarkConfig> out;
  for (int k = 0; k < config.random_pockmarks; ++k) {
    sim::Rng rng(seed, sim::StreamId("seabed.pockmarks"), static_cast<std::uint64_t>(k));
    PockmarkConfig p;
    p.diameter_m = rng.Uniform(config.pockmark_diameter_range_m.x(), config.pockmark_diameter_range_m.y());
    p.depth_m = rng.Uniform(config.pockmark_depth_range_m.x(), config.pockmark_depth_range_m.y());
    // centre inside the patch, the whole bowl too when the patch is large enough
    const Eigen::Vector2d half = 0.5 * config.extent_m;
    const Eigen::Vector2d margin = (half.array() - 0.5 * p.diameter_m).max(0.0);
    p.center_m = Eigen::Vector2d(rng.Uniform(-margin.x(), margin.x()), rng.Uniform(-margin.y(), margin.y()));
    out.push_back(p);
  }
  out.insert(out.end(), config.pockmarks.begin(), config.pockmarks.end());
  return out;
}

double SeabedDepth(const SeabedConfig& config, std::uint64_t seed, double x_m, double y_m) {
  const SeabedModel m = MakeModel(config, seed);
  const LocalFeatures f = Near(m, Eigen::Vector2d(x_m, y_m), Eigen::Vector2d(x_m, y_m));
  return Depth(m, f, x_m, y_m);
}

Scene GenerateSeabed(const SeabedConfig& config, std::uint64_t seed) {
  config.Validate();
  const SeabedModel model = MakeModel(config, seed);
  Scene scene;
  scene.materials = {MakeMaterial("sediment", 0.35, -27.0), MakeMaterial("rock", 0.2, -18.0)};
  // grid: n cells per side, vertex (i, j) at (x0 + i·dx, y0 + j·dy), cut into tiles of t cells
  const Grid grid = GridOf(config);
  const int nx = grid.nx, ny = grid.ny;
  const double dx = config.extent_m.x() / nx, dy = config.extent_m.y() / ny;
  const double x0 = -0.5 * config.extent_m.x(), y0 = -0.5 * config.extent_m.y();
  const int tile_cells = grid.tile_cells, tiles_x = grid.tiles_x, tiles_y = grid.tiles_y;
  for (int ti = 0; ti < tiles_x; ++ti) {
    for (int tj = 0; tj < tiles_y; ++tj) {
      const int i0 = ti * tile_cells, i1 = std::min(nx, i0 + tile_cells);
      const int j0 = tj * tile_cells, j1 = std::min(ny, j0 + tile_cells);
      const Eigen::Vector2d lo(x0 + i0 * dx, y0 + j0 * dy), hi(x0 + i1 * dx, y0 + j1 * dy);
      const LocalFeatures features = Near(model, lo, hi);
      // vertices from integer indices so shared tile edges are bit-identical
      SceneObject tile;
      tile.name = tiles_x * tiles_y == 1 ? "seabed" : "tile_" + std::to_string(ti) + "_" + std::to_string(tj);
      tile.material_id = 0;
      const int vx = i1 - i0 + 1, vy = j1 - j0 + 1;
      tile.mesh = MakeHeightField(0.0, 0.0, 1.0, 1.0, vx, vy, [&](double fi, double fj) {
        const double x = x0 + (i0 + static_cast<int>(fi)) * dx, y = y0 + (j0 + static_cast<int>(fj)) * dy;
        return Depth(model, features, x, y);
      });
      for (int i = 0; i < vx; ++i)
        for (int j = 0; j < vy; ++j) {
          Eigen::Vector3f& v = tile.mesh.vertices[static_cast<std::size_t>(i) * vy + j];
          v.x() = static_cast<float>(x0 + (i0 + i) * dx);
          v.y() = static_cast<float>(y0 + (j0 + j) * dy);
        }
      scene.objects.push_back(std::move(tile));
    }
  }
  // boulders resting on the height field, ~30% of their height buried
  if (config.boulders > 0) {
    SceneObject boulders;
    boulders.name = "boulders";
    boulders.material_id = 1;
    const LocalFeatures all = Near(model, Eigen::Vector2d(x0, y0), Eigen::Vector2d(-x0, -y0));
    for (int k = 0; k < config.boulders; ++k) {
      sim::Rng rng(seed, sim::StreamId("seabed.boulders"), static_cast<std::uint64_t>(k));
      const double d = rng.Uniform(config.boulder_diameter_range_m.x(), config.boulder_diameter_range_m.y());
      const double a = 0.5 * d, b = a * rng.Uniform(0.6, 1.0), c = a * rng.Uniform(0.45, 0.8);
      const double x = rng.Uniform(x0 + a, -x0 - a), y = rng.Uniform(y0 + a, -y0 - a);
      const double yaw_deg = rng.Uniform(0.0, 360.0);
      const double z = Depth(model, all, x, y) - 0.4 * c;
      AppendMesh(&boulders.mesh, MakeBoulder(rng.NextU64(), a, b, c),
                 MakeTransform(Eigen::Vector3d(x, y, z), Eigen::Vector3d(0, 0, yaw_deg)));
    }
    scene.objects.push_back(std::move(boulders));
  }
  return scene;
}

}  // namespace seatwin::scenes
