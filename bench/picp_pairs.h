#pragma once
/// @file
/// Synthetic registration pairs for the pICP tests and benchmarks (header-only, test/bench code, not part
/// of the slam library): two noisy samplings of one analytic seabed patch, the second expressed in a frame
/// displaced by a known q_true, with an initial guess drawn from N(q_true, P_q0).
///
/// Frames: I_ref (z down, metres); the new cloud is in I_new with X_{I_ref I_new} = q_true. The surface is
/// z = depth_m + relief·h(x/scale, y/scale) in I_ref, h a sum of sinusoids and Gaussian mounds and pits of
/// unit amplitude. Point noise is drawn with the reported covariance P = diag(σ_h², σ_h², σ_v²) (in each
/// cloud's own frame) and is independent between points and between runs (`run`).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "sim/gaussian.h"
#include "sim/pose.h"
#include "sim/rng.h"
#include "slam/point_cloud.h"

namespace seatwin::bench {

struct PicpPairSpec {
  int points = 4000;       ///< approximate points per cloud
  double spacing_m = 0.3;  ///< sampling step (the patch side is spacing·√points)
  double depth_m = 20.0;
  double relief_m = 1.0;  ///< 0 gives a flat seabed
  double scale_m = 12.0;  ///< horizontal length scale of the relief
  /// kBumps: sinusoids with mounds and pits; kFacets: planar facets (triangle waves); kCosines: two cosines
  /// with one whole period over the new patch, whose curvature biases of a local-plane
  /// fit cancel by symmetry, leaving the registration error to the point noise alone.
  enum class Surface { kBumps, kFacets, kCosines } surface = Surface::kBumps;
  double sigma_h_m = 0.02;       ///< horizontal point noise (drawn and reported)
  double sigma_v_m = 0.02;       ///< vertical point noise
  double overlap_shift_m = 0.0;  ///< the new patch is sampled this far along x from the reference one
  double ref_margin_m = 1.0;     ///< the reference patch extends this much beyond the new one on every side
  sim::PoseVec q_true = sim::MakePose(0.8, -0.6, 0.1, 0.01, -0.01, 0.05);
  sim::Matrix6d P_q0 = (sim::Vector6d() << 0.5, 0.5, 0.05, 0.005, 0.005, 0.03).finished().cwiseAbs2().asDiagonal();
  std::uint64_t seed = 7;
};

struct PicpPair {
  slam::PointCloud ref;
  slam::PointCloud moved;  ///< the new cloud, in I_new
  sim::PoseVec q_true;
  sim::Gaussian6 q0;  ///< drawn from N(q_true, P_q0)
};

/// Depth of the analytic seabed at (x, y) in I_ref.
inline double PairSurface(const PicpPairSpec& s, double x, double y) {
  const double u = x / s.scale_m, v = y / s.scale_m;
  if (s.surface == PicpPairSpec::Surface::kCosines) {
    const double side = std::lround(std::sqrt(static_cast<double>(s.points))) * s.spacing_m;
    const double k = 2.0 * M_PI / side;
    return s.depth_m + s.relief_m * (0.6 * std::cos(k * x) + 0.4 * std::cos(k * y));
  }
  if (s.surface == PicpPairSpec::Surface::kFacets) {
    // triangle waves of unit amplitude along two oblique directions: planar facets, slopes ~4·relief/scale
    const auto tri = [](double t) { return 4.0 * std::abs(t - std::floor(t + 0.5)) - 1.0; };
    return s.depth_m + s.relief_m * (0.6 * tri(0.5 * u + 0.2 * v + 0.13) + 0.4 * tri(0.6 * v - 0.25 * u + 0.41));
  }
  const double h = 0.6 * std::sin(2.1 * u + 0.3) * std::cos(1.7 * v) + 0.4 * std::sin(1.3 * (u + 0.7 * v)) +
                   0.8 * std::exp(-((u - 0.8) * (u - 0.8) + (v - 0.3) * (v - 0.3)) / 0.15) -
                   0.6 * std::exp(-((u + 0.7) * (u + 0.7) + (v + 0.5) * (v + 0.5)) / 0.2);
  return s.depth_m + s.relief_m * h;
}

/// Pair number `run` of the spec (deterministic in (seed, run)).
inline PicpPair MakePicpPair(const PicpPairSpec& s, std::uint64_t run) {
  PicpPair out;
  out.q_true = s.q_true;
  sim::Rng rng(s.seed, sim::StreamId("picp_pair"), run);
  const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(s.points))));
  const int extra = static_cast<int>(std::ceil(s.ref_margin_m / s.spacing_m));
  const Eigen::Vector3d sig(s.sigma_h_m, s.sigma_h_m, s.sigma_v_m);
  const Eigen::Matrix3d P = sig.cwiseAbs2().asDiagonal();
  const sim::PoseVec q_inv = sim::Inverse(s.q_true);
  for (int pass = 0; pass < 2; ++pass) {
    const int n_side = pass == 0 ? side + 2 * extra : side;
    const double half = 0.5 * n_side * s.spacing_m;
    for (int a = 0; a < n_side; ++a)
      for (int b = 0; b < n_side; ++b) {
        // jittered grids (the new one anywhere in its cell), the new patch inside the margin, shifted along x
        const double jitter = (pass == 0 ? 0.3 : 1.0) * s.spacing_m;
        const double x = -half + (a + 0.5) * s.spacing_m + (pass == 0 ? 0.0 : s.overlap_shift_m) +
                         jitter * (rng.Uniform() - 0.5);
        const double y = -half + (b + 0.5) * s.spacing_m + jitter * (rng.Uniform() - 0.5);
        const Eigen::Vector3d p_ref(x, y, PairSurface(s, x, y));
        const Eigen::Vector3d noise(sig.x() * rng.Normal(), sig.y() * rng.Normal(), sig.z() * rng.Normal());
        if (pass == 0) {
          out.ref.Add(p_ref + noise, P);
        } else {
          out.moved.Add(sim::CompoundPoint(q_inv, p_ref) + noise, P);
        }
      }
  }
  // initial guess from the initial covariance
  const Eigen::LLT<sim::Matrix6d> llt(s.P_q0);
  sim::Vector6d z;
  for (int k = 0; k < 6; ++k) z(k) = rng.Normal();
  out.q0.mean = s.q_true + llt.matrixL() * z;
  out.q0.cov = s.P_q0;
  return out;
}

}  // namespace seatwin::bench
