#include "eval/floor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "eval/consistency.h"
#include "eval/map_distance.h"
#include "render/ray_scene.h"
#include "scenes/seabed.h"
#include "sim/pose.h"
#include "slam/pose_slam.h"

namespace seatwin::eval {
namespace {

constexpr double kSeabedDepth_m = 20.0;

// a flat seabed z = kSeabedDepth_m (NED) as an Embree scene
std::unique_ptr<render::RayScene> FlatSeabed() {
  scenes::SeabedConfig bed;
  bed.extent_m = {120.0, 120.0};
  bed.resolution_m = 2.0;
  bed.tile_size_m = 60.0;
  bed.depth_m = kSeabedDepth_m;
  bed.relief_m = 0.0;
  bed.random_pockmarks = 0;
  bed.boulders = 0;
  bed.cliff = false;
  bed.lava_ridge = false;
  return render::RayScene::Build(scenes::GenerateSeabed(bed, 1));
}

// Two reciprocal passes over the flat seabed, 30 pings each, with zero-noise sensing: every range is the
// exact distance along the beam from the TRUE sensor pose to the plane (computed here in closed form), and
// the ping records carry a NOMINAL mount that is wrong by 0.1–0.2 m and 2°/1° (what the vehicle believes),
// while the truth records carry the true one. `hit_W` gets the exact hit points.
struct Passes {
  std::vector<sim::MbesPing> pings;
  std::vector<sim::MbesPingTruth> truths;
  std::vector<SubmapPingRange> submaps;
  std::vector<Eigen::Vector3d> hit_W;  // of the beams the map keeps, in map order
  std::vector<int> hit_submap;
};

Passes ZeroNoisePasses(double min_range_m) {
  Passes p;
  const Eigen::Vector3d p_BS_true(0.5, 0.1, 0.4), p_BS_nominal(0.5, 0.0, 0.3);
  const Eigen::Quaterniond q_BS_true(Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(1.0 * M_PI / 180, Eigen::Vector3d::UnitY()));
  for (std::uint64_t k = 0; k < 60; ++k) {
    const bool north = k < 30;
    const double along = north ? -15.0 + k : 15.0 - (k - 30.0);
    sim::PoseVec X_WB;
    X_WB << along, north ? 0.0 : 4.0, 5.0 + 0.01 * k, 0.03 * std::sin(0.5 * k), 0.02 * std::cos(0.3 * k),
        north ? 0.05 : M_PI + 0.04;
    sim::MbesPing ping;
    ping.t_ns = static_cast<sim::TimeNs>(k) * 1000000000;
    ping.ping_index = 100 + k;
    ping.p_BS_B = p_BS_nominal;
    sim::MbesPingTruth truth;
    truth.t_ns = ping.t_ns;
    truth.ping_index = ping.ping_index;
    truth.X_WB = X_WB;
    truth.p_BS_B = p_BS_true;
    truth.q_BS = q_BS_true;
    const Eigen::Isometry3d T_WB = sim::ToIsometry(X_WB);
    for (int b = 0; b < 41; ++b) {
      const float beta = static_cast<float>((-60.0 + 3.0 * b) * M_PI / 180.0);
      const Eigen::Vector3d o_W = T_WB * p_BS_true;
      const Eigen::Vector3d d_W = T_WB.linear() *
                                  (q_BS_true * Eigen::Vector3d(0, std::sin(double{beta}), std::cos(double{beta})));
      const double r = (kSeabedDepth_m - o_W.z()) / d_W.z();
      // beam 7 lost, beam 20 of every 10th ping shorter than the minimum range (both dropped from the map)
      const bool valid = b != 7;
      const float range = (b == 20 && k % 10 == 0) ? static_cast<float>(0.5 * min_range_m) : static_cast<float>(r);
      ping.beam_angle_rad.push_back(beta);
      ping.range_m.push_back(range);
      ping.valid.push_back(valid ? 1 : 0);
      if (valid && range >= min_range_m) {
        p.hit_W.push_back(o_W + static_cast<double>(range) * d_W);
        p.hit_submap.push_back(north ? 0 : 1);
      }
    }
    p.pings.push_back(ping);
    p.truths.push_back(truth);
  }
  p.submaps = {{100, 129}, {130, 159}};
  return p;
}

TEST(TruthPosedMap, ZeroNoiseAndTheTrueMountReproduceTheTruth) {
  const double min_range_m = 0.5;
  const Passes p = ZeroNoisePasses(min_range_m);
  const std::optional<MapCloud> map = TruthPosedMap(p.pings, p.truths, p.submaps, min_range_m);
  ASSERT_TRUE(map.has_value());
  // the same soundings, in map order (the dropped beams dropped), tagged with their submap
  ASSERT_EQ(map->p_W.size(), p.hit_W.size());
  EXPECT_EQ(map->submap_id, p.hit_submap);
  // on the plane to float precision (the range is a float32: |r| ≤ 40 m, so ≤ 40 · 2⁻²⁴ m along the beam);
  // with the nominal mount instead (2° and 0.1 m off) points would be 0.1–1 m off
  double worst_plane = 0, worst_hit = 0;
  for (std::size_t i = 0; i < map->p_W.size(); ++i) {
    worst_plane = std::max(worst_plane, std::abs(map->p_W[i].z() - kSeabedDepth_m));
    worst_hit = std::max(worst_hit, (map->p_W[i] - p.hit_W[i]).norm());
  }
  EXPECT_LT(worst_plane, 5e-6);
  EXPECT_LT(worst_hit, 1e-9);  // the hit points of the ranges as stored: the same equation
  // map-to-truth (the distance to the Embree surface, points at the PLY's float32 as scored): 0 to float
  // precision
  std::vector<Eigen::Vector3d> p32;
  for (const auto& q : map->p_W) {
    volatile float f[3] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    p32.emplace_back(f[0], f[1], f[2]);  // (through a volatile: GCC 12 -O3 may fold the round trip)
  }
  const auto scene = FlatSeabed();
  const std::vector<double> dist = MapToTruthDistances(*scene, p32, 2);
  double worst = 0;
  for (double d : dist) worst = std::max(worst, d);
  EXPECT_LT(worst, 1e-5);
}

TEST(TruthPosedMap, CbeeOfAPerfectMapIsItsSamplingFloor) {
  // with zero noise and the true mounts, CBEE is not 0: it is what the point spacing alone gives (the
  // distance from a point of one pass to the nearest subsampled point of the other), the same as that of
  // the exact hit points; and larger with a sparser sampling (every second ping)
  const Passes p = ZeroNoisePasses(0.5);
  const MapCloud map = *TruthPosedMap(p.pings, p.truths, p.submaps, 0.5);
  MapCloud exact;
  exact.p_W = p.hit_W;
  exact.submap_id = p.hit_submap;
  const ConsistencyMetrics c = EvaluateConsistency(map), e = EvaluateConsistency(exact);
  EXPECT_NEAR(c.cbee_rms_m, e.cbee_rms_m, 1e-6);
  EXPECT_EQ(c.cbee_cells, e.cbee_cells);
  EXPECT_GT(c.cbee_cells, 50);
  // the floor: between 0.05 m and the largest spacing (1 m along-track, ≤ 1.3 m across at 60°)
  EXPECT_GT(c.cbee_rms_m, 0.05);
  EXPECT_LT(c.cbee_rms_m, 1.3);
  EXPECT_LT(c.grid_std_mean_m, 1e-5);  // every point on the plane: no depth spread
  MapCloud sparse;
  for (std::size_t i = 0; i < map.p_W.size(); ++i)
    if (static_cast<int>(std::floor(map.p_W[i].x())) % 2 == 0)
      sparse.p_W.push_back(map.p_W[i]), sparse.submap_id.push_back(map.submap_id[i]);
  EXPECT_GT(EvaluateConsistency(sparse).cbee_rms_m, c.cbee_rms_m);
}

TEST(TruthPosedMap, AMissingPingOrTruthIsNoMap) {
  Passes p = ZeroNoisePasses(0.5);
  p.truths.erase(p.truths.begin() + 40);
  EXPECT_FALSE(TruthPosedMap(p.pings, p.truths, p.submaps, 0.5).has_value());
  p = ZeroNoisePasses(0.5);
  EXPECT_FALSE(TruthPosedMap(p.pings, p.truths, {{99, 129}}, 0.5).has_value());
}

TEST(ExcessRemoved, HandComputedCases) {
  // dr 1.0, slam 0.8, floor 0.6: the excess 0.4, of which 0.2 removed
  EXPECT_DOUBLE_EQ(ExcessRemoved(1.0, 0.8, 0.6), 0.5);
  EXPECT_DOUBLE_EQ(ExcessRemoved(1.0, 0.6, 0.6), 1.0);
  EXPECT_DOUBLE_EQ(ExcessRemoved(1.0, 1.2, 0.6), -0.5);  // worse than DR
  EXPECT_DOUBLE_EQ(ExcessRemoved(0.0631, 0.0600, 0.06), 0.0031 / 0.0031);
  // not applicable: DR within 5 % of the floor (0.62 − 0.6 = 0.02 < 0.03), or below it
  EXPECT_TRUE(std::isnan(ExcessRemoved(0.62, 0.61, 0.6)));
  EXPECT_TRUE(std::isnan(ExcessRemoved(0.5, 0.55, 0.6)));
  EXPECT_TRUE(std::isnan(ExcessRemoved(0.0, 0.0, 0.0)));
  EXPECT_FALSE(std::isnan(ExcessRemoved(0.63, 0.61, 0.6)));  // 0.03: at 5 %, applicable
  // the metric keys: only where dr, the estimate and the floor all have the metric
  Metrics m{{"dr.cbee", 0.9},   {"slam.cbee", 0.8},        {"truth_posed.cbee", 0.7}, {"dr.cells", 100},
            {"slam.cells", 90}, {"truth_posed.cells", 99}, {"dr.grid_std_m", 0.1},    {"slam.grid_std_m", 0.1}};
  ExcessRemovedMetrics("slam", &m);
  EXPECT_NEAR(m.at("slam.cbee_excess_removed"), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(m.at("slam.cells_excess_removed")));  // 1 cell of excess < 5 % of 99
  EXPECT_EQ(m.count("slam.grid_std_m_excess_removed"), 0u);
  // not applicable is written as null
  EXPECT_NE(MetricsToJson(m).find("\"slam.cells_excess_removed\": null"), std::string::npos) << MetricsToJson(m);
}

// NEES of n errors drawn from N(0, P) (d = 6), scored against `scale` · P
std::vector<std::array<double, 2>> GaussianNees(int n, double scale) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> normal;
  sim::Matrix6d A;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) A(r, c) = (r == c ? 1.0 : 0.0) + 0.3 * std::sin(1.0 + r + 2.0 * c);
  const sim::Matrix6d P = A * A.transpose();
  std::vector<std::array<double, 2>> out;
  for (int i = 0; i < n; ++i) {
    sim::Vector6d z;
    for (int k = 0; k < 6; ++k) z[k] = normal(gen);
    const sim::Vector6d e = A * z;
    out.push_back({e.dot((scale * P).ldlt().solve(e)), 6.0});
  }
  return out;
}

