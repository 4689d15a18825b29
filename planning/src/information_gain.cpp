#include "fruitcover/planning/information_gain.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/map/ray_walk_impl.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>

namespace fruitcover::planning {

GainModel parseGainModel(const std::string& text, const std::string& what) { return enumFromString<GainModel>(text, what); }

std::string toString(GainModel model) { return enumToString(model); }

GainEvaluator::GainEvaluator(const map::RoiMap& map, const sensor::CameraIntrinsics& camera, GainParams params)
    : map_(map), chunks_(map.knownSpace()), params_(params), proximity_(map.proximityGrid()) {
  buildAxisTables();
  buildHalfCubes();
  // Rays through the centres of a rays_x × rays_y grid of image cells, ending at depth `range`.
  for (int j = 0; j < params_.rays_y; ++j) {
    for (int i = 0; i < params_.rays_x; ++i) {
      const double u = (i + 0.5) * camera.width / params_.rays_x - 0.5;
      const double v = (j + 0.5) * camera.height / params_.rays_y - 0.5;
      directions_.push_back(camera.rayDirection(u, v) * params_.range);
    }
  }
}

std::vector<Vec3> GainEvaluator::rayEnds(const Pose& camera, const Vec3& target) const {
  if (params_.model == GainModel::SingleRay) {
    return {target};
  }
  std::vector<Vec3> ends;
  ends.reserve(directions_.size());
  for (const Vec3& d : directions_) {
    ends.push_back(camera * d);
  }
  return ends;
}

void GainEvaluator::buildAxisTables() {
  if (proximity_.weights.empty()) {
    return;
  }
  const long long strides[3] = {1, proximity_.dims.x(), static_cast<long long>(proximity_.dims.x()) * proximity_.dims.y()};
  for (std::size_t a = 0; a < 3; ++a) {
    // Keys whose centres fall in the grid's cells along this axis, one key of margin each side.
    const int axis = static_cast<int>(a);
    Vec3 lo = Vec3::Zero();
    Vec3 hi = Vec3::Zero();
    lo[axis] = proximity_.min_cell[axis] * proximity_.cell_size;
    hi[axis] = (proximity_.min_cell[axis] + proximity_.dims[axis]) * proximity_.cell_size;
    map::Key k_lo;
    map::Key k_hi;
    if (!map_.keyOf(lo, k_lo) || !map_.keyOf(hi, k_hi)) {
      continue;
    }
    first_key_[a] = static_cast<int>(k_lo[a]) - 1;
    for (int key = first_key_[a]; key <= static_cast<int>(k_hi[a]) + 1; ++key) {
      map::Key k(0, 0, 0);
      k[a] = static_cast<octomap::key_type>(key);
      const int cell =
          static_cast<int>(std::floor(map_.centerOf(k)[axis] / proximity_.cell_size)) - proximity_.min_cell[axis];
      axis_offset_[a].push_back(cell >= 0 && cell < proximity_.dims[axis] ? cell * strides[a] : kOutside);
    }
    // The cells' key ranges: runs of equal entries (a key's cell grows with the key, so the grid's
    // keys are one run of cells with kOutside entries at both ends).
    const std::vector<long long>& offsets = axis_offset_[a];
    std::vector<unsigned> cell_first(offsets.size());  // per entry, the first and last key of its run
    std::vector<unsigned> cell_last(offsets.size());
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      const bool starts = i == 0 || offsets[i] != offsets[i - 1];
      cell_first[i] = starts ? static_cast<unsigned>(first_key_[a]) + static_cast<unsigned>(i) : cell_first[i - 1];
    }
    for (std::size_t i = offsets.size(); i-- > 0;) {
      const bool ends = i + 1 == offsets.size() || offsets[i] != offsets[i + 1];
      cell_last[i] = ends ? static_cast<unsigned>(first_key_[a]) + static_cast<unsigned>(i) : cell_last[i + 1];
    }
    const auto first_on = std::find_if(offsets.begin(), offsets.end(), [](long long o) { return o != kOutside; });
    if (first_on != offsets.end()) {
      const auto last_on = std::find_if(offsets.rbegin(), offsets.rend(), [](long long o) { return o != kOutside; });
      grid_first_[a] = static_cast<unsigned>(first_key_[a]) + static_cast<unsigned>(first_on - offsets.begin());
      grid_last_[a] = static_cast<unsigned>(first_key_[a]) + static_cast<unsigned>(offsets.rend() - last_on - 1);
    }
    // Each grid cell's keys along this axis.
    cell_of_entry_[a].assign(offsets.size(), 0U);
    first_key_of_cell_[a].assign(static_cast<std::size_t>(proximity_.dims[static_cast<int>(a)]), 0U);
    last_key_of_cell_[a].assign(static_cast<std::size_t>(proximity_.dims[static_cast<int>(a)]), 0U);
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      if (offsets[i] == kOutside) {
        continue;
      }
      const auto cell = static_cast<unsigned>(offsets[i] / strides[a]);
      cell_of_entry_[a][i] = cell;
      first_key_of_cell_[a][cell] = cell_first[i];
      last_key_of_cell_[a][cell] = cell_last[i];
    }
  }
}

