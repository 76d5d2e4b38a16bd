#include "slam/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <utility>

namespace seatwin::slam {
namespace {

// weighted pca with the given weights
void Solve(const PointCloud& cloud, const std::vector<std::uint32_t>& idx, Plane* pl) {
  pl->weight_sum = 0.0;
  pl->centroid.setZero();
  for (std::size_t k = 0; k < idx.size(); ++k) {
    pl->weight_sum += pl->weights[k];
    pl->centroid += pl->weights[k] * cloud.points[idx[k]];
  }
  pl->centroid /= pl->weight_sum;  // eq. (26)
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector3d u = cloud.points[idx[k]] - pl->centroid;
    C += pl->weights[k] * u * u.transpose();  // eq. (27)
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  pl->eigenvalues = es.eigenvalues();
  pl->eigenvectors = es.eigenvectors();
  if (pl->eigenvectors.col(0).z() < 0) pl->eigenvectors.col(0) *= -1.0;
  pl->normal = pl->eigenvectors.col(0);
  pl->d = pl->normal.dot(pl->centroid);
  const double scale = std::max(pl->eigenvalues(2), 1e-300);
  pl->valid = pl->eigenvalues(1) > 1e-12 * scale && pl->eigenvalues(1) > 0.0 && pl->eigenvalues(0) < pl->eigenvalues(1);
}

}  // namespace

double Plane::DistanceVariance(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d u = x - centroid;
  const double a1 = eigenvectors.col(1).dot(u), a2 = eigenvectors.col(2).dot(u);
  return a1 * a1 / eigenvalues(1) + a2 * a2 / eigenvalues(2) + 1.0 / weight_sum;
}

Eigen::Matrix3d Plane::NormalCovariance() const {
  return eigenvectors.col(1) * eigenvectors.col(1).transpose() / eigenvalues(1) +
         eigenvectors.col(2) * eigenvectors.col(2).transpose() / eigenvalues(2);
}

Plane FitPlane(const PointCloud& cloud, const std::vector<std::uint32_t>& idx, PlaneWeights weights) {
  Plane pl;
  FitPlane(cloud, idx, weights, &pl);
  return pl;
}

void FitPlane(const PointCloud& cloud, const std::vector<std::uint32_t>& idx, PlaneWeights weights, Plane* out) {
  Plane& pl = *out;
  // a fresh plane, keeping the weights' storage
  std::vector<double> w = std::move(pl.weights);
  pl = Plane{};
  pl.weights = std::move(w);
  pl.weights.clear();
  if (idx.size() < 3) return;
  // trace weights w = 3 / Tr P (eq. (24), exponent −1)
  pl.weights.resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    pl.weights[k] = 3.0 / std::max(cloud.covariances[idx[k]].trace(), 1e-300);
  Solve(cloud, idx, &pl);
  if (!pl.valid || weights == PlaneWeights::kTrace) return;
  // refit with the variance along the normal
  const Eigen::Vector3d n = pl.normal;
  for (std::size_t k = 0; k < idx.size(); ++k)
    pl.weights[k] = 1.0 / std::max(n.dot(cloud.covariances[idx[k]] * n), 1e-300);
  Solve(cloud, idx, &pl);
}

std::vector<Eigen::RowVector3d> DistanceJacobianWrtPoints(const Plane& pl, const PointCloud& cloud,
                                                          const std::vector<std::uint32_t>& idx,
                                                          const Eigen::Vector3d& x) {
  std::vector<Eigen::RowVector3d> J(idx.size());
  const Eigen::Vector3d u = x - pl.centroid;
  const Eigen::Vector3d& nu = pl.normal;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const double w = pl.weights[k];
    const Eigen::Vector3d v = cloud.points[idx[k]] - pl.centroid;
    // centroid term: −νᵀ ∂p_µ/∂r_j
    Eigen::RowVector3d row = -(w / pl.weight_sum) * nu.transpose();
    // normal term: δν = −Σ_k e_k (e_kᵀ δC ν)/(λ_k − λ_0), δC = w(δr vᵀ + v δrᵀ)
    for (int c = 1; c <= 2; ++c) {
      const Eigen::Vector3d e = pl.eigenvectors.col(c);
      const double gap = pl.eigenvalues(c) - pl.eigenvalues(0);
      row -= (e.dot(u) / gap) * w * (v.dot(nu) * e.transpose() + e.dot(v) * nu.transpose());
    }
    J[k] = row;
  }
  return J;
}

}  // namespace seatwin::slam
