#include "fruitcover/core/rng.hpp"
#include "fruitcover/map/known_space.hpp"
#include "fruitcover/map/ray_walk_impl.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace fruitcover::map {
namespace {

// The keys a cursor gives from where it is to the end of its walk.
std::vector<Key> restOfWalk(RayCursor cursor) {
  std::vector<Key> keys;
  do {
    keys.emplace_back(static_cast<octomap::key_type>(cursor.x()), static_cast<octomap::key_type>(cursor.y()),
                      static_cast<octomap::key_type>(cursor.z()));
  } while (cursor.advance());
  return keys;
}

bool inBox(const RayCursor& c, const unsigned lo[3], const unsigned hi[3]) {
  return c.x() >= lo[0] && c.x() <= hi[0] && c.y() >= lo[1] && c.y() <= hi[1] && c.z() >= lo[2] && c.z() <= hi[2];
}

// skipInside leaves the walk exactly where stepping key by key to the box's last key does: the
// same number of keys and the same walk afterwards (keys and, through them, the t values).
TEST(RayCursor, SkipInsideLandsWhereSteppingDoes) {
  const RoiOcTree tree(0.01);
  Rng rng(21);
  long long skipped = 0;
  long long declined = 0;
  long long tried = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 a = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2));
    Vec3 b = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2));
    if (i % 7 == 0) {
      b.y() = a.y();  // a direction component of zero
    }
    if (i % 13 == 0) {
      b = a + Vec3(0.3, 0.0003, -0.0002);  // nearly along an axis: long runs
    }
    Vec3 origin = a;
    if (i % 3 == 0) {
      // From a voxel centre along a diagonal: two or three axes' t values tie at every step.
      origin = ((a / 0.01).array().floor() + 0.5).matrix() * 0.01;
      const double s = i % 2 == 0 ? 0.4 : -0.3;
      b = origin + Vec3(s, s, i % 4 == 0 ? s : 0.0);
    }
    RayKeyWalker walker;
    RayCursor cursor;
    ASSERT_TRUE(walker.start(tree, toPoint3d(origin), toPoint3d(b)));
    if (!walker.begin(cursor)) {
      continue;
    }
    const std::vector<Key> whole = restOfWalk(cursor);
    std::size_t at = 0;  // index of the cursor's key in `whole`
    while (at + 1 < whole.size()) {
      // A box around the current key, from a single voxel to a chunk's size.
      const unsigned edge = 1U + static_cast<unsigned>(rng.uniform(0.0, 1.0) * 64.0);
      const unsigned key[3] = {cursor.x(), cursor.y(), cursor.z()};
      unsigned lo[3];
      unsigned hi[3];
      for (int k = 0; k < 3; ++k) {
        const unsigned below = static_cast<unsigned>(rng.uniform(0.0, 1.0) * edge);
        lo[k] = key[k] - std::min(below, key[k]);
        hi[k] = lo[k] + edge - 1U;
      }
      RayCursor stepped = cursor;
      if (cursor.endInside(lo, hi)) {
        ASSERT_TRUE(cursor.advance());
        ++at;
        continue;
      }
      long long expected = 0;
      for (RayCursor probe = stepped; probe.advance() && inBox(probe, lo, hi);) {
        stepped = probe;
        ++expected;
      }
      ++tried;
      const long long moved = cursor.skipInside(lo, hi);
      if (moved < 0) {
        ++declined;
        ASSERT_EQ(restOfWalk(cursor), std::vector<Key>(whole.begin() + static_cast<long>(at), whole.end())) << "ray " << i;
        ASSERT_TRUE(cursor.advance());
        ++at;
        continue;
      }
      ASSERT_EQ(moved, expected) << "ray " << i << " at key " << at;
      at += static_cast<std::size_t>(moved);
      ASSERT_EQ(restOfWalk(cursor), std::vector<Key>(whole.begin() + static_cast<long>(at), whole.end())) << "ray " << i;
      skipped += moved;
      if (!cursor.advance()) {
        break;
      }
      ++at;
    }
  }
  EXPECT_GT(skipped, 100000);
  EXPECT_LT(declined * 100, tried);  // near ties are rare
}