void GainEvaluator::buildHalfCubes() {
  const Eigen::Vector3i dims = proximity_.dims;
  half_level_.assign(proximity_.weights.size(), 0);
  if (proximity_.weights.empty()) {
    return;
  }
  const auto index = [&](int x, int y, int z) {
    return static_cast<std::size_t>(x) + static_cast<std::size_t>(dims.x()) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(z));
  };
  // all_half[c]: the aligned cube of the current level whose first cell is c is on the grid and
  // weighs 0.5 throughout. Level 0: the cell itself.
  std::vector<std::uint8_t> all_half(proximity_.weights.size());
  for (std::size_t i = 0; i < all_half.size(); ++i) {
    all_half[i] = proximity_.weights[i] == 0.5 ? 1 : 0;
  }
  for (unsigned level = 1; level <= kMaxHalfLevel; ++level) {
    const int edge = 1 << level;
    const int half = edge / 2;
    std::vector<std::uint8_t> next(all_half.size(), 0);
    for (int z = 0; z + edge <= dims.z(); z += edge) {
      for (int y = 0; y + edge <= dims.y(); y += edge) {
        for (int x = 0; x + edge <= dims.x(); x += edge) {
          bool all = true;
          for (int k = 0; k < 8 && all; ++k) {
            all = all_half[index(x + (k & 1) * half, y + ((k >> 1) & 1) * half, z + (k >> 2) * half)] != 0;
          }
          if (!all) {
            continue;
          }
          next[index(x, y, z)] = 1;
          for (int dz = 0; dz < edge; ++dz) {
            for (int dy = 0; dy < edge; ++dy) {
              for (int dx = 0; dx < edge; ++dx) {
                half_level_[index(x + dx, y + dy, z + dz)] = static_cast<std::uint8_t>(level);
              }
            }
          }
        }
      }
    }
    all_half.swap(next);
  }
}

double GainEvaluator::unknownBoxWeight(const unsigned key[3], unsigned lo[3], unsigned hi[3]) const {
  long long index = 0;
  unsigned entry[3] = {0, 0, 0};
  for (std::size_t a = 0; a < 3; ++a) {
    entry[a] = key[a] - static_cast<unsigned>(first_key_[a]);
    if (entry[a] >= axis_offset_[a].size() || axis_offset_[a][entry[a]] == kOutside) {
      // Off the grid along this axis: every key beyond the grid on this side weighs 0.5.
      if (grid_first_[a] <= grid_last_[a]) {
        if (key[a] < grid_first_[a]) {
          hi[a] = std::min(hi[a], grid_first_[a] - 1U);
        } else {
          lo[a] = std::max(lo[a], grid_last_[a] + 1U);
        }
      }
      return 0.5;
    }
    index += axis_offset_[a][entry[a]];
  }
  const double weight = proximity_.weights[static_cast<std::size_t>(index)];
  const unsigned level = weight == 0.5 ? half_level_[static_cast<std::size_t>(index)] : 0U;
  const unsigned mask = (1U << level) - 1U;  // the cube of 2^level cells of 0.5 around the cell
  for (std::size_t a = 0; a < 3; ++a) {
    const unsigned first_cell = cell_of_entry_[a][entry[a]] & ~mask;
    lo[a] = std::max(lo[a], first_key_of_cell_[a][first_cell]);
    hi[a] = std::min(hi[a], last_key_of_cell_[a][first_cell | mask]);
  }
  return weight;
}

