// Writes the seed corpus of every fuzz target into OUT/<target>/: small, valid inputs made by the
// project itself (no third-party files), from which libFuzzer mutates.
//   usage: fuzz_corpus OUT
#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/plant_generator.hpp"
#include "fruitcover/sim/trial.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using fruitcover::writeFileAtomic;

std::string tga(int w, int h, bool rle) {
  std::string bytes(18, '\0');
  bytes[2] = rle ? 10 : 2;
  bytes[12] = static_cast<char>(w);
  bytes[14] = static_cast<char>(h);
  bytes[16] = 24;
  for (int i = 0; i < w * h; ++i) {
    if (rle) bytes += '\0';  // a raw packet of one texel
    bytes += std::string("\x20\x40\xd0", 3);
  }
  return bytes;
}

// The map files that once crashed OctoMap's reader or slipped through ours, made here rather than
// committed (maps are data files): ctest replays them with the rest of the corpus.
void mapRegressions(const fs::path& dir, const std::string& small_map) {
  const std::string header = "# Octomap OcTree file\nid RoiOcTree\nsize 5000\nres 0.01\ndata\n";
  writeFileAtomic(dir / "regression-header-only.ot", header);
  writeFileAtomic(dir / "regression-no-data-line.ot", "# Octomap OcTree file\nid RoiOcTree\nsize 1\nres 0.01\n");
  writeFileAtomic(dir / "regression-garbage-after-header.ot", header + std::string(20000, '\xff'));
  writeFileAtomic(dir / "regression-truncated.ot", small_map.substr(0, small_map.size() / 2));
  // 2000 nodes each with only its first child: a chain far deeper than the tree's 16 levels.
  std::string chain_ot = "# Octomap OcTree file\nid RoiOcTree\nsize 2000\nres 0.01\ndata\n";
  std::string chain_bt = "# Octomap OcTree binary file\nid OcTree\nsize 2000\nres 0.01\ndata\n";
  for (int i = 0; i < 2000; ++i) {
    chain_ot += std::string(8, '\0') + '\x01';  // value and ROI log-odds (zero), child bits
    chain_bt += std::string("\x03\x00", 2);      // .bt: child 0 is an inner node
  }
  writeFileAtomic(dir / "regression-deep-chain.ot", chain_ot);
  writeFileAtomic(dir / "regression-deep-chain.bt", chain_bt);
}

void maps(const fs::path& dir) {
  fruitcover::map::RoiMap map;
  fruitcover::LabelledScan scan;
  scan.origin = fruitcover::Vec3(0, 0, 0);
  for (int i = 0; i < 20; ++i) {
    scan.points.emplace_back(0.3f + 0.01f * static_cast<float>(i), 0.05f * static_cast<float>(i % 5), 0.1f);
    scan.roi.push_back(i % 3 == 0 ? 1 : 0);
  }
  map.insert(scan);
  map.save(dir / "small.ot");
  map.exportBinaryOcTree(dir / "small.bt");
  fruitcover::map::RoiMap().save(dir / "empty.ot");
  mapRegressions(dir, fruitcover::readFile(dir / "small.ot"));
}

// The textures that once crashed a reader or slipped through ours, made here rather than
// committed: a 16000² header with 100 bytes of texels, a 64² RLE image cut after its first packet,
// and a 64² raw image cut after 2045 of its 4096 texels.
void textureRegressions(const fs::path& dir) {
  std::string huge = tga(0, 0, false);
  huge[12] = '\x80', huge[13] = '\x3e', huge[14] = '\x80', huge[15] = '\x3e';
  writeFileAtomic(dir / "regression-huge-header.tga", huge + std::string(100, ' '));
  std::string rle = tga(64, 64, true).substr(0, 18);
  writeFileAtomic(dir / "regression-truncated-rle.tga", rle + std::string("\x85\x10\x10\xe0", 4));
  std::string raw = tga(64, 64, false).substr(0, 18);
  for (int i = 0; i < 2045; ++i) raw += std::string("\x10\x10\xe0", 3);
  writeFileAtomic(dir / "regression-truncated.tga", raw);
}

void textures(const fs::path& dir) {
  textureRegressions(dir);
  writeFileAtomic(dir / "raw.tga", tga(4, 3, false));
  writeFileAtomic(dir / "rle.tga", tga(3, 2, true));
  const cv::Mat image(5, 4, CV_8UC3, cv::Scalar(20, 60, 200));
  std::vector<std::uint8_t> png;
  cv::imencode(".png", image, png);
  writeFileAtomic(dir / "small.png", std::string(png.begin(), png.end()));
  std::vector<std::uint8_t> bmp;
  cv::imencode(".bmp", image, bmp);
  writeFileAtomic(dir / "small.bmp", std::string(bmp.begin(), bmp.end()));
}

