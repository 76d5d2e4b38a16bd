#pragma once
/// @file
/// A preview of a world: a pinhole camera in air (straight rays, no water) producing depth, normal,
/// object-id and a shaded colour image, so a user can see a world before sensing it.
///
/// Camera frame C: x right, y down, z forward (optical axis), origin at the centre of projection; pose X_WC
/// in W (NED). Pixel (u, v) (0-based, centre of pixel at u + ½) looks along
///     d_C = normalize([(u + ½ − W/2) / f, (v + ½ − H/2) / f, 1]),   f = (W/2) / tan(hfov/2)   [pixels].
/// Depth is the z_C coordinate of the hit (not the range), +inf where nothing is hit.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "render/ray_scene.h"
#include "scenes/scene.h"

namespace seatwin::render {

/// A pinhole camera for previews.
struct PreviewCamera {
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< pose of C in W
  int width_px = 480;                                      ///< > 0
  int height_px = 320;                                     ///< > 0
  double hfov_deg = 60.0;                                  ///< horizontal field of view, (0, 180)
};

/// The rendered layers, row-major (index v·width + u).
struct PreviewImage {
  int width_px = 0, height_px = 0;
  std::vector<float> depth_m;             ///< z_C of the hit, +inf for no hit
  std::vector<Eigen::Vector3f> normal_W;  ///< unit normal facing the camera; zero for no hit
  std::vector<int> object_id;             ///< −1 for no hit
  std::vector<std::uint8_t> rgb;          ///< shaded colour, 3 bytes per pixel (sRGB-ish, gamma 2.2)
};

/// A camera looking at the bounding box of the scene (or of the objects `focus_object_ids`, when not
/// empty) from the direction `azimuth_deg` (from north towards east; 225° = from the south-west) and above
/// (35° below the horizon), at the distance where the
/// box's bounding sphere about fills the field of view; image rows run downwards in W (y_C·ẑ ≥ 0).
/// @pre width_px, height_px > 0
PreviewCamera FramingCamera(const scenes::Scene& scene, int width_px, int height_px, double hfov_deg = 60.0,
                            const std::vector<int>& focus_object_ids = {}, double azimuth_deg = 225.0);

/// The direction of pixel (u, v) in C (unit), per the equation in the file comment.
Eigen::Vector3d PixelDirection_C(const PreviewCamera& camera, double u_px, double v_px);

/// Renders all layers: one ray per pixel (row batches through IntersectBatch), Lambertian shading with a
/// key light from the north-west 30° above the horizon plus a headlight, each material coloured by a hue
/// from its id, scaled by its reflectance.
PreviewImage RenderPreview(const RayScene& scene, const PreviewCamera& camera);

}  // namespace seatwin::render
