#include "sensors/laser/calib_stripes.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace seatwin::sensors::laser {
namespace {

// step 1: the most-supported line u = a + b·v through a pair of the (up to 40) evenly spaced detections
std::vector<bool> RansacLine(const std::vector<Eigen::Vector2d>& uv, double tol_px) {
  const size_t n = uv.size(), m = std::min<size_t>(n, 40);
  std::vector<bool> best(n, false);
  size_t best_count = 0;
  for (size_t i = 0; i < m; ++i)
    for (size_t j = i + 1; j < m; ++j) {
      const Eigen::Vector2d& p = uv[i * n / m];
      const Eigen::Vector2d& q = uv[j * n / m];
      if (std::abs(q.y() - p.y()) < 1.0) continue;
      const double b = (q.x() - p.x()) / (q.y() - p.y()), a = p.x() - b * p.y();
      std::vector<bool> in(n);
      size_t count = 0;
      for (size_t k = 0; k < n; ++k) count += (in[k] = std::abs(a + b * uv[k].y() - uv[k].x()) <= tol_px);
      if (count > best_count) {
        best_count = count;
        best = std::move(in);
      }
    }
  return best;
}

}  // namespace

std::vector<bool> StripeInliers(const std::vector<Eigen::Vector2d>& uv, const StripeFilterOptions& options) {
  const size_t n = uv.size();
  std::vector<bool> keep(n, false);
  if (static_cast<int>(n) < options.min_points) return keep;
  const std::vector<bool> line = RansacLine(uv, options.ransac_tol_px);
  const int inliers = static_cast<int>(std::count(line.begin(), line.end(), true));
  if (inliers < std::max(3, options.min_points)) return keep;
  // step 2: u = c0 + c1·v + c2·v² over the line's inliers (v scaled to O(1) for the conditioning)
  const double scale = 1e-3;
  Eigen::MatrixXd A(inliers, 3);
  Eigen::VectorXd b(inliers);
  for (size_t k = 0, r = 0; k < n; ++k)
    if (line[k]) {
      const double v = uv[k].y() * scale;
      A.row(static_cast<Eigen::Index>(r)) << 1.0, v, v * v;
      b(static_cast<Eigen::Index>(r++)) = uv[k].x();
    }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  // step 3
  for (size_t k = 0; k < n; ++k) {
    const double v = uv[k].y() * scale;
    keep[k] = std::abs(c(0) + c(1) * v + c(2) * v * v - uv[k].x()) <= options.keep_tol_px;
  }
  return keep;
}

std::vector<Eigen::Vector2d> DetectStripe(const LaserImage& image, PeakDetector detector, double threshold_dn,
                                          const StripeFilterOptions& options) {
  std::vector<Eigen::Vector2d> found;
  for (int row = 0; row < image.height; row += std::max(1, options.row_stride)) {
    const RowPeak peak = DetectRowPeak(image, row, detector, threshold_dn);
    if (peak.valid) found.emplace_back(peak.column_px, row);
  }
  const std::vector<bool> keep = StripeInliers(found, options);
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < found.size(); ++k)
    if (keep[k]) out.push_back(found[k]);
  return out;
}

}  // namespace seatwin::sensors::laser
