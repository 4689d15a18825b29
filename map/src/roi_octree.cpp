#include "fruitcover/map/roi_octree.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>

namespace fruitcover::map {

void RoiOcTreeNode::addRoiLogOdds(float update, float lo, float hi) {
  roi_log_odds_ = std::clamp(roi_log_odds_ + update, lo, hi);
}

float RoiOcTreeNode::maxChildRoiLogOdds() const {
  float result = -std::numeric_limits<float>::max();
  if (children != nullptr) {
    for (unsigned i = 0; i < 8; ++i) {
      if (children[i] != nullptr) {
        result = std::max(result, static_cast<const RoiOcTreeNode*>(children[i])->roi_log_odds_);
      }
    }
  }
  return result;
}

std::istream& RoiOcTreeNode::readData(std::istream& s) {
  s.read(reinterpret_cast<char*>(&value), sizeof(value));
  s.read(reinterpret_cast<char*>(&roi_log_odds_), sizeof(roi_log_odds_));
  return s;
}

std::ostream& RoiOcTreeNode::writeData(std::ostream& s) const {
  s.write(reinterpret_cast<const char*>(&value), sizeof(value));
  s.write(reinterpret_cast<const char*>(&roi_log_odds_), sizeof(roi_log_odds_));
  return s;
}

RoiOcTree::RoiOcTree(double res) : OccupancyOcTreeBase<RoiOcTreeNode>(res) {}

bool RoiOcTree::isNodeCollapsible(const RoiOcTreeNode* node) const {
  if (!nodeChildExists(node, 0)) {
    return false;
  }
  const RoiOcTreeNode* first = getNodeChild(node, 0);
  if (nodeHasChildren(first)) {
    return false;
  }
  for (unsigned i = 1; i < 8; ++i) {
    if (!nodeChildExists(node, i)) {
      return false;
    }
    const RoiOcTreeNode* child = getNodeChild(node, i);
    if (nodeHasChildren(child) || !(*child == *first)) {
      return false;
    }
  }
  return true;
}

bool RoiOcTree::pruneNode(RoiOcTreeNode* node) {
  if (!isNodeCollapsible(node)) {
    return false;
  }
  node->copyData(*getNodeChild(node, 0));
  for (unsigned i = 0; i < 8; ++i) {
    deleteNodeChild(node, i);
  }
  delete[] node->children;
  node->children = nullptr;
  return true;
}

void RoiOcTree::updateFromChildren(RoiOcTreeNode* node) {
  node->setLogOdds(node->getMaxChildLogOdds());
  node->roi_log_odds_ = node->maxChildRoiLogOdds();
}

void RoiOcTree::updateInnerOccupancy() {
  if (root != nullptr) {
    updateInnerRecurs(root, 0);
  }
}

void RoiOcTree::updateInnerRecurs(RoiOcTreeNode* node, unsigned depth) {
  if (!nodeHasChildren(node)) {
    return;
  }
  if (depth < tree_depth) {
    for (unsigned i = 0; i < 8; ++i) {
      if (nodeChildExists(node, i)) {
        updateInnerRecurs(getNodeChild(node, i), depth + 1);
      }
    }
  }
  updateFromChildren(node);
}

bool RoiOcTree::deleteVoxel(const octomap::OcTreeKey& key) {
  if (root == nullptr) {
    return false;
  }
  bool found = false;
  if (deleteVoxelRecurs(root, 0, key, found)) {
    delete root;
    root = nullptr;
    tree_size = 0;
  }
  size_changed = true;
  return found;
}

bool RoiOcTree::deleteVoxelRecurs(RoiOcTreeNode* node, unsigned depth, const octomap::OcTreeKey& key, bool& found) {
  if (depth == tree_depth) {
    found = true;
    return true;
  }
  const unsigned pos = octomap::computeChildIdx(key, static_cast<int>(tree_depth - 1 - depth));
  if (!nodeChildExists(node, pos)) {
    if (nodeHasChildren(node)) {
      return false;  // unknown already
    }
    expandNode(node);  // a pruned leaf covering the key
  }
  if (!deleteVoxelRecurs(getNodeChild(node, pos), depth + 1, key, found)) {
    if (nodeHasChildren(node)) {
      updateFromChildren(node);
    }
    return false;
  }
  deleteNodeChild(node, pos);
  if (!nodeHasChildren(node)) {
    delete[] node->children;
    node->children = nullptr;
    return true;
  }
  updateFromChildren(node);
  return false;
}

void RoiOcTree::setRootForBatch(RoiOcTreeNode* new_root) {
  root = new_root;
  tree_size = 1;
  size_changed = true;
}

void RoiOcTree::writeFile(const std::filesystem::path& path) const {
  std::ostringstream out(std::ios::binary);
  if (!write(out)) {
    throw InputError(fmt::format("{}: cannot serialise the map", path.string()));
  }
  writeFileAtomic(path, out.str());
}

std::unique_ptr<RoiOcTree> RoiOcTree::readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open map file", path.string()));
  }
  std::string line;
  std::getline(in, line);
  if (line.rfind("# Octomap OcTree file", 0) != 0) {
    throw InputError(fmt::format("{}: not an OctoMap .ot file (first line '{}')", path.string(), line.substr(0, 40)));
  }
  // RoiOcTree derives from AbstractOcTree, whose header reader is protected; a local subclass
  // reaches it without registering the tree type in OctoMap's global factory.
  struct HeaderReader : octomap::AbstractOcTree {
    static bool read(std::istream& s, std::string& id, unsigned& size, double& res) {
      return readHeader(s, id, size, res);
    }
  };
  std::string id;
  unsigned size = 0;
  double res = 0.0;
  if (!HeaderReader::read(in, id, size, res)) {
    throw InputError(fmt::format("{}: corrupt OctoMap header", path.string()));
  }
  if (id != "RoiOcTree") {
    throw InputError(fmt::format("{}: holds a '{}', expected a fruitcover 'RoiOcTree'", path.string(), id));
  }
  if (!(res > 0.0) || res > 10.0) {
    throw InputError(fmt::format("{}: implausible resolution {}", path.string(), res));
  }
  auto tree = std::make_unique<RoiOcTree>(res);
  if (size > 0) {
    tree->readData(in);
    if (!in || tree->size() != size) {
      throw InputError(fmt::format("{}: truncated or corrupt map data ({} of {} nodes read)", path.string(),
                                   tree->size(), size));
    }
  }
  return tree;
}

std::string RoiOcTree::binaryOcTreeBytes() const {
  // The same header AbstractOccupancyOcTree::writeBinaryConst writes, but with the id of a plain
  // OcTree: the binary body only encodes free / occupied / inner per child, which is node-type
  // agnostic, so every OctoMap tool (octovis, OcTree::readBinary) reads it.
  std::ostringstream s(std::ios::binary);
  s << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
  s << "id OcTree\n";
  s << "size " << size() << "\n";
  s << "res " << getResolution() << "\n";
  s << "data\n";
  writeBinaryData(s);
  return std::move(s).str();
}

void RoiOcTree::writeBinaryOcTree(const std::filesystem::path& path) const {
  writeFileAtomic(path, binaryOcTreeBytes());
}

std::unique_ptr<octomap::OcTree> RoiOcTree::toOcTree() const {
  auto out = std::make_unique<octomap::OcTree>(resolution);
  std::istringstream in(binaryOcTreeBytes(), std::ios::binary);
  if (!out->readBinary(in)) {
    throw std::runtime_error("RoiOcTree: binary OcTree round trip failed");
  }
  return out;
}

}  // namespace fruitcover::map