// Adding 0.5 to a sum in [2^(e-1), 2^e) is exact while the result stays below 2^e (0.5 is
// a multiple of the sum's ulp for sums below 2^52), so those additions are done as one; the
// addition that crosses 2^e rounds and is done alone, as the reference does it. (Bit operations
// instead of frexp/ldexp/ceil, which are library calls.)
double addRepeated(double sum, double value, long long count) {
  if (value == 0.5) {
    while (count > 0 && sum < 0x1p50) {
      // 2^e: the sum's exponent field plus one with an empty mantissa (1 for a sum of 0).
      const std::uint64_t bits = std::bit_cast<std::uint64_t>(sum);
      const std::uint64_t exponent = bits >> 52U;
      const double top = sum == 0.0 ? 1.0 : std::bit_cast<double>((exponent + 1U) << 52U);
      // Additions that stay below top: k with sum + k/2 < top, i.e. k < 2·(top − sum), which
      // is exact (Sterbenz) and an integer multiple of the ulp, so its ceiling is found exactly.
      const double room = 2.0 * (top - sum);
      long long below = static_cast<long long>(room);
      below -= static_cast<double>(below) == room ? 1 : 0;
      const long long exact = std::min(count, below);
      sum += 0.5 * static_cast<double>(exact);
      count -= exact;
      if (count > 0) {
        sum += 0.5;
        --count;
      }
    }
  }
  for (; count > 0; --count) {
    sum += value;
  }
  return sum;
}

double GainEvaluator::rayGain(const Vec3& origin, const Vec3& end) const {
  map::KnownSpace::Reader reader(map_.knownSpace(), chunks_);
  return rayGain(origin, end, reader);
}

// Both steps are inlined into rayGain: as calls, the sum and the count would live in memory
// (8 % slower, measured).
[[gnu::always_inline]] inline bool GainEvaluator::walkMixedBrick(map::RayCursor& ray, const map::KnownSpace::Block& brick, double& weight,
                                   long long& voxels) const {
  for (;;) {
    const std::uint8_t state = brick.stateInBrick(ray.x(), ray.y(), ray.z());
    if (state == static_cast<std::uint8_t>(map::VoxelState::Occupied)) {
      voxels += ray.remaining();
      return false;
    }
    if (state == static_cast<std::uint8_t>(map::VoxelState::Unknown)) {
      weight += unknownWeight(map::Key(static_cast<octomap::key_type>(ray.x()), static_cast<octomap::key_type>(ray.y()),
                                       static_cast<octomap::key_type>(ray.z())));
    }
    if (!ray.advance()) {
      return false;
    }
    if (!brick.holdsInBrick(ray.x(), ray.y(), ray.z())) {
      return true;
    }
    ++voxels;
  }
}

[[gnu::always_inline]] inline bool GainEvaluator::crossAlikeBlock(map::RayCursor& ray, map::KnownSpace::Block& block, double& weight,
                                    long long& voxels) const {
  const unsigned at[3] = {ray.x(), ray.y(), ray.z()};
  const bool unknown = block.state == static_cast<std::uint8_t>(map::VoxelState::Unknown);
  const double each = unknown ? unknownBoxWeight(at, block.lo, block.hi) : 0.0;
  const bool ends_here = ray.endInside(block.lo, block.hi);
  long long more = 0;
  if (!ends_here) {
    more = std::max(ray.skipInside(block.lo, block.hi), 0LL);  // -1: this voxel alone
  } else if (ray.endCountExact()) {
    more = ray.remaining();
  }
  weight = unknown ? addRepeated(weight, each, 1 + more) : weight;
  voxels += more;
  return !(ends_here && ray.endCountExact()) && ray.advance();
}

