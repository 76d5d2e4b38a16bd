#include "sim/gaussian.h"

#include <gtest/gtest.h>

#include "sim/pose.h"
#include "sim/rng.h"

namespace seatwin::sim {
namespace {

// first-order propagation through point compounding matches Monte Carlo for small noise
TEST(Gaussian, PropagationMatchesMonteCarlo) {
  const PoseVec X = MakePose(1, 2, 3, 0.1, -0.2, 0.7);
  Gaussian3 p{Eigen::Vector3d(5, -1, 10), Eigen::Matrix3d::Zero()};
  p.cov.diagonal() << 0.01, 0.04, 0.0025;
  p.cov(0, 1) = p.cov(1, 0) = 0.005;
  const Gaussian3 y = Propagate<3, 3>(p, [&](const Eigen::Vector3d& v, Eigen::Matrix3d* J) {
    Matrix36d J1;
    return CompoundPoint(X, v, &J1, J);
  });
  // sample
  const Eigen::Matrix3d L = p.cov.llt().matrixL();
  constexpr int kN = 50000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int k = 0; k < kN; ++k) {
    Rng rng(1, StreamId("gauss"), k);
    const Eigen::Vector3d v = p.mean + L * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    const Eigen::Vector3d q = CompoundPoint(X, v);
    mean += q;
    second += q * q.transpose();
  }
  mean /= kN;
  const Eigen::Matrix3d cov = second / kN - mean * mean.transpose();
  EXPECT_LT((mean - y.mean).norm(), 0.005);
  EXPECT_LT((cov - y.cov).norm(), 0.05 * y.cov.norm());
  EXPECT_LT((y.cov - y.cov.transpose()).norm(), 1e-15);  // exactly symmetric
  // a Mahalanobis distance of the mean error is small; of a 3σ offset it is 9
  const Eigen::Vector3d off(3.0 * std::sqrt(p.cov(2, 2)), 0, 0);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity() * p.cov(2, 2);
  EXPECT_NEAR(MahalanobisSq<3>(off, D), 9.0, 1e-12);
}

TEST(Gaussian, LinearPropagation) {
  Gaussian<2> x{Eigen::Vector2d(1, 2), Eigen::Matrix2d::Identity()};
  Eigen::Matrix2d J;
  J << 2, 0, 1, 1;
  const auto y = PropagateLinear<2, 2>(x, J, Eigen::Vector2d(1, 0));
  EXPECT_EQ(y.mean, Eigen::Vector2d(3, 3));
  EXPECT_EQ(y.cov, J * J.transpose());
}

}  // namespace
}  // namespace seatwin::sim