TEST(Nees, TwoSidedFailsBothAnInflatedAndADeflatedCovariance) {
  const int n = 2000;
  const auto passes = [](const NeesSummary& s) {
    return std::abs(s.inside_two_sided - 0.95) < 0.02 && s.mean >= s.mean_lo && s.mean <= s.mean_hi;
  };
  const NeesSummary honest = SummariseNees(GaussianNees(n, 1.0));
  EXPECT_TRUE(passes(honest)) << honest.inside_two_sided << " " << honest.mean;
  EXPECT_NEAR(honest.below_upper_95, 0.95, 0.02);
  // inflated ×4: NEES = χ²₆/4, P(χ²₆/4 ≥ χ²₆(0.025) = 1.237) = P(χ²₆ ≥ 4.95) ≈ 0.55, mean 1.5
  const NeesSummary inflated = SummariseNees(GaussianNees(n, 4.0));
  EXPECT_FALSE(passes(inflated));
  EXPECT_NEAR(inflated.inside_two_sided, 0.55, 0.04);
  EXPECT_LT(inflated.mean, inflated.mean_lo);
  EXPECT_GT(inflated.below_upper_95, 0.99);  // the one-sided figure passes it: why it is two-sided now
  // deflated ×1/4: NEES = 4χ²₆, P(4χ²₆ ≤ 14.45) = P(χ²₆ ≤ 3.61) ≈ 0.27, mean 24
  const NeesSummary deflated = SummariseNees(GaussianNees(n, 0.25));
  EXPECT_FALSE(passes(deflated));
  EXPECT_NEAR(deflated.inside_two_sided, 0.27, 0.04);
  EXPECT_GT(deflated.mean, deflated.mean_hi);
}

