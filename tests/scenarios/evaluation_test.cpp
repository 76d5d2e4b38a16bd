#include "scenarios/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seatwin::scenarios {
namespace {

std::vector<sim::TrajectorySample> Line(double offset_y, double yaw = 0.0, int n = 201) {
  std::vector<sim::TrajectorySample> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) t[i] = {i * 100'000'000ll, sim::MakePose(0.1 * i, offset_y, 20, 0, 0, yaw), sim::Vector6d::Zero()};
  return t;
}

TEST(Evaluation, AteOfAConstantOffset) {
  const auto truth = Line(0.0);
  const auto e = EvaluateTrajectory(Line(0.5), truth, 5.0);
  EXPECT_EQ(e.samples, 201);
  EXPECT_NEAR(e.ate_rmse_m, 0.5, 1e-12);
  EXPECT_NEAR(e.ate_median_m, 0.5, 1e-12);
  EXPECT_NEAR(e.rpe_rmse_m, 0.0, 1e-12);  // a constant offset has no relative error
  const auto aligned = EvaluateTrajectory(Line(0.5), truth, 5.0, /*align_se3=*/true);
  EXPECT_NEAR(aligned.ate_rmse_m, 0.0, 1e-9);
}

TEST(Evaluation, InterpolatesTruthBetweenSamples) {
  const auto truth = Line(0.0);
  const auto X = InterpolatePose(truth, 150'000'000);  // halfway between samples 1 and 2
  ASSERT_TRUE(X.has_value());
  EXPECT_NEAR((*X)[0], 0.15, 1e-12);
  EXPECT_FALSE(InterpolatePose(truth, -1).has_value());
  // estimates outside the truth span are not scored
  auto est = Line(0.0);
  est.push_back({100000000000ll, sim::PoseVec::Zero(), sim::Vector6d::Zero()});
  EXPECT_EQ(EvaluateTrajectory(est, truth).samples, 201);
}

TEST(Evaluation, RpeSeesDrift) {
  // a linearly growing cross-track drift of 1 cm per sample
  auto est = Line(0.0);
  for (std::size_t i = 0; i < est.size(); ++i) est[i].X_WB[1] = 0.01 * static_cast<double>(i);
  const auto e = EvaluateTrajectory(est, Line(0.0), 1.0);  // Δ = 1 s = 10 samples → 0.1 m
  EXPECT_NEAR(e.rpe_rmse_m, 0.1, 1e-9);
  EXPECT_NEAR(e.final_error_m, 2.0, 1e-9);
}

MapCloud TwoPlanes(double dz, double spacing = 0.1) {
  MapCloud m;
  for (int id = 0; id < 2; ++id)
    for (int i = 0; i < 100; ++i)
      for (int j = 0; j < 100; ++j) {
        m.p_W.emplace_back(i * spacing, j * spacing, 20.0 + id * dz);
        m.submap_id.push_back(id);
      }
  return m;
}

TEST(Evaluation, ConsistencyOfCoincidentAndOffsetSubmaps) {
  ConsistencyOptions o;
  o.cell_2d_m = 1.0;
  o.cell_3d_m = 0.5;
  const auto same = EvaluateConsistency(TwoPlanes(0.0), o);
  EXPECT_NEAR(same.cbee_rms_m, 0.0, 1e-12);
  EXPECT_NEAR(same.grid_std_mean_m, 0.0, 1e-9);
  const auto off = EvaluateConsistency(TwoPlanes(0.3), o);
  EXPECT_NEAR(off.cbee_rms_m, 0.3, 1e-9);  // the nearest point of the other submap is straight below
  EXPECT_NEAR(off.grid_std_mean_m, 0.15, 1e-9);
  // the doubled surface occupies two layers of 3D cells when the offset exceeds a cell
  const auto far = EvaluateConsistency(TwoPlanes(1.0), o);
  EXPECT_EQ(same.cells_3d * 2, far.cells_3d);
  // a single submap has no consistency error at all
  MapCloud one = TwoPlanes(0.3);
  std::fill(one.submap_id.begin(), one.submap_id.end(), 0);
  EXPECT_EQ(EvaluateConsistency(one, o).cbee_cells, 0);
}

TEST(Evaluation, MapToTruthAgainstAPlane) {
  const MapCloud m = TwoPlanes(0.2);
  const auto r = EvaluateMapToTruth(m, [](const Eigen::Vector3d& p) { return std::abs(p.z() - 20.0); });
  EXPECT_EQ(r.points, 20000);
  EXPECT_NEAR(r.mean_m, 0.1, 1e-9);
  EXPECT_NEAR(r.p95_m, 0.2, 1e-9);
}

}  // namespace
}  // namespace seatwin::scenarios
