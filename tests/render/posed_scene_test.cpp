// render/posed_scene: a static part plus posed instances answers every ray as the static scene rebuilt with the
// instances' vertices moved to their poses does, before and after re-posing (issue 21).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "render/posed_scene.h"
#include "render/ray_scene.h"
#include "sim/rng.h"
#include "test_utils/analytic_meshes.h"

namespace seatwin::render {
namespace {

scenes::Scene StaticPart() {
  scenes::Scene scene = test::SceneOf(
      {test::MakeTestPlane(2.0, 5.0, 10), test::MakeTestSphere(Eigen::Vector3d(1.0, -1.0, 1.5), 0.3, 24)});
  scene.objects[1].name = "sphere";
  return scene;
}

/// The moving parts in their own frames: a "link" cylinder and a "wrist" sphere, each with its own material.
std::vector<scenes::Scene> Instances() {
  scenes::Scene link = test::SceneOf({test::MakeTestCylinder(0.0, 0.0, 0.05, -0.2, 0.2, 24)});
  link.materials = {scenes::Material{"link", 0.3}};
  scenes::Scene wrist = test::SceneOf({test::MakeTestSphere(Eigen::Vector3d::Zero(), 0.08, 16)});
  wrist.materials = {scenes::Material{"wrist", 0.6}, scenes::Material{"spare", 0.1}};
  wrist.objects[0].material_id = 1;
  return {link, wrist};
}

/// The reference: one scene with the instances' vertices moved to X_WI (objects and materials appended in order).
scenes::Scene Rebuilt(const std::vector<Eigen::Isometry3d>& X_WI) {
  scenes::Scene scene = StaticPart();
  const std::vector<scenes::Scene> parts = Instances();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const int material_offset = static_cast<int>(scene.materials.size());
    scene.materials.insert(scene.materials.end(), parts[k].materials.begin(), parts[k].materials.end());
    for (scenes::SceneObject object : parts[k].objects) {
      for (Eigen::Vector3f& v : object.mesh.vertices) v = (X_WI[k] * v.cast<double>()).cast<float>();
      object.material_id += material_offset;
      scene.objects.push_back(object);
    }
  }
  return scene;
}

Eigen::Isometry3d RandomPose(sim::Rng& rng) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Uniform(0.6, 1.6));
  const Eigen::Vector3d axis = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
  X.linear() = Eigen::AngleAxisd(rng.Uniform(0, M_PI), axis).matrix();
  return X;
}

/// A fan from 0.5 m above the floor's origin side, looking down (+z, NED) over the instances.
std::vector<Ray> Fan() {
  std::vector<Ray> rays;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      Ray r;
      r.origin_W = Eigen::Vector3d(0.0, 0.0, -0.5);
      r.dir_W = Eigen::Vector3d(-0.6 + 0.02 * i, -0.6 + 0.02 * j, 1.0).normalized();
      rays.push_back(r);
    }
  }
  return rays;
}

void ExpectSameHit(const Hit& a, const Hit& b, std::size_t r) {
  ASSERT_EQ(a.valid, b.valid) << r;
  if (!a.valid) return;
  EXPECT_EQ(a.object_id, b.object_id) << r;
  EXPECT_EQ(a.material_id, b.material_id) << r;
  EXPECT_NEAR(a.distance_m, b.distance_m, 2e-6) << r;  // float vertices rounded in I vs in W
  EXPECT_LT((a.point_W - b.point_W).norm(), 2e-6) << r;
  EXPECT_LT((a.normal_W - b.normal_W).norm(), 1e-4) << r;
}

TEST(RenderPosedScene, MatchesTheRebuiltStaticSceneAcrossRePoses) {
  PosedScene posed(StaticPart(), Instances());
  ASSERT_EQ(posed.instance_count(), 2);
  const std::vector<Ray> rays = Fan();
  sim::Rng rng(4, sim::StreamId("render.posed_scene"), 0);
  for (int step = 0; step < 4; ++step) {
    const std::vector<Eigen::Isometry3d> X_WI{RandomPose(rng), RandomPose(rng)};
    posed.SetPose(0, X_WI[0]);
    posed.SetPose(1, X_WI[1]);
    const std::unique_ptr<RayScene> reference = RayScene::Build(Rebuilt(X_WI));
    std::vector<Hit> batch(rays.size()), reference_batch(rays.size());
    posed.IntersectBatch(rays, batch);
    reference->IntersectBatch(rays, reference_batch);
    int on_instances = 0;
    for (std::size_t r = 0; r < rays.size(); ++r) {
      const Hit hit = posed.Intersect(rays[r]);
      ExpectSameHit(hit, reference->Intersect(rays[r]), r);
      ExpectSameHit(batch[r], reference_batch[r], r);
      Ray shadow = rays[r];
      shadow.t_max_m = 1.2;
      EXPECT_EQ(posed.Occluded(shadow), reference->Occluded(shadow)) << r;
      on_instances += hit.valid && hit.object_id >= 2;
    }
    EXPECT_GT(on_instances, 20) << "step " << step;  // the instances are in view (the test can see them move)
  }
}

TEST(RenderPosedScene, AnInstanceMovedAwayNoLongerShadowsTheFloor) {
  PosedScene posed(StaticPart(), Instances());
  Ray down;
  down.origin_W = Eigen::Vector3d(0.0, 0.0, -0.5);
  down.dir_W = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(-3.0, 0.0, 1.0);
  posed.SetPose(0, X);  // the link cylinder out of the way
  X.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  posed.SetPose(1, X);  // the wrist sphere (r 0.08) 1 m down the ray
  Hit hit = posed.Intersect(down);
  ASSERT_TRUE(hit.valid);
  EXPECT_EQ(hit.object_id, 3);
  EXPECT_EQ(hit.material_id, 3);  // static materials {default}, link {link}, wrist {wrist, spare}: spare is 3
  EXPECT_NEAR(hit.distance_m, 1.5 - 0.08, 1e-3);  // tessellated sphere: its pole vertex is exact
  X.translation() = Eigen::Vector3d(3.0, 0.0, 1.0);
  posed.SetPose(1, X);
  hit = posed.Intersect(down);
  ASSERT_TRUE(hit.valid);
  EXPECT_EQ(hit.object_id, 0);  // the floor, 2.5 m down
  EXPECT_NEAR(hit.distance_m, 2.5, 1e-9);
}

}  // namespace
}  // namespace seatwin::render
