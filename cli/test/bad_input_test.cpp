// Hostile and careless input, one case per defect of the reliability issue: each must exit 2 with a
// message that names the file (or option) and the field, never crash, never slip through. The
// table in docs/reliability.md lists the same cases.

#include "cli_support.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fruitcover::testing::CliTest;
using fruitcover::testing::fileBytes;
using fruitcover::testing::quoted;
using fruitcover::testing::Result;
using fruitcover::testing::run;

void write(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

class BadInput : public CliTest {
 protected:
  // Runs `args`, expects exit 2 and every one of `needles` in the output.
  void expectRefused(const std::string& args, const std::vector<std::string>& needles) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    for (const std::string& needle : needles) {
      EXPECT_NE(r.output.find(needle), std::string::npos) << args << "\nexpected: " << needle << "\ngot: " << r.output;
    }
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
  // A world with one model holding `geometry` as its visual.
  fs::path worldWith(const std::string& geometry, const std::string& pose = "0 0 0 0 0 0") {
    const fs::path path = dir_ / "w.world";
    write(path, "<sdf version='1.6'><world name='w'><model name='m'><pose>" + pose +
                    "</pose><link name='l'><visual name='v'><geometry>" + geometry +
                    "</geometry></visual></link></model></world></sdf>");
    return path;
  }
  std::string sceneInfo(const fs::path& world) { return "scene-info --world " + quoted(world) + " --model-path " + quoted(dir_); }
};

// --- crashes -------------------------------------------------------------------------------

TEST_F(BadInput, CorruptMapFilesGivePlanAClearError) {
  const std::string header = "# Octomap OcTree file\nid RoiOcTree\nsize 5000\nres 0.01\ndata\n";
  write(dir_ / "garbage.ot", header + std::string(40000, '\xff'));
  write(dir_ / "header-only.ot", header);
  ASSERT_EQ(run("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out x").status, 2);  // no views yet
  write(dir_ / "views.txt", "0.2 0.1 0.8 0.23 0.55 0.45\n");
  ASSERT_EQ(run("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " + quoted(dir_ / "good.ot")).status, 0);
  const std::string good = fileBytes(dir_ / "good.ot");
  write(dir_ / "cut.ot", good.substr(0, good.size() / 2));
  const std::string plan = "plan --scenario paper-1 --look-at '0.2 0.1 0.8 0.23 0.55 0.45' --map ";
  expectRefused(plan + quoted(dir_ / "garbage.ot"), {"garbage.ot", "claims 5000 nodes"});
  expectRefused(plan + quoted(dir_ / "header-only.ot"), {"header-only.ot", "claims 5000 nodes"});
  expectRefused(plan + quoted(dir_ / "cut.ot"), {"cut.ot", "nodes"});
  expectRefused(plan + quoted(dir_), {"is a folder, expected a map file"});
}

TEST_F(BadInput, SdfIncludeCyclesAndDeepChainsAreNamed) {
  const auto model = [&](const std::string& name, const std::string& includes) {
    write(dir_ / name / "model.sdf", "<sdf version='1.6'><model name='" + name + "'><include><uri>model://" + includes +
                                         "</uri></include></model></sdf>");
  };
  model("selfish", "selfish");
  model("ping", "pong");
  model("pong", "ping");
  for (int i = 0; i < 3000; ++i) model("chain" + std::to_string(i), "chain" + std::to_string(i + 1));
  const auto world = [&](const std::string& name) {
    const fs::path path = dir_ / (name + ".world");
    write(path, "<sdf version='1.6'><world name='w'><include><uri>model://" + name + "</uri></include></world></sdf>");
    return path;
  };
  expectRefused(sceneInfo(world("selfish")), {"include cycle", "selfish/model.sdf → ", "selfish/model.sdf"});
  expectRefused(sceneInfo(world("ping")), {"include cycle", "ping/model.sdf", "pong/model.sdf"});
  expectRefused(sceneInfo(world("chain0")), {"includes nested deeper than 32", "chain0/model.sdf"});
}

// --- textures -----------------------------------------------------------------------------

// An uncompressed 24-bit TGA of w × h texels, all red.
std::string tga(int w, int h, bool with_pixels = true) {
  std::string bytes(18, '\0');
  bytes[2] = 2;  // uncompressed true colour
  bytes[12] = static_cast<char>(w & 0xff);
  bytes[13] = static_cast<char>(w >> 8);
  bytes[14] = static_cast<char>(h & 0xff);
  bytes[15] = static_cast<char>(h >> 8);
  bytes[16] = 24;
  if (with_pixels) {
    for (int i = 0; i < w * h; ++i) bytes += std::string("\x10\x10\xe0", 3);
  }
  return bytes;
}

TEST_F(BadInput, TruncatedAndHugeTexturesAreRefused) {
  const auto textured = [&](const std::string& texture_bytes) {
    write(dir_ / "tex.tga", texture_bytes);
    write(dir_ / "m.mtl", "newmtl red\nKd 1 1 1\nmap_Kd tex.tga\n");
    write(dir_ / "plant.obj", "mtllib m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    return sceneInfo(worldWith("<mesh><uri>plant.obj</uri></mesh>"));
  };
  ASSERT_EQ(run(textured(tga(64, 64))).status, 0) << run(textured(tga(64, 64))).output;
  const std::string whole = tga(64, 64);
  expectRefused(textured(whole.substr(0, whole.size() / 2)), {"tex.tga", "truncated texture"});
  std::string huge = tga(16000, 16000, false);
  huge += std::string(100, '\x20');  // 118 bytes that claim 768 MB of texels
  expectRefused(textured(huge), {"tex.tga", "16000×16000", "outside the limits"});
}

// --- geometry -----------------------------------------------------------------------------

std::string collada(const std::string& unit, bool with_triangle) {
  const std::string positions = with_triangle ? "0 0 0 0.1 0 0 0 0.1 0" : "";
  return "<?xml version='1.0'?><COLLADA xmlns='http://www.collada.org/2005/11/COLLADASchema' version='1.4.1'><asset>"
         "<unit name='meter' meter='" + unit + "'/><up_axis>Z_UP</up_axis></asset><library_geometries><geometry id='g'>"
         "<mesh><source id='p'><float_array id='pa' count='" + std::to_string(with_triangle ? 9 : 0) + "'>" + positions +
         "</float_array><technique_common><accessor source='#pa' count='" + std::to_string(with_triangle ? 3 : 0) +
         "' stride='3'><param name='X' type='float'/><param name='Y' type='float'/><param name='Z' type='float'/>"
         "</accessor></technique_common></source><vertices id='v'><input semantic='POSITION' source='#p'/></vertices>"
         "<triangles count='" + std::to_string(with_triangle ? 1 : 0) + "'><input semantic='VERTEX' source='#v' offset='0'/><p>" +
         (with_triangle ? "0 1 2" : "") + "</p></triangles></mesh></geometry></library_geometries><library_visual_scenes>"
         "<visual_scene id='s'><node id='n'><instance_geometry url='#g'/></node></visual_scene></library_visual_scenes>"
         "<scene><instance_visual_scene url='#s'/></scene></COLLADA>";
}

TEST_F(BadInput, DegenerateOrAbsurdGeometryIsRefused) {
  write(dir_ / "empty.dae", collada("1", false));
  expectRefused(sceneInfo(worldWith("<mesh><uri>empty.dae</uri></mesh>")), {"empty.dae", "no triangles"});
  write(dir_ / "tri.dae", collada("1", true));
  ASSERT_EQ(run(sceneInfo(worldWith("<mesh><uri>tri.dae</uri></mesh>"))).status, 0);
  for (const char* scale : {"0 0 0", "1e30 1 1", "-1 1 1"}) {
    expectRefused(sceneInfo(worldWith(std::string("<mesh><uri>tri.dae</uri><scale>") + scale + "</scale></mesh>")),
                  {"w.world", "<scale>", "scale factors must be in (0, 1000]"});
  }
  write(dir_ / "unit0.dae", collada("0", true));
  expectRefused(sceneInfo(worldWith("<mesh><uri>unit0.dae</uri></mesh>")), {"unit0.dae"});
  write(dir_ / "unit-huge.dae", collada("1e30", true));
  expectRefused(sceneInfo(worldWith("<mesh><uri>unit-huge.dae</uri></mesh>")), {"model 'm'", "beyond the world"});
  expectRefused(sceneInfo(worldWith("<box><size>1 1 1</size></box>", "1e308 0 0 0 0 0")),
                {"w.world", "<pose>", "outside the world"});
  expectRefused(sceneInfo(worldWith("<plane><normal>0 0 1</normal><size>-5 5</size></plane>")),
                {"w.world", "<size>", "plane sizes must be in (0, 100000]"});
  expectRefused(sceneInfo(worldWith("")), {"w.world", "<geometry>", "expected a shape inside"});
  expectRefused(sceneInfo(worldWith("<sphere><radius>1e300</radius></sphere>")), {"w.world", "<radius>", "(0, 10000]"});
  expectRefused(sceneInfo(worldWith("<box><size>1e300 1 1</size></box>")), {"w.world", "box sizes must be in (0, 10000]"});
  write(dir_ / "nan.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\n"
                          "endfacet\nendsolid t\n");
  expectRefused(sceneInfo(worldWith("<mesh><uri>nan.stl</uri></mesh>")), {"nan.stl", "non-finite coordinate"});
}

// Issue 35, items 10 and 12: a Collada unit of -1 mirrored the mesh and "abc" was taken as 1; SDF
// colours outside [0, 1] were clamped without a word; a second shape in one <geometry> was
// dropped; a zero-size plane passed the SDF and failed later, naming the wrong file.
// Issue 35, item 12: row-N for 243 ≤ N ≤ 1000 (documented) failed on a plant seed that cannot
// hold 7 fruits, with a plant generator message the user never asked about; a bag that is not
// one exited 1 as an internal error; text that is not UTF-8 exited 1 when the outputs were written.
TEST_F(BadInput, MessagesAndExitCodesNameTheRealProblem) {
  const Result row = run("scene-info --scenario row-300");
  EXPECT_EQ(row.status, 0) << row.output;
  EXPECT_NE(row.output.find("2100"), std::string::npos) << "7 fruits on each of 300 plants:\n" << row.output;
  write(dir_ / "random.bag", std::string(3000, 'x'));
  write(dir_ / "empty.bag", "");
  // (The sanitizer build has no ROS: there every --bag is refused as such, also exit 2.)
  const bool with_ros = run("map --bag " + quoted(dir_ / "empty.bag") + " --out " + quoted(dir_ / "m.ot"))
                            .output.find("built without ROS 1") == std::string::npos;
  for (const char* bag : {"random.bag", "empty.bag"}) {
    expectRefused("map --bag " + quoted(dir_ / bag) + " --out " + quoted(dir_ / "m.ot"),
                  with_ros ? std::vector<std::string>{bag, "rosbag"} : std::vector<std::string>{"built without ROS 1"});
  }
  expectRefused("run --check --scenario paper-1 --name \"$(printf 'a\\377')\"", {"scene.name", "UTF-8"});
}

TEST_F(BadInput, SilentlyAcceptedGeometryAndColoursAreRefused) {
  for (const char* unit : {"-1", "abc", "nan", ""}) {
    write(dir_ / "unit.dae", collada(unit, true));
    expectRefused(sceneInfo(worldWith("<mesh><uri>unit.dae</uri></mesh>")), {"unit.dae", "<unit>", "meter"});
  }
  const auto withMaterial = [&](const std::string& material) {
    const fs::path path = dir_ / "c.world";
    write(path, "<sdf version='1.6'><world name='w'><model name='m'><link name='l'><visual name='v'><geometry><box><size>1 1 "
                "1</size></box></geometry><material>" + material + "</material></visual></link></model></world></sdf>");
    return path;
  };
  expectRefused(sceneInfo(withMaterial("<diffuse>1.5 0 0 1</diffuse>")), {"c.world", "<diffuse>", "[0, 1]"});
  expectRefused(sceneInfo(withMaterial("<diffuse>nan 0 0 1</diffuse>")), {"c.world", "<diffuse>", "finite numbers"});
  EXPECT_EQ(run(sceneInfo(withMaterial("<diffuse>0.5 0.2 0.1 1</diffuse>"))).status, 0);
  expectRefused(sceneInfo(worldWith("<box><size>1 1 1</size></box><sphere><radius>1</radius></sphere>")),
                {"w.world", "<sphere>", "a second shape"});
  expectRefused(sceneInfo(worldWith("<plane><normal>0 0 1</normal><size>0 0</size></plane>")),
                {"w.world", "<size>", "plane sizes must be in (0, 100000]"});
}

// --- options ------------------------------------------------------------------------------

TEST_F(BadInput, NanAndOutOfRangeOptionsAreRefused) {
  const std::string out = " --out " + quoted(dir_ / "o");
  for (const char* option : {"--budget nan", "--budget inf", "--m2s-threshold nan", "--m2s-step nan"}) {
    expectRefused(std::string("run ") + option + out, {std::string(option).substr(0, std::string(option).find(' ')), "finite"});
  }
  expectRefused("render --scenario paper-1 --look-at '0 0 1 1 0 1' --depth-noise nan" + out, {"--depth-noise", "finite"});
  expectRefused("report " + quoted(dir_) + " --grid nan", {"--grid", "finite"});
  expectRefused("report " + quoted(dir_) + " --alpha nan", {"--alpha", "finite"});
  for (const char* seed : {"-1", "18446744073709551616", "4611686018427387905", "1.5"}) {
    expectRefused(std::string("run --seed ") + seed + out, {"--seed", "expected a whole number in [0, 4611686018427387904]"});
    expectRefused(std::string("experiment --scenarios paper-1 --planners global --seed ") + seed + out, {"--seed"});
  }
  // The same limit in YAML.
  write(dir_ / "study.yaml", "scenarios: [paper-1]\nplanners: [global]\nseed: 4611686018427387905\n");
  expectRefused("experiment " + quoted(dir_ / "study.yaml") + out, {"study.yaml", "seed"});
  write(dir_ / "trial.yaml", "trial: {seed: 4611686018427387905}\n");
  expectRefused("run --check --config " + quoted(dir_ / "trial.yaml"), {"trial.yaml", "trial.seed"});
  // A pose of 1e308 is bad input (2), not "no motion" (3).
  expectRefused("plan --scenario paper-1 --look-at '1e308 0 1 0 0 1'", {"--look-at", "outside the world"});
}

// --- YAML ---------------------------------------------------------------------------------

TEST_F(BadInput, YamlDuplicatesColoursAndCountsAreRefused) {
  write(dir_ / "dup.yaml", "trial:\n  seed: 1\n  seed: 2\n");
  expectRefused("run --check --config " + quoted(dir_ / "dup.yaml"), {"dup.yaml", "line 3", "trial.seed", "given twice"});
  write(dir_ / "twins.yaml", "plants:\n  - {name: a, generate: {seed: 1}}\n  - {name: a, generate: {seed: 2}}\n");
  expectRefused("scene-info --world " + quoted(dir_ / "twins.yaml"), {"twins.yaml", "model 'a' is defined twice"});
  write(dir_ / "colour.yaml", "boxes:\n  - {size: [1, 1, 1], color: [2, 0, 0]}\n");
  expectRefused("scene-info --world " + quoted(dir_ / "colour.yaml"), {"colour.yaml", "boxes[0].color", "[0, 1]"});
  write(dir_ / "many.yaml", "fruit_count: [20, 20]\n");
  expectRefused("generate-plant --params " + quoted(dir_ / "many.yaml") + " --out " + quoted(dir_ / "p.obj"),
                {"many.yaml", "fruit_count", "only", "fit"});
  write(dir_ / "half.yaml", "fruit_count: [6.5, 7]\n");
  expectRefused("generate-plant --params " + quoted(dir_ / "half.yaml") + " --out " + quoted(dir_ / "p.obj"),
                {"half.yaml", "fruit_count", "whole numbers"});
  write(dir_ / "rays.yaml", "rays_x: 4096\nrays_y: 4096\n");
  expectRefused("run --check --planner-config " + quoted(dir_ / "rays.yaml"), {"rays.yaml", "rays_x × rays_y", "4096"});
  write(dir_ / "distances.yaml", "min_distance: 0.6\n");
  expectRefused("run --check --planner-config " + quoted(dir_ / "distances.yaml"), {"distances.yaml", "min_distance"});
  write(dir_ / "map.yaml", "clamp_min: 0.6\n");
  expectRefused("run --check --map-config " + quoted(dir_ / "map.yaml"), {"map.yaml", "clamp_min"});
}

// Issue 35, item 1: a recursive alias crashed every YAML reader (SIGSEGV) and an alias bomb ran
// for minutes; both are refused with the file named, in every kind of YAML input.
TEST_F(BadInput, RecursiveAliasesAndAliasBombsAreRefusedEverywhere) {
  write(dir_ / "a.yaml", "a: &x [*x]\n");
  const std::string a = quoted(dir_ / "a.yaml");
  expectRefused("run --check --config " + a, {"a.yaml", "nested deeper than"});
  expectRefused("run --check --planner-config " + a, {"a.yaml", "nested deeper than"});
  expectRefused("run --check --map-config " + a, {"a.yaml", "nested deeper than"});
  expectRefused("scene-info --world " + a, {"a.yaml", "nested deeper than"});
  expectRefused("generate-plant --params " + a + " --out " + quoted(dir_ / "p.obj"), {"a.yaml", "nested deeper than"});
  expectRefused("experiment " + a + " --out " + quoted(dir_ / "e"), {"a.yaml", "nested deeper than"});
  expectRefused("run --check --set 'trial.budget=&x [*x]'", {"--set", "nested deeper than"});
  std::string laughs = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char level = 'b'; level <= 'j'; ++level) {
    laughs += std::string(1, level) + ": &" + level + " [";
    for (int i = 0; i < 10; ++i) laughs += std::string(i ? ", *" : "*") + static_cast<char>(level - 1);
    laughs += "]\n";
  }
  write(dir_ / "laughs.yaml", laughs);
  const auto start = std::chrono::steady_clock::now();
  expectRefused("run --check --config " + quoted(dir_ / "laughs.yaml"), {"laughs.yaml", "expands to more than"});
  expectRefused("scene-info --world " + quoted(dir_ / "laughs.yaml"), {"laughs.yaml", "expands to more than"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  write(dir_ / "two.yaml", "trial: {budget: 30}\n---\ntrial: {budget: 40}\n");
  expectRefused("run --check --config " + quoted(dir_ / "two.yaml"), {"two.yaml", "line 2", "a second YAML document"});
}

// Issue 35, item 9: `--check` passed configurations the run then refused, a budget per metre made
// a budget outside trial.budget's range (or a tiny one was raised to 0.1 s without a word), and a
// rail 1e9 m from the plants made a trial of 0 motions. --check runs every check the run does.
TEST_F(BadInput, CheckRunsEveryCheckTheRunDoes) {
  expectRefused("run --check --scenario paper-1 --budget-per-metre 0.01", {"trial.budget_per_metre", "outside trial.budget's range"});
  expectRefused("run --check --scenario row-40 --budget-per-metre 100000",
                {"trial.budget_per_metre", "100000 s/m", "outside trial.budget's range [0.1, 1000000]"});
  for (const std::string check : {"--check ", ""}) {
    expectRefused("run " + check + "--scenario paper-1 --base rail --set 'robot.rail_start=[0, 0, -5]' --set robot.rail_length=2 "
                      "--out " + quoted(dir_ / "t"),
                  {"robot.rail_start"});
    expectRefused("run " + check + "--scenario paper-1 --base rail --set 'robot.rail_start=[1e9, 0, 0.4]' --set robot.rail_length=2 "
                      "--out " + quoted(dir_ / "t"),
                  {"robot.rail_start", "from the plants"});
  }
  EXPECT_EQ(run("run --check --scenario paper-1 --budget-per-metre 10").status, 0);
}

// --- outputs ------------------------------------------------------------------------------

// Issue 35, item 3: an output naming a device, FIFO or socket was replaced by a regular file
// (`mknod n c 1 7; fruitcover map ... --out n` left an 11 MB file; as root /dev/null itself).
// Refused before any work, for every output option; the node stays what it was.
TEST_F(BadInput, OutputsThatAreDevicesOrFifosAreRefusedBeforeTheWork) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path device = dir_ / "device";
  ASSERT_EQ(::mknod(device.c_str(), S_IFCHR | 0644, makedev(1, 7)), 0) << "the tests run as root (CI does)";
  write(dir_ / "views.txt", "0.5 -0.6 0.6 0.5 0.0 0.5\n");
  for (const fs::path& node : {fifo, device}) {
    const std::string n = quoted(node);
    const std::string kind = node == fifo ? "a FIFO" : "a device";
    expectRefused("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " + n, {node.string(), kind});
    expectRefused("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " + quoted(dir_ / "m.ot") +
                      " --ply " + n,
                  {node.string(), kind});
    expectRefused("plan --scenario paper-1 --look-at '0.5 -0.6 0.6 0.5 0.0 0.5' --json --trajectory " + n, {node.string(), kind});
    expectRefused("generate-plant --out " + quoted(dir_ / "x.xyz"), {"unsupported export format"});
    EXPECT_FALSE(fs::is_regular_file(node));
  }
  // Mesh outputs: the node under the mesh's own name, and an OBJ's .mtl beside it.
  ASSERT_EQ(::mkfifo((dir_ / "plant.obj").c_str(), 0644), 0);
  expectRefused("generate-plant --out " + quoted(dir_ / "plant.obj"), {"plant.obj", "a FIFO"});
  expectRefused("export-scene --scenario paper-1 --out " + quoted(dir_ / "plant.obj"), {"plant.obj", "a FIFO"});
  ASSERT_EQ(::mknod((dir_ / "scene.mtl").c_str(), S_IFCHR | 0644, makedev(1, 7)), 0);
  expectRefused("export-scene --scenario paper-1 --out " + quoted(dir_ / "scene.obj"), {"scene.mtl", "a device"});
  EXPECT_FALSE(fs::exists(dir_ / "scene.obj"));
  // The viewer's page and folders named as files.
  ASSERT_EQ(run("run --scenario paper-1 --budget 3 --out " + quoted(dir_ / "trial")).status, 0);
  expectRefused("view " + quoted(dir_ / "trial") + " --out " + quoted(fifo), {fifo.string(), "a FIFO"});
  expectRefused("run --scenario paper-1 --budget 3 --out " + quoted(fifo), {fifo.string(), "not a folder"});
  EXPECT_FALSE(fs::is_regular_file(fifo));
  EXPECT_FALSE(fs::is_regular_file(device));
}

// Issue 35, item 4: on a full disk the mesh exports reported success with a cut file, and a report
// rerun cut the previous report's figures. A file-size limit (ulimit -f, SIGXFSZ ignored, so a
// write past it fails with EFBIG as on a full disk) stands in for the full disk.
TEST_F(BadInput, AFullDiskIsAnErrorAndLeavesThePreviousOutputsWhole) {
  const std::string full_disk = "trap '' XFSZ; ulimit -f 200; ";  // 200 KiB
  for (const char* name : {"plant.obj", "plant.ply", "plant.glb"}) {
    const Result r = run("generate-plant --out " + quoted(dir_ / name), full_disk);
    EXPECT_EQ(r.status, 2) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / name)) << name << ": no cut file";
  }
  // A report, then its rerun on the full disk: refused, the first report whole.
  ASSERT_EQ(run("experiment --scenarios paper-1 --planners global --trials 1 --budget 3 --out " + quoted(dir_ / "e")).status, 0);
  ASSERT_EQ(run("report " + quoted(dir_ / "e")).status, 0);
  std::map<std::string, std::string> before;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "e" / "report")) {
    if (entry.is_regular_file()) before[entry.path().lexically_relative(dir_ / "e").string()] = fileBytes(entry.path());
  }
  ASSERT_GT(before.size(), 5U);
  const Result again = run("report " + quoted(dir_ / "e"), "trap '' XFSZ; ulimit -f 20; ");
  EXPECT_EQ(again.status, 2) << again.output;
  std::map<std::string, std::string> after;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "e" / "report")) {
    if (entry.is_regular_file()) after[entry.path().lexically_relative(dir_ / "e").string()] = fileBytes(entry.path());
  }
  EXPECT_EQ(after, before) << "the previous report must stay whole";
  for (const auto& entry : fs::directory_iterator(dir_ / "e")) {
    EXPECT_EQ(entry.path().filename().string().find(".report.staging"), std::string::npos) << "no staging folder left";
  }
}

