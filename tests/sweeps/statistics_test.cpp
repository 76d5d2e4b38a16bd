// collect's statistics (sweeps/statistics.h, sweeps/collect.h) against hand-computed values and closed forms.
#include "sweeps/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/rng.h"
#include "sweeps/collect.h"

namespace seatwin::sweeps {
namespace {

// a plan of 4 shards: axis "a" = x (shards 0, 1), y (shards 2, 3)
Plan SmallPlan() {
  Plan p;
  p.axis_keys = {"a"};
  p.shards = {{0, 1, {"x"}}, {1, 2, {"x"}}, {2, 1, {"y"}}, {3, 2, {"y"}}};
  return p;
}

std::vector<ShardMetrics> SmallTable() {
  // dr.ate_rmse_m 1 2 3 6; slam.ate_rmse_m 0.5 1.5 4 7 (SLAM wins in shards 0 and 1); foo only in two shards
  std::vector<ShardMetrics> m(4);
  const double dr[] = {1, 2, 3, 6}, slam[] = {0.5, 1.5, 4, 7};
  for (int i = 0; i < 4; ++i) m[i] = {true, {{"dr.ate_rmse_m", dr[i]}, {"slam.ate_rmse_m", slam[i]}}};
  m[0].metrics["foo"] = 4.0;
  m[3].metrics["foo"] = NAN;  // a non-finite value is left out
  return m;
}

TEST(SweepStatistics, HandComputedSmallTable) {
  const Collected c = Aggregate(SmallPlan(), SmallTable());
  ASSERT_EQ(c.groups.size(), 3u);  // all, a=x, a=y
  const SampleSummary& all = c.groups[0].metrics.at("dr.ate_rmse_m");
  EXPECT_EQ(all.n, 4);
  EXPECT_DOUBLE_EQ(all.mean, 3.0);
  EXPECT_DOUBLE_EQ(all.median, 2.5);
  EXPECT_DOUBLE_EQ(all.std, std::sqrt(14.0 / 3.0));  // (4 + 1 + 0 + 9) / (4 − 1)
  EXPECT_DOUBLE_EQ(c.groups[0].metrics.at("slam_beats_dr.ate_rmse_m").mean, 0.5);
  EXPECT_EQ(c.groups[0].metrics.at("foo").n, 1);
  EXPECT_EQ(c.groups[1].value, "x");
  EXPECT_DOUBLE_EQ(c.groups[1].metrics.at("slam_beats_dr.ate_rmse_m").mean, 1.0);
  EXPECT_DOUBLE_EQ(c.groups[2].metrics.at("slam_beats_dr.ate_rmse_m").mean, 0.0);
  // two values {3, 6}: the resample means are 3, 4.5, 6 with probabilities ¼, ½, ¼, so the 2.5 % and 97.5 %
  // quantiles of 2000 resamples are 3 and 6 (P(fewer than 50 of 2000 at 3) ≈ 1e-60)
  const SampleSummary& y = c.groups[2].metrics.at("dr.ate_rmse_m");
  EXPECT_DOUBLE_EQ(y.mean, 4.5);
  EXPECT_DOUBLE_EQ(y.std, std::sqrt(4.5));
  EXPECT_DOUBLE_EQ(y.ci_low, 3.0);
  EXPECT_DOUBLE_EQ(y.ci_high, 6.0);
  const std::string csv = SweepCsv(c);
  EXPECT_NE(csv.find("\n,,dr.ate_rmse_m,4,3,2.5,2.160246899469287,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\na,y,dr.ate_rmse_m,2,4.5,4.5,2.1213203435596424,3,6\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\na,x,slam_beats_dr.ate_rmse_m,2,1,1,0,1,1\n"), std::string::npos) << csv;
}

// nees_consistent.E: 1 where E's mean NEES lies inside its own [lo95, hi95], the bounds included
TEST(SweepStatistics, NeesConsistencyFractionPerEstimate) {
  std::vector<ShardMetrics> m(4);
  const double dr[] = {5.0, 646.8, 4.5, 7.7}, picp[] = {3.0, 1.0, 1820.5, 2.5};
  for (int i = 0; i < 4; ++i) {
    m[i].complete = true;
    m[i].metrics = {{"dr.nees_mean", dr[i]},           {"dr.nees_mean_lo95", 4.5},
                    {"dr.nees_mean_hi95", 7.7},        {"slam.picp_nees_mean", picp[i]},
                    {"slam.picp_nees_mean_lo95", 2.5}, {"slam.picp_nees_mean_hi95", 4.2}};
  }
  m[3].metrics["slam.picp_nees_mean_hi95"] = NAN;  // no interval: the shard is left out
  const Collected c = Aggregate(SmallPlan(), m);
  const SampleSummary& d = c.groups[0].metrics.at("nees_consistent.dr");
  EXPECT_EQ(d.n, 4);
  EXPECT_DOUBLE_EQ(d.mean, 0.75);  // shards 0, 2, 3 (4.5 and 7.7 on the bounds)
  const SampleSummary& p = c.groups[0].metrics.at("nees_consistent.picp");
  EXPECT_EQ(p.n, 3);
  EXPECT_DOUBLE_EQ(p.mean, 1.0 / 3.0);                                       // shard 0 only
  EXPECT_EQ(c.groups[0].metrics.count("nees_consistent.slam"), 0u);          // no slam.nees_mean
  EXPECT_DOUBLE_EQ(c.groups[1].metrics.at("nees_consistent.dr").mean, 0.5);  // a = x: shards 0, 1
}

TEST(SweepStatistics, IncompleteShardsAreMissingNotZero) {
  std::vector<ShardMetrics> m = SmallTable();
  m[3] = ShardMetrics{};  // not complete
  const Collected c = Aggregate(SmallPlan(), m);
  EXPECT_EQ(c.missing, std::vector<int>{3});
  EXPECT_EQ(c.groups[0].metrics.at("dr.ate_rmse_m").n, 3);
  EXPECT_DOUBLE_EQ(c.groups[0].metrics.at("dr.ate_rmse_m").mean, 2.0);
  EXPECT_NE(SweepJson(SmallPlan(), c).find("\"missing\": [\n  3\n ]"), std::string::npos) << SweepJson(SmallPlan(), c);
}

// the percentile bootstrap of the mean of n normal values: its 95 % interval tends to x̄ ± 1.96 s/√n
TEST(SweepStatistics, BootstrapIntervalMatchesTheNormalTheoryForLargeN) {
  std::vector<double> x;
  for (int i = 0; i < 400; ++i) x.push_back(sim::Rng(5, sim::StreamId("test"), i).Normal(10.0, 2.0));
  const SampleSummary s = Summarise(x, 4000, 1);
  const double half = 1.96 * s.std / std::sqrt(400.0);
  EXPECT_NEAR(0.5 * (s.ci_high - s.ci_low), half, 0.08 * half);
  EXPECT_NEAR(0.5 * (s.ci_high + s.ci_low), s.mean, 0.1 * half);
  // deterministic: the same seed gives the same bits, another seed another (close) interval
  const SampleSummary again = Summarise(x, 4000, 1);
  EXPECT_EQ(again.ci_low, s.ci_low);
  EXPECT_EQ(again.ci_high, s.ci_high);
  EXPECT_NE(Summarise(x, 4000, 2).ci_low, s.ci_low);
}

TEST(SweepStatistics, DegenerateSamples) {
  const SampleSummary one = Summarise({2.5}, 2000, 1);
  EXPECT_EQ(one.n, 1);
  EXPECT_TRUE(std::isnan(one.std));
  EXPECT_EQ(one.ci_low, 2.5);
  EXPECT_EQ(one.ci_high, 2.5);
  const SampleSummary same = Summarise({1.0, 1.0, 1.0}, 2000, 1);
  EXPECT_EQ(same.std, 0.0);
  EXPECT_EQ(same.ci_low, 1.0);
  EXPECT_EQ(same.ci_high, 1.0);
  EXPECT_TRUE(std::isnan(Summarise({}, 2000, 1).mean));
  EXPECT_DOUBLE_EQ(QuantileSorted({0.0, 10.0}, 0.25), 2.5);  // type 7: h = (2 − 1)·0.25
}

}  // namespace
}  // namespace seatwin::sweeps
