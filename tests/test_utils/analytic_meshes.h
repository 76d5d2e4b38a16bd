#pragma once
// Analytic test meshes (independent of scenes/mesh_builders, so the builders can be checked against them):
// a square plane, a UV sphere and a capped cylinder, in NED metres, outward normals.
#include <Eigen/Core>

#include "scenes/scene.h"

namespace seatwin::test {

/// Square plane z = depth_m over [−half_m, half_m]², n×n cells, normals up (−z).
scenes::TriangleMesh MakeTestPlane(double depth_m, double half_m, int n);

/// UV sphere of radius_m about centre_m; `segments` around, segments/2 pole to pole.
scenes::TriangleMesh MakeTestSphere(const Eigen::Vector3d& centre_m, double radius_m, int segments);

/// Cylinder of radius_m about the z axis through (cx, cy), z ∈ [z0_m, z1_m], capped.
scenes::TriangleMesh MakeTestCylinder(double cx_m, double cy_m, double radius_m, double z0_m, double z1_m,
                                      int segments);

/// A scene with one object per mesh, material 0.
scenes::Scene SceneOf(std::initializer_list<scenes::TriangleMesh> meshes);

}  // namespace seatwin::test
