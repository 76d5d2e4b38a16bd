#include "sim/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

namespace seatwin::sim {
namespace {

TEST(Rng, PureFunctionOfCounters) {
  Rng a(42, StreamId("dvl"), 7), b(42, StreamId("dvl"), 7);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
  // any counter changes the value
  EXPECT_NE(Rng(42, StreamId("dvl"), 7).NextU64(), Rng(43, StreamId("dvl"), 7).NextU64());
  EXPECT_NE(Rng(42, StreamId("dvl"), 7).NextU64(), Rng(42, StreamId("ahrs"), 7).NextU64());
  EXPECT_NE(Rng(42, StreamId("dvl"), 7).NextU64(), Rng(42, StreamId("dvl"), 8).NextU64());
  static_assert(StreamId("mbes") == StreamId("mbes"));
}

TEST(Rng, IdenticalAcrossThreads) {
  // the values of sample k do not depend on which thread computes them or in which order
  constexpr int kN = 10000;
  std::vector<double> serial(kN), threaded(kN);
  for (int k = 0; k < kN; ++k) serial[k] = Rng(9, StreamId("mbes"), k).Normal();
  std::thread t1([&] {
    for (int k = kN - 1; k >= 0; k -= 2) threaded[k] = Rng(9, StreamId("mbes"), k).Normal();
  });
  std::thread t2([&] {
    for (int k = kN - 2; k >= 0; k -= 2) threaded[k] = Rng(9, StreamId("mbes"), k).Normal();
  });
  t1.join();
  t2.join();
  EXPECT_EQ(serial, threaded);
}

TEST(Rng, UniformAndNormalMoments) {
  constexpr int kN = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0, sn4 = 0;
  double umin = 1, umax = 0;
  for (int k = 0; k < kN; ++k) {
    Rng rng(5, StreamId("moments"), k);
    const double u = rng.Uniform();
    const double n = rng.Normal();
    su += u, su2 += u * u, sn += n, sn2 += n * n, sn4 += n * n * n * n;
    umin = std::min(umin, u), umax = std::max(umax, u);
  }
  const double mu = su / kN, vu = su2 / kN - mu * mu;
  const double mn = sn / kN, vn = sn2 / kN - mn * mn;
  EXPECT_NEAR(mu, 0.5, 0.005);
  EXPECT_NEAR(vu, 1.0 / 12.0, 0.002);
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  EXPECT_NEAR(mn, 0.0, 0.01);
  EXPECT_NEAR(vn, 1.0, 0.01);
  EXPECT_NEAR(sn4 / kN, 3.0, 0.06);  // Gaussian kurtosis
}

TEST(Rng, NormalTailsMatchGaussian) {
  // fraction beyond 2σ is 4.55 %
  constexpr int kN = 200000;
  int beyond = 0;
  for (int k = 0; k < kN; ++k) beyond += std::abs(Rng(6, StreamId("tails"), k).Normal()) > 2.0;
  EXPECT_NEAR(static_cast<double>(beyond) / kN, 0.0455, 0.002);
}

TEST(Rng, DrawsWithinASampleAreUncorrelated) {
  constexpr int kN = 100000;
  double sxy = 0;
  for (int k = 0; k < kN; ++k) {
    Rng rng(7, StreamId("corr"), k);
    sxy += rng.Normal() * rng.Normal();
  }
  EXPECT_NEAR(sxy / kN, 0.0, 0.015);
}

}  // namespace
}  // namespace seatwin::sim
