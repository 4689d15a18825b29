// End-to-end tests of the fruitcover executable: exit codes, outputs and error messages.

#include "cli_support.hpp"
#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/testsupport/shared_data.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <csignal>
#include <thread>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using fruitcover::testing::gazeboDir;
using fruitcover::testing::modelsDir;
using fruitcover::testing::worldFile;
using fruitcover::testing::CliTest;
using fruitcover::testing::Result;
using fruitcover::testing::quoted;
using fruitcover::testing::run;

TEST_F(CliTest, HelpOnEveryCommand) {
  for (const char* sub : {"", "scene-info", "render", "export-scene", "generate-plant", "map", "plan", "run", "experiment",
                          "report", "config"}) {
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub << "\n" << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
  }
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("no-such-command").status, 2);
}

nlohmann::json sceneInfo(const std::string& args) {
  const Result r = run("scene-info --json " + args);
  EXPECT_EQ(r.status, 0) << r.output;
  return nlohmann::json::parse(r.output.substr(r.output.find('{')));
}

TEST_F(CliTest, SceneInfoWorld14MatchesGroundTruthFile) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  const nlohmann::json info = sceneInfo("--world " + quoted(worldFile("world14")) + " --model-path " + quoted(modelsDir()));
  ASSERT_EQ(info["plants"].size(), 4U);
  ASSERT_EQ(info["fruits"].size(), 14U);
  EXPECT_GT(info["triangles"].get<int>(), 100000);
  // Every fruit box equals a ground-truth box shifted by its plant's position, within 5 mm per bound.
  const YAML::Node reference = YAML::LoadFile((gazeboDir() / "ground_truth/VG07_6_rois.yaml").string());
  std::map<std::string, std::array<double, 3>> plant_position;
  for (const auto& plant : info["plants"]) {
    plant_position[plant["name"]] = {plant["pose"][0], plant["pose"][1], plant["pose"][2]};
  }
  for (const auto& fruit : info["fruits"]) {
    const auto offset = plant_position.at(fruit["plant"]);
    double best = 1e9;
    for (const auto& box : reference) {
      double error = 0.0;
      for (int a = 0; a < 3; ++a) {
        error = std::max(error, std::abs(fruit["min"][a].get<double>() - box["min"][a].as<double>() - offset[static_cast<std::size_t>(a)]));
        error = std::max(error, std::abs(fruit["max"][a].get<double>() - box["max"][a].as<double>() - offset[static_cast<std::size_t>(a)]));
      }
      best = std::min(best, error);
    }
    EXPECT_LE(best, 0.005) << "fruit " << fruit["id"];
  }
}

TEST_F(CliTest, SceneInfoFindsModelsThroughEnvironment) {
  FRUITCOVER_REQUIRE_SHARED_DATA();
  unsetenv("GAZEBO_MODEL_PATH");
  const Result r = run("scene-info --json --world " + quoted(worldFile("world19")));
  EXPECT_EQ(r.status, 2) << "without a model path the plant meshes cannot resolve";
  setenv("GAZEBO_MODEL_PATH", modelsDir().c_str(), 1);
  const nlohmann::json info = sceneInfo("--world " + quoted(worldFile("world19")));
  unsetenv("GAZEBO_MODEL_PATH");
  EXPECT_EQ(info["plants"].size(), 4U);
  EXPECT_EQ(info["fruits"].size(), 28U);
}

TEST_F(CliTest, SceneInfoBuiltInScenarios) {
  EXPECT_EQ(sceneInfo("--scenario paper-1")["fruits"].size(), 14U);
  EXPECT_EQ(sceneInfo("--scenario paper-3")["plants"].size(), 12U);
}

