#pragma once
/// @file
/// Test fixtures of the laser SLAM: an analytic pipe-and-valve structure on a tank floor (cylinders, boxes and a
/// plane, frame W, NED: z down, the floor at z = floor_z_m) and a laser scanner that sees it as the real one
/// does: a sheet swept by a mirror, one ray per (mirror step, stripe column) from the scanner's centre,
/// the nearest hit only (occlusions, partial views), range noise along the ray and pixel-like noise across it.
/// Scanner frame S: z forward (the optical axis), x right, y down; the mirror sweeps about S's y axis and
/// each step's sheet spans angles about S's x axis.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/pose.h"
#include "slam/point_cloud.h"

namespace seatwin::slam::testing {

struct Cylinder {
  Eigen::Vector3d a;  ///< start of the axis (W)
  Eigen::Vector3d d;  ///< unit axis direction
  double length_m = 1.0;
  double radius_m = 0.1;
};
struct Box {
  Eigen::Vector3d lo, hi;  ///< axis-aligned corners (W)
};
struct Structure {
  std::vector<Cylinder> cylinders;
  std::vector<Box> boxes;
  bool floor = true;
  double floor_z_m = 5.0;
};

/// A CIRS-like pipe-and-valve structure (about 3 × 2 × 1 m) standing on the floor around W's x–y origin:
/// two parallel main pipes, risers, a branch with an elbow, two valve bodies with hand wheels.
Structure PipeAndValveStructure();

/// One long pipe (length 30 m along W's x axis) and nothing else: no floor (the degenerate case).
Structure LonePipe(double radius_m = 0.15, double z_m = 4.0);

/// Ray-casting distance along unit direction u from o to the nearest surface (< 0: no hit within max_m).
double CastRay(const Structure& s, const Eigen::Vector3d& o, const Eigen::Vector3d& u, double max_m);

struct ScanPattern {
  int steps = 120;               ///< mirror steps (sheet angles about S's y axis)
  int columns = 100;             ///< rays per sheet
  double sweep_half_rad = 0.45;  ///< mirror half sweep
  double sheet_half_rad = 0.40;  ///< half opening of each sheet
  double max_range_m = 6.0;
  double sigma_along_m = 0.002;      ///< range noise 1σ
  double sigma_across_rad = 0.0005;  ///< angular noise 1σ per transverse axis
};

/// A scan: points in S with their covariances (the laser model), their true W positions and mirror steps.
struct SimScan {
  PointCloud cloud_S;
  std::vector<Eigen::Vector3d> truth_W;
  std::vector<std::uint32_t> step;
};

/// Scans `s` from X_WS. The noise is drawn from sim::Rng(seed, StreamId("laser_scan_fixture"), ray index).
SimScan ScanStructure(const Structure& s, const sim::PoseVec& X_WS, const ScanPattern& pattern, std::uint64_t seed);

/// A scanner pose looking at `target` from horizontal bearing `bearing_rad` (from the target, about W's z),
/// `distance_m` away horizontally and `height_m` above it (S's z axis at the target, S's x horizontal).
sim::PoseVec LookAt(const Eigen::Vector3d& target, double bearing_rad, double distance_m, double height_m);

}  // namespace seatwin::slam::testing