double GainEvaluator::rayGain(const Vec3& origin, const Vec3& end, map::KnownSpace::Reader& reader) const {
  // The walk crosses a block of alike voxels (a missing chunk, an octant or brick of unknown
  // voxels, a brick of free ones, narrowed to one proximity weight) in one go, adding its weight
  // once per voxel as the reference does; in mixed bricks it reads voxel by voxel. Weights until
  // the first occupied voxel; after it the walk only counts N_r, which is the whole ray as
  // computeRayKeys returns it.
  map::RayKeyWalker walker;
  map::RayCursor ray;
  if (!walker.start(map_.tree(), map::toPoint3d(origin), map::toPoint3d(end)) || !walker.begin(ray)) {
    return 0.0;
  }
  double weight = 0.0;
  long long voxels = 0;
  for (bool more = true; more;) {
    ++voxels;
    map::KnownSpace::Block block = reader.block(map::Key(static_cast<octomap::key_type>(ray.x()),
                                                         static_cast<octomap::key_type>(ray.y()),
                                                         static_cast<octomap::key_type>(ray.z())));
    more = block.state == map::KnownSpace::Block::kMixed ? walkMixedBrick(ray, block, weight, voxels)
                                                         : crossAlikeBlock(ray, block, weight, voxels);
  }
  return weight / static_cast<double>(voxels);
}

double GainEvaluator::gain(const Pose& camera, const Vec3& target) const {
  // Rays one after the other. (Walking four in lockstep, to overlap their cache misses, was
  // measured 1.6× slower: the lanes' state no longer fits in registers.)
  const std::vector<Vec3> ends = rayEnds(camera, target);
  map::KnownSpace::Reader reader(map_.knownSpace(), chunks_);  // the rays start in one chunk
  double sum = 0.0;
  for (const Vec3& end : ends) {
    sum += rayGain(camera.translation(), end, reader);
  }
  return ends.empty() ? 0.0 : sum / static_cast<double>(ends.size());
}

std::vector<double> GainEvaluator::gains(std::span<const Pose> cameras, std::span<const Vec3> targets) const {
  // Candidates in Morton order of their camera position: neighbours in the order cast rays
  // through the same bricks, which then are still in the cache. Results keep the input order.
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  order.reserve(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    map::Key k;
    std::uint64_t code = 0;
    if (map_.keyOf(cameras[i].translation(), k)) {
      for (unsigned bit = 0; bit < 16; ++bit) {
        for (unsigned a = 0; a < 3; ++a) {
          code |= static_cast<std::uint64_t>((k[a] >> bit) & 1U) << (3U * bit + a);
        }
      }
    }
    order.emplace_back(code, i);
  }
  std::sort(order.begin(), order.end());
  std::vector<double> result(cameras.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t n) {
    const std::size_t i = order[n].second;
    result[i] = gain(cameras[i], i < targets.size() ? targets[i] : Vec3(cameras[i].translation()));
  });
  return result;
}

double referenceGain(const map::RoiMap& map, const Vec3& origin, std::span<const Vec3> ray_ends) {
  const map::RoiOcTree& tree = map.tree();
  octomap::KeyRay ray;
  double sum = 0.0;
  for (const Vec3& end : ray_ends) {
    if (!tree.computeRayKeys(map::toPoint3d(origin), map::toPoint3d(end), ray) || ray.size() == 0) {
      continue;
    }
    double weight = 0.0;
    for (const octomap::OcTreeKey& key : ray) {
      const map::RoiOcTreeNode* node = tree.search(key);
      if (node == nullptr) {
        weight += map.proximityWeight(map.centerOf(key));
      } else if (tree.isNodeOccupied(node)) {
        break;
      }
    }
    sum += weight / static_cast<double>(ray.size());
  }
  return ray_ends.empty() ? 0.0 : sum / static_cast<double>(ray_ends.size());
}

}  // namespace fruitcover::planning
