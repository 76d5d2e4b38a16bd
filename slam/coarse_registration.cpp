// The only PCL user of seatwin (slam/coarse_registration.h): its headers are SYSTEM includes of this file alone.
#include "slam/coarse_registration.h"

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "sim/rng.h"
#include "slam/kdtree.h"

namespace seatwin::slam {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

// a subsampled cloud with its descriptors
struct Described {
  std::vector<Eigen::Vector3d> p;
  Features::Ptr f;
};

// step 1: voxel-grid centroids (PCL computes in float: the clouds are taken relative to their first point)
Cloud::Ptr Subsample(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& origin, double voxel_m) {
  Cloud::Ptr in(new Cloud);
  in->reserve(pts.size());
  for (const Eigen::Vector3d& p : pts) {
    const Eigen::Vector3d d = p - origin;
    in->push_back(pcl::PointXYZ(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z())));
  }
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  const float leaf = static_cast<float>(voxel_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*out);
  return out;
}

// steps 1–3 for one cloud
Described Describe(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& viewpoint,
                   const CoarseRegistrationConfig& c) {
  const Eigen::Vector3d origin = pts.front();
  const Cloud::Ptr cloud = Subsample(pts, origin, c.voxel_m);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  // step 2: PCA normals turned towards the viewpoint
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(c.normal_radius_m);
  const Eigen::Vector3d v = viewpoint - origin;
  ne.setViewPoint(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  ne.compute(*normals);
  // step 3: FPFH (single-threaded estimator)
  Described d;
  d.f.reset(new Features);
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(cloud);
  fpfh.setInputNormals(normals);
  fpfh.setSearchMethod(tree);
  fpfh.setRadiusSearch(c.feature_radius_m);
  fpfh.compute(*d.f);
  d.p.reserve(cloud->size());
  for (const pcl::PointXYZ& q : *cloud) d.p.push_back(origin + q.getVector3fMap().cast<double>());
  return d;
}

bool Finite(const pcl::FPFHSignature33& f) {
  return std::all_of(std::begin(f.histogram), std::end(f.histogram), [](float x) { return std::isfinite(x); });
}

// step 4: (new index, ref index) pairs, the `candidates` nearest reference descriptors of each new point
std::vector<std::array<std::uint32_t, 2>> Correspond(const Described& ref, const Described& nw, int candidates) {
  // points whose neighbourhood was too small have NaN descriptors: left out of both sides
  Features::Ptr ref_ok(new Features);
  std::vector<std::uint32_t> ref_index;
  for (std::size_t j = 0; j < ref.f->size(); ++j)
    if (Finite((*ref.f)[j])) {
      ref_ok->push_back((*ref.f)[j]);
      ref_index.push_back(static_cast<std::uint32_t>(j));
    }
  std::vector<std::array<std::uint32_t, 2>> out;
  if (ref_ok->empty()) return out;
  pcl::KdTreeFLANN<pcl::FPFHSignature33> tree;
  tree.setInputCloud(ref_ok);
  const int k = std::min<int>(candidates, static_cast<int>(ref_ok->size()));
  pcl::Indices idx(k);
  std::vector<float> d2(k);
  for (std::size_t i = 0; i < nw.f->size(); ++i) {
    if (!Finite((*nw.f)[i])) continue;
    if (tree.nearestKSearch((*nw.f)[i], k, idx, d2) <= 0) continue;
    for (int m = 0; m < k; ++m) out.push_back({static_cast<std::uint32_t>(i), ref_index[idx[m]]});
  }
  return out;
}

// the rigid transform (no scale) taking src onto dst (Umeyama 1991)
Eigen::Isometry3d Kabsch(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst) {
  Eigen::Isometry3d T;
  T.matrix() = Eigen::umeyama(src, dst, false);
  return T;
}

// the prerejection of step 5: every edge long enough and alike in both clouds
bool EdgesAgree(const Eigen::Matrix3d& s, const Eigen::Matrix3d& d, const CoarseRegistrationConfig& c) {
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3;
    const double ls = (s.col(a) - s.col(b)).norm(), ld = (d.col(a) - d.col(b)).norm();
    if (ls < c.min_edge_m || ld < c.min_edge_m) return false;
    if (std::min(ls, ld) < c.edge_similarity * std::max(ls, ld)) return false;
  }
  return true;
}

