// The benchmark workloads (bench/ray_bench.h) and the product's ray queries on them: the fans and random
// rays are what they claim, and the query API finds on them the analytic distances, which the raw-Embree
// baseline the benchmark compares against agrees with (no timing assertions).
#include "bench/ray_bench.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bench/embree_raw.h"
#include "test_utils/analytic_meshes.h"

namespace seatwin::bench {
namespace {

using render::BatchOptions;
using render::Hit;
using render::HitPrecision;

TEST(RayBenchTest, FansAndRandomRaysAreUnitAndDeterministic) {
  const scenes::Scene s = test::SceneOf({test::MakeTestPlane(30.0, 200.0, 8)});
  const std::vector<Ray> fans = MakeFanRays(s, 3, 64, 5);
  ASSERT_EQ(fans.size(), 3u * 64 * 5);
  for (const Ray& r : fans) {
    EXPECT_NEAR(r.dir_W.norm(), 1.0, 1e-12);
    EXPECT_GT(r.dir_W.z(), 0.4);                     // within ±65° of nadir
    EXPECT_NEAR(r.origin_W.z(), 30.0 - 10.0, 1e-6);  // 10 m above the shallowest vertex
  }
  const std::vector<Ray> a = MakeRandomRays(s, 500, 3), b = MakeRandomRays(s, 500, 3), c = MakeRandomRays(s, 500, 4);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].origin_W, b[i].origin_W);
    EXPECT_EQ(a[i].dir_W, b[i].dir_W);
    EXPECT_NEAR(a[i].dir_W.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(a[0].origin_W.z(), 20.0, 10.0 + 1e-9);
  EXPECT_NE(a[0].origin_W, c[0].origin_W);
}

// the workload the benchmark times, through the product: every fan ray hits the plane z = 30 m 10 m below
// its origin at 10 / cos(angle off nadir); kExact to 1e-9 m, kFloat and the raw baseline to float precision
TEST(RayBenchTest, TheQueryApiFindsTheAnalyticDistancesOnTheBenchmarkFans) {
  auto rs = RayScene::Build(test::SceneOf({test::MakeTestPlane(30.0, 1000.0, 8)}));
  const std::vector<Ray> fans = MakeFanRays(rs->scene(), 2, 32, 4);
  for (bool coherent : {true, false}) {
    std::vector<Hit> exact(fans.size()), fast(fans.size());
    rs->IntersectBatch(fans, exact, BatchOptions{coherent, BatchKernel::kAuto, HitPrecision::kExact});
    rs->IntersectBatch(fans, fast, BatchOptions{coherent, BatchKernel::kAuto, HitPrecision::kFloat});
    RawHits raw;
    RawIntersect(*rs, fans, RawKernelOf(BatchOptions{coherent}), &raw);
    for (std::size_t i = 0; i < fans.size(); ++i) {
      const double expected = 10.0 / fans[i].dir_W.z();
      ASSERT_TRUE(exact[i].valid && fast[i].valid) << i;
      EXPECT_NEAR(exact[i].distance_m, expected, 1e-9) << i;
      EXPECT_NEAR(exact[i].point_W.z(), 30.0, 1e-9) << i;
      EXPECT_NEAR(fast[i].distance_m, expected, 1e-5 * expected) << i;
      EXPECT_NEAR(raw.distance(i), expected, 1e-5 * expected) << i;
    }
  }
  // the measurement runs every path over the same rays: all hit, as many rays as given
  const RayThroughput t = MeasureRays(*rs, fans, true, 2, 1);
  EXPECT_EQ(t.rays, fans.size());
  EXPECT_DOUBLE_EQ(t.hit_fraction, 1.0);
  EXPECT_TRUE(std::isfinite(t.batch_ratio) && t.batch_ratio > 0.0);
  EXPECT_TRUE(std::isfinite(t.single_exact_ratio) && t.single_exact_ratio > 0.0);
}

}  // namespace
}  // namespace seatwin::bench