TEST(Nees, TheIntervalOfTheMeanIsThatOfChiSquareOfTheSummedDimension) {
  // N samples of d = 6: the mean of N consistent NEES is χ²_{6N}/N; against the Wilson–Hilferty
  // approximation χ²_k(p) ≈ k (1 − 2/(9k) + z_p √(2/(9k)))³ (relative error < 1e-4 at k = 12000)
  std::vector<std::array<double, 2>> s(2000, {6.0, 6.0});
  const NeesSummary sum = SummariseNees(s);
  const double k = 12000, z = 1.959963984540054;
  const auto wh = [&](double zp) { return k * std::pow(1 - 2 / (9 * k) + zp * std::sqrt(2 / (9 * k)), 3) / 2000; };
  EXPECT_NEAR(sum.mean_lo, wh(-z), 1e-4 * wh(-z));
  EXPECT_NEAR(sum.mean_hi, wh(z), 1e-4 * wh(z));
  EXPECT_DOUBLE_EQ(sum.mean, 6.0);
  EXPECT_EQ(sum.inside_two_sided, 1.0);
  // the per-sample bounds: χ²₆(0.025) = 1.2373, χ²₆(0.975) = 14.4494 (tables)
  EXPECT_EQ(SummariseNees({{1.23, 6.0}}).inside_two_sided, 0.0);
  EXPECT_EQ(SummariseNees({{1.24, 6.0}}).inside_two_sided, 1.0);
  EXPECT_EQ(SummariseNees({{14.44, 6.0}}).inside_two_sided, 1.0);
  EXPECT_EQ(SummariseNees({{14.46, 6.0}}).inside_two_sided, 0.0);
}