// remaining() counts the keys stepping would give, with and without the exact count.
TEST(RayCursor, RemainingCountsTheRestOfTheWalk) {
  const RoiOcTree tree(0.01);
  Rng rng(22);
  int exact = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 a = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2));
    Vec3 b = rng.uniform3(Vec3(-1, -1, 0), Vec3(1, 1, 2));
    if (i % 5 == 0) {
      b = (b / 0.01).array().round().matrix() * 0.01;  // on voxel faces: the count must step
    }
    RayKeyWalker walker;
    RayCursor cursor;
    ASSERT_TRUE(walker.start(tree, toPoint3d(a), toPoint3d(b)));
    if (!walker.begin(cursor)) {
      continue;
    }
    exact += cursor.endCountExact() ? 1 : 0;
    const long long stop = static_cast<long long>(rng.uniform(0.0, 1.0) * 200.0);
    for (long long k = 0; k < stop; ++k) {  // to a key the walk gives
      RayCursor next = cursor;
      if (!next.advance()) {
        break;
      }
      cursor = next;
    }
    EXPECT_EQ(cursor.remaining() + 1, static_cast<long long>(restOfWalk(cursor).size())) << "ray " << i;
  }
  EXPECT_GT(exact, 2000);
  EXPECT_LT(exact, 3000);
}

// A block's box holds its key and, unless mixed, only voxels of its state (sampled: every third
// voxel along each axis and the last), octants and missing chunks included; the directory's
// reader reads what the hash's does.
TEST(KnownSpaceBlocks, BoxesHoldOneStateAndDirectoryReadsAlike) {
  KnownSpace space;
  Rng rng(23);
  const unsigned base = 32768U;
  // A free slab and scattered occupied voxels in a few chunks; the rest unknown.
  for (unsigned x = base; x < base + 40; ++x) {
    for (unsigned y = base; y < base + 70; ++y) {
      for (unsigned z = base + 3; z < base + 11; ++z) {
        space.set(Key(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y), static_cast<octomap::key_type>(z)), 1);
      }
    }
  }
  for (int i = 0; i < 300; ++i) {
    const auto c = [&](unsigned span) { return static_cast<octomap::key_type>(base + static_cast<unsigned>(rng.uniform(0.0, span))); };
    space.set(Key(c(120), c(120), c(40)), 2);
  }
  const KnownSpace::Directory directory(space);
  KnownSpace::Reader plain(space);
  KnownSpace::Reader indexed(space, directory);
  int mixed = 0;
  int large = 0;
  for (int i = 0; i < 3000; ++i) {
    const auto c = [&](unsigned span) { return static_cast<unsigned>(base - 20 + rng.uniform(0.0, span)); };
    const Key key(static_cast<octomap::key_type>(c(180)), static_cast<octomap::key_type>(c(180)), static_cast<octomap::key_type>(c(80)));
    ASSERT_EQ(indexed.get(key), plain.get(key));
    const KnownSpace::Block block = indexed.block(key);
    for (unsigned a = 0; a < 3; ++a) {
      ASSERT_LE(block.lo[a], key[a]);
      ASSERT_GE(block.hi[a], key[a]);
    }
    if (block.state == KnownSpace::Block::kMixed) {
      ++mixed;
      EXPECT_EQ(block.stateInBrick(key[0], key[1], key[2]), plain.get(key));
      continue;
    }
    large += block.hi[0] - block.lo[0] > 7 ? 1 : 0;
    // Every third voxel along each axis and the last one.
    const auto samples = [&](unsigned a) {
      std::vector<unsigned> v;
      for (unsigned k = block.lo[a]; k < block.hi[a]; k += 3) v.push_back(k);
      v.push_back(block.hi[a]);
      return v;
    };
    for (const unsigned z : samples(2)) {
      for (const unsigned y : samples(1)) {
        for (const unsigned x : samples(0)) {
          ASSERT_EQ(plain.get(Key(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y), static_cast<octomap::key_type>(z))),
                    block.state);
        }
      }
    }
  }
  EXPECT_GT(mixed, 20);
  EXPECT_GT(large, 200);
}

}  // namespace
}  // namespace fruitcover::map
