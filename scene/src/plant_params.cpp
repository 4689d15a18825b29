#include "fruitcover/core/error.hpp"
#include "fruitcover/scene/plant_generator.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fruitcover::scene {
namespace {

Range readRange(const YamlField& field, double lo, double hi, bool whole) {
  const std::vector<double> v = field.asDoubles(2);
  if (whole && (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))) {
    field.fail(fmt::format("expected whole numbers [lo, hi], got [{}, {}]", v[0], v[1]));
  }
  if (v[0] > v[1]) {
    field.fail(fmt::format("expected [lo, hi] with lo <= hi, got [{}, {}]", v[0], v[1]));
  }
  if (v[0] < lo || v[1] > hi) {
    field.fail(fmt::format("expected values in [{}, {}], got [{}, {}]", lo, hi, v[0], v[1]));
  }
  return {v[0], v[1]};
}

Eigen::Vector3f readColor(const YamlField& field) {
  const std::vector<double> v = field.asDoubles(3);
  for (const double c : v) {
    if (c < 0.0 || c > 1.0) {
      field.fail("expected an RGB colour with components in [0, 1]");
    }
  }
  return Eigen::Vector3d(v[0], v[1], v[2]).cast<float>();
}

// Field name, bounds: one table for reading and validating so the two never disagree.
struct RangeField {
  const char* name;
  Range PlantParams::*member;
  double lo;
  double hi;
  bool whole = false;  ///< counts: whole numbers only
};

constexpr RangeField kRangeFields[] = {
    {"height", &PlantParams::height, 0.1, 3.0},
    {"stem_count", &PlantParams::stem_count, 1, 6, true},
    {"fork_height", &PlantParams::fork_height, 0.0, 1.0},
    {"stem_radius", &PlantParams::stem_radius, 0.001, 0.05},
    {"stem_lean", &PlantParams::stem_lean, 0, 60},
    {"internode", &PlantParams::internode, 0.01, 0.3},
    {"leaf_length", &PlantParams::leaf_length, 0.01, 0.5},
    {"leaf_width_ratio", &PlantParams::leaf_width_ratio, 0.05, 1.5},
    {"extra_leaves", &PlantParams::extra_leaves, 0, 6, true},
    {"petiole_length", &PlantParams::petiole_length, 0.0, 0.2},
    {"leaf_droop", &PlantParams::leaf_droop, 0, 90},
    {"leaf_elevation", &PlantParams::leaf_elevation, -60, 80},
    {"fruit_count", &PlantParams::fruit_count, 0, 40, true},
    {"fruit_size", &PlantParams::fruit_size, 0.01, 0.3},
    {"fruit_aspect", &PlantParams::fruit_aspect, 0.3, 3.0},
    {"fruit_lobes", &PlantParams::fruit_lobes, 2, 6, true},
    {"peduncle_length", &PlantParams::peduncle_length, 0.0, 0.2},
    {"fruit_zone", &PlantParams::fruit_zone, 0.0, 3.0},
    {"distractor_count", &PlantParams::distractor_count, 0, 40, true},
};

}  // namespace

PlantParams PlantParams::fromYaml(const YamlField& doc) {
  PlantParams p;
  std::vector<std::string> allowed = {"leaf_skip", "occluded_fraction", "stem_color", "leaf_color", "fruit_color",
                                      "color_jitter", "distractor_colors"};
  for (const RangeField& f : kRangeFields) {
    allowed.emplace_back(f.name);
    if (const auto field = doc.optional(f.name)) {
      p.*(f.member) = readRange(*field, f.lo, f.hi, f.whole);
    }
  }
  doc.expectOnlyKeys(allowed);
  p.leaf_skip = doc.get("leaf_skip", p.leaf_skip, 0.0, 1.0);
  p.occluded_fraction = doc.get("occluded_fraction", p.occluded_fraction, 0.0, 1.0);
  p.color_jitter = doc.get("color_jitter", p.color_jitter, 0.0, 0.5);
  if (const auto f = doc.optional("stem_color")) {
    p.stem_color = readColor(*f);
  }
  if (const auto f = doc.optional("leaf_color")) {
    p.leaf_color = readColor(*f);
  }
  if (const auto f = doc.optional("fruit_color")) {
    p.fruit_color = readColor(*f);
  }
  if (const auto f = doc.optional("distractor_colors")) {
    p.distractor_colors.clear();
    for (const YamlField& colour : f->list()) p.distractor_colors.push_back(readColor(colour));
    if (p.distractor_colors.empty()) f->fail("expected a list of one or more RGB colours");
  }
  p.validate(doc.source());
  return p;
}

PlantParams PlantParams::fromFile(const std::filesystem::path& path) {
  const YamlField doc = YamlField::loadFile(path);
  if (doc.node().IsNull()) {
    return PlantParams();
  }
  return fromYaml(doc);
}

void PlantParams::validate(const std::string& what) const {
  for (const RangeField& f : kRangeFields) {
    const Range& r = this->*(f.member);
    if (!(r.lo <= r.hi) || r.lo < f.lo || r.hi > f.hi) {
      throw InputError(fmt::format("{}: {}: expected lo <= hi within [{}, {}], got [{}, {}]", what, f.name, f.lo, f.hi,
                                   r.lo, r.hi));
    }
    if (f.whole && (r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi))) {
      throw InputError(fmt::format("{}: {}: expected whole numbers, got [{}, {}]", what, f.name, r.lo, r.hi));
    }
  }
  if (distractor_count.hi > 0 && distractor_colors.empty()) {
    throw InputError(fmt::format("{}: distractor_colors: expected one or more colours for the distractors", what));
  }
  if (fork_height.hi >= height.lo) {
    throw InputError(fmt::format("{}: fork_height: must stay below height ({} >= {})", what, fork_height.hi, height.lo));
  }
}

}  // namespace fruitcover::scene
