#pragma once
/// @file
/// Closed-form triangle meshes the generators assemble worlds from. Every builder returns a mesh in its own
/// local frame L (metres), triangles counter-clockwise seen from outside (outward normal (b−a)×(c−a)).
/// Curved surfaces are tessellated with `segments` facets around; the chordal error of a circle of radius r
/// is r·(1 − cos(π/segments)).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "scenes/scene.h"

namespace seatwin::scenes {

/// Axis-aligned box of full size `size_m`, centred on the origin of L (12 triangles).
TriangleMesh MakeBox(const Eigen::Vector3d& size_m);

/// Solid cylinder of `radius_m` along +z of L from z = 0 to z = length_m, with end caps.
/// @pre radius_m > 0, length_m > 0, segments ≥ 3
TriangleMesh MakeCylinder(double radius_m, double length_m, int segments);

/// UV sphere of `radius_m` centred on the origin of L; `segments` around, segments/2 from pole to pole.
/// @pre radius_m > 0, segments ≥ 4
TriangleMesh MakeSphere(double radius_m, int segments);

/// Torus segment around +z of L: tube of radius `minor_m` whose centre line is the circle of radius
/// `major_m` in the xy plane, swept from angle 0 (+x) to `arc_rad` (counter-clockwise about +z). A full
/// torus when arc_rad ≥ 2π (closed); otherwise the two end circles are capped (elbows).
/// @pre 0 < minor_m < major_m, segments ≥ 3
TriangleMesh MakeTorus(double major_m, double minor_m, double arc_rad, int segments_major, int segments_minor);

/// Surface of revolution about +z of L of the profile (radius r_i ≥ 0, height z_i) given bottom to top.
/// Profile points with r = 0 close the surface at the axis; otherwise the ends are capped with discs.
/// @pre profile.size() ≥ 2, segments ≥ 3
TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile_rz_m, int segments);

/// Right prism: the simple polygon `polygon_xy_m` (counter-clockwise about +z, convex) extruded from z = 0
/// to z = length_m, with both caps.
/// @pre polygon.size() ≥ 3, length_m > 0
TriangleMesh MakePrism(const std::vector<Eigen::Vector2d>& polygon_xy_m, double length_m);

/// A lofted tube through closed cross-section loops (each loop counter-clockwise by the right-hand rule
/// about the direction towards the next loop, all with the same point count), capped at both ends with a fan about each
/// loop's centroid. The propeller blades and the boulders are built with it.
/// @pre loops.size() ≥ 2, every loop has ≥ 3 points
TriangleMesh MakeLoft(const std::vector<std::vector<Eigen::Vector3d>>& loops);

/// Height field z = depth(x, y) on the grid x = x0 + i·dx (i < nx), y = y0 + j·dy (j < ny) of the NED frame
/// (z down), triangulated with normals facing up (−z, into the water).
/// @pre nx ≥ 2, ny ≥ 2
TriangleMesh MakeHeightField(double x0_m, double y0_m, double dx_m, double dy_m, int nx, int ny,
                             const std::function<double(double x_m, double y_m)>& depth_m);

/// Appends `src` to `dst` with its vertices mapped by X_DS (dst frame D ← src frame S).
void AppendMesh(TriangleMesh* dst, const TriangleMesh& src,
                const Eigen::Isometry3d& X_DS = Eigen::Isometry3d::Identity());

/// The rigid transform of a translation and roll/pitch/yaw in degrees (R = Rz·Ry·Rx).
Eigen::Isometry3d MakeTransform(const Eigen::Vector3d& p_m, const Eigen::Vector3d& rpy_deg = Eigen::Vector3d::Zero());

}  // namespace seatwin::scenes