TEST(Nees, RegistrationAgainstTheTrueRelativePoseHandComputed) {
  // two submap frames 10 m apart on a straight true track; pICP says 10.3 m with σ = 0.1 m on x and y (its
  // U keeps x and y: d = 2), the guess said 10.1 m: NEES 0.3²/0.1² = 9, error 0.3 m, guess error 0.1 m
  std::vector<sim::TrajectorySample> truth(3);
  for (int i = 0; i < 3; ++i) truth[i].t_ns = i * 1000000000LL, truth[i].X_WB[0] = 10.0 * i;
  std::vector<sim::SubmapEstimate> submaps(2);
  for (int i = 0; i < 2; ++i) {
    submaps[i].t_center_ns = truth[i].t_ns;
    submaps[i].X_WI_slam = submaps[i].X_WI_dr = truth[i].X_WB;
    submaps[i].P_slam = sim::Matrix6d::Identity();
  }
  slam::RegistrationRecord r;
  r.new_index = 1, r.ref_indices = {0}, r.accepted = true, r.dof = 2;
  r.U = Eigen::MatrixXd::Zero(2, 6);
  r.U(0, 0) = r.U(1, 1) = 1.0;
  r.result.q << 10.3, 0, 0, 0, 0, 0;
  r.result.covariance = 0.01 * sim::Matrix6d::Identity();
  r.q0.mean << 10.1, 0, 0, 0, 0, 0;
  Metrics m;
  const auto errors = SubmapMetrics(submaps, {}, {r}, truth, &m);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NEAR(errors[0].nees, 9.0, 1e-9);
  EXPECT_NEAR(errors[0].error_m, 0.3, 1e-12);
  EXPECT_NEAR(errors[0].guess_error_m, 0.1, 1e-12);
  EXPECT_EQ(m.at("slam.picp_better_than_guess_fraction"), 0.0);
  // χ²₂(0.975) = 7.378 < 9: outside
  EXPECT_EQ(m.at("slam.picp_nees_inside_95_two_sided_fraction"), 0.0);
  EXPECT_NEAR(m.at("slam.picp_nees_mean"), 9.0, 1e-9);
  // submap poses exactly true: NEES 0, below the two-sided interval
  EXPECT_EQ(m.at("slam.nees_inside_95_two_sided_fraction"), 0.0);
  EXPECT_EQ(m.at("slam.nees_inside_95_fraction"), 1.0);
  EXPECT_EQ(m.count("dr.nees_mean"), 0u);  // no DR covariances given
  // no noise R recorded (R = 0): no slam.registration_nees_*
  EXPECT_EQ(m.count("slam.registration_nees_mean"), 0u);
  EXPECT_TRUE(std::isnan(errors[0].noise_nees));
  // the noise the SLAM used, R = 100 × pICP's (σ = 1 m): NEES 0.3²/1² = 0.09, inside [χ²₂(0.025), χ²₂(0.975)]
  r.R = 100.0 * r.result.covariance;
  Metrics m_r;
  const auto errors_r = SubmapMetrics(submaps, {}, {r}, truth, &m_r);
  ASSERT_EQ(errors_r.size(), 1u);
  EXPECT_NEAR(errors_r[0].noise_nees, 0.09, 1e-12);
  EXPECT_NEAR(m_r.at("slam.registration_nees_mean"), 0.09, 1e-12);
  EXPECT_EQ(m_r.at("slam.registration_nees_samples"), 1.0);
  EXPECT_EQ(m_r.at("slam.registration_nees_inside_95_two_sided_fraction"), 1.0);  // χ²₂ ∈ [0.0506, 7.378]
  EXPECT_NEAR(m_r.at("slam.picp_nees_mean"), 9.0, 1e-9);                          // unchanged
}

}  // namespace
}  // namespace seatwin::eval