// Issue 35, item 5: a trial whose map.ot was cut (`head -c 1000`) counted as complete on resume,
// and `view` then failed. summary.json lists every output with its size; a rerun redoes the trial.
TEST_F(BadInput, ACutOutputMakesATrialIncomplete) {
  const std::string experiment = "experiment --scenarios paper-1 --planners global --trials 1 --budget 3 --out " + quoted(dir_ / "e");
  ASSERT_EQ(run(experiment).status, 0);
  const fs::path map = dir_ / "e" / "trials" / "paper-1" / "global" / "seed-0001" / "map.ot";
  const std::string whole = fileBytes(map);
  write(map, whole.substr(0, 1000));
  const Result rerun = run(experiment);
  EXPECT_EQ(rerun.status, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("0 complete before, 1 run now"), std::string::npos) << rerun.output;
  EXPECT_EQ(fileBytes(map), whole) << "the trial ran again, the same (seeded)";
  write(map, whole.substr(0, 1000));
  const Result report = run("report " + quoted(dir_ / "e"));
  EXPECT_NE(report.output.find("map.ot has 1000 bytes"), std::string::npos) << report.output;
}

// --- experiments --------------------------------------------------------------------------

TEST_F(BadInput, ExperimentsCheckScenesAndVariantsBeforeTheFirstTrial) {
  write(dir_ / "variant.yaml", "scenarios: [paper-1]\nplanners: [global, {name: huge-step, planner: combined, options: "
                               "{m2s-step: 5}}]\ntrials: 3\nbudget: 4\n");
  const auto start = std::chrono::steady_clock::now();
  expectRefused("experiment " + quoted(dir_ / "variant.yaml") + " --out " + quoted(dir_ / "e1"),
                {"cannot run", "paper-1 / huge-step", "--m2s-step"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  EXPECT_FALSE(fs::exists(dir_ / "e1" / "trials")) << "no trial ran";
  // Issue 35, item 12: the refused experiment left its experiment.yaml, and the corrected one was
  // then refused as "a different experiment". Now the folder takes the corrected one.
  write(dir_ / "variant.yaml", "scenarios: [paper-1]\nplanners: [global]\ntrials: 1\nbudget: 3\n");
  const Result corrected = run("experiment " + quoted(dir_ / "variant.yaml") + " --out " + quoted(dir_ / "e1"));
  EXPECT_EQ(corrected.status, 0) << corrected.output;
  write(dir_ / "broken.world", "<sdf version='1.6'><world name='w'><model name='m'>");
  expectRefused("experiment --scenarios " + quoted(dir_ / "broken.world") + " --planners global --trials 2 --budget 4 --out " +
                    quoted(dir_ / "e2"),
                {"cannot run", "broken / global", "broken.world", "malformed XML"});
}

TEST_F(BadInput, ReportRefusesTrialsOfDifferentBudgetsUnderOneLabel) {
  ASSERT_EQ(run("run --planner global --budget 3 --out " + quoted(dir_ / "r" / "a")).status, 0);
  ASSERT_EQ(run("run --planner global --budget 4 --seed 2 --out " + quoted(dir_ / "r" / "b")).status, 0);
  expectRefused("report " + quoted(dir_ / "r"), {"paper-1 / global", "different budgets"});
}

// --- outputs and concurrency ----------------------------------------------------------------

TEST_F(BadInput, OutputsAreCheckedBeforeTheWork) {
  write(dir_ / "file", "x");
  const auto start = std::chrono::steady_clock::now();
  expectRefused("run --budget 120 --out " + quoted(dir_ / "file"), {"file", "not a folder"});
  expectRefused("run --budget 120 --out " + quoted(dir_ / "file" / "sub"), {"file/sub", "cannot create"});
  write(dir_ / "views.txt", "0.2 0.1 0.8 0.23 0.55 0.45\n");
  expectRefused("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " + quoted(dir_ / "file" / "m.ot"),
                {"file"});
  expectRefused("report " + quoted(dir_) + " --out " + quoted(dir_ / "file" / "rep"), {"file"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 15.0)
      << "the errors come before any trial runs";
}

TEST_F(BadInput, AKilledRunLeavesTheOldOutputWholeAndNoTemporaries) {
  const fs::path out = dir_ / "trial";
  ASSERT_EQ(run("run --planner global --budget 4 --seed 1 --out " + quoted(out)).status, 0);
  const std::string metrics = fileBytes(out / "metrics.csv");
  const std::string summary = fileBytes(out / "summary.json");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(FRUITCOVER_EXE, FRUITCOVER_EXE, "-q", "run", "--planner", "global", "--budget", "60", "--seed", "2", "--out",
            out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(fileBytes(out / "metrics.csv"), metrics) << "the old trial is untouched";
  EXPECT_EQ(fileBytes(out / "summary.json"), summary);
  // The next run into the folder removes what the killed one left and replaces the trial whole.
  ASSERT_EQ(run("run --planner global --budget 4 --seed 3 --out " + quoted(out)).status, 0);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".staging"), std::string::npos) << entry.path();
  }
  EXPECT_NE(fileBytes(out / "summary.json").find("\"seed\": 3"), std::string::npos);
}

// A corrupt cell in a trial's CSVs is named by file, line and column: `view` refuses the folder
// (exit 2) and `report` leaves the trial out saying why (issue 35, item 11).
TEST_F(BadInput, CorruptTrialCsvsAreNamedByFileLineAndColumn) {
  const fs::path trial = dir_ / "study" / "t";
  ASSERT_EQ(run("run --planner global --budget 4 --seed 1 --no-viewer --out " + quoted(trial)).status, 0);
  const std::string metrics = fileBytes(trial / "metrics.csv");
  const std::size_t second_row = metrics.find('\n', metrics.find('\n') + 1) + 1;
  std::string corrupt = metrics;
  const std::size_t cell = corrupt.find(',', corrupt.find(',', second_row) + 1) + 1;  // its motion_duration_s
  corrupt.replace(cell, corrupt.find(',', cell) - cell, "nan");
  write(trial / "metrics.csv", corrupt);
  expectRefused("view " + quoted(trial) + " --out " + quoted(dir_ / "v.html"),
                {"metrics.csv: line 3: column 'motion_duration_s': expected a finite number, got 'nan'"});
  const Result report = run("report " + quoted(dir_ / "study"));
  EXPECT_EQ(report.status, 2) << report.output;  // no complete trial is left
  EXPECT_NE(report.output.find("incomplete trial, left out (" + (trial / "metrics.csv").string() + ": line 3"), std::string::npos)
      << report.output;
  write(trial / "metrics.csv", metrics.substr(0, metrics.size() - 20));  // a cut last row
  expectRefused("view " + quoted(trial) + " --out " + quoted(dir_ / "v.html"), {"metrics.csv: line", "cells, the header has"});
}

// Issue 35, item 8: an sbatch option with a newline is refused before anything is written.
TEST_F(BadInput, SbatchOptionsWithANewlineAreRefused) {
  const fs::path out = dir_ / "slurm-study";
  expectRefused("experiment --scenarios paper-1 --planners global --trials 2 --budget 3 --slurm --print-script "
                "--sbatch-arg \"$(printf '%s\\n%s' --time=1 'rm -rf x')\" --out " + quoted(out),
                {"--sbatch-arg", "control characters"});
  EXPECT_FALSE(fs::exists(out)) << "nothing is written";
}

TEST_F(BadInput, ExperimentsIntoOneFolderDoNotMix) {
  const std::string study = "experiment --scenarios paper-1 --planners global --trials 2 --budget 3 --out " + quoted(dir_ / "e");
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = std::string(FRUITCOVER_EXE) + " -q " + study + " --shard 1/1 > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  expectRefused(study + " --shard 1/2", {"would overlap"});
  expectRefused("experiment --scenarios paper-1 --planners combined --trials 2 --budget 3 --out " + quoted(dir_ / "e"),
                {"different experiment"});
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // An altered trial folder is not complete: the rerun redoes exactly that trial.
  const fs::path seed1 = dir_ / "e" / "trials" / "paper-1" / "global" / "seed-0001";
  const fs::path seed2 = dir_ / "e" / "trials" / "paper-1" / "global" / "seed-0002";
  write(seed1 / "metrics.csv", fileBytes(seed2 / "metrics.csv"));
  const Result rerun = run(study);
  EXPECT_EQ(rerun.status, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("1 complete before, 1 run now"), std::string::npos) << rerun.output;
}

// The row planner's values (issue 36): a stretch length ≤ 0, and the planner on a base without a rail.
TEST_F(BadInput, RowPlannerValuesAreChecked) {
  expectRefused("run --check --scenario row-12 --planner row --base static",
                {"robot.base", "the row planner plans along a rail", "got 'static'"});
  expectRefused("run --check --scenario row-12 --planner row --set row.stretch_length=0", {"row.stretch_length"});
  expectRefused("run --check --scenario row-12 --planner row --set row.stretch_length=-1", {"row.stretch_length"});
  const Result ok = run("run --check --scenario row-12 --planner row --base rail");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// VMP's values (issue 36): view distances that do not fit together, target shares over 1, the
// planner on a base without a rail.
TEST_F(BadInput, VmpValuesAreChecked) {
  expectRefused("run --check --scenario row-12 --planner vmp --set vmp.min_view_distance=0.8",
                {"vmp", "min_view_distance", "max_view_distance"});
  expectRefused("run --check --scenario row-12 --planner vmp --set vmp.roi_share=0.9", {"roi_share + occupied_share"});
  expectRefused("run --check --scenario row-12 --planner vmp --set vmp.segment_length=0", {"vmp.segment_length"});
  expectRefused("run --check --scenario row-12 --planner vmp --base gantry", {"robot.base", "the vmp planner plans along a rail"});
  const Result ok = run("run --check --scenario row-12 --planner vmp");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// Both aisles (issue 36): a transfer time < 0, two aisles on a base without a rail, a far rail far
// from the plants.
TEST_F(BadInput, BothAislesValuesAreChecked) {
  expectRefused("run --check --scenario row-12-both --set robot.transfer_time=-1", {"robot.transfer_time"});
  expectRefused("run --check --scenario row-12 --base gantry --set robot.aisles=2",
                {"robot.aisles", "two aisles need a rail", "got 'gantry'"});
  expectRefused("run --check --scenario row-12 --set robot.aisles=3", {"robot.aisles"});
  expectRefused("run --check --scenario row-12-both --set 'robot.far_rail_start=[0, 1e6, 0]'",
                {"robot.far_rail_start", "from the plants"});
  const Result ok = run("run --check --scenario row-12-both --planner row --set robot.transfer_time=0");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

// --- messages -----------------------------------------------------------------------------

TEST_F(BadInput, MessagesNameTheRealCause) {
  expectRefused("scene-info --world " + quoted(dir_), {"is a folder, expected a SDF file"});
  expectRefused("scene-info --world /dev/null", {"/dev/null", "not a regular file"});
  expectRefused("run --check --config " + quoted(dir_), {quoted(dir_).substr(1, 10)});
  expectRefused("frobnicate", {"unknown command 'frobnicate'"});
  write(dir_ / "p.yaml", "alpha: -1\n");
  expectRefused("run --check --planner-config " + quoted(dir_ / "p.yaml"), {"p.yaml", "alpha"});
  const Result ok = run("run --check");
  EXPECT_EQ(ok.output.find("Success"), std::string::npos);
}

}  // namespace
