#include "manip/occupancy_map.h"

#include <cmath>

#include <octomap/OcTree.h>

namespace seatwin::manip {
namespace {

octomap::point3d ToOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

/// Number of full-resolution voxels in a leaf of edge `size` (a pruned block counts all its voxels).
std::size_t VoxelsInLeaf(double size, double resolution) {
  const auto per_edge = static_cast<std::size_t>(std::llround(size / resolution));
  return per_edge * per_edge * per_edge;
}

}  // namespace

OccupancyMap::OccupancyMap(double resolution_m)
    : resolution_m_(resolution_m), tree_(std::make_unique<octomap::OcTree>(resolution_m)) {}

OccupancyMap::~OccupancyMap() = default;

OccupancyMap::OccupancyMap(const OccupancyMap& other)
    : resolution_m_(other.resolution_m_), tree_(std::make_unique<octomap::OcTree>(*other.tree_)) {}

void OccupancyMap::InsertScan(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3d>& hits_W,
                              double max_range_m) {
  octomap::Pointcloud cloud;
  cloud.reserve(hits_W.size());
  for (const Eigen::Vector3d& p : hits_W) cloud.push_back(ToOcto(p));
  tree_->insertPointCloud(cloud, ToOcto(origin_W), max_range_m > 0.0 ? max_range_m : -1.0);
}

Occupancy OccupancyMap::Query(const Eigen::Vector3d& p_W) const {
  const octomap::OcTreeNode* node = tree_->search(p_W.x(), p_W.y(), p_W.z());
  if (node == nullptr) return Occupancy::kUnknown;
  return tree_->isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
}

std::size_t OccupancyMap::SetFreeWhere(const Eigen::AlignedBox3d& box_W,
                                       const std::function<bool(const Eigen::Vector3d&)>& inside) {
  if (box_W.isEmpty()) return 0;
  const octomap::OcTreeKey lo = tree_->coordToKey(ToOcto(box_W.min()));
  const octomap::OcTreeKey hi = tree_->coordToKey(ToOcto(box_W.max()));
  const float free = tree_->getClampingThresMinLog();
  std::vector<octomap::OcTreeKey> set;
  for (unsigned x = lo[0]; x <= hi[0]; ++x) {
    for (unsigned y = lo[1]; y <= hi[1]; ++y) {
      for (unsigned z = lo[2]; z <= hi[2]; ++z) {
        const octomap::OcTreeKey key(x, y, z);
        const octomap::point3d c = tree_->keyToCoord(key);
        if (!inside(Eigen::Vector3d(c.x(), c.y(), c.z()))) continue;
        tree_->setNodeValue(key, free, /*lazy_eval=*/true);
        set.push_back(key);
      }
    }
  }
  UpdateAncestors(set);
  return set.size();
}

void OccupancyMap::UpdateAncestors(const std::vector<octomap::OcTreeKey>& keys) {
  if (keys.empty()) return;
  // bottom-up, as OcTree::updateInnerOccupancy: an inner node's log-odds = the maximum of its children's
  const auto depth = static_cast<int>(tree_->getTreeDepth());
  for (int d = depth - 1; d >= 1; --d) {
    octomap::KeySet done;
    for (const octomap::OcTreeKey& key : keys) {
      const octomap::OcTreeKey at_depth = tree_->adjustKeyAtDepth(key, static_cast<unsigned>(d));
      if (!done.insert(at_depth).second) continue;
      octomap::OcTreeNode* node = tree_->search(at_depth, static_cast<unsigned>(d));
      if (node != nullptr && tree_->nodeHasChildren(node)) node->updateOccupancyChildren();
    }
  }
  octomap::OcTreeNode* root = tree_->getRoot();
  if (root != nullptr && tree_->nodeHasChildren(root)) root->updateOccupancyChildren();
}

std::vector<Eigen::Vector3d> OccupancyMap::UnknownVoxelsWhere(
    const Eigen::AlignedBox3d& box_W, const std::function<bool(const Eigen::Vector3d&)>& inside) const {
  std::vector<Eigen::Vector3d> unknown;
  if (box_W.isEmpty()) return unknown;
  const octomap::OcTreeKey lo = tree_->coordToKey(ToOcto(box_W.min()));
  const octomap::OcTreeKey hi = tree_->coordToKey(ToOcto(box_W.max()));
  for (unsigned x = lo[0]; x <= hi[0]; ++x) {
    for (unsigned y = lo[1]; y <= hi[1]; ++y) {
      for (unsigned z = lo[2]; z <= hi[2]; ++z) {
        const octomap::OcTreeKey key(x, y, z);
        const octomap::point3d c = tree_->keyToCoord(key);
        const Eigen::Vector3d c_W(c.x(), c.y(), c.z());
        if (inside(c_W) && tree_->search(key) == nullptr) unknown.push_back(c_W);
      }
    }
  }
  return unknown;
}

Eigen::Vector3d OccupancyMap::VoxelCentre(const Eigen::Vector3d& p_W) const {
  const octomap::point3d c = tree_->keyToCoord(tree_->coordToKey(p_W.x(), p_W.y(), p_W.z()));
  return Eigen::Vector3d(c.x(), c.y(), c.z());
}

std::vector<Eigen::Vector3d> OccupancyMap::OccupiedVoxelCentres() const {
  std::vector<Eigen::Vector3d> centres;
  for (auto it = tree_->begin_leafs(); it != tree_->end_leafs(); ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const auto n = static_cast<int>(std::llround(size / resolution_m_));
    const Eigen::Vector3d corner = Eigen::Vector3d(it.getX(), it.getY(), it.getZ()) -
                                   Eigen::Vector3d::Constant(0.5 * size);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k)
          centres.push_back(corner + resolution_m_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
      }
    }
  }
  return centres;
}

