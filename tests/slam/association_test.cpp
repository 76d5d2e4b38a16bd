#include "slam/association.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "bench/picp_pairs.h"
#include "sim/rng.h"
#include "slam/kdtree.h"
#include "slam/picp.h"
#include "slam/plane_fit.h"
#include "slam/support_grid.h"
#include "test_utils/numeric_jacobian.h"

namespace seatwin::slam {
namespace {

TEST(KdTree, RadiusAndNearestMatchBruteForce) {
  sim::Rng rng(3, sim::StreamId("kd"), 0);
  std::vector<Eigen::Vector3d> p(3000);
  for (auto& x : p) x = Eigen::Vector3d(rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-1, 1));
  const KdTree3 tree(p);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d c(rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-1, 1));
    std::vector<std::uint32_t> got, want;
    tree.RadiusSearch(c, 1.3, &got);
    std::int64_t nearest = 0;
    for (std::uint32_t j = 0; j < p.size(); ++j) {
      if ((p[j] - c).norm() <= 1.3) want.push_back(j);
      if ((p[j] - c).squaredNorm() < (p[nearest] - c).squaredNorm()) nearest = j;
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want);
    EXPECT_EQ(tree.Nearest(c), nearest);
  }
}

TEST(Association, GridAndKdTreeEqualBruteForce) {
  bench::PicpPairSpec spec;
  spec.points = 1600;
  spec.sigma_h_m = 0.15;  // anisotropic ellipsoids, as in submaps
  spec.sigma_v_m = 0.02;
  const bench::PicpPair pair = bench::MakePicpPair(spec, 0);
  std::vector<Eigen::Vector3d> m;
  std::vector<Eigen::Matrix3d> C;
  MapNewPoints(pair.moved, pair.q0, &m, &C);
  const double chi2 = 7.8147;
  Associations brute, kd, grid, grid_fine;
  Associator(pair.ref, chi2, AssociationMethod::kBruteForce).Associate(m, C, &brute);
  Associator(pair.ref, chi2, AssociationMethod::kKdTree).Associate(m, C, &kd);
  const Associator g(pair.ref, chi2, AssociationMethod::kGrid);
  g.Associate(m, C, &grid);
  Associator(pair.ref, chi2, AssociationMethod::kGrid, 0.1).Associate(m, C, &grid_fine);
  std::size_t total = 0;
  for (std::size_t i = 0; i < brute.queries(); ++i) total += brute.SetSize(i);
  ASSERT_GT(total, 10 * brute.queries());  // a non-trivial test: many compatible points per query
  for (const Associations* a : {&kd, &grid, &grid_fine}) {
    EXPECT_EQ(a->offsets, brute.offsets);
    EXPECT_EQ(a->ref, brute.ref);
    EXPECT_EQ(a->d2, brute.d2);
    EXPECT_EQ(a->best, brute.best);
    EXPECT_LT(a->exact_tests, brute.exact_tests / 5);
  }
  EXPECT_GT(g.grid_cell_m(), 0.0);
}

TEST(Association, BestIsTheSmallestMahalanobisDistance) {
  PointCloud ref;
  ref.Add({0, 0, 0}, Eigen::Matrix3d::Identity() * 0.01);
  ref.Add({0.1, 0, 0}, Eigen::Matrix3d::Identity() * 1.0);  // nearer in metres, farther in Mahalanobis
  ref.Add({5, 0, 0}, Eigen::Matrix3d::Identity() * 0.01);
  Associations a;
  Associator(ref, 7.8147, AssociationMethod::kGrid).Associate({Eigen::Vector3d(0.08, 0, 0)},
                                                              {Eigen::Matrix3d::Identity() * 0.01}, &a);
  ASSERT_EQ(a.SetSize(0), 2u);
  EXPECT_EQ(a.best[0], 1);  // d² = 0.0004/1.01 < 0.0064/0.02
  Associations b;
  Associator(ref, 7.8147, AssociationMethod::kGrid).Associate({Eigen::Vector3d(0.0, 0, 0)},
                                                              {Eigen::Matrix3d::Identity() * 0.01}, &b);
  EXPECT_EQ(b.best[0], 0);
}

TEST(PlaneFit, ExactPlaneAndDistanceJacobian) {
  PointCloud c;
  sim::Rng rng(5, sim::StreamId("plane"), 0);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
  std::vector<std::uint32_t> idx;
  for (int k = 0; k < 9; ++k) {
    const Eigen::Vector3d t(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 0);
    Eigen::Vector3d p = t - n * (n.dot(t) - 3.0);  // on νᵀx = 3
    p += 0.01 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    c.Add(p, Eigen::Vector3d(0.01, 0.02, 0.005 * (1 + k)).asDiagonal());
    idx.push_back(k);
  }
  const Plane pl = FitPlane(c, idx, PlaneWeights::kTrace);
  ASSERT_TRUE(pl.valid);
  EXPECT_GT(pl.normal.dot(n), 0.99);
  // ∂s/∂r_j against refitting with a perturbed point
  const Eigen::Vector3d x(0.5, 0.3, 3.2);
  const auto J = DistanceJacobianWrtPoints(pl, c, idx, x);
  for (std::size_t j = 0; j < idx.size(); ++j) {
    const auto f = [&](const Eigen::Vector3d& r) {
      PointCloud cc = c;
      cc.points[j] = r;
      Eigen::Matrix<double, 1, 1> s;
      s(0) = FitPlane(cc, idx, PlaneWeights::kTrace).Distance(x);
      return s;
    };
    const Eigen::RowVector3d Jn = seatwin::test::NumericJacobian<1, 3>(f, c.points[j], 1e-6);
    EXPECT_LT((J[j] - Jn).norm(), 1e-6) << j;
  }
}

TEST(PlaneFit, DistanceVarianceMatchesMonteCarlo) {
  // isotropic noise σ on a horizontal patch: the trace weights are exact here
  const double sigma = 0.02;
  const Eigen::Vector3d x(0.8, -0.4, 0.0);
  std::vector<std::uint32_t> idx;
  for (std::uint32_t k = 0; k < 12; ++k) idx.push_back(k);
  double sum2 = 0.0, predicted = 0.0;
  const int runs = 3000;
  for (int r = 0; r < runs; ++r) {
    sim::Rng rng(9, sim::StreamId("plane_mc"), r);
    PointCloud c;
    for (std::uint32_t k = 0; k < 12; ++k) {
      const Eigen::Vector3d p((k % 4) * 0.4 - 0.6, (k / 4) * 0.4 - 0.4, 0.0);
      c.Add(p + sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()),
            Eigen::Matrix3d::Identity() * sigma * sigma);
    }
    const Plane pl = FitPlane(c, idx, PlaneWeights::kTrace);
    // the true signed distance of x is 0 (x is on z = 0)
    const double s = pl.Distance(x);
    sum2 += s * s;
    predicted += pl.DistanceVariance(x);
  }
  EXPECT_NEAR(sum2 / runs, predicted / runs, 0.1 * predicted / runs);
}

}  // namespace
}  // namespace seatwin::slam