struct Hypothesis {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int inliers = -1;
  int scored = 0;
};

// correspondence inliers of T, and optionally their indices
int CountInliers(const Eigen::Isometry3d& T, const Described& ref, const Described& nw,
                 const std::vector<std::array<std::uint32_t, 2>>& corr, double r, std::vector<std::size_t>* in) {
  int n = 0;
  const double r2 = r * r;
  for (std::size_t k = 0; k < corr.size(); ++k)
    if ((T * nw.p[corr[k][0]] - ref.p[corr[k][1]]).squaredNorm() <= r2) {
      ++n;
      if (in != nullptr) in->push_back(k);
    }
  return n;
}

// step 5: the RANSAC loop over seeded hypotheses
Hypothesis Ransac(const Described& ref, const Described& nw, const std::vector<std::array<std::uint32_t, 2>>& corr,
                  const CoarseRegistrationConfig& c) {
  Hypothesis best;
  const std::uint64_t stream = sim::StreamId("coarse_registration");
  for (int h = 0; h < c.iterations; ++h) {
    sim::Rng rng(c.seed, stream, static_cast<std::uint64_t>(h));
    std::array<std::size_t, 3> k{};
    for (std::size_t& x : k) x = static_cast<std::size_t>(rng.UniformInt(corr.size()));
    if (k[0] == k[1] || k[1] == k[2] || k[0] == k[2]) continue;
    Eigen::Matrix3d s, d;
    for (int m = 0; m < 3; ++m) {
      s.col(m) = nw.p[corr[k[m]][0]];
      d.col(m) = ref.p[corr[k[m]][1]];
    }
    if (!EdgesAgree(s, d, c)) continue;
    const Eigen::Isometry3d T = Kabsch(s, d);
    ++best.scored;
    const int n = CountInliers(T, ref, nw, corr, c.inlier_distance_m, nullptr);
    if (n > best.inliers) {
      best.inliers = n;
      best.T = T;
    }
  }
  return best;
}

// step 6: nearest-neighbour pairs within r under T; returns the refit, fills the inlier count and RMS
Eigen::Isometry3d RefitNearest(const Eigen::Isometry3d& T, const KdTree3& ref_tree, const Described& nw, double r,
                               std::size_t* inliers, double* rms_m) {
  std::vector<Eigen::Vector3d> src, dst;
  double sum2 = 0.0;
  const double r2 = r * r;
  for (const Eigen::Vector3d& p : nw.p) {
    const Eigen::Vector3d m = T * p;
    const std::int64_t j = ref_tree.Nearest(m);
    if (j < 0) continue;
    const double e2 = (ref_tree.points()[static_cast<std::size_t>(j)] - m).squaredNorm();
    if (e2 > r2) continue;
    src.push_back(p);
    dst.push_back(ref_tree.points()[static_cast<std::size_t>(j)]);
    sum2 += e2;
  }
  *inliers = src.size();
  *rms_m = src.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(src.size()));
  if (src.size() < 3) return T;
  const Eigen::Map<const Eigen::Matrix3Xd> S(src[0].data(), 3, static_cast<Eigen::Index>(src.size()));
  const Eigen::Map<const Eigen::Matrix3Xd> D(dst[0].data(), 3, static_cast<Eigen::Index>(dst.size()));
  return Kabsch(S, D);
}

