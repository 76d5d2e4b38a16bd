#include "eval/consistency.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>
#include <string>

#include "eval/map_distance.h"
#include "render/ray_scene.h"
#include "scenes/seabed.h"
#include "sim/rng.h"

namespace seatwin::eval {
namespace {

// every field ==, the fast function at 1, 2 and 3 threads against the reference
void ExpectSameAsReference(const MapCloud& map, const ConsistencyOptions& o, const std::string& what) {
  const ConsistencyMetrics ref = EvaluateConsistency(map, o);
  for (int threads : {1, 2, 3}) {
    const ConsistencyMetrics fast = EvaluateConsistencyFast(map, o, threads);
    EXPECT_EQ(fast.cbee_rms_m, ref.cbee_rms_m) << what << " threads " << threads;
    EXPECT_EQ(fast.cbee_cells, ref.cbee_cells) << what << " threads " << threads;
    EXPECT_EQ(fast.cells_3d, ref.cells_3d) << what << " threads " << threads;
    EXPECT_EQ(fast.grid_std_mean_m, ref.grid_std_mean_m) << what << " threads " << threads;
  }
}

// `submaps` strips of a bumpy surface overlapping in y, each shifted by its own offset (an inconsistent
// map), the points of all submaps interleaved in a pseudo-random order when `shuffle`
MapCloud OverlappingStrips(int submaps, int points_per_submap, std::uint64_t seed, bool shuffle,
                           const Eigen::Vector3d& origin = Eigen::Vector3d::Zero(), double spread_m = 1.0) {
  MapCloud map;
  sim::Rng rng(seed, sim::StreamId("strips"), 0);
  for (int s = 0; s < submaps; ++s) {
    const Eigen::Vector3d shift(rng.Normal(0, 0.3), rng.Normal(0, 0.3), rng.Normal(0, 0.2));
    for (int i = 0; i < points_per_submap; ++i) {
      const double x = rng.Uniform(0, 30) * spread_m, y = (4.0 * s + rng.Uniform(0, 12)) * spread_m;
      const double z = 20 + 0.5 * std::sin(0.3 * x) * std::cos(0.2 * y) + rng.Normal(0, 0.02);
      map.p_W.push_back(origin + Eigen::Vector3d(x, y, z) + shift);
      map.submap_id.push_back(3 * s - 4);  // negative ids too
    }
  }
  if (shuffle)
    for (std::size_t i = map.p_W.size(); i > 1; --i) {
      const std::size_t j = rng.UniformInt(i);
      std::swap(map.p_W[i - 1], map.p_W[j]);
      std::swap(map.submap_id[i - 1], map.submap_id[j]);
    }
  return map;
}

TEST(ConsistencyFast, OverlappingSubmapsAsTheReference) {
  const MapCloud map = OverlappingStrips(6, 4000, 1, /*shuffle=*/false);
  const ConsistencyMetrics ref = EvaluateConsistency(map, {});
  ASSERT_GT(ref.cbee_cells, 100);  // a map with something to score
  ASSERT_GT(ref.cbee_rms_m, 0.05);
  ASSERT_GT(ref.grid_std_mean_m, 0.01);
  ExpectSameAsReference(map, {}, "in submap order");
}

TEST(ConsistencyFast, InterleavedSubmapsAsTheReference) {
  // submaps not in input order: each cell's groups need the stable sort by submap
  const MapCloud map = OverlappingStrips(5, 3000, 2, /*shuffle=*/true);
  ExpectSameAsReference(map, {}, "shuffled");
  ConsistencyOptions o;
  o.points_per_submap_cell = 3;  // fewer points than draws: draws wrap around
  o.cell_2d_m = 0.7;
  o.cell_3d_m = 0.3;
  ExpectSameAsReference(map, o, "3 per cell");
  o.compute_cbee = false;
  ExpectSameAsReference(map, o, "no cbee");
  o.compute_cbee = true;
  o.draws = 0;  // the reference's 0 / 0: no cell scores
  ExpectSameAsReference(map, o, "no draws");
}

TEST(ConsistencyFast, TiedCellsAndDuplicatePoints) {
  // points exactly on cell edges, duplicates inside one submap and across submaps (zero distances)
  MapCloud map;
  for (int s = 0; s < 3; ++s)
    for (int i = -6; i <= 6; ++i)
      for (int j = -6; j <= 6; ++j)
        for (int rep = 0; rep < 1 + (i + j + s) % 3 * ((i + j + s) % 3 > 0); ++rep) {
          map.p_W.emplace_back(0.5 * i, 0.5 * j, s == 2 ? 10.0 : 10.0 + 0.25 * (i % 2));
          map.submap_id.push_back(s);
        }
  const ConsistencyMetrics ref = EvaluateConsistency(map, {});
  ASSERT_GT(ref.cells_3d, 0);
  ExpectSameAsReference(map, {}, "ties");
}

TEST(ConsistencyFast, CellsBeyondTwentyOneBits) {
  // the reference's packed keys do not fit (its tuple sorts), here the sparse (radix) path
  MapCloud far = OverlappingStrips(4, 1500, 3, true, Eigen::Vector3d(3.0e6, -2.5e6, 1.5e6));
  const MapCloud near = OverlappingStrips(3, 1500, 4, true);
  far.p_W.insert(far.p_W.end(), near.p_W.begin(), near.p_W.end());
  far.submap_id.insert(far.submap_id.end(), near.submap_id.begin(), near.submap_id.end());
  ExpectSameAsReference(far, {}, "3e6 m apart");
  // submap ids beyond 22 bits
  MapCloud big_ids = near;
  for (int& id : big_ids.submap_id) id = id * 5'000'000 + 123;
  ExpectSameAsReference(big_ids, {}, "large submap ids");
}

TEST(ConsistencyFast, GridsBeyondTwoToTheSixtyFourCells) {
  // clusters 1e15 m apart on every axis: the 3D grid falls back to the tuple sort, the 2D axes to ranks
  MapCloud map;
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d origin = Eigen::Vector3d::Constant(c == 0 ? -1.0e15 : c == 1 ? 0.0 : 2.0e15);
    const MapCloud part = OverlappingStrips(3, 800, 10 + c, true, origin);
    map.p_W.insert(map.p_W.end(), part.p_W.begin(), part.p_W.end());
    map.submap_id.insert(map.submap_id.end(), part.submap_id.begin(), part.submap_id.end());
  }
  ExpectSameAsReference(map, {}, "1e15 m apart");
}

TEST(ConsistencyFast, EmptyAndOneSubmap) {
  ExpectSameAsReference({}, {}, "empty");
  const MapCloud one = OverlappingStrips(1, 2000, 5, false);
  const ConsistencyMetrics fast = EvaluateConsistencyFast(one, {}, 2);
  EXPECT_EQ(fast.cbee_cells, 0);  // no cell is seen twice
  EXPECT_EQ(fast.grid_std_mean_m, 0.0);
  EXPECT_GT(fast.cells_3d, 100);
  ExpectSameAsReference(one, {}, "one submap");
  MapCloud single;
  single.p_W = {Eigen::Vector3d(1.2, -3.4, 5.6)};
  single.submap_id = {7};
  ExpectSameAsReference(single, {}, "one point");
}

TEST(ConsistencyFast, TwoParallelPlanesClosedForm) {
  // submap 0 on z = 10, submap 1 on z = 10 + h over the same xy grid: every point's nearest other-submap
  // point is straight below or above (distance h), so every cell's value and the CBEE are h; the depth
  // std of a cell with as many points of each is h / 2; #Cells counts two layers of 0.5 m cells
  const double h = 0.3;
  MapCloud map;
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 40; ++j) {
        map.p_W.emplace_back(0.05 + 0.25 * i, 0.05 + 0.25 * j, 10.35 + h * s);
        map.submap_id.push_back(s);
      }
  const ConsistencyMetrics m = EvaluateConsistencyFast(map, {}, 2);
  EXPECT_EQ(m.cbee_cells, 100);  // 10 × 10 cells of 1 m
  EXPECT_NEAR(m.cbee_rms_m, h, 1e-12);
  EXPECT_NEAR(m.grid_std_mean_m, h / 2, 1e-12);
  EXPECT_EQ(m.cells_3d, 2 * 20 * 20);  // z 10.35 and 10.65 fall in two different 0.5 m layers
}

