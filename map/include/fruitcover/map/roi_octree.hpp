#pragma once
/// @file
/// The ROI octree: an OctoMap occupancy tree whose nodes also hold an ROI (fruit) log-odds.
/// Built the way OctoMap builds ColorOcTree: a node type derived from OcTreeNode and a tree type
/// derived from OccupancyOcTreeBase, kept apart.

#include <octomap/OcTreeNode.h>
#include <octomap/OcTree.h>
#include <octomap/OccupancyOcTreeBase.h>

#include "fruitcover/core/geometry.hpp"

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>

namespace fruitcover::map {

/// A point in OctoMap's single-precision type, for calls into the tree.
inline octomap::point3d toPoint3d(const Vec3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

class RoiOcTree;

/// A node with occupancy log-odds (OctoMap's `value`) and ROI log-odds. Inner nodes hold the
/// maximum of their children for both, as OctoMap does for occupancy.
class RoiOcTreeNode : public octomap::OcTreeNode {
 public:
  friend class RoiOcTree;

  RoiOcTreeNode() = default;
  RoiOcTreeNode(const RoiOcTreeNode& rhs) = default;
  RoiOcTreeNode& operator=(const RoiOcTreeNode& rhs) = default;

  /// Nodes come from a pool of 16-byte blocks (node_pool.cpp): a frame creates and prunes
  /// hundreds of thousands of them. The pool made a world19 tree update about 5 % faster
  /// (27.9 to 26.4 ms); most of malloc's share in the profile was tearing trees down, where the
  /// pool's delete is one push onto a free list (docs/performance.md).
  /// OctoMap news and deletes nodes as NODE*, so its code takes these too.
  static void* operator new(std::size_t size);
  static void operator delete(void* block, std::size_t size) noexcept;

  bool operator==(const RoiOcTreeNode& rhs) const { return rhs.value == value && rhs.roi_log_odds_ == roi_log_odds_; }
  void copyData(const RoiOcTreeNode& from) {
    OcTreeNode::copyData(from);
    roi_log_odds_ = from.roi_log_odds_;
  }

  float roiLogOdds() const { return roi_log_odds_; }
  void setRoiLogOdds(float log_odds) { roi_log_odds_ = log_odds; }
  /// Adds `update` and clamps to [lo, hi].
  void addRoiLogOdds(float update, float lo, float hi);
  /// Maximum ROI log-odds over the existing children (−∞ when there are none).
  float maxChildRoiLogOdds() const;

  std::istream& readData(std::istream& s);
  std::ostream& writeData(std::ostream& s) const;

 private:
  float roi_log_odds_ = 0.0f;
};

/// Occupancy + ROI octree. Pruning merges children only when both values agree; inner nodes keep
/// the children's maximum of both. Saved as `.ot` with the tree id "RoiOcTree" (read back with
/// `readFile`); `toOcTree` gives a standard OcTree that octovis and every OctoMap tool open (.bt).
class RoiOcTree : public octomap::OccupancyOcTreeBase<RoiOcTreeNode> {
 public:
  explicit RoiOcTree(double resolution);
  // OctoMap's copy makes the children of copied nodes as base-class nodes (new
  // OcTreeDataNode<float>), which this tree would then delete as pooled RoiOcTreeNodes.
  RoiOcTree(const RoiOcTree&) = delete;
  RoiOcTree& operator=(const RoiOcTree&) = delete;

  RoiOcTree* create() const override { return new RoiOcTree(resolution); }
  std::string getTreeType() const override { return "RoiOcTree"; }
  bool isNodeCollapsible(const RoiOcTreeNode* node) const override;
  bool pruneNode(RoiOcTreeNode* node) override;

  /// Recomputes every inner node (occupancy and ROI = max of children).
  void updateInnerOccupancy();
  /// Sets an inner node's occupancy and ROI from its children.
  static void updateFromChildren(RoiOcTreeNode* node);

  /// Clamping bounds shared by the ROI value (REFERENCE §4: the occupancy clamps).
  float roiClampMin() const { return getClampingThresMinLog(); }
  float roiClampMax() const { return getClampingThresMaxLog(); }

  /// Writes the full tree (.ot, both values) atomically.
  void writeFile(const std::filesystem::path& path) const;
  /// Reads a map file: an `.ot` written by writeFile (occupancy and ROI values), or a standard
  /// OctoMap `.bt` (occupancy only, e.g. from octomap_server or octovis; no voxel is ROI). Throws
  /// InputError naming the file and what is wrong when it is missing, not an OctoMap file, of
  /// another tree type, truncated, longer than its header says or otherwise corrupt.
  static std::unique_ptr<RoiOcTree> readFile(const std::filesystem::path& path);
  /// The same from bytes in memory; `source` names them in messages. Never trusts the bytes:
  /// the header is checked line by line, the node stream is read without recursion, with the
  /// tree's 16 levels, the header's node count and the bytes present as bounds, before or while
  /// anything is allocated (OctoMap's own readers recurse without a bound).
  static std::unique_ptr<RoiOcTree> readBytes(std::string_view bytes, const std::string& source);
  /// Writes the occupancy as a standard OctoMap binary tree (.bt, maximum likelihood: free or
  /// occupied), which octovis opens.
  void writeBinaryOcTree(const std::filesystem::path& path) const;
  /// The same .bt content read back into a standard octomap::OcTree.
  std::unique_ptr<octomap::OcTree> toOcTree() const;
  std::string binaryOcTreeBytes() const;

  /// Removes the voxel at `key` (making it unknown), expanding a pruned ancestor first and freeing
  /// emptied inner nodes. Used instead of OctoMap's deleteNode, which leaves a child array behind
  /// when a whole branch empties (and asserts on it). Returns false if it was unknown already.
  bool deleteVoxel(const octomap::OcTreeKey& key);

  /// Access for the fast inserter, which builds nodes in batches.
  void setRootForBatch(RoiOcTreeNode* new_root);
  void noteSizeChanged() { size_changed = true; }
  /// Node edits for an inserter that changes disjoint subtrees from several threads: the same as
  /// createNodeChild, expandNode and pruneNode, but they leave the tree's node count alone (a
  /// shared counter would race); the caller adds up the changes (+1, +8, −8 when pruned) and hands
  /// the sum to addBatchNodes once its threads are done.
  static RoiOcTreeNode* createChildUncounted(RoiOcTreeNode* node, unsigned index);
  static void expandUncounted(RoiOcTreeNode* node);
  bool pruneUncounted(RoiOcTreeNode* node) const;
  void addBatchNodes(long long delta) {
    tree_size = static_cast<std::size_t>(static_cast<long long>(tree_size) + delta);
    size_changed = true;
  }

 protected:
  // The node streams of .ot and .bt files, read iteratively with every bound checked.
  void readNodes(std::string_view data, std::size_t expected_nodes, const std::string& source);
  void readBinaryNodes(std::string_view data, std::size_t expected_nodes, const std::string& source);
  void updateInnerRecurs(RoiOcTreeNode* node, unsigned depth);
  // Returns true when `node` became empty and its parent should drop it.
  bool deleteVoxelRecurs(RoiOcTreeNode* node, unsigned depth, const octomap::OcTreeKey& key, bool& found);
};

}  // namespace fruitcover::map
