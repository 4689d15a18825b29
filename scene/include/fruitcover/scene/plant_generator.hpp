#pragma once
/// @file
/// Procedural sweet-pepper plants: the project's own plants for every scene it ships.

#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/scene/mesh.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fruitcover::scene {

/// A closed interval that generator parameters are drawn from uniformly.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

/// Every parameter of a generated plant. Defaults give a greenhouse sweet pepper trained to 2–3
/// stems, about 0.8 m tall, with 6–8 red, blocky, 3–4-lobed fruits of 5–9 cm and a share of them
/// hidden behind a leaf. Lengths in metres, angles in degrees.
struct PlantParams {
  Range height{0.70, 0.85};         ///< top of the stems above the plant origin
  Range stem_count{2, 3};           ///< stems after the first fork (whole numbers)
  Range fork_height{0.10, 0.18};
  Range stem_radius{0.006, 0.009};  ///< at the base; stems taper to 40 %
  Range stem_lean{8, 20};           ///< from vertical
  Range internode{0.04, 0.06};      ///< spacing of leaf nodes along a stem

  Range leaf_length{0.10, 0.17};
  Range leaf_width_ratio{0.42, 0.55};
  Range extra_leaves{0, 2};         ///< leaves on a short side shoot at each node (whole numbers)
  Range petiole_length{0.03, 0.06};
  Range leaf_droop{15, 45};         ///< how far the blade tip bends down
  Range leaf_elevation{10, 40};     ///< petiole angle above horizontal
  double leaf_skip = 0.15;          ///< chance that a node carries no leaf

  Range fruit_count{6, 8};          ///< whole numbers; 0..0 gives a fruitless plant
  Range fruit_size{0.05, 0.09};     ///< largest extent of a fruit
  Range fruit_aspect{0.85, 1.3};    ///< height / width
  Range fruit_lobes{3, 4};
  Range peduncle_length{0.015, 0.035};
  Range fruit_zone{0.22, 0.62};     ///< heights (m above the plant origin) where fruits hang
  double occluded_fraction = 0.4;   ///< share of fruits that get a leaf in front of them
  /// Distractors: fruits of other colours (unripe green, yellow varieties) hung like fruits after
  /// them, never ground truth (materials "distractor_<k>"); a red-fruit detector must ignore them.
  Range distractor_count{0, 0};     ///< whole numbers
  /// Colours the distractors take in turn: VG07frt0's yellow (162, 154, 35), an unripe green.
  std::vector<Eigen::Vector3f> distractor_colors{{0.635f, 0.604f, 0.137f}, {0.30f, 0.50f, 0.10f}};

  Eigen::Vector3f stem_color{0.40f, 0.46f, 0.16f};   ///< like VG07brn1 (101, 118, 40)
  Eigen::Vector3f leaf_color{0.24f, 0.33f, 0.08f};   ///< like VG07lef1/2 (60, 82, 20)
  Eigen::Vector3f fruit_color{0.85f, 0.26f, 0.06f};  ///< between VG07frt1 and VG07frt2
  double color_jitter = 0.05;                        ///< per-organ colour variation

  /// Reads a YAML file (fields named as above; ranges as [lo, hi]); unknown fields and bad values
  /// are errors naming the file and field. Fields left out keep their defaults.
  static PlantParams fromYaml(const YamlField& doc);
  static PlantParams fromFile(const std::filesystem::path& path);
  /// Throws InputError("<what>: <field>: ...") when a range is reversed or out of bounds.
  void validate(const std::string& what) const;
};

/// Builds one plant standing at the origin (Z up) from `params` and `seed`. Deterministic: the same
/// parameters and seed give a byte-identical mesh. Materials are "stem", "leaf" and "fruit_<k>"
/// (the default fruit pattern matches "fruit"); there are no textures.
TriangleMesh generatePlant(const PlantParams& params, std::uint64_t seed);

}  // namespace fruitcover::scene