TEST_F(CliTest, RenderWritesImagesAndArray) {
  const Result r = run("render --scenario paper-1 --look-at '0.2 0.05 0.6 0.2 0.55 0.4' --array --out " + quoted(dir_));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* name : {"color.png", "depth.png", "labels.png", "camera.json", "array_0.png", "array_4.png", "array_8.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  }
  std::ifstream depth(dir_ / "depth.png", std::ios::binary);
  std::string header(33, '\0');
  depth.read(header.data(), 33);
  EXPECT_EQ(header.substr(1, 3), "PNG");
  EXPECT_EQ(static_cast<int>(header[24]), 16) << "depth.png must be 16-bit";
  const nlohmann::json meta = nlohmann::json::parse(std::ifstream(dir_ / "camera.json"));
  EXPECT_EQ(meta["array"].size(), 9U);
}

TEST_F(CliTest, ExportSceneAndGeneratePlant) {
  Result r = run("export-scene --scenario paper-2 --plants-only --out " + quoted(dir_ / "scene.gltf"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "scene.gltf"));
  r = run("generate-plant --seed 5 --out " + quoted(dir_ / "plant.obj"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "plant.obj"));
  EXPECT_TRUE(fs::exists(dir_ / "plant.mtl"));
  r = run("generate-plant --seed 5 --out " + quoted(dir_ / "plant.abc"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unsupported export format"), std::string::npos);
}

TEST_F(CliTest, MapBuildsAndSavesTheRoiOctree) {
  std::ofstream(dir_ / "views.txt") << "# two views of the first fruit plant\n"
                                       "0.23 0.1 0.6 0.23 0.55 0.45\n\n0.7 0.55 0.6 0.23 0.55 0.45\n";
  const Result r = run("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " +
                       quoted(dir_ / "m.ot") + " --ply " + quoted(dir_ / "m.ply") + " --bt " + quoted(dir_ / "m.bt"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ROI voxels"), std::string::npos);
  for (const char* name : {"m.ot", "m.ply", "m.bt"}) {
    EXPECT_GT(fs::file_size(dir_ / name), 1000U) << name;
  }
}

TEST_F(CliTest, PlanReportsDurationsFailuresAndBase) {
  // world14 asks for no base: the static pole; the trajectory file starts at the start pose.
  const fs::path csv = dir_ / "trajectory.csv";
  const Result ok = run("plan --world " + quoted(worldFile("world14")) + " --model-path " + quoted(modelsDir()) +
                        " --look-at '0.2 0.1 0.7 0 0.56 0.4' --json --trajectory " + quoted(csv));
  ASSERT_EQ(ok.status, 0) << ok.output;
  const nlohmann::json j = nlohmann::json::parse(ok.output.substr(ok.output.find('{'), ok.output.rfind('}') - ok.output.find('{') + 1));
  EXPECT_EQ(j["base"], "static");
  EXPECT_TRUE(j["ok"]);
  EXPECT_GT(j["duration_s"].get<double>(), 0.0);
  EXPECT_GT(j["joint_length_rad"].get<double>(), 0.0);
  EXPECT_EQ(j["goal"].size(), 6U);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,q1,q2,q3,q4,q5,q6,camera_x,camera_y,camera_z");
  // The gantry on request: 9 coordinates.
  const Result gantry = run("plan --scenario paper-2 --base gantry --look-at '0.2 0.1 0.7 0.75 0.75 0.4' --json");
  ASSERT_EQ(gantry.status, 0) << gantry.output;
  EXPECT_NE(gantry.output.find("\"base\": \"gantry\""), std::string::npos) << gantry.output;
  // A camera inside the pole: no motion, a reason, exit 3; out of reach: "unreachable".
  const Result blocked = run("plan --scenario paper-1 --look-at '0.04 0 0.5 -0.3 0 0.5'");
  EXPECT_EQ(blocked.status, 3) << blocked.output;
  EXPECT_NE(blocked.output.find("in collision"), std::string::npos) << blocked.output;
  const Result far = run("plan --scenario paper-1 --look-at '3 3 0.5 3 4 0.5'");
  EXPECT_EQ(far.status, 3) << far.output;
  EXPECT_NE(far.output.find("unreachable"), std::string::npos) << far.output;
  EXPECT_EQ(run("plan --scenario paper-1 --base tripod --look-at '0.2 0.1 0.7 0 0.56 0.4'").status, 2);
  EXPECT_EQ(run("plan --scenario paper-1 --look-at '0.2 0.1 nan 0 0.56 0.4'").status, 2);
}

// A short trial on the default scenario writes every output, and the same seed gives the same
// metrics.csv byte for byte (each run is its own process, as the experiment runner uses them).
TEST_F(CliTest, RunWritesOutputsAndReproducesMetricsBytes) {
  const Result first = run("run --budget 8 --planner combined --seed 3 --views --out " + quoted(dir_ / "a"));
  ASSERT_EQ(first.status, 0) << first.output;
  for (const char* name : {"metrics.csv", "summary.json", "trajectory.csv", "timing.csv", "map.ot", "map.ply",
                           "fruits.csv", "overview.png", "views/step-000-start.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "a" / name)) << name;
  }
  std::ifstream summary_file(dir_ / "a" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  for (const char* key : {"detected_rois", "gt_fruits", "covered_roi_volume", "plan_duration_s", "wall_time_s", "seed",
                          "planner", "version"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["gt_fruits"], 14);
  EXPECT_EQ(summary["seed"], 3);
  EXPECT_GE(summary["plan_duration_s"].get<double>(), 8.0);
  EXPECT_GT(summary["detected_rois"].get<int>(), 0);
  // The fruit list: one summary entry and one fruits.csv row per instance, in the same order.
  ASSERT_TRUE(summary["fruits"].is_array());
  EXPECT_EQ(summary["fruits"].size(), summary["instances"].get<std::size_t>());
  EXPECT_GT(summary["instances"].get<int>(), 0);
  {
    std::ifstream fruits_file(dir_ / "a" / "fruits.csv");
    std::string line;
    std::getline(fruits_file, line);
    EXPECT_EQ(line.rfind("id,center_x,center_y,center_z,axis_a,axis_b,axis_c,", 0), 0U) << line;
    std::size_t rows = 0;
    while (std::getline(fruits_file, line)) {
      if (line.empty()) continue;
      EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(summary["fruits"][rows]["id"].get<int>()));
      ++rows;
    }
    EXPECT_EQ(rows, summary["fruits"].size());
  }
  // timing.csv: the wall time by phase of every row, in disjoint intervals within the row's period,
  // so they add up to at most the row's wall time (1 ms of rounding per column allowed).
  {
    std::ifstream timing_file(dir_ / "a" / "timing.csv");
    std::string line;
    std::getline(timing_file, line);
    EXPECT_EQ(line, "step,wall_time_s,render_ms,array_render_ms,detection_ms,scan_building_ms,map_insert_ms,obstacles_ms,"
                    "move_to_see_ms,frontiers_ms,proximity_ms,sampling_ms,gain_ms,motion_planning_ms,metrics_ms,output_ms");
    double previous_wall = 0.0;
    std::size_t rows = 0;
    while (std::getline(timing_file, line)) {
      std::istringstream cells(line);
      std::vector<double> values;
      for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stod(cell));
      ASSERT_EQ(values.size(), 16U) << line;
      double phases = 0.0;
      for (std::size_t i = 2; i < values.size(); ++i) {
        EXPECT_GE(values[i], 0.0) << line;
        phases += values[i];
      }
      EXPECT_LE(phases, 1000.0 * (values[1] - previous_wall) + 14.0) << line;
      EXPECT_GT(values[2], 0.0) << "every row renders the RGB-D frame: " << line;
      EXPECT_GT(values[6], 0.0) << "every row inserts its frame: " << line;
      previous_wall = values[1];
      ++rows;
    }
    EXPECT_EQ(rows, summary["motions"].get<std::size_t>() + 1);
  }
  EXPECT_NE(first.output.find("progress: "), std::string::npos) << "progress lines when stderr is no terminal";
  // --quiet: errors only on stderr (no progress, no info), the one-line summary still on stdout.
  const Result second = fruitcover::testing::runSplit(
      "run --budget 8 --planner combined --seed 3 -q --out " + quoted(dir_ / "b"), dir_ / "quiet-stderr.txt");
  ASSERT_EQ(second.status, 0) << second.errors;
  EXPECT_EQ(second.errors, "");
  EXPECT_NE(second.output.find(" motions, "), std::string::npos) << second.output;
  const auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(dir_ / "a" / "metrics.csv"), bytes(dir_ / "b" / "metrics.csv"));
  EXPECT_EQ(bytes(dir_ / "a" / "overview.png").substr(1, 3), "PNG");
  EXPECT_FALSE(fs::exists(dir_ / "b" / "views"));  // only with --views
  // One view per logged row (each executed motion and the start).
  std::size_t views = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir_ / "a" / "views")) ++views;
  EXPECT_EQ(views, static_cast<std::size_t>(summary["motions"].get<int>() + 1));
  EXPECT_GT(bytes(dir_ / "a" / "metrics.csv").size(), 200U);
  EXPECT_EQ(run("run --planner greedy --out " + quoted(dir_ / "c")).status, 2);
  EXPECT_EQ(run("run --budget -1 --out " + quoted(dir_ / "c")).status, 2);
  EXPECT_EQ(run("run --m2s-step 0 --out " + quoted(dir_ / "c")).status, 2);
}

// Every seed folder of an experiment's trials/SCENARIO/PLANNER folder, and the leftovers.
struct TrialFolders {
  int complete = 0;
  int leftovers = 0;  // .partial or .failed
};
TrialFolders countTrials(const fs::path& dir) {
  TrialFolders count;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".partial") || name.ends_with(".failed")) {
      ++count.leftovers;
    } else if (fs::is_regular_file(entry.path() / "summary.json")) {
      ++count.complete;
    }
  }
  return count;
}