// The meshes that once crashed, leaked or hung a reader or slipped through ours, made here rather
// than committed. Each starts with the fuzz target's format byte (2: .ply, 3: .stl).
void meshRegressions(const fs::path& dir, const std::string& plant_ply, const std::string& plant_stl) {
  // Cut at 64 KiB: a PLY inside its vertex records fails an assertion in Debian's assimp 5.2; an
  // ASCII STL inside a facet makes assimp leak the mesh it was building.
  writeFileAtomic(dir / "regression-truncated-ply-assimp-assert.ply", plant_ply.substr(0, 65536));
  writeFileAtomic(dir / "regression-truncated-stl-assimp-leak.stl", plant_stl.substr(0, 65536));
  // A header whose end_header line is misspelt: assimp's PLY reader loops forever.
  writeFileAtomic(dir / "regression-ply-no-end-header.ply",
                  "\x02ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_index\nend_hgader\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  // An ASCII STL with a nan coordinate.
  writeFileAtomic(dir / "regression-nan.stl",
                  "\x03solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\n"
                  "endfacet\nendsolid t\n");
}

void meshes(const fs::path& dir, const fs::path& scratch) {
  fruitcover::scene::PlantParams params;
  params.height = {0.3, 0.3};
  params.fruit_count = {1, 1};
  params.fruit_zone = {0.1, 0.28};
  params.fork_height = {0.05, 0.05};
  const fruitcover::scene::TriangleMesh plant = fruitcover::scene::generatePlant(params, 3);
  const char* extensions[] = {".dae", ".obj", ".ply", ".stl"};
  for (int i = 1; i < 4; ++i) {
    const fs::path file = scratch / (std::string("plant") + extensions[i]);
    fruitcover::scene::exportMesh(plant, file);
    writeFileAtomic(dir / (std::string("plant") + extensions[i]), std::string(1, static_cast<char>(i)) + fruitcover::readFile(file));
  }
  meshRegressions(dir, fruitcover::readFile(dir / "plant.ply"), fruitcover::readFile(dir / "plant.stl"));
  const std::string collada =
      "<?xml version='1.0'?><COLLADA xmlns='http://www.collada.org/2005/11/COLLADASchema' version='1.4.1'><asset><unit "
      "name='inch' meter='0.0254'/><up_axis>Z_UP</up_axis></asset><library_geometries><geometry id='g'><mesh><source "
      "id='p'><float_array id='pa' count='9'>0 0 0 1 0 0 0 1 0</float_array><technique_common><accessor source='#pa' "
      "count='3' stride='3'><param name='X' type='float'/><param name='Y' type='float'/><param name='Z' type='float'/>"
      "</accessor></technique_common></source><vertices id='v'><input semantic='POSITION' source='#p'/></vertices>"
      "<triangles count='1'><input semantic='VERTEX' source='#v' offset='0'/><p>0 1 2</p></triangles></mesh></geometry>"
      "</library_geometries><library_visual_scenes><visual_scene id='s'><node id='n'><matrix>2 0 0 0 0 2 0 0 0 0 2 0 0 "
      "0 0 1</matrix><instance_geometry url='#g'/></node></visual_scene></library_visual_scenes><scene>"
      "<instance_visual_scene url='#s'/></scene></COLLADA>";
  writeFileAtomic(dir / "triangle.dae", std::string(1, '\0') + collada);
  // Regression (made here, not committed): a COLLADA scene whose only node holds no geometry.
  writeFileAtomic(dir / "regression-no-geometry.dae",
                  std::string(1, '\0') +
                      "<?xml version='1.0'?><COLLADA xmlns='http://www.collada.org/2005/11/COLLADASchema' version='1.4.1'>"
                  "<asset><unit name='meter' meter='1'/></asset><library_visual_scenes><visual_scene id='s'><node id='n'/>"
                  "</visual_scene></library_visual_scenes><scene><instance_visual_scene url='#s'/></scene></COLLADA>");
}

void worlds(const fs::path& dir) {
  writeFileAtomic(dir / "shapes.world",
                  "<?xml version='1.0'?>\n<sdf version='1.6'><world name='w'><scene><background>0.7 0.7 0.7 1</background>"
                  "</scene><model name='ground'><static>1</static><link name='l'><collision name='c'><geometry><plane>"
                  "<normal>0 0 1</normal><size>10 10</size></plane></geometry></collision><visual name='v'><geometry><plane>"
                  "<normal>0 0 1</normal><size>10 10</size></plane></geometry><material><diffuse>0.5 0.5 0.5 1</diffuse>"
                  "</material></visual></link></model><model name='stuff'><pose>1 0 0 0 0 0.5</pose><link name='l'>"
                  "<visual name='b'><geometry><box><size>0.2 0.3 0.4</size></box></geometry></visual><visual name='c'>"
                  "<pose>0 1 0 0 0 0</pose><geometry><cylinder><radius>0.1</radius><length>0.5</length></cylinder>"
                  "</geometry></visual><visual name='s'><geometry><sphere><radius>0.05</radius></sphere></geometry></visual>"
                  "</link><model name='inner'><link name='l'><visual name='e'><geometry><empty/></geometry></visual></link>"
                  "</model></model></world></sdf>\n");
  writeFileAtomic(dir / "includes.world",
                  "<sdf version='1.6'><world name='w'><include><uri>model://box</uri><name>b1</name><pose>0 0 1 0 0 0</pose>"
                  "</include><include><uri>model://plant</uri><static>true</static></include><state world_name='w'><model "
                  "name='b1'><pose>0 1 1 0 0 0</pose><scale>1 1 1</scale></model></state></world></sdf>");
  writeFileAtomic(dir / "model.sdf",
                  "<sdf version='1.6'><model name='plant'><link name='l'><visual name='v'><geometry><mesh><uri>"
                  "model://plant/leaf.obj</uri><scale>2 2 2</scale></mesh></geometry></visual></link></model></sdf>");
}

void modelConfigs(const fs::path& dir) {
  writeFileAtomic(dir / "model.config",
                  "<?xml version='1.0'?><model><name>m</name><version>1.0</version><sdf version='1.5'>model.sdf</sdf>"
                  "<sdf version='1.6'>model.sdf</sdf><author><name>fruitcover</name></author></model>");
}

void yamlScenes(const fs::path& dir) {
  writeFileAtomic(dir / "scene.yaml",
                  "name: tiny\nbase: static\nroom: {ceiling: 3}\nbackground: [0.7, 0.7, 0.7]\nplants:\n"
                  "  - {name: p1, pose: [0.5, 0, 0, 0, 0, 0], generate: {seed: 2, fruits: true}}\n"
                  "  - {name: p2, pose: [-0.5, 0, 0, 0, 0, 1], generate: {seed: 3, fruits: false}}\n"
                  "boxes:\n  - {name: table, pose: [0, 1, 0.4, 0, 0, 0], size: [1, 0.5, 0.8], color: [0.4, 0.3, 0.2]}\n");
}

void plantParams(const fs::path& dir) {
  writeFileAtomic(dir / "plant.yaml",
                  "height: [0.5, 0.6]\nstem_count: [2, 2]\nfork_height: [0.1, 0.12]\nleaf_length: [0.1, 0.12]\n"
                  "fruit_count: [2, 3]\nfruit_size: [0.05, 0.06]\nfruit_zone: [0.2, 0.45]\noccluded_fraction: 0.5\n"
                  "leaf_skip: 0.2\nstem_color: [0.4, 0.46, 0.16]\nfruit_color: [0.85, 0.26, 0.06]\ncolor_jitter: 0.03\n");
}

void configs(const fs::path& dir) {
  writeFileAtomic(dir / "trial.yaml", fruitcover::sim::trialConfigYaml(fruitcover::sim::TrialConfig{}, false));
  writeFileAtomic(dir / "sections.yaml",
                  "trial: {planner: global, seed: 3, budget: 30}\nmap: {roi_threshold: 0.5}\n"
                  "global_planner: {gain: single-ray, sampling_region: [-1, -1, 0, 1, 1, 1]}\n");
  writeFileAtomic(dir / "planner.yaml", "alpha: 0.3\nrays_x: 8\nrays_y: 6\nmax_rounds: 2\n");
  writeFileAtomic(dir / "map.yaml", "resolution: 0.02\nprob_hit: 0.75\nroi_hit: 1.0\n");
}

void experiments(const fs::path& dir) {
  writeFileAtomic(dir / "study.yaml",
                  "scenarios: [paper-1, paper-2]\nplanners:\n  - combined\n  - {name: short, planner: combined, options: "
                  "{m2s-step: 0.03, set: [map.roi_threshold=0.5]}}\ntrials: 3\nseed: 5\nbudget: 30\narm: ur5e\njobs: 2\n"
                  "out: results\n");
}

void views(const fs::path& dir) {
  writeFileAtomic(dir / "views.txt", "# eye, then target\n0.2 0.1 0.8 0.23 0.55 0.45\n\n-0.1 0 0.9 0 0.5 0.4\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_corpus OUT\n");
    return 2;
  }
  const fs::path out(argv[1]);
  const fs::path scratch = out / ".scratch";
  fs::create_directories(scratch);
  maps(out / "map_file");
  textures(out / "texture");
  meshes(out / "mesh", scratch);
  worlds(out / "sdf_world");
  modelConfigs(out / "model_config");
  yamlScenes(out / "yaml_scene");
  plantParams(out / "plant_params");
  configs(out / "config");
  experiments(out / "experiment_spec");
  views(out / "views");
  fs::remove_all(scratch);
  std::printf("seed corpus written to %s\n", out.c_str());
  return 0;
}