TEST(MapDistance, TheTwoRadiusDistancesAtAnyThreadCount) {
  // survey-like lines of points from 1 mm to 60 m off a rough seabed (some beyond the full radius):
  // per point the distance of one full 50 m search, at 1, 2 and 3 threads
  scenes::SeabedConfig bed;
  bed.extent_m = {40.0, 40.0};
  bed.resolution_m = 0.5;
  bed.tile_size_m = 20.0;
  bed.boulders = 3;
  bed.random_pockmarks = 2;
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(scenes::GenerateSeabed(bed, 3));
  std::vector<Eigen::Vector3d> p;
  sim::Rng rng(4, sim::StreamId("map_distance"), 0);
  for (int line = 0; line < 30; ++line)
    for (int k = 0; k < 200; ++k) {
      const double u = rng.Uniform();
      const double off = u < 0.8 ? rng.Normal(0, 0.05) : u < 0.97 ? rng.Uniform(-2, 2) : rng.Uniform(-60, 60);
      const double x = -20 + 0.2 * k + rng.Normal(0, 0.02), y = -19 + 1.3 * line;
      p.emplace_back(x, y, scenes::SeabedDepth(bed, 3, x, y) + off);
    }
  std::vector<double> reference;
  for (const auto& q : p) {
    const render::ClosestPoint cp = scene->Closest(q, kMapToTruthFar_m);
    reference.push_back(cp.valid ? cp.distance_m : kMapToTruthFar_m);
  }
  int beyond = 0, near = 0;
  for (double d : reference) beyond += d == kMapToTruthFar_m, near += d < 0.1;
  ASSERT_GT(beyond, 10);
  ASSERT_GT(near, 3000);
  for (int threads : {1, 2, 3}) {
    const std::vector<double> fast = MapToTruthDistances(*scene, p, threads);
    ASSERT_EQ(fast.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_EQ(fast[i], reference[i]) << i << " threads " << threads;
    }
  }
  EXPECT_TRUE(MapToTruthDistances(*scene, {}, 2).empty());
}