TEST_F(CliTest, ExperimentKilledMidRunCompletesOnRerunWithEveryTrialOnce) {
  const fs::path out = dir_ / "exp";
  const std::string args = "-q experiment --scenarios paper-1 --planners global --trials 3 --budget 4 --jobs 1 --out " + out.string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + std::string(FRUITCOVER_EXE) + " " + args + " > /dev/null 2>&1").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill the experiment (SIGKILL: no chance to clean up) once its first trial is complete and the
  // second is running.
  const fs::path trials = out / "trials" / "paper-1" / "global";
  bool first_done = false;
  for (int i = 0; i < 6000 && !first_done; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    first_done = fs::is_regular_file(trials / "seed-0001" / "summary.json");
  }
  ASSERT_TRUE(first_done) << "the first trial never completed";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the running trial dies with it
  const TrialFolders killed = countTrials(trials);
  EXPECT_LT(killed.complete, 3);
  EXPECT_GE(killed.complete, 1);

  const Result rerun = run(args);
  ASSERT_EQ(rerun.status, 0) << rerun.output;
  const TrialFolders after = countTrials(trials);
  EXPECT_EQ(after.complete, 3);
  EXPECT_EQ(after.leftovers, 0);
  const Result again = run("experiment --scenarios paper-1 --planners global --trials 3 --budget 4 --out " + out.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("3 complete before, 0 run now"), std::string::npos) << again.output;

  const Result other = run("experiment --scenarios paper-1 --planners global --trials 3 --budget 5 --out " + out.string());
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.output.find("experiment.yaml: describes a different experiment"), std::string::npos) << other.output;

  const Result report = run("report " + out.string());
  ASSERT_EQ(report.status, 0) << report.output;
  const nlohmann::json results = nlohmann::json::parse(std::ifstream(out / "report" / "results.json"));
  EXPECT_EQ(results["scenarios"]["paper-1"]["global"]["detected_rois"]["n"].get<int>(), 3);
  EXPECT_TRUE(fs::is_regular_file(out / "report" / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(out / "report" / "figures" / "paper-1-covered_roi_volume.svg"));
}