// the correspondence-inlier refit that starts step 6
Eigen::Isometry3d RefitCorrespondences(const Hypothesis& h, const Described& ref, const Described& nw,
                                       const std::vector<std::array<std::uint32_t, 2>>& corr, double r) {
  std::vector<std::size_t> in;
  CountInliers(h.T, ref, nw, corr, r, &in);
  if (in.size() < 3) return h.T;
  Eigen::Matrix3Xd S(3, static_cast<Eigen::Index>(in.size())), D(3, static_cast<Eigen::Index>(in.size()));
  for (std::size_t m = 0; m < in.size(); ++m) {
    S.col(static_cast<Eigen::Index>(m)) = nw.p[corr[in[m]][0]];
    D.col(static_cast<Eigen::Index>(m)) = ref.p[corr[in[m]][1]];
  }
  return Kabsch(S, D);
}

}  // namespace

std::string CoarseRegistrationConfig::Validate() const {
  std::ostringstream err;
  if (!(voxel_m > 0.0)) err << "voxel_m must be > 0; ";
  if (!(normal_radius_m > voxel_m)) err << "normal_radius_m must be > voxel_m; ";
  if (!(feature_radius_m > normal_radius_m)) err << "feature_radius_m must be > normal_radius_m; ";
  if (candidates < 1) err << "candidates must be >= 1; ";
  if (iterations < 1) err << "iterations must be >= 1; ";
  if (!(min_edge_m >= 0.0)) err << "min_edge_m must be >= 0; ";
  if (!(edge_similarity > 0.0 && edge_similarity <= 1.0)) err << "edge_similarity must be in (0, 1]; ";
  if (!(inlier_distance_m > 0.0)) err << "inlier_distance_m must be > 0; ";
  if (refine_iterations < 0) err << "refine_iterations must be >= 0; ";
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0)) err << "min_inlier_fraction must be in [0, 1]; ";
  return err.str();
}

CoarseRegistrationResult CoarseRegister(const std::vector<Eigen::Vector3d>& ref, const Eigen::Vector3d& ref_viewpoint,
                                        const std::vector<Eigen::Vector3d>& new_points,
                                        const Eigen::Vector3d& new_viewpoint, const CoarseRegistrationConfig& c) {
  CoarseRegistrationResult res;
  if (ref.size() < 3 || new_points.size() < 3) {
    res.message = "too few points";
    return res;
  }
  const Described R = Describe(ref, ref_viewpoint, c);
  const Described N = Describe(new_points, new_viewpoint, c);
  res.ref_points = R.p.size();
  res.new_points = N.p.size();
  const std::vector<std::array<std::uint32_t, 2>> corr = Correspond(R, N, c.candidates);
  res.correspondences = corr.size();
  if (corr.size() < 3) {
    res.message = "too few feature correspondences";
    return res;
  }
  const Hypothesis best = Ransac(R, N, corr, c);
  res.hypotheses_scored = best.scored;
  res.best_correspondence_inliers = std::max(best.inliers, 0);
  if (best.inliers < 3) {
    res.message = "no hypothesis with 3 inliers";
    return res;
  }
  const KdTree3 ref_tree(R.p);
  Eigen::Isometry3d T = RefitCorrespondences(best, R, N, corr, c.inlier_distance_m);
  std::size_t inliers = 0;
  for (int it = 0; it < c.refine_iterations; ++it)
    T = RefitNearest(T, ref_tree, N, c.inlier_distance_m, &inliers, &res.inlier_rms_m);
  RefitNearest(T, ref_tree, N, c.inlier_distance_m, &inliers, &res.inlier_rms_m);  // the final score
  res.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(N.p.size());
  res.q = sim::FromIsometry(T);
  res.success = res.inlier_fraction >= c.min_inlier_fraction;
  std::ostringstream msg;
  msg << (res.success ? "coarse registration found" : "coarse registration failed") << ": " << inliers << " of "
      << N.p.size() << " subsampled points within " << c.inlier_distance_m << " m (RMS " << res.inlier_rms_m << " m), "
      << best.inliers << " of " << corr.size() << " correspondences, " << best.scored << " hypotheses scored";
  res.message = msg.str();
  return res;
}

}  // namespace seatwin::slam
