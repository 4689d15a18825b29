#include "fruitcover/scene/plant_generator.hpp"
#include "fruitcover/core/constants.hpp"

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/rng.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fruitcover::scene {
namespace {

using Eigen::Vector3f;
constexpr double kDeg = kPi / 180.0;

double draw(Rng& rng, const Range& r) { return r.lo + (r.hi - r.lo) * rng.uniform(); }
int drawInt(Rng& rng, const Range& r) {
  const auto lo = static_cast<long long>(std::llround(r.lo));
  const auto hi = static_cast<long long>(std::llround(r.hi));
  return static_cast<int>(lo + static_cast<long long>(rng.uniformIndex(static_cast<std::uint64_t>(hi - lo + 1))));
}

Vector3f jittered(Rng& rng, const Vector3f& color, double jitter) {
  const auto scale = static_cast<float>(1.0 + jitter * (2.0 * rng.uniform() - 1.0));
  return (color * scale).cwiseMax(0.0f).cwiseMin(1.0f);
}

// Any unit vector orthogonal to `v`.
Vec3 orthogonal(const Vec3& v) {
  const Vec3 helper = std::abs(v.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  return v.cross(helper).normalized();
}

// A tube along `points` with per-point radii; ring frames by parallel transport so it never twists.
void addTube(TriangleMesh& mesh, const std::vector<Vec3>& points, const std::vector<double>& radii,
             std::uint32_t material, int sides) {
  if (points.size() < 2) {
    return;
  }
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  Vec3 normal = orthogonal(points[1] - points[0]);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 tangent =
        (i + 1 < points.size() ? points[i + 1] - points[i] : points[i] - points[i - 1]).normalized();
    normal = (normal - normal.dot(tangent) * tangent).normalized();
    const Vec3 binormal = tangent.cross(normal);
    for (int s = 0; s < sides; ++s) {
      const double a = 2.0 * kPi * s / sides;
      mesh.positions.push_back(
          (points[i] + radii[i] * (std::cos(a) * normal + std::sin(a) * binormal)).cast<float>());
    }
  }
  const auto ring = static_cast<std::uint32_t>(sides);
  for (std::uint32_t i = 0; i + 1 < points.size(); ++i) {
    for (std::uint32_t s = 0; s < ring; ++s) {
      const std::uint32_t a = base + i * ring + s;
      const std::uint32_t b = base + i * ring + (s + 1) % ring;
      mesh.triangles.push_back({a, b, b + ring});
      mesh.triangles.push_back({a, b + ring, a + ring});
      mesh.triangle_materials.insert(mesh.triangle_materials.end(), 2, material);
    }
  }
}

struct Node {
  Vec3 position;
  Vec3 stem_direction;
  double radius;
  double azimuth;  // of the stem's lean, for the side leaves grow to
};

struct Stem {
  std::vector<Vec3> points;
  std::vector<double> radii;
};

// A stem from `start` leaning by `lean` towards `azimuth`, straightening as it grows, up to `top`.
Stem growStem(Rng& rng, const PlantParams& p, const Vec3& start, double r0, double lean, double azimuth, double top,
              std::vector<Node>& nodes) {
  Stem stem;
  Vec3 position = start;
  double current_lean = lean;
  double r = r0;
  stem.points.push_back(position);
  stem.radii.push_back(r);
  const double total = std::max(top - start.z(), 0.05);
  while (position.z() < top) {
    const double step = draw(rng, p.internode);
    const double wobble = 0.15 * (2.0 * rng.uniform() - 1.0);
    const Vec3 dir(std::sin(current_lean) * std::cos(azimuth + wobble), std::sin(current_lean) * std::sin(azimuth + wobble),
                   std::cos(current_lean));
    position += step * dir;
    current_lean *= 0.88;
    r = r0 * std::max(0.4, 1.0 - 0.6 * (position.z() - start.z()) / total);
    stem.points.push_back(position);
    stem.radii.push_back(r);
    nodes.push_back(Node{position, dir, r, azimuth});
  }
  return stem;
}

// A leaf: petiole from `origin` along `out` (tilted up by `elevation`), then an ovate blade that
// droops towards its tip and folds slightly along the midrib.
void addLeaf(TriangleMesh& mesh, Rng& rng, const PlantParams& p, const Vec3& origin, double azimuth, double elevation,
             double length, std::uint32_t stem_material, std::uint32_t leaf_material) {
  const Vec3 out(std::cos(azimuth) * std::cos(elevation), std::sin(azimuth) * std::cos(elevation), std::sin(elevation));
  const double petiole = draw(rng, p.petiole_length);
  const Vec3 blade_root = origin + petiole * out;
  addTube(mesh, {origin, 0.5 * (origin + blade_root) + Vec3(0, 0, 0.004), blade_root}, {0.0022, 0.0019, 0.0016},
          stem_material, 5);

  const double width = length * draw(rng, p.leaf_width_ratio);
  const double droop = draw(rng, p.leaf_droop) * kDeg;
  const double fold = (10.0 + 15.0 * rng.uniform()) * kDeg;
  const double twist = 0.3 * (2.0 * rng.uniform() - 1.0);
  const Vec3 horizontal_out = Vec3(out.x(), out.y(), 0.0).normalized();
  const Vec3 side0 = Vec3::UnitZ().cross(horizontal_out).normalized();
  constexpr int kAlong = 8;
  constexpr int kAcross = 2;  // per half
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  Vec3 midrib = blade_root;
  for (int i = 0; i <= kAlong; ++i) {
    const double s = static_cast<double>(i) / kAlong;
    // The midrib starts along the petiole and bends down by `droop` at the tip.
    const double pitch = elevation * (1.0 - s) - droop * s * s;
    const Vec3 dir = (std::cos(pitch) * horizontal_out + std::sin(pitch) * Vec3::UnitZ()).normalized();
    if (i > 0) {
      midrib += (length / kAlong) * dir;
    }
    // Ovate outline: widest at about 40 % of the length, pointed tip.
    const double half_width = 0.5 * width * std::pow(std::sin(kPi * std::pow(s, 0.75)), 0.9);
    const double angle = twist * s;
    const Vec3 side = (std::cos(angle) * side0 + std::sin(angle) * dir.cross(side0)).normalized();
    const Vec3 up = dir.cross(side).normalized();
    for (int j = -kAcross; j <= kAcross; ++j) {
      const double t = static_cast<double>(j) / kAcross;
      const Vec3 p3 = midrib + t * half_width * side + std::abs(t) * half_width * std::sin(fold) * up;
      mesh.positions.push_back(p3.cast<float>());
    }
  }
  const auto row = static_cast<std::uint32_t>(2 * kAcross + 1);
  for (std::uint32_t i = 0; i < kAlong; ++i) {
    for (std::uint32_t j = 0; j + 1 < row; ++j) {
      const std::uint32_t a = base + i * row + j;
      mesh.triangles.push_back({a, a + 1, a + row + 1});
      mesh.triangles.push_back({a, a + row + 1, a + row});
      mesh.triangle_materials.insert(mesh.triangle_materials.end(), 2, leaf_material);
    }
  }
}

// A blocky bell-pepper body hanging from `top` along `axis` (pointing down), with `lobes` lobes,
// scaled so that its largest extent is `size`.
void addFruit(TriangleMesh& mesh, Rng& rng, const Vec3& top, const Vec3& axis, double size, double aspect, int lobes,
              std::uint32_t material) {
  constexpr int kRings = 14;
  constexpr int kSegments = 24;
  const double height = aspect >= 1.0 ? size : size * aspect;
  const double radius = 0.5 * (aspect >= 1.0 ? size / aspect : size);
  const double lobe_depth = 0.08 + 0.06 * rng.uniform();
  const double phase = 2.0 * kPi * rng.uniform();
  const Vec3 u = orthogonal(axis);
  const Vec3 v = axis.cross(u);
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  // Top pole (where the peduncle enters, slightly sunk), rings, bottom pole.
  mesh.positions.push_back((top + 0.08 * height * axis).cast<float>());
  for (int i = 1; i < kRings; ++i) {
    const double t = static_cast<double>(i) / kRings;
    // Profile: a superellipse (exponent 3) gives the flat shoulders and straight walls of a bell
    // pepper; the bottom tapers slightly.
    const double profile = std::cbrt(1.0 - std::pow(std::abs(2.0 * t - 1.0), 3.0)) * (1.0 - 0.18 * t * t);
    for (int s = 0; s < kSegments; ++s) {
      const double a = 2.0 * kPi * s / kSegments;
      // Lobes deepen towards the bottom, where a pepper's lobes show most.
      const double lobe = 1.0 - lobe_depth * (0.5 + t) * 0.5 * (1.0 - std::cos(lobes * a + phase));
      const double r = radius * profile * lobe;
      mesh.positions.push_back((top + t * height * axis + r * (std::cos(a) * u + std::sin(a) * v)).cast<float>());
    }
  }
  mesh.positions.push_back((top + 0.96 * height * axis).cast<float>());
  // Scale about the top so that the largest world-axis extent is exactly `size`.
  Aabb bounds;
  for (std::size_t i = base; i < mesh.positions.size(); ++i) {
    bounds.extend(mesh.positions[i].cast<double>());
  }
  const double scale = size / bounds.size().maxCoeff();
  for (std::size_t i = base; i < mesh.positions.size(); ++i) {
    mesh.positions[i] = (top + scale * (mesh.positions[i].cast<double>() - top)).cast<float>();
  }
  const auto seg = static_cast<std::uint32_t>(kSegments);
  const std::uint32_t bottom = base + 1 + (kRings - 1) * seg;
  for (std::uint32_t s = 0; s < seg; ++s) {
    const std::uint32_t s1 = (s + 1) % seg;
    mesh.triangles.push_back({base, base + 1 + s1, base + 1 + s});
    for (std::uint32_t i = 0; i + 2 < kRings; ++i) {
      const std::uint32_t a = base + 1 + i * seg;
      mesh.triangles.push_back({a + s, a + s1, a + seg + s1});
      mesh.triangles.push_back({a + s, a + seg + s1, a + seg + s});
    }
    const std::uint32_t last = base + 1 + (kRings - 2) * seg;
    mesh.triangles.push_back({last + s, last + s1, bottom});
  }
  mesh.triangle_materials.resize(mesh.triangles.size(), material);
}

struct PlacedFruit {
  Vec3 center;
  double radius;
};

}  // namespace

TriangleMesh generatePlant(const PlantParams& p, std::uint64_t seed) {
  p.validate("plant parameters");
  Rng rng(seed);
  TriangleMesh mesh;
  const std::uint32_t stem_material =
      mesh.addMaterial(Material{"stem", "", jittered(rng, p.stem_color, p.color_jitter), nullptr});
  const std::uint32_t leaf_material =
      mesh.addMaterial(Material{"leaf", "", jittered(rng, p.leaf_color, p.color_jitter), nullptr});

  // Main stem up to the fork, then the stems.
  std::vector<Node> nodes;
  const double r0 = draw(rng, p.stem_radius);
  const double fork = draw(rng, p.fork_height);
  const double top = draw(rng, p.height);
  Stem trunk;
  for (int i = 0; i <= 4; ++i) {
    const double t = i / 4.0;
    trunk.points.emplace_back(0.004 * std::sin(7.0 * t + static_cast<double>(seed % 7)), 0.0, -0.03 + t * (fork + 0.03));
    trunk.radii.push_back(r0 * (1.1 - 0.1 * t));
  }
  addTube(mesh, trunk.points, trunk.radii, stem_material, 8);
  const int stems = drawInt(rng, p.stem_count);
  const double azimuth0 = 2.0 * kPi * rng.uniform();
  for (int s = 0; s < stems; ++s) {
    const double azimuth = azimuth0 + 2.0 * kPi * s / stems + 0.3 * (2.0 * rng.uniform() - 1.0);
    const double lean = draw(rng, p.stem_lean) * kDeg;
    const double stem_top = top * (0.9 + 0.1 * rng.uniform());
    const Stem stem = growStem(rng, p, trunk.points.back(), 0.85 * r0, lean, azimuth, stem_top, nodes);
    addTube(mesh, stem.points, stem.radii, stem_material, 7);
  }

  // Leaves at the nodes, alternating by the golden angle around each stem.
  double phyllotaxis = 2.0 * kPi * rng.uniform();
  for (const Node& node : nodes) {
    phyllotaxis += 137.5 * kDeg;
    if (rng.bernoulli(p.leaf_skip)) {
      continue;
    }
    // Leaves grow mostly outward from the plant's centre, spread around by phyllotaxis.
    const double azimuth = node.azimuth + 0.9 * std::sin(phyllotaxis) * kPi / 2.0;
    // Younger leaves near the top are smaller.
    const double length = draw(rng, p.leaf_length) * (1.0 - 0.35 * std::clamp((node.position.z() - 0.5) / 0.4, 0.0, 1.0));
    addLeaf(mesh, rng, p, node.position, azimuth, draw(rng, p.leaf_elevation) * kDeg, length, stem_material,
            leaf_material);
    // A side shoot carries a few more leaves, which makes the canopy as dense as a real one.
    const int extra = drawInt(rng, p.extra_leaves);
    for (int e = 0; e < extra; ++e) {
      const double side_azimuth = azimuth + (e % 2 == 0 ? 1.0 : -1.0) * (0.6 + 0.6 * rng.uniform());
      const Vec3 shoot = node.position + Vec3(0.012 * std::cos(side_azimuth), 0.012 * std::sin(side_azimuth), 0.01);
      addLeaf(mesh, rng, p, shoot, side_azimuth, draw(rng, p.leaf_elevation) * kDeg, 0.8 * length, stem_material,
              leaf_material);
    }
  }

  // Fruits hang from nodes in the fruit zone, not touching each other or the stems; distractors
  // (fruits of other colours, never ground truth) hang the same way after them, so a plant's red
  // fruits are the same with or without distractors.
  const auto nodesBetween = [&](double lo, double hi) {
    std::vector<std::size_t> within;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].position.z() >= lo && nodes[i].position.z() <= hi) within.push_back(i);
    }
    return within;
  };
  std::vector<PlacedFruit> placed;
  const auto hang = [&](int count, const std::vector<std::size_t>& candidates, const auto& material_of) {
    int hung = 0;
    for (int attempt = 0; attempt < 400 && hung < count && !candidates.empty(); ++attempt) {
      const Node& node = nodes[candidates[rng.uniformIndex(candidates.size())]];
      const double size = draw(rng, p.fruit_size);
      const double aspect = draw(rng, p.fruit_aspect);
      const int lobes = drawInt(rng, p.fruit_lobes);
      const double radius = 0.5 * (aspect >= 1.0 ? size / aspect : size);
      const double height = aspect >= 1.0 ? size : size * aspect;
      const double side = node.azimuth + (2.0 * rng.uniform() - 1.0) * 1.4;
      const Vec3 outward(std::cos(side), std::sin(side), 0.0);
      const double peduncle = draw(rng, p.peduncle_length);
      // The peduncle leaves the node outward and bends down; the fruit hangs below its end, set
      // off from the stem by its own radius.
      const Vec3 bend = node.position + (node.radius + 0.6 * peduncle) * outward + Vec3(0, 0, 0.005);
      const Vec3 fruit_top = bend + (radius * 0.9) * outward - (0.6 * peduncle) * Vec3::UnitZ();
      const Vec3 axis = (-Vec3::UnitZ() + 0.25 * (2.0 * rng.uniform() - 1.0) * outward).normalized();
      const Vec3 center = fruit_top + 0.5 * height * axis;
      const double bound = 0.5 * std::sqrt(height * height + 4.0 * radius * radius);
      const bool clear = std::all_of(placed.begin(), placed.end(), [&](const PlacedFruit& other) {
        return (other.center - center).norm() > 1.1 * (bound + other.radius);
      });
      if (!clear || fruit_top.z() - height < 0.05) {
        continue;
      }
      placed.push_back({center, bound});
      addTube(mesh, {node.position, bend, fruit_top + 0.1 * height * axis}, {0.0035, 0.003, 0.003}, stem_material, 6);
      const std::uint32_t material = mesh.addMaterial(material_of(hung++));
      addFruit(mesh, rng, fruit_top, axis, size, aspect, lobes, material);
      if (rng.bernoulli(p.occluded_fraction)) {
        // A leaf from the same node whose blade passes in front of the fruit, seen from outside.
        const double leaf_length = std::max(2.2 * radius + 0.04, draw(rng, p.leaf_length));
        const Vec3 in_front = center + (radius + 0.018) * outward;
        const Vec3 offset = in_front - node.position;
        const double azimuth = std::atan2(offset.y(), offset.x()) + 0.35 * (2.0 * rng.uniform() - 1.0);
        const double elevation = std::clamp(std::atan2(offset.z(), offset.head<2>().norm()), -70.0 * kDeg, 10.0 * kDeg);
        addLeaf(mesh, rng, p, node.position + 0.01 * outward, azimuth, elevation, leaf_length, stem_material,
                leaf_material);
      }
    }
    return hung;
  };
  const int fruit_count = drawInt(rng, p.fruit_count);
  const int fruits_hung = hang(fruit_count, nodesBetween(p.fruit_zone.lo, p.fruit_zone.hi), [&](int k) {
    return Material{fmt::format("fruit_{}", k), "", jittered(rng, p.fruit_color, p.color_jitter), nullptr};
  });
  if (p.distractor_count.hi > 0 && !p.distractor_colors.empty()) {
    // Distractors may hang anywhere from 10 cm up, around the red fruits, which took their places first.
    const int hung = hang(drawInt(rng, p.distractor_count), nodesBetween(0.1, p.height.hi), [&](int k) {
      const Eigen::Vector3f& colour = p.distractor_colors[static_cast<std::size_t>(k) % p.distractor_colors.size()];
      return Material{fmt::format("distractor_{}", k), "", jittered(rng, colour, p.color_jitter), nullptr};
    });
    if (static_cast<double>(hung) < p.distractor_count.lo) {
      throw InputError(fmt::format("distractor_count: only {} distractors fit beside the fruits on this plant (seed "
                                   "{}), at least {} were asked for",
                                   hung, seed, p.distractor_count.lo));
    }
  }
  if (static_cast<double>(fruits_hung) < p.fruit_count.lo) {
    throw InputError(fmt::format("fruit_count: only {} fruits fit on this plant (seed {}), at least {} were asked for; "
                                 "widen fruit_zone, raise height or choose a smaller fruit_size",
                                 fruits_hung, seed, p.fruit_count.lo));
  }

  mesh.validate("generated plant");
  return mesh;
}

}  // namespace fruitcover::scene