TEST_F(CliTest, ExperimentAndReportRejectBadInput) {
  EXPECT_EQ(run("experiment --scenarios paper-9 --planners global --out " + (dir_ / "x").string()).status, 2);
  EXPECT_EQ(run("experiment --scenarios paper-1 --planners greedy --out " + (dir_ / "x").string()).status, 2);
  EXPECT_EQ(run("experiment --scenarios paper-1 --planners global --shard 3/2 --out " + (dir_ / "x").string()).status, 2);
  EXPECT_EQ(run("experiment --scenarios paper-1 --planners global").status, 2);  // no --out
  const Result missing = run("experiment " + (dir_ / "nope.yaml").string() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("nope.yaml"), std::string::npos) << missing.output;
  fs::create_directories(dir_ / "empty");
  const Result empty = run("report " + (dir_ / "empty").string());
  EXPECT_EQ(empty.status, 2);
  EXPECT_NE(empty.output.find("no complete trials"), std::string::npos) << empty.output;
  EXPECT_EQ(run("report " + (dir_ / "absent").string()).status, 2);
}

TEST_F(CliTest, MapRejectsBadViews) {
  std::ofstream(dir_ / "views.txt") << "0 0 1 1 1 nan\n";
  Result r = run("map --scenario paper-1 --views " + quoted(dir_ / "views.txt") + " --out " + quoted(dir_ / "m.ot"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("views.txt:1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m.ot"));
  std::ofstream(dir_ / "empty.txt") << "# nothing\n";
  r = run("map --scenario paper-1 --views " + quoted(dir_ / "empty.txt") + " --out " + quoted(dir_ / "m.ot"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("no views"), std::string::npos) << r.output;
}

// Bad input: a clear message naming the problem, exit status 2, never a crash.
class CliBadInput : public CliTest {
 protected:
  Result world(const std::string& body) {
    std::ofstream(dir_ / "w.world") << body;
    return run("scene-info --world " + quoted(dir_ / "w.world") + " --model-path " + quoted(dir_));
  }
  static std::string visual(const std::string& geometry, const std::string& pose = "0 0 0 0 0 0") {
    return "<sdf version='1.6'><world name='w'><model name='m'><pose>" + pose +
           "</pose><link name='l'><visual name='v'><geometry>" + geometry +
           "</geometry></visual></link></model></world></sdf>";
  }
};

TEST_F(CliBadInput, MissingFile) {
  const Result r = run("scene-info --world " + quoted(dir_ / "absent.world"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("absent.world: SDF file not found"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, MalformedXml) {
  const Result r = world("<sdf version='1.6'><world name='w'><model name='m'>");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("w.world:1: malformed XML"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, UnresolvableModelUri) {
  const Result r = world(visual("<mesh><uri>model://ghost/meshes/ghost.dae</uri></mesh>"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("cannot resolve 'model://ghost/meshes/ghost.dae'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("searched: " + dir_.string()), std::string::npos) << r.output;
}

TEST_F(CliBadInput, MeshWithNoTriangles) {
  std::ofstream(dir_ / "flat.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const Result r = world(visual("<mesh><uri>flat.obj</uri></mesh>"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("flat.obj"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, NanPose) {
  const Result r = world(visual("<box><size>1 1 1</size></box>", "0 0 nan 0 0 0"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("<pose>: expected 6 finite numbers, got '0 0 nan 0 0 0'"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, UnknownGeometry) {
  const Result r = world(visual("<polyline><height>1</height></polyline>"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown geometry type 'polyline'"), std::string::npos) << r.output;
}

TEST_F(CliBadInput, BadOptions) {
  Result r = run("render --scenario paper-1 --look-at '1 2 3' --out " + quoted(dir_));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--look-at '1 2 3': expected 6 numbers"), std::string::npos) << r.output;
  r = run("render --scenario paper-1 --look-at '0 0 1 0 0 1' --out " + quoted(dir_));
  EXPECT_EQ(r.status, 2);
  r = run("scene-info --scenario paper-7");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("unknown scenario 'paper-7'"), std::string::npos);
  r = run("scene-info --scenario paper-1 --world x.world");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("exactly one of --world FILE and --scenario NAME"), std::string::npos);
  r = run("scene-info --scenario paper-1 --model-path " + quoted(dir_ / "nowhere"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("not a folder"), std::string::npos);
  // An output folder that cannot be created: a clear error, and nothing half-written.
  std::ofstream(dir_ / "file") << "x";
  r = run("render --scenario paper-1 --look-at '0 0 1 1 0 1' --out " + quoted(dir_ / "file" / "sub"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("cannot create folder"), std::string::npos) << r.output;
}

}  // namespace
