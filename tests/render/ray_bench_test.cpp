// The benchmark workloads: sizes, unit directions, determinism and hit fractions (no timing assertions).
#include "render/ray_bench.h"

#include <gtest/gtest.h>

#include "test_utils/analytic_meshes.h"

namespace seatwin::render {
namespace {

TEST(RayBenchTest, FansAndRandomRaysAreUnitAndDeterministic) {
  const scenes::Scene s = test::SceneOf({test::MakeTestPlane(30.0, 200.0, 8)});
  const std::vector<Ray> fans = MakeFanRays(s, 3, 64, 5);
  ASSERT_EQ(fans.size(), 3u * 64 * 5);
  for (const Ray& r : fans) {
    EXPECT_NEAR(r.dir_W.norm(), 1.0, 1e-12);
    EXPECT_GT(r.dir_W.z(), 0.4);                  // within ±65° of nadir
    EXPECT_NEAR(r.origin_W.z(), 30.0 - 10.0, 1e-6);  // 10 m above the shallowest vertex
  }
  const std::vector<Ray> a = MakeRandomRays(s, 500, 3), b = MakeRandomRays(s, 500, 3), c = MakeRandomRays(s, 500, 4);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].origin_W, b[i].origin_W);
    EXPECT_EQ(a[i].dir_W, b[i].dir_W);
    EXPECT_NEAR(a[i].dir_W.norm(), 1.0, 1e-12);
  }
  EXPECT_NE(a[0].origin_W, c[0].origin_W);
}

TEST(RayBenchTest, MeasureReportsEveryFigure) {
  auto rs = RayScene::Build(test::SceneOf({test::MakeTestPlane(30.0, 1000.0, 8)}));
  const std::vector<Ray> fans = MakeFanRays(rs->scene(), 2, 32, 4);
  for (int threads : {1, 2}) {
    const RayThroughput t = MeasureRays(*rs, fans, true, threads, 1);
    EXPECT_EQ(t.rays, fans.size());
    EXPECT_EQ(t.threads, threads);
    EXPECT_DOUBLE_EQ(t.hit_fraction, 1.0);
    EXPECT_GT(t.api_batch_mrays_s, 0.0);
    EXPECT_GT(t.raw_batch_mrays_s, 0.0);
    EXPECT_GT(t.api_single_mrays_s, 0.0);
    EXPECT_GT(t.raw_single_mrays_s, 0.0);
    EXPECT_GT(t.batch_ratio, 0.0);
    EXPECT_GT(t.single_ratio, 0.0);
  }
  EXPECT_GT(MeasureKernel(*rs, fans, BatchKernel::kStream, true, 2, 1), 0.0);
}

}  // namespace
}  // namespace seatwin::render
