#pragma once
/// @file
/// Coarse, global registration of two point clouds from geometric features (thesis Ch.5: the scans of the
/// pipe-and-valve structure are first aligned without an initial guess, then refined by pICP, slam/picp.h).
///
/// Frames: `ref` points in frame A, `new_points` in frame B (any metric frames, e.g. two scans' I frames,
/// slam/laser_slam.h). The result q = X_AB, the pose of B in A as [x y z φ θ ψ] (m, rad), so that
/// p_A ≈ q ⊕ p_B for points of the same surface.
///
/// ## Method (FPFH + RANSAC; Rusu, Blodow & Beetz 2009, "Fast Point Feature Histograms for 3D
/// registration"; the sample-consensus prerejective variant of Buch et al. 2013)
/// 1. Voxel-grid subsampling of each cloud to `voxel_m` (the centroid of each occupied voxel).
/// 2. Normals by PCA over the neighbours within `normal_radius_m`, each turned towards its cloud's
///    viewpoint (the sensor, so that both scans orient a surface alike).
/// 3. FPFH descriptors (33 bins) over the neighbours within `feature_radius_m`.
/// 4. Correspondences: for every new point, its `candidates` nearest reference points in descriptor space
///    (L2 over the 33 bins).
/// 5. RANSAC over hypotheses h = 0 … `iterations` − 1: three correspondences drawn with
///    `sim::Rng(seed, StreamId("coarse_registration"), h)`; prerejected unless every edge of the sampled
///    triangle is longer than `min_edge_m` and the three edge lengths agree between the clouds to the ratio
///    `edge_similarity`; the rigid transform of the three (Kabsch/Umeyama, no scale); scored by the number
///    of correspondences brought within `inlier_distance_m` (the first best wins a tie).
/// 6. The best hypothesis refitted to its correspondence inliers, then `refine_iterations` rounds of
///    nearest-neighbour refitting over the subsampled new cloud: each new point paired with its nearest
///    reference point when within `inlier_distance_m`, the rigid transform of those pairs (the usual final
///    RANSAC model from all inliers; correspondences here are geometric, not feature, matches).
/// Success when the final fraction of subsampled new points within `inlier_distance_m` of the reference is
/// at least `min_inlier_fraction`.
///
/// Deterministic: single-threaded, the random draws a pure function of (seed, hypothesis index); the same
/// inputs give byte-identical results at any thread count (PCL's OpenMP estimators are not used).
/// Library: PCL (Debian libpcl-dev) for the subsampling, normals and FPFH, confined to
/// slam/coarse_registration.cpp; this header uses Eigen and sim types only.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/pose.h"

namespace seatwin::slam {

/// Coarse-registration configuration (defaults for laser scans of a tank structure taken 2–3.5 m away:
/// pipes ≥ 5 cm in radius, ~mm point noise).
///
/// | field | unit | default | meaning |
/// |---|---|---|---|
/// | voxel_m | m | 0.04 | voxel-grid leaf |
/// | normal_radius_m | m | 0.10 | PCA normal neighbourhood |
/// | feature_radius_m | m | 0.25 | FPFH neighbourhood |
/// | candidates | – | 3 | nearest reference descriptors kept per new point |
/// | iterations | – | 20000 | RANSAC hypotheses |
/// | min_edge_m | m | 0.15 | shortest edge of a sampled triangle |
/// | edge_similarity | – | 0.9 | smallest ratio of corresponding edge lengths |
/// | inlier_distance_m | m | 0.06 | inlier threshold (correspondences and final refit) |
/// | refine_iterations | – | 10 | nearest-neighbour refits of the best hypothesis |
/// | min_inlier_fraction | – | 0.25 | success threshold (fraction of subsampled new points) |
/// | seed | – | 1 | RANSAC seed (`sim::Rng`) |
struct CoarseRegistrationConfig {
  double voxel_m = 0.04;
  double normal_radius_m = 0.10;
  double feature_radius_m = 0.25;
  int candidates = 3;
  int iterations = 20000;
  double min_edge_m = 0.15;
  double edge_similarity = 0.9;
  double inlier_distance_m = 0.06;
  int refine_iterations = 10;
  double min_inlier_fraction = 0.25;
  std::uint64_t seed = 1;

  std::string Validate() const;  ///< empty when valid
};

/// What a coarse registration returns (all outcomes are data).
struct CoarseRegistrationResult {
  bool success = false;
  sim::PoseVec q = sim::PoseVec::Zero();  ///< X_AB, pose of the new cloud's frame in the reference's
  std::size_t ref_points = 0;             ///< after subsampling
  std::size_t new_points = 0;             ///< after subsampling
  std::size_t correspondences = 0;        ///< feature correspondences (step 4)
  int hypotheses_scored = 0;              ///< hypotheses that passed the prerejection
  int best_correspondence_inliers = 0;    ///< score of the best hypothesis (step 5)
  double inlier_fraction = 0.0;           ///< final, over the subsampled new points (step 6)
  double inlier_rms_m = 0.0;              ///< RMS distance of the final inlier pairs
  std::string message;
};

/// Registers `new_points` (frame B, seen from `new_viewpoint` in B) to `ref` (frame A, seen from
/// `ref_viewpoint` in A) without an initial guess. @pre config.Validate() is empty.
CoarseRegistrationResult CoarseRegister(const std::vector<Eigen::Vector3d>& ref, const Eigen::Vector3d& ref_viewpoint,
                                        const std::vector<Eigen::Vector3d>& new_points,
                                        const Eigen::Vector3d& new_viewpoint,
                                        const CoarseRegistrationConfig& config = {});

}  // namespace seatwin::slam
