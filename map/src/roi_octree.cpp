#include "fruitcover/map/roi_octree.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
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

RoiOcTreeNode* RoiOcTree::createChildUncounted(RoiOcTreeNode* node, unsigned index) {
  if (node->children == nullptr) {
    node->children = new octomap::AbstractOcTreeNode*[8];  // as OctoMap's allocNodeChildren
    for (unsigned i = 0; i < 8; ++i) node->children[i] = nullptr;
  }
  auto* child = new RoiOcTreeNode();
  node->children[index] = child;
  return child;
}

void RoiOcTree::expandUncounted(RoiOcTreeNode* node) {
  for (unsigned i = 0; i < 8; ++i) createChildUncounted(node, i)->copyData(*node);
}

bool RoiOcTree::pruneUncounted(RoiOcTreeNode* node) const {
  if (!isNodeCollapsible(node)) {
    return false;
  }
  node->copyData(*getNodeChild(node, 0));
  for (unsigned i = 0; i < 8; ++i) {
    delete static_cast<RoiOcTreeNode*>(node->children[i]);  // collapsible: leaves, nothing below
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
  requireReadableFile(path, "map file (.ot or .bt)");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open map file: {}", path.string(), std::strerror(errno)));
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw InputError(fmt::format("{}: cannot read map file", path.string()));
  }
  return readBytes(bytes, path.string());
}

namespace {

// The header of an OctoMap file: the first line names the format, comment lines follow, then
// "id", "size" and "res" lines in any order, then "data" alone on its line.
struct MapHeader {
  bool binary = false;
  std::string id;
  std::size_t size = 0;
  double resolution = 0.0;
  std::size_t data_offset = 0;
};

MapHeader parseMapHeader(std::string_view bytes, const std::string& source) {
  MapHeader header;
  std::size_t pos = 0;
  int line_number = 0;
  const auto next_line = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    if (end - pos > 1024) {
      throw InputError(fmt::format("{}: line {}: header line longer than 1024 bytes (not an OctoMap file?)", source,
                                   line_number + 1));
    }
    line.assign(bytes.substr(pos, end - pos));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = std::min(end + 1, bytes.size());
    ++line_number;
    return true;
  };
  std::string line;
  if (!next_line(line)) throw InputError(fmt::format("{}: empty file, expected an OctoMap map (.ot or .bt)", source));
  if (line.rfind("# Octomap OcTree binary file", 0) == 0) {
    header.binary = true;
  } else if (line.rfind("# Octomap OcTree file", 0) != 0) {
    throw InputError(fmt::format("{}: not an OctoMap map: the first line is '{}', expected '# Octomap OcTree file' (.ot) "
                                 "or '# Octomap OcTree binary file' (.bt)",
                                 source, line.substr(0, 60)));
  }
  bool have_size = false;
  bool have_res = false;
  while (next_line(line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line == "data") {
      if (header.id.empty() || !have_size || !have_res) {
        throw InputError(fmt::format("{}: line {}: 'data' before the header's id, size and res lines", source, line_number));
      }
      header.data_offset = pos;
      return header;
    }
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    std::string value;
    fields >> value;
    std::string rest;
    if (value.empty() || (fields >> rest)) {
      throw InputError(fmt::format("{}: line {}: expected 'KEY VALUE' in the header, got '{}'", source, line_number, line.substr(0, 60)));
    }
    if (key == "id") {
      header.id = value;
    } else if (key == "size") {
      char* end = nullptr;
      errno = 0;
      const unsigned long long n = std::strtoull(value.c_str(), &end, 10);
      if (*end != '\0' || value[0] == '-' || errno != 0) {
        throw InputError(fmt::format("{}: line {}: size: expected a node count, got '{}'", source, line_number, value));
      }
      header.size = static_cast<std::size_t>(n);
      have_size = true;
    } else if (key == "res") {
      char* end = nullptr;
      header.resolution = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !std::isfinite(header.resolution) || header.resolution < 1e-4 || header.resolution > 10.0) {
        throw InputError(fmt::format("{}: line {}: res: expected a resolution in [0.0001, 10] m, got '{}'", source,
                                     line_number, value));
      }
      have_res = true;
    } else {
      throw InputError(fmt::format("{}: line {}: unknown header field '{}' (expected id, size, res or data)", source,
                                   line_number, key));
    }
  }
  throw InputError(fmt::format("{}: the header ends without a 'data' line (truncated?)", source));
}

// A cursor over the node stream that reports truncation instead of reading past the end.
class ByteReader {
 public:
  ByteReader(std::string_view data, const std::string& source) : data_(data), source_(source) {}
  void read(void* out, std::size_t n) {
    if (data_.size() - pos_ < n) {
      throw InputError(fmt::format("{}: truncated map data: ends after {} bytes of nodes", source_, pos_));
    }
    std::memcpy(out, data_.data() + pos_, n);
    pos_ += n;
  }
  std::size_t remaining() const { return data_.size() - pos_; }

