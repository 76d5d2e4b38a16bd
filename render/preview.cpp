#include "render/preview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "sim/assert.h"

namespace seatwin::render {
namespace {

constexpr double kPi = std::numbers::pi;

// a distinct, stable colour per material id (golden-ratio hues, moderate saturation)
Eigen::Vector3d MaterialColour(int id) {
  const double h = std::fmod(0.13 + 0.618033988749895 * id, 1.0) * 6.0;
  const double s = 0.45, v = 1.0;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  Eigen::Vector3d rgb;
  switch (static_cast<int>(h)) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  return rgb.array() + m;
}

std::uint8_t ToByte(double linear) {
  const double g = std::pow(std::clamp(linear, 0.0, 1.0), 1.0 / 2.2);
  return static_cast<std::uint8_t>(std::lround(255.0 * g));
}

}  // namespace

Eigen::Vector3d PixelDirection_C(const PreviewCamera& camera, double u_px, double v_px) {
  const double f = 0.5 * camera.width_px / std::tan(0.5 * camera.hfov_deg * kPi / 180.0);
  return Eigen::Vector3d((u_px + 0.5 - 0.5 * camera.width_px) / f, (v_px + 0.5 - 0.5 * camera.height_px) / f, 1.0)
      .normalized();
}

PreviewCamera FramingCamera(const scenes::Scene& scene, int width_px, int height_px, double hfov_deg,
                            const std::vector<int>& focus_object_ids, double azimuth_deg) {
  SEATWIN_DEMAND(width_px > 0 && height_px > 0);
  PreviewCamera cam;
  cam.width_px = width_px;
  cam.height_px = height_px;
  cam.hfov_deg = hfov_deg;
  // bounds of the scene (a unit box at the origin when empty)
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (!focus_object_ids.empty() &&
        std::find(focus_object_ids.begin(), focus_object_ids.end(), static_cast<int>(i)) == focus_object_ids.end())
      continue;
    for (const auto& v : scene.objects[i].mesh.vertices) {
      lo = lo.cwiseMin(v.cast<double>());
      hi = hi.cwiseMax(v.cast<double>());
    }
  }
  if (!(lo.array() <= hi.array()).all()) lo = -Eigen::Vector3d::Ones(), hi = Eigen::Vector3d::Ones();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-3);
  // view direction: from `azimuth_deg` (from north towards east), 35° below the horizon (NED: +z is down)
  const double az = azimuth_deg * kPi / 180.0, el = 35.0 * kPi / 180.0;
  const Eigen::Vector3d from_centre(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
  const double half_fov = 0.5 * std::min(hfov_deg, hfov_deg * height_px / width_px) * kPi / 180.0;
  const double dist = radius / std::sin(half_fov) * 0.85;  // the bounding sphere slightly cropped
  const Eigen::Vector3d p = centre + dist * from_centre;
  // optical axis towards the centre; image "down" (y_C) as close to world down (+z) as possible:
  // x_C = ẑ × z_C, y_C = z_C × x_C has y_C·ẑ = 1 − (z_C·ẑ)² ≥ 0
  const Eigen::Vector3d z_C = (centre - p).normalized();
  Eigen::Vector3d x_C = Eigen::Vector3d::UnitZ().cross(z_C);
  if (x_C.norm() < 1e-9) x_C = Eigen::Vector3d::UnitY();
  x_C.normalize();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  cam.X_WC.linear().col(0) = x_C;
  cam.X_WC.linear().col(1) = y_C;
  cam.X_WC.linear().col(2) = z_C;
  cam.X_WC.translation() = p;
  return cam;
}

PreviewImage RenderPreview(const RayScene& scene, const PreviewCamera& camera) {
  SEATWIN_DEMAND(camera.width_px > 0 && camera.height_px > 0);
  const int w = camera.width_px, h = camera.height_px;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  PreviewImage img;
  img.width_px = w;
  img.height_px = h;
  img.depth_m.assign(n, std::numeric_limits<float>::infinity());
  img.normal_W.assign(n, Eigen::Vector3f::Zero());
  img.object_id.assign(n, -1);
  img.rgb.assign(3 * n, 0);
  const Eigen::Matrix3d R_WC = camera.X_WC.linear();
  const Eigen::Vector3d z_W = R_WC.col(2);
  // key light from the north-west, 40° above the horizon (direction towards the light, NED)
  const double laz = 315.0 * kPi / 180.0, lel = 30.0 * kPi / 180.0;
  const Eigen::Vector3d to_light(std::cos(lel) * std::cos(laz), std::cos(lel) * std::sin(laz), -std::sin(lel));
  std::vector<Ray> rays(static_cast<std::size_t>(w));
  std::vector<Hit> hits(static_cast<std::size_t>(w));
  for (int v = 0; v < h; ++v) {
    // one image row per batch (coherent)
    for (int u = 0; u < w; ++u) {
      Ray& r = rays[static_cast<std::size_t>(u)];
      r.origin_W = camera.X_WC.translation();
      r.dir_W = R_WC * PixelDirection_C(camera, u, v);
    }
    scene.IntersectBatch(rays, hits, BatchOptions{true, BatchKernel::kAuto});
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const Hit& hit = hits[static_cast<std::size_t>(u)];
      Eigen::Vector3d colour;
      if (hit.valid) {
        img.depth_m[i] = static_cast<float>(hit.distance_m * rays[static_cast<std::size_t>(u)].dir_W.dot(z_W));
        img.normal_W[i] = hit.normal_W.cast<float>();
        img.object_id[i] = hit.object_id;
        // lambert key + headlight + ambient, object hue × reflectance (scaled to be visible)
        const double key = std::max(0.0, hit.normal_W.dot(to_light));
        const double head = std::max(0.0, -hit.normal_W.dot(rays[static_cast<std::size_t>(u)].dir_W));
        const auto& mats = scene.scene().materials;
        const double albedo = hit.material_id >= 0 && hit.material_id < static_cast<int>(mats.size())
                                  ? mats[static_cast<std::size_t>(hit.material_id)].reflectance
                                  : 0.5;
        const double shade = 0.08 + 0.77 * key + 0.15 * head;
        colour = MaterialColour(hit.material_id) * shade * (0.5 + albedo);
      } else {
        // background: a vertical gradient
        const double t = static_cast<double>(v) / h;
        colour = Eigen::Vector3d(0.05, 0.12, 0.22) * (1.0 - t) + Eigen::Vector3d(0.01, 0.03, 0.07) * t;
      }
      for (int k = 0; k < 3; ++k) img.rgb[3 * i + static_cast<std::size_t>(k)] = ToByte(colour[k]);
    }
  }
  return img;
}

}  // namespace seatwin::render