std::size_t OccupancyMap::OccupiedVoxelCount() const {
  std::size_t count = 0;
  for (auto it = tree_->begin_leafs(); it != tree_->end_leafs(); ++it) {
    if (tree_->isNodeOccupied(*it)) count += VoxelsInLeaf(it.getSize(), resolution_m_);
  }
  return count;
}

std::size_t OccupancyMap::FreeVoxelCount() const {
  std::size_t count = 0;
  for (auto it = tree_->begin_leafs(); it != tree_->end_leafs(); ++it) {
    if (!tree_->isNodeOccupied(*it)) count += VoxelsInLeaf(it.getSize(), resolution_m_);
  }
  return count;
}

std::shared_ptr<const octomap::OcTree> OccupancyMap::Snapshot(
    UnknownSpace unknown, const Eigen::AlignedBox3d& workspace_W,
    const std::vector<Eigen::Vector3d>& presumed_occupied_W, const std::vector<Eigen::Vector3d>& assumed_free_W) const {
  auto copy = std::make_shared<octomap::OcTree>(*tree_);
  if (!presumed_occupied_W.empty()) {
    for (const Eigen::Vector3d& p : presumed_occupied_W) {
      const octomap::OcTreeKey key = copy->coordToKey(ToOcto(p));
      if (tree_->search(key) == nullptr) copy->setNodeValue(key, copy->getClampingThresMaxLog(), true);
    }
    copy->updateInnerOccupancy();
  }
  if (unknown == UnknownSpace::kFree || workspace_W.isEmpty()) return copy;
  const octomap::OcTreeKey lo = copy->coordToKey(ToOcto(workspace_W.min()));
  const octomap::OcTreeKey hi = copy->coordToKey(ToOcto(workspace_W.max()));
  const float occupied = copy->getClampingThresMaxLog();
  octomap::KeySet assumed_free;
  for (const Eigen::Vector3d& p : assumed_free_W) assumed_free.insert(copy->coordToKey(ToOcto(p)));
  octomap::OcTreeKey key;
  for (unsigned x = lo[0]; x <= hi[0]; ++x) {
    for (unsigned y = lo[1]; y <= hi[1]; ++y) {
      for (unsigned z = lo[2]; z <= hi[2]; ++z) {
        key = octomap::OcTreeKey(x, y, z);
        if (tree_->search(key) == nullptr && assumed_free.count(key) == 0) copy->setNodeValue(key, occupied, true);
      }
    }
  }
  copy->updateInnerOccupancy();
  copy->prune();
  return copy;
}

}  // namespace seatwin::manip