TEST(MapDistance, WallsAndPointsOffTheGridAsOneFullSearch) {
  // a small seabed with a vertical wall of long thin triangles standing on it, and points beside the
  // wall, on grid-cell borders, off the patch (some beyond the full radius) and far away
  scenes::SeabedConfig bed;
  bed.extent_m = {20.0, 20.0};
  bed.resolution_m = 0.5;
  bed.tile_size_m = 10.0;
  bed.boulders = 2;
  bed.random_pockmarks = 1;
  scenes::Scene world = scenes::GenerateSeabed(bed, 5);
  scenes::SceneObject wall;
  wall.name = "wall";
  for (int k = 0; k <= 8; ++k) {
    wall.mesh.vertices.emplace_back(2.0f, -8.0f + 2.0f * k, 20.0f);
    wall.mesh.vertices.emplace_back(2.0f, -8.0f + 2.0f * k, 40.0f);
  }
  for (int k = 0; k < 8; ++k) {
    wall.mesh.triangles.emplace_back(2 * k, 2 * k + 2, 2 * k + 1);
    wall.mesh.triangles.emplace_back(2 * k + 1, 2 * k + 2, 2 * k + 3);
  }
  world.objects.push_back(wall);
  const std::unique_ptr<render::RayScene> scene = render::RayScene::Build(world);
  std::vector<Eigen::Vector3d> p;
  sim::Rng rng(6, sim::StreamId("map_distance_wall"), 0);
  for (int i = 0; i < 3000; ++i) {
    const double u = rng.Uniform();
    if (u < 0.4)  // beside the wall
      p.emplace_back(2.0 + rng.Normal(0, 0.3), rng.Uniform(-9, 9), rng.Uniform(20, 41));
    else if (u < 0.6)  // on half-metre borders
      p.emplace_back(0.5 * std::round(rng.Uniform(-20, 20)), 0.5 * std::round(rng.Uniform(-20, 20)),
                     bed.depth_m + rng.Normal(0, 0.1));
    else if (u < 0.9)  // off the patch, up to 70 m
      p.emplace_back(rng.Uniform(-80, 80), rng.Uniform(-80, 80), rng.Uniform(0, 60));
    else  // far away
      p.emplace_back(rng.Uniform(-1e4, 1e4), 1e5, -3e3);
  }
  p.emplace_back(NAN, 0.0, 30.0);  // no distance: the far radius, as the scene query gives
  int beyond = 0, near_wall = 0;
  std::vector<double> reference;
  for (const auto& q : p) {
    const render::ClosestPoint cp = scene->Closest(q, kMapToTruthFar_m);
    reference.push_back(cp.valid ? cp.distance_m : kMapToTruthFar_m);
    beyond += reference.back() == kMapToTruthFar_m;
    near_wall += std::abs(q.x() - 2.0) < 0.3 && std::abs(q.y()) < 8 && q.z() < 40 && reference.back() < 0.3;
  }
  ASSERT_GT(beyond, 300);
  ASSERT_GT(near_wall, 500);
  for (int threads : {1, 3}) {
    const std::vector<double> fast = MapToTruthDistances(*scene, p, threads);
    for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(fast[i], reference[i]) << i << " threads " << threads;
  }
}