 private:
  std::string_view data_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

std::unique_ptr<RoiOcTree> RoiOcTree::readBytes(std::string_view bytes, const std::string& source) {
  const MapHeader header = parseMapHeader(bytes, source);
  const std::string_view data = bytes.substr(header.data_offset);
  if (header.binary ? header.id != "OcTree" && header.id != "RoiOcTree" : header.id != "RoiOcTree") {
    throw InputError(fmt::format("{}: holds a '{}' map, expected {}", source, header.id,
                                 header.binary ? "a binary 'OcTree' (.bt)" : "a fruitcover 'RoiOcTree' (.ot)"));
  }
  // An .ot node takes 9 bytes; a .bt record of 2 bytes announces at most 8 nodes. A count the
  // bytes cannot hold is refused before anything is allocated.
  const std::size_t most = header.binary ? 8 * (data.size() / 2) + 1 : data.size() / (sizeof(float) * 2 + 1);
  if (header.size > most) {
    throw InputError(fmt::format("{}: the header claims {} nodes, the file holds at most {} (truncated?)", source,
                                 header.size, most));
  }
  auto tree = std::make_unique<RoiOcTree>(header.resolution);
  if (header.size == 0) {
    if (!data.empty()) throw InputError(fmt::format("{}: {} bytes of data after a header of 0 nodes", source, data.size()));
    return tree;
  }
  if (header.binary) {
    tree->readBinaryNodes(data, header.size, source);
  } else {
    tree->readNodes(data, header.size, source);
  }
  return tree;
}

void RoiOcTree::readNodes(std::string_view data, std::size_t expected_nodes, const std::string& source) {
  ByteReader in(data, source);
  std::size_t count = 0;
  const auto read_node = [&](RoiOcTreeNode* node) {
    float values[2];
    in.read(values, sizeof(values));
    if (!std::isfinite(values[0]) || !std::isfinite(values[1]) || std::abs(values[0]) > 1e3f || std::abs(values[1]) > 1e3f) {
      throw InputError(fmt::format("{}: node {}: log-odds {} / {} are not plausible (corrupt data)", source, count,
                                   values[0], values[1]));
    }
    node->setValue(values[0]);
    node->setRoiLogOdds(values[1]);
    std::uint8_t children = 0;
    in.read(&children, 1);
    if (++count > expected_nodes) {
      throw InputError(fmt::format("{}: more nodes than the header's {} (corrupt data)", source, expected_nodes));
    }
    return children;
  };
  struct Frame {
    RoiOcTreeNode* node;
    std::uint8_t children;
    unsigned next = 0;
  };
  clear();
  root = new RoiOcTreeNode();
  tree_size = 1;
  std::vector<Frame> stack{{root, read_node(root)}};
  while (!stack.empty()) {
    Frame& top = stack.back();
    while (top.next < 8 && ((top.children >> top.next) & 1U) == 0) ++top.next;
    if (top.next == 8) {
      stack.pop_back();
      continue;
    }
    if (stack.size() > tree_depth) {
      throw InputError(fmt::format("{}: a node below the tree's {} levels (corrupt data)", source, tree_depth));
    }
    RoiOcTreeNode* child = createNodeChild(top.node, top.next++);
    const std::uint8_t children = read_node(child);
    stack.push_back({child, children});
  }
  tree_size = count;
  size_changed = true;
  if (count != expected_nodes) {
    throw InputError(fmt::format("{}: {} nodes read, the header says {} (truncated or corrupt)", source, count, expected_nodes));
  }
  if (in.remaining() != 0) {
    throw InputError(fmt::format("{}: {} bytes after the last node (corrupt data)", source, in.remaining()));
  }
}

void RoiOcTree::readBinaryNodes(std::string_view data, std::size_t expected_nodes, const std::string& source) {
  ByteReader in(data, source);
  const float free_value = getClampingThresMinLog();
  const float occupied_value = getClampingThresMaxLog();
  std::size_t count = 1;
  struct Frame {
    RoiOcTreeNode* node;
    std::uint16_t codes;  // 2 bits per child: 01 free leaf, 10 occupied leaf, 11 inner node
    unsigned next = 0;
  };
  // Creates the children a node's two code bytes announce and returns the codes.
  const auto read_codes = [&](RoiOcTreeNode* node) {
    std::uint8_t bytes[2];
    in.read(bytes, 2);
    const std::uint16_t codes = static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8U));
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned code = (codes >> (2 * i)) & 3U;
      if (code == 0) continue;
      if (++count > expected_nodes) {
        throw InputError(fmt::format("{}: more nodes than the header's {} (corrupt data)", source, expected_nodes));
      }
      RoiOcTreeNode* child = createNodeChild(node, i);
      // bit 2i set alone: free leaf; bit 2i+1 alone: occupied leaf; both: inner (values follow).
      child->setValue(code == 1 ? free_value : occupied_value);
      child->setRoiLogOdds(getClampingThresMinLog());
    }
    return codes;
  };
  clear();
  root = new RoiOcTreeNode();
  root->setRoiLogOdds(getClampingThresMinLog());
  tree_size = 1;
  std::vector<Frame> stack{{root, read_codes(root)}};
  while (!stack.empty()) {
    Frame& top = stack.back();
    while (top.next < 8 && ((top.codes >> (2 * top.next)) & 3U) != 3U) ++top.next;
    if (top.next == 8) {
      if (!nodeHasChildren(top.node)) {
        if (top.node == root) break;  // nothing known: an empty map
        throw InputError(fmt::format("{}: an inner node without children (corrupt data)", source));
      }
      updateFromChildren(top.node);
      stack.pop_back();
      continue;
    }
    if (stack.size() >= tree_depth) {
      throw InputError(fmt::format("{}: an inner node at the tree's leaf level {} (corrupt data)", source, tree_depth));
    }
    RoiOcTreeNode* child = getNodeChild(top.node, top.next++);
    stack.push_back({child, read_codes(child)});
  }
  tree_size = count;
  size_changed = true;
  if (count != expected_nodes) {
    throw InputError(fmt::format("{}: {} nodes read, the header says {} (truncated or corrupt)", source, count, expected_nodes));
  }
  if (in.remaining() != 0) {
    throw InputError(fmt::format("{}: {} bytes after the last node (corrupt data)", source, in.remaining()));
  }
  if (!nodeHasChildren(root)) clear();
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
