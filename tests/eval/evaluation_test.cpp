// Evaluation against truth (eval/evaluation.h): trajectory errors, consistency, map-to-truth, percentiles.
#include "eval/evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/rng.h"

namespace seatwin::eval {
namespace {

std::vector<sim::TrajectorySample> Line(double offset_y, double yaw = 0.0, int n = 201) {
  std::vector<sim::TrajectorySample> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    t[i] = {i * 100'000'000ll, sim::MakePose(0.1 * i, offset_y, 20, 0, 0, yaw), sim::Vector6d::Zero()};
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

TEST(Evaluation, PercentilesAsAFullSortGivesThem) {
  // the median and P95 (selection, not a sort) against the sorted values, on ties and on distinct values
  for (int n : {1, 2, 3, 20, 1001, 20000}) {
    std::vector<double> v;
    sim::Rng rng(5, sim::StreamId("percentile"), static_cast<std::uint64_t>(n));
    for (int i = 0; i < n; ++i) v.push_back(i % 7 == 0 ? 0.5 : rng.Uniform());
    MapCloud m;
    m.p_W.assign(v.size(), Eigen::Vector3d::Zero());
    m.submap_id.assign(v.size(), 0);
    const auto r = EvaluateMapToTruth(m, [&, i = std::size_t{0}](const Eigen::Vector3d&) mutable { return v[i++]; });
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const double pos = 0.95 * static_cast<double>(n - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    const double p95 = i + 1 < s.size() ? s[i] * (1 - f) + s[i + 1] * f : s[i];
    const double median = n % 2 ? s[n / 2] : 0.5 * (s[n / 2] + s[n / 2 - 1]);
    EXPECT_EQ(r.p95_m, p95) << n;
    EXPECT_EQ(r.median_m, median) << n;
  }
}

// points on a 1/8 m lattice in a 30 × 20 × 1.5 m box, 5 submaps
MapCloud LatticeCloud() {
  MapCloud near;
  sim::Rng rng(8, sim::StreamId("far"), 0);
  for (int i = 0; i < 6000; ++i) {
    near.p_W.emplace_back(std::floor(rng.Uniform() * 240) / 8.0, std::floor(rng.Uniform() * 160) / 8.0,
                          20.0 + std::floor(rng.Uniform() * 12) / 8.0);
    near.submap_id.push_back(static_cast<int>((i * 7) % 5));
  }
  return near;
}

TEST(Evaluation, ConsistencyIsTheSameFarFromTheOrigin) {
  // cell keys are packed relative to the smallest cell: the same grid, the same metrics far away
  // (points on a 1/8 m lattice, shifted by 2^22 m: exact in double, so every distance is exact too)
  const MapCloud near = LatticeCloud();
  MapCloud far = near;
  for (auto& p : far.p_W) p += Eigen::Vector3d(4194304.0, -4194304.0, 0.0);
  for (const bool cbee : {true, false}) {
    ConsistencyOptions o;
    o.compute_cbee = cbee;
    const ConsistencyMetrics a = EvaluateConsistency(near, o), b = EvaluateConsistency(far, o);
    ASSERT_GT(a.cells_3d, 100);
    EXPECT_EQ(a.cells_3d, b.cells_3d);
    EXPECT_EQ(a.grid_std_mean_m, b.grid_std_mean_m);
    EXPECT_EQ(a.cbee_cells, b.cbee_cells);
    EXPECT_EQ(a.cbee_rms_m, b.cbee_rms_m);
    if (cbee) {
      EXPECT_GT(a.cbee_cells, 10);
    }
  }
}

TEST(Evaluation, ConsistencyOfCellRangesBeyondOneKeyTakesTheGeneralPathWithTheSameMetrics) {
  // two copies of a cloud 2^40 m apart in x and y: their cell ranges need more than 64 bits, so the grid is
  // sorted on index tuples; with the copy 2^20 m away the keys are packed; every metric is the same
  const MapCloud a = LatticeCloud();
  const auto two_copies = [&](double offset_m) {
    MapCloud m = a;
    for (std::size_t i = 0; i < a.p_W.size(); ++i) {
      m.p_W.push_back(a.p_W[i] + Eigen::Vector3d(offset_m, offset_m, 0.0));
      m.submap_id.push_back(a.submap_id[i]);
    }
    return m;
  };
  const MapCloud packed = two_copies(1048576.0), general = two_copies(1099511627776.0);
  for (const bool cbee : {true, false}) {
    ConsistencyOptions o;
    o.compute_cbee = cbee;
    const ConsistencyMetrics one = EvaluateConsistency(a, o), p = EvaluateConsistency(packed, o),
                             g = EvaluateConsistency(general, o);
    EXPECT_EQ(p.cells_3d, 2 * one.cells_3d);
    EXPECT_EQ(g.cells_3d, p.cells_3d);
    EXPECT_EQ(g.grid_std_mean_m, p.grid_std_mean_m);
    EXPECT_EQ(g.cbee_cells, p.cbee_cells);
    EXPECT_EQ(g.cbee_rms_m, p.cbee_rms_m);
    EXPECT_NEAR(p.grid_std_mean_m, one.grid_std_mean_m, 1e-12);
    if (cbee) {
      EXPECT_EQ(p.cbee_cells, 2 * one.cbee_cells);
      EXPECT_NEAR(p.cbee_rms_m, one.cbee_rms_m, 1e-12);
    }
  }
}

}  // namespace
}  // namespace seatwin::eval