// RegistrationNoiseNees: NEES = uᵀ (U R Uᵀ)⁻¹ u, u = U (q̂ ⊖ q_true), on a planted error with a known answer
TEST(RegistrationNoiseNees, PlantedErrorOnTheUsedRowsWithWrappedYaw) {
  const double deg = M_PI / 180.0;
  slam::RegistrationRecord r;
  const sim::Vector6d sigma = (sim::Vector6d() << 0.01, 0.02, 0.03, 0.1 * deg, 0.2 * deg, 0.3 * deg).finished();
  r.R = sigma.cwiseAbs2().asDiagonal();
  r.result.covariance = 1e-6 * r.R;  // pICP's own covariance: not what this NEES reads
  r.dof = 4;                         // x, y, z, yaw (the 2.5D update)
  r.U = Eigen::MatrixXd::Zero(4, 6);
  r.U(0, 0) = r.U(1, 1) = r.U(2, 2) = r.U(3, 5) = 1.0;
  // x +1σ, y −2σ, z 0, pitch 5σ (not a used row), yaw −1σ across ±π
  const sim::PoseVec q_true = (sim::PoseVec() << 1.0, 2.0, 0.5, 0.0, 0.0, -M_PI + 0.15 * deg).finished();
  r.result.q = q_true;
  r.result.q(0) += 0.01, r.result.q(1) -= 0.04, r.result.q(4) += 1.0 * deg, r.result.q(5) = M_PI - 0.15 * deg;
  const auto nees = RegistrationNoiseNees(r, q_true);
  ASSERT_TRUE(nees.has_value());
  EXPECT_NEAR(*nees, 1.0 + 4.0 + 0.0 + 1.0, 1e-9);
  // no rows, or no recorded noise (a dataset written before R was): no figure
  slam::RegistrationRecord no_rows = r;
  no_rows.U.resize(0, 6), no_rows.dof = 0;
  EXPECT_FALSE(RegistrationNoiseNees(no_rows, q_true).has_value());
  slam::RegistrationRecord no_noise = r;
  no_noise.R.setZero();
  EXPECT_FALSE(RegistrationNoiseNees(no_noise, q_true).has_value());
}

// a Monte Carlo of the generating process: errors drawn from N(0, R) with a correlated R give a mean NEES of
// d = 6 (χ²₆: mean 6, variance 12), and R taken 4× too large a mean of 1.5
TEST(RegistrationNoiseNees, MeanIsTheDimensionWhenTheErrorsAreDrawnFromR) {
  sim::Matrix6d A;
  sim::Rng draw_a(3, sim::StreamId("registration_nees_cov"), 0);
  for (int k = 0; k < 36; ++k) A(k / 6, k % 6) = draw_a.Normal();
  const sim::Matrix6d R = 1e-4 * (A * A.transpose() + 0.1 * sim::Matrix6d::Identity());
  const sim::Matrix6d L = R.llt().matrixL();
  slam::RegistrationRecord r, inflated;
  r.dof = 6, r.U = Eigen::MatrixXd::Identity(6, 6), r.R = R;
  inflated = r, inflated.R = 4.0 * R;
  const sim::PoseVec q_true = (sim::PoseVec() << 3.0, -1.0, 0.2, 0.01, -0.02, 0.5).finished();
  const int n = 4000;
  double sum = 0.0, sum_inflated = 0.0;
  for (int i = 0; i < n; ++i) {
    sim::Rng rng(3, sim::StreamId("registration_nees"), static_cast<std::uint64_t>(i));
    sim::Vector6d z;
    for (int k = 0; k < 6; ++k) z(k) = rng.Normal();
    r.result.q = q_true + L * z;
    inflated.result.q = r.result.q;
    sum += *RegistrationNoiseNees(r, q_true);
    sum_inflated += *RegistrationNoiseNees(inflated, q_true);
  }
  const double tol = 4.0 * std::sqrt(12.0 / n);  // 4σ of the mean of n χ²₆ draws
  EXPECT_NEAR(sum / n, 6.0, tol);
  EXPECT_NEAR(sum_inflated / n, 1.5, tol / 4.0);
}

}  // namespace
}  // namespace seatwin::eval
