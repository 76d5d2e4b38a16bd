#pragma once
/// @file
/// Stripe pixels of one calibration image of a projection plane (Palomer Ch.6 §4.1.2, §4.1.4; docs/laser.md
/// §9.6): the row-peak detector on every n-th row, then the rows whose peak is not the stripe removed. A row
/// the stripe leaves (it runs off the image or off the plane) still has a maximum, and a noise or
/// light-curtain pixel above the threshold there becomes a detection hundreds of pixels off the stripe; the
/// plane ∩ sheet is a smooth curve in the image, so the detections that are the stripe lie on one curve
/// u(v) (a line up to the lens distortion and the ports' refraction). Filter, deterministic:
///  1. RANSAC over lines u = a + b·v through pairs of detections (every pair of up to 40 evenly spaced
///     ones): the line with the most detections within `ransac_tol_px` (ties: the first);
///  2. least squares of u = c0 + c1·v + c2·v² over that line's inliers;
///  3. kept: the detections within `keep_tol_px` of the quadratic.
/// Pixels as in pinhole.h (centres at integer coordinates); rows v, columns u.

#include <Eigen/Core>
#include <vector>

#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {

struct StripeFilterOptions {
  int row_stride = 10;
  double ransac_tol_px = 3.0;
  double keep_tol_px = 1.5;
  int min_points = 10;  ///< fewer detections (or inliers) than this: none kept
};

/// The detections (column, row) of the stripe of `image` kept by the filter, in row order.
std::vector<Eigen::Vector2d> DetectStripe(const LaserImage& image, PeakDetector detector, double threshold_dn,
                                          const StripeFilterOptions& options = {});

/// The filter alone: which of `uv` (column, row) the curve keeps.
std::vector<bool> StripeInliers(const std::vector<Eigen::Vector2d>& uv, const StripeFilterOptions& options = {});

}  // namespace seatwin::sensors::laser
