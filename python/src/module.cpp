// fruitcover._core: the C++ core for Python (pybind11). The Python package `fruitcover`
// (python/fruitcover/__init__.py) re-exports it and adds the Gymnasium-shaped environment.
// Conventions: poses are 4×4 float64 NumPy arrays (world from camera body: x forward, z up, as
// everywhere in fruitcover), images are NumPy arrays (colour RGB uint8 H×W×3, depth float32 H×W in
// metres, NaN = no return) that share memory with the C++ image where they can, bad input raises
// fruitcover.InputError (a ValueError) with the CLI's message, and long calls release the GIL.

#include "fruitcover/core/error.hpp"
#include "fruitcover/core/yaml_fields.hpp"
#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/outputs/metrics_table.hpp"
#include "fruitcover/map/roi_map.hpp"
#include "fruitcover/perception/roi_detector.hpp"
#include "fruitcover/perception/scan_builder.hpp"
#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/robot/motion_planner.hpp"
#include "fruitcover/robot/robot_model.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/scene/mesh_io.hpp"
#include "fruitcover/scene/scenarios.hpp"
#include "fruitcover/renderer/renderer.hpp"
#include "fruitcover/sim/config_aliases.hpp"
#include "fruitcover/sim/environment.hpp"
#include "fruitcover/sim/trial.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

namespace py = pybind11;
using namespace pybind11::literals;

namespace fruitcover::python {
namespace {

// --- NumPy conversions -------------------------------------------------------------------------

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

Pose poseFrom(const DoubleArray& array, const char* what) {
  if (array.ndim() != 2 || array.shape(0) != 4 || array.shape(1) != 4) {
    throw InputError(fmt::format("{}: expected a 4×4 pose matrix", what));
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = array.at(r, c);
  }
  if (!m.allFinite()) throw InputError(fmt::format("{}: not finite", what));
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if (!(rotation.transpose() * rotation).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || rotation.determinant() < 0.0 ||
      !m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1))) {
    throw InputError(fmt::format("{}: expected a rigid transform (orthonormal rotation, last row 0 0 0 1)", what));
  }
  Pose pose = Pose::Identity();
  pose.matrix() = m;
  return pose;
}

py::array_t<double> poseArray(const Pose& pose) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = pose.matrix()(r, c);
  }
  return out;
}

Vec3 vec3From(const DoubleArray& array, const char* what) {
  if (array.size() != 3) throw InputError(fmt::format("{}: expected 3 numbers", what));
  const Vec3 v(array.data()[0], array.data()[1], array.data()[2]);
  if (!v.allFinite()) throw InputError(fmt::format("{}: not finite", what));
  return v;
}

py::array_t<double> vecArray(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

Eigen::VectorXd vectorFrom(const DoubleArray& array, Eigen::Index size, const char* what) {
  if (array.ndim() != 1 || array.size() != size) throw InputError(fmt::format("{}: expected {} numbers", what, size));
  Eigen::VectorXd v(size);
  std::copy(array.data(), array.data() + size, v.data());
  if (!v.allFinite()) throw InputError(fmt::format("{}: not finite", what));
  return v;
}

// An image shared with Python: the Mat's buffer stays alive as long as the array does.
py::array matArray(cv::Mat mat) {
  if (!mat.isContinuous()) mat = mat.clone();
  auto* owner = new cv::Mat(std::move(mat));  // owned by the capsule below
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const auto rows = static_cast<py::ssize_t>(owner->rows);
  const auto cols = static_cast<py::ssize_t>(owner->cols);
  const auto channels = static_cast<py::ssize_t>(owner->channels());
  const auto element = static_cast<py::ssize_t>(owner->elemSize1());
  py::dtype dtype = owner->depth() == CV_8U ? py::dtype::of<std::uint8_t>()
                    : owner->depth() == CV_32F ? py::dtype::of<float>()
                    : owner->depth() == CV_32S ? py::dtype::of<std::int32_t>()
                                               : py::dtype::of<std::uint16_t>();
  if (channels == 1) {
    return py::array(dtype, {rows, cols}, {cols * element, element}, owner->data, free_when_done);
  }
  return py::array(dtype, {rows, cols, channels}, {cols * channels * element, channels * element, element}, owner->data,
                   free_when_done);
}

// Colour as Python users expect it: RGB (fruitcover keeps OpenCV's BGR inside).
py::array rgbArray(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return matArray(std::move(rgb));
}

cv::Mat bgrFrom(const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& rgb, const char* what) {
  if (rgb.ndim() != 3 || rgb.shape(2) != 3) throw InputError(fmt::format("{}: expected an H×W×3 RGB uint8 image", what));
  const cv::Mat view(static_cast<int>(rgb.shape(0)), static_cast<int>(rgb.shape(1)), CV_8UC3,
                     const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

cv::Mat depthFrom(const FloatArray& depth, const char* what) {
  if (depth.ndim() != 2) throw InputError(fmt::format("{}: expected an H×W float32 depth image (m)", what));
  return cv::Mat(static_cast<int>(depth.shape(0)), static_cast<int>(depth.shape(1)), CV_32FC1,
                 const_cast<float*>(depth.data()))
      .clone();
}

py::array_t<double> pointsArray(const std::vector<Vec3>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = points[i][k];
  }
  return out;
}

py::array_t<double> keyCenters(const map::RoiMap& map, const std::vector<map::Key>& keys) {
  std::vector<Vec3> points;
  points.reserve(keys.size());
  for (const map::Key& k : keys) points.push_back(map.centerOf(k));
  return pointsArray(points);
}

py::object jsonToPython(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

// --- configuration ------------------------------------------------------------------------------

// As `fruitcover run` composes it: defaults, the configuration file, the keyword arguments given,
// then the "section.key=value" overrides.
sim::TrialConfig trialConfig(const std::optional<std::string>& config_file, const std::optional<std::string>& scenario,
                             const std::optional<std::string>& world, const std::vector<std::string>& model_path,
                             const std::optional<std::string>& planner, const std::optional<double>& budget,
                             const std::optional<std::uint64_t>& seed, const std::optional<std::string>& base,
                             const std::vector<std::string>& sets) {
  sim::TrialConfig config;
  if (config_file) sim::readTrialConfig(*config_file, config);
  sim::SceneArguments given;
  given.world = world;
  given.scenario = scenario;
  if (!model_path.empty()) given.model_paths = model_path;
  sim::applySceneArguments(given, config.scene);
  // The keyword arguments are the command line's aliases of configuration keys, checked alike.
  const auto alias = [&](const char* name, const std::string& value) {
    sim::applyAlias(name, value, fmt::format("{}={}", name, value), config);
  };
  if (planner) alias("planner", *planner);
  if (seed) alias("seed", std::to_string(*seed));
  if (budget) alias("budget", formatNumber(*budget));
  if (base) alias("base", *base);
  for (const std::string& text : sets) {
    sim::readTrialConfigText(assignmentAsYaml(text, "set"), fmt::format("set {}", text), config);
  }
  config.validate("the arguments");
  return config;
}

scene::SceneRequest sceneRequest(const std::optional<std::string>& world, const std::optional<std::string>& scenario,
                                 const std::vector<std::string>& model_path, std::uint64_t scene_seed) {
  return sim::sceneRequestFor({world, scenario, model_path, scene_seed, {}});
}

// A scene with the meshes it was loaded from (a Scene points into its MeshLibrary).
struct LoadedScene {
  std::shared_ptr<scene::MeshLibrary> meshes = std::make_shared<scene::MeshLibrary>();
  scene::Scene scene;
  scene::GroundTruth truth;
};

std::shared_ptr<LoadedScene> loadScene(const std::optional<std::string>& world, const std::optional<std::string>& scenario,
                                       const std::vector<std::string>& model_path, std::uint64_t scene_seed) {
  auto loaded = std::make_shared<LoadedScene>();
  loaded->scene = scene::loadScene(sceneRequest(world, scenario, model_path, scene_seed), *loaded->meshes);
  loaded->truth = scene::extractGroundTruth(loaded->scene);
  return loaded;
}

// A renderer with the scene it draws (kept alive with it).
struct SceneRenderer {
  std::shared_ptr<LoadedScene> scene;
  sensor::Renderer renderer;
};

py::dict metricsDict(const eval::Metrics& metrics) { return jsonToPython(sim::metricsJson(metrics)); }

py::dict viewpointDict(const planning::Viewpoint& v) {
  return py::dict("pose"_a = poseArray(v.pose), "target"_a = pointsArray({v.target}).attr("reshape")(3),
                  "kind"_a = planning::toString(v.kind), "gain"_a = v.gain, "cost"_a = v.cost, "utility"_a = v.utility);
}

py::dict stepDict(const sim::EnvironmentStep& step) {
  return py::dict("moved"_a = step.moved, "kind"_a = step.kind, "message"_a = step.message,
                  "motion_duration"_a = step.motion_duration_s, "plan_duration"_a = step.plan_duration_s,
                  "reward"_a = step.reward, "truncated"_a = step.truncated, "metrics"_a = metricsDict(step.metrics));
}

void bindScene(py::module_& m) {
  py::class_<sensor::CameraIntrinsics>(m, "CameraIntrinsics", "Pinhole intrinsics of the RGB-D camera (pixels, metres).")
      .def(py::init([] { return sensor::CameraIntrinsics::paperCamera(); }), "The paper's camera (640×480).")
      .def_readwrite("width", &sensor::CameraIntrinsics::width)
      .def_readwrite("height", &sensor::CameraIntrinsics::height)
      .def_readwrite("fx", &sensor::CameraIntrinsics::fx)
      .def_readwrite("fy", &sensor::CameraIntrinsics::fy)
      .def_readwrite("cx", &sensor::CameraIntrinsics::cx)
      .def_readwrite("cy", &sensor::CameraIntrinsics::cy)
      .def_readwrite("min_depth", &sensor::CameraIntrinsics::min_depth, "nearest depth seen (m)")
      .def_readwrite("max_depth", &sensor::CameraIntrinsics::max_depth, "farthest depth with a return (m)")
      .def("__repr__", [](const sensor::CameraIntrinsics& k) {
        return fmt::format("CameraIntrinsics({}×{}, fx={}, fy={}, cx={}, cy={})", k.width, k.height, k.fx, k.fy, k.cx, k.cy);
      });

  py::class_<scene::Fruit>(m, "Fruit", "A ground-truth fruit of a scene (world frame, metres).")
      .def_readonly("id", &scene::Fruit::id, "1-based, the value in rendered label images")
      .def_readonly("plant", &scene::Fruit::plant)
      .def_property_readonly("center", [](const scene::Fruit& f) { return vecArray(f.center); })
      .def_property_readonly("box_min", [](const scene::Fruit& f) { return vecArray(f.box.min); })
      .def_property_readonly("box_max", [](const scene::Fruit& f) { return vecArray(f.box.max); })
      .def("surface_area", &scene::Fruit::surfaceArea, "m²")
      .def("__repr__", [](const scene::Fruit& f) {
        return fmt::format("Fruit(id={}, plant='{}', center=[{:.3f}, {:.3f}, {:.3f}])", f.id, f.plant, f.center.x(), f.center.y(),
                           f.center.z());
      });

  py::class_<LoadedScene, std::shared_ptr<LoadedScene>>(m, "Scene", "A scene: a Gazebo world, a YAML scene or a built-in scenario.")
      .def(py::init(&loadScene), "world"_a = std::nullopt, "scenario"_a = std::nullopt, "model_path"_a = std::vector<std::string>{},
           "scene_seed"_a = 1,
           "Loads exactly one of world (an SDF .world/.sdf or fruitcover .yaml file; model:// URIs resolved through "
           "model_path and GAZEBO_MODEL_PATH) and scenario (paper-1, paper-2, paper-3, ...; scene_seed seeds its plants).")
      .def_property_readonly("source", [](const LoadedScene& s) { return s.scene.source; })
      .def_property_readonly("fruits", [](const LoadedScene& s) { return s.truth.fruits; }, "ground-truth fruits")
      .def_property_readonly("plant_bounds",
                             [](const LoadedScene& s) {
                               const Aabb b = s.scene.plantBounds();
                               return py::make_tuple(vecArray(b.min), vecArray(b.max));
                             },
                             "(min, max) corners of the plants' box (m)")
      .def(
          "export",
          [](const LoadedScene& s, const std::filesystem::path& path, bool plants_only) {
            scene::TriangleMesh merged;
            for (const scene::VisualInstance& instance : s.scene.visualInstances()) {
              if (plants_only && !s.scene.models[instance.model_index].is_plant) continue;
              merged.append(*instance.mesh, instance.world_from_mesh.cast<float>());
            }
            if (merged.triangles.empty()) throw InputError(fmt::format("{}: nothing to export", s.scene.source));
            scene::exportMesh(merged, path);
          },
          "path"_a, "plants_only"_a = false, "Writes the visual geometry as one mesh (glTF, GLB, OBJ, PLY or STL by extension).")
      .def("__repr__", [](const LoadedScene& s) {
        return fmt::format("Scene('{}', {} fruits)", s.scene.source, s.truth.fruits.size());
      });

  m.def("look_at", [](const DoubleArray& eye, const DoubleArray& target) {
    return poseArray(lookAtPose(vec3From(eye, "eye"), vec3From(target, "target")));
  }, "eye"_a, "target"_a, "The camera pose at eye looking at target, image upright (4×4).");
}

void bindRenderer(py::module_& m) {
  py::class_<SceneRenderer, std::shared_ptr<SceneRenderer>>(m, "Renderer",
                                                            "Embree ray casting of the RGB-D camera and the 3×3 camera array.")
      .def(py::init([](std::shared_ptr<LoadedScene> scene, std::optional<sensor::CameraIntrinsics> camera,
                       double depth_noise_at_1m, std::uint64_t noise_seed) {
             sensor::RenderOptions options;
             if (camera) options.intrinsics = *camera;
             options.intrinsics.validate("camera");
             if (!(depth_noise_at_1m >= 0.0 && depth_noise_at_1m <= 1.0)) {
               throw InputError("depth_noise_at_1m: expected 0…1 m");
             }
             options.depth_noise_at_1m = depth_noise_at_1m;
             options.noise_seed = noise_seed;
             auto* raw = new SceneRenderer{scene, sensor::Renderer(scene->scene, scene->truth, options)};
             return std::shared_ptr<SceneRenderer>(raw);
           }),
           "scene"_a, "camera"_a = std::nullopt, "depth_noise_at_1m"_a = 0.0, "noise_seed"_a = 1)
      .def(
          "render_rgbd",
          [](const SceneRenderer& r, const DoubleArray& pose, std::uint64_t frame_index) {
            const Pose camera = poseFrom(pose, "pose");
            sensor::RenderedFrame frame;
            {
              py::gil_scoped_release release;
              frame = r.renderer.renderRgbd(camera, frame_index);
            }
            return py::dict("color"_a = rgbArray(frame.frame.color), "depth"_a = matArray(frame.frame.depth),
                            "labels"_a = matArray(frame.labels), "pose"_a = poseArray(frame.frame.camera_pose));
          },
          "pose"_a, "frame_index"_a = 0,
          "Colour (H×W×3 uint8 RGB), depth (H×W float32 m, NaN = no return) and fruit labels (H×W uint16, 0 = none) "
          "at a camera pose; frame_index picks the depth noise.")
      .def(
          "render_array",
          [](const SceneRenderer& r, const DoubleArray& pose) {
            const Pose center = poseFrom(pose, "pose");
            sensor::ArrayImages images;
            {
              py::gil_scoped_release release;
              images = r.renderer.renderArray(center);
            }
            py::list colors, poses;
            for (std::size_t i = 0; i < images.color.size(); ++i) {
              colors.append(rgbArray(images.color[i]));
              poses.append(poseArray(images.poses[i]));
            }
            return py::dict("color"_a = colors, "poses"_a = poses);
          },
          "pose"_a, "The 3×3 array's nine colour images (row by row, 4 = centre) and camera poses around a centre pose.")
      .def(
          "_time_render_ms",
          [](const SceneRenderer& r, const DoubleArray& pose, int repetitions) {
            // For bench/python_environment_bench.py: the C++ render alone, to subtract from the Python call.
            const Pose camera = poseFrom(pose, "pose");
            py::gil_scoped_release release;
            std::vector<double> ms;
            for (int i = 0; i < repetitions; ++i) {
              const auto start = std::chrono::steady_clock::now();
              const sensor::RenderedFrame frame = r.renderer.renderRgbd(camera, 0);
              ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
            }
            std::sort(ms.begin(), ms.end());
            return ms.empty() ? 0.0 : ms[ms.size() / 2];
          },
          "pose"_a, "repetitions"_a = 20);
}

void bindMap(py::module_& m) {
  py::class_<fruits::FruitMap>(m, "RoiMap",
                               "The ROI octree (occupancy and ROI (fruit) log-odds over OctoMap) with its fruit instances.")
      .def(py::init([](double resolution, std::optional<std::string> config) {
             fruits::FruitMapParams params;
             params.resolution = resolution;
             if (config) ConfigReader::read(YamlField::loadFile(*config), params);
             params.validate(config.value_or("resolution"));
             return fruits::FruitMap(params);
           }),
           "resolution"_a = 0.01, "config"_a = std::nullopt, "resolution in m; config: a YAML file of map parameters")
      .def_static("load", [](const std::filesystem::path& path) { return fruits::FruitMap::load(path); }, "path"_a,
                  "Reads a .ot map written by save (or fruitcover run / map).")
      .def("save", [](const fruits::FruitMap& map, const std::filesystem::path& path) { map.roi().save(path); }, "path"_a,
           "Writes the map with its ROI log-odds (.ot), atomically.")
      .def("export_binary_octree", [](const fruits::FruitMap& map, const std::filesystem::path& path) { map.roi().exportBinaryOcTree(path); },
           "path"_a, "A standard OctoMap .bt (occupancy only) for octovis.")
      .def("export_ply", [](const fruits::FruitMap& map, const std::filesystem::path& path) { map.exportPly(path); }, "path"_a)
      .def_property_readonly("resolution", [](const fruits::FruitMap& map) { return map.roi().resolution(); })
      .def(
          "insert_points",
          [](fruits::FruitMap& map, const DoubleArray& origin, const FloatArray& points,
             std::optional<py::array_t<bool, py::array::c_style | py::array::forcecast>> roi) {
            if (points.ndim() != 2 || points.shape(1) != 3) throw InputError("points: expected an N×3 array (m)");
            LabelledScan scan;
            scan.origin = vec3From(origin, "origin");
            const auto n = static_cast<std::size_t>(points.shape(0));
            scan.points.reserve(n);
            const float* xyz = points.data();
            for (std::size_t i = 0; i < n; ++i) scan.points.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
            if (roi) {
              if (roi->ndim() != 1 || static_cast<std::size_t>(roi->size()) != n) throw InputError("roi: expected N flags");
              scan.roi.assign(roi->data(), roi->data() + n);
            }
            py::gil_scoped_release release;
            const map::InsertStats stats = map.insert(scan);
            return stats.points - stats.skipped_points;
          },
          "origin"_a, "points"_a, "roi"_a = std::nullopt,
          "Inserts world points seen from origin (rays free up to each point, the point occupied; roi flags mark fruit). "
          "Returns the number of points inserted.")
      .def(
          "insert_frame",
          [](fruits::FruitMap& map, const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& color,
             const FloatArray& depth, const DoubleArray& pose, std::optional<sensor::CameraIntrinsics> camera) {
            sensor::RgbdFrame frame;
            frame.color = bgrFrom(color, "color");
            frame.depth = depthFrom(depth, "depth");
            frame.camera_pose = poseFrom(pose, "pose");
            frame.intrinsics = camera.value_or(sensor::CameraIntrinsics::paperCamera());
            if (frame.color.size() != frame.depth.size() || frame.color.cols != frame.intrinsics.width ||
                frame.color.rows != frame.intrinsics.height) {
              throw InputError(fmt::format("color and depth: expected the camera's {}×{} pixels", frame.intrinsics.width,
                                           frame.intrinsics.height));
            }
            py::gil_scoped_release release;
            const perception::ScanBuilder scans(perception::RoiDetectorParams::globalPlanner(), map.roi().resolution());
            map.insert(scans.build(frame));
          },
          "color"_a, "depth"_a, "pose"_a, "camera"_a = std::nullopt,
          "Detects the red fruit in an RGB-D frame, labels and voxel-filters its points, and inserts them (as the planner does).")
      .def(
          "state",
          [](const fruits::FruitMap& fruit_map, const DoubleArray& point) {
            const map::RoiMap& map = fruit_map.roi();
            switch (map.state(vec3From(point, "point"))) {
              case map::VoxelState::Free: return "free";
              case map::VoxelState::Occupied: return "occupied";
              default: return "unknown";
            }
          },
          "point"_a, "The voxel's state at a world point: unknown, free or occupied.")
      .def("is_roi", [](const fruits::FruitMap& fruit_map, const DoubleArray& point) {
        const map::RoiMap& map = fruit_map.roi();
        map::Key key;
        return map.keyOf(vec3From(point, "point"), key) && map.isRoi(key);
      }, "point"_a)
      .def("roi_voxels", [](const fruits::FruitMap& fruit_map) {
        const map::RoiMap& map = fruit_map.roi();
        return keyCenters(map, std::vector<map::Key>(map.roiVoxels().begin(), map.roiVoxels().end()));
      }, "Centres of the ROI voxels (N×3, m).")
      .def("roi_frontiers", [](const fruits::FruitMap& map) { return keyCenters(map.roi(), map.roi().roiFrontiers()); },
           "Centres of the ROI frontier voxels (free, beside unknown, next to fruit).")
      .def("general_frontiers", [](const fruits::FruitMap& fruit_map, const DoubleArray& box_min, const DoubleArray& box_max) {
        const map::RoiMap& map = fruit_map.roi();
        return keyCenters(map, map.generalFrontiers(Aabb{vec3From(box_min, "box_min"), vec3From(box_max, "box_max")}));
      }, "box_min"_a, "box_max"_a, "Centres of the frontier voxels inside the box.")
      .def("occupied_voxels", [](const fruits::FruitMap& map) {
        const std::vector<fruits::FruitVoxel> voxels = map.fruitVoxels(map.fruitInstances());
        std::vector<Vec3> centres;
        py::array_t<bool> roi(static_cast<py::ssize_t>(voxels.size()));
        py::array_t<std::int32_t> instance(static_cast<py::ssize_t>(voxels.size()));
        for (std::size_t i = 0; i < voxels.size(); ++i) {
          centres.push_back(voxels[i].center);
          roi.mutable_data()[i] = voxels[i].roi;
          instance.mutable_data()[i] = voxels[i].instance;
        }
        return py::dict("centers"_a = pointsArray(centres), "roi"_a = roi, "instance"_a = instance);
      }, "Every occupied voxel: centres (N×3), ROI flags and fruit instance ids (0 = none).")
      .def("counts", [](const fruits::FruitMap& fruit_map) {
        const map::RoiMap& map = fruit_map.roi();
        const map::MapCounts c = map.counts();
        return py::dict("known_voxels"_a = c.known_voxels, "occupied_voxels"_a = c.occupied_voxels,
                        "roi_voxels"_a = c.roi_voxels, "tree_nodes"_a = c.tree_nodes);
      })
      .def("clusters", [](const fruits::FruitMap& fruit_map, std::size_t min_voxels) {
        const map::RoiMap& map = fruit_map.roi();
        py::list out;
        for (const map::RoiCluster& c : map.clusters(min_voxels)) {
          out.append(py::dict("voxels"_a = c.voxels.size(), "center"_a = vecArray(c.center), "box_min"_a = vecArray(c.box.min),
                              "box_max"_a = vecArray(c.box.max)));
        }
        return out;
      }, "min_voxels"_a = 10, "26-connected ROI clusters (the paper's detections).")
      .def("fruit_instances", [](const fruits::FruitMap& map) {
        py::list out;
        for (const fruits::FruitInstance& f : map.fruitInstances()) {
          py::array_t<double> rotation({3, 3});
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) rotation.mutable_at(r, c) = f.shape.rotation(r, c);
          }
          out.append(py::dict("id"_a = f.id, "center"_a = vecArray(f.shape.center), "axes"_a = vecArray(f.shape.axes),
                              "rotation"_a = rotation,
                              "volume"_a = f.volume, "voxels"_a = f.voxels.size(), "surface_seen"_a = f.surface_seen,
                              "fit_rms"_a = f.fit_rms));
        }
        return out;
      }, "The fruit instances: fitted superellipsoid centre, semi-axes (m) and rotation, volume (m³), voxels, surface seen.");

  m.def("detect_roi", [](const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& color) {
    const perception::RoiDetector detector;
    return matArray(detector.mask(bgrFrom(color, "color")));
  }, "color"_a, "The fruit detector's mask of an RGB image (H×W uint8, 255 = fruit).");
}

// An arm on its base, with the motion planner.
struct Arm {
  robot::RobotModel model;
};

void bindRobot(py::module_& m) {
  py::class_<Arm>(m, "Robot", "A UR arm (ur5, ur5e) on its base: static pole, ceiling gantry or rail (the default "
                                   "rail: 7 m along +x from (-0.5, -0.6), arm base 0.4 m up).")
      .def(py::init([](const std::string& arm, const std::string& base) {
             return Arm{robot::RobotModel(robot::UrParams::byName(arm, "arm"), robot::BaseConfig::byName(base, "base"))};
           }),
           "arm"_a = "ur5", "base"_a = "static")
      .def_property_readonly("dof", [](const Arm& a) { return a.model.dof(); }, "joints (gantry or rail axes first, then the arm's six)")
      .def_property_readonly("start", [](const Arm& a) { return vecArray(a.model.base().start); }, "start configuration")
      .def_property_readonly("lower_limits", [](const Arm& a) { return vecArray(a.model.lowerLimits()); })
      .def_property_readonly("upper_limits", [](const Arm& a) { return vecArray(a.model.upperLimits()); })
      .def("camera_pose", [](const Arm& a, const DoubleArray& q) {
        return poseArray(a.model.cameraPose(vectorFrom(q, a.model.dof(), "q")));
      }, "q"_a, "Forward kinematics: the camera pose (4×4) at joint configuration q (rad, m).")
      .def("inverse", [](const Arm& a, const DoubleArray& pose, std::optional<DoubleArray> seed) {
        const Eigen::VectorXd start = seed ? vectorFrom(*seed, a.model.dof(), "seed") : Eigen::VectorXd(a.model.base().start);
        py::list out;
        for (const robot::Configuration& q : a.model.inverseCamera(poseFrom(pose, "pose"), start)) out.append(vecArray(q));
        return out;
      }, "pose"_a, "seed"_a = std::nullopt, "Inverse kinematics: configurations within the limits that put the camera at pose.")
      .def("reachable", [](const Arm& a, const DoubleArray& pose) {
        return !a.model.inverseCamera(poseFrom(pose, "pose"), a.model.base().start).empty();
      }, "pose"_a)
      .def("plan", [](const Arm& a, const DoubleArray& start, const DoubleArray& pose, const LoadedScene* scene,
                      const fruits::FruitMap* map, std::uint64_t seed) {
        const robot::Configuration q0 = vectorFrom(start, a.model.dof(), "start");
        const Pose goal = poseFrom(pose, "pose");
        robot::MotionPlan plan;
        {
          py::gil_scoped_release release;
          robot::ObstacleGrid grid = robot::structureObstacles(scene ? scene->scene : scene::Scene{}, a.model);
          if (map) grid.addOccupiedVoxels(map->roi());
          robot::MotionPlanner planner(a.model, {}, seed);
          planner.setObstacles(&grid);
          plan = planner.planToCamera(q0, goal);
        }
        py::dict out("ok"_a = plan.ok(), "message"_a = plan.message);
        if (plan.ok()) {
          const std::vector<robot::Configuration>& waypoints = plan.trajectory.waypoints();
          py::array_t<double> path({static_cast<py::ssize_t>(waypoints.size()), static_cast<py::ssize_t>(a.model.dof())});
          auto w = path.mutable_unchecked<2>();
          for (std::size_t i = 0; i < waypoints.size(); ++i) {
            for (int j = 0; j < a.model.dof(); ++j) w(static_cast<py::ssize_t>(i), j) = waypoints[i][j];
          }
          out["waypoints"] = path;
          out["duration"] = plan.trajectory.duration();
        }
        return out;
      }, "start"_a, "pose"_a, "scene"_a = nullptr, "map"_a = nullptr, "seed"_a = 1,
      "A collision-free motion (OMPL RRTConnect around the scene's structure and the map's occupied voxels) from the "
      "start configuration to a camera pose: ok, message, waypoints (N×dof) and duration (s).");
}

void bindPlanning(py::module_& m) {
  m.def("planners", [] {
    py::list out;
    for (const planning::PlannerInfo& p : planning::plannerRegistry()) out.append(p.name);
    return out;
  }, "The registered planners' names.");
  m.def("default_config", [] { return sim::trialConfigYaml(sim::TrialConfig{}, true); },
        "The default trial configuration as commented YAML (what `fruitcover config` prints).");
  m.def("evaluate", [](const fruits::FruitMap& map, const LoadedScene& scene) {
    return metricsDict(eval::Evaluator(scene.truth, map.roi().resolution()).evaluate(map));
  }, "map"_a, "scene"_a, "The paper's metrics and ours for a map against the scene's ground truth (as summary.json names them).");
  m.def(
      "run_trial",
      [](std::optional<std::string> scenario, std::optional<std::string> world, std::vector<std::string> model_path,
         std::optional<std::string> planner, std::optional<double> budget, std::optional<std::uint64_t> seed,
         std::optional<std::string> base, std::optional<std::string> config, std::vector<std::string> set,
         std::optional<std::filesystem::path> out) {
        const sim::TrialConfig requested = trialConfig(config, scenario, world, model_path, planner, budget, seed, base, set);
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          scene::MeshLibrary meshes;
          const scene::Scene s = scene::loadScene(requested.scene.request("the arguments"), meshes);
          const sim::TrialConfig resolved = sim::resolveTrialConfig(s, requested);
          fruits::FruitMap final_map;
          const sim::TrialResult result = sim::runTrial(s, resolved, {}, &final_map);
          const std::vector<fruits::FruitInstance> instances = final_map.fruitInstances();
          summary = sim::trialSummary(result, resolved, &instances);
          if (out) sim::writeTrialOutputs(*out, result, resolved, &final_map, &s);
        }
        return jsonToPython(summary);
      },
      py::kw_only(), "scenario"_a = std::nullopt, "world"_a = std::nullopt, "model_path"_a = std::vector<std::string>{},
      "planner"_a = std::nullopt, "budget"_a = std::nullopt, "seed"_a = std::nullopt, "base"_a = std::nullopt,
      "config"_a = std::nullopt, "set"_a = std::vector<std::string>{}, "out"_a = std::nullopt,
      "One trial, as `fruitcover run` runs it (defaults, then config, then the keyword arguments, then set=['section.key=value']): "
      "returns summary.json's content; out= also writes the trial's files (metrics.csv, summary.json, map.ot, ...).");

  m.def(
      "read_metrics",
      [](const std::string& path) {
        // The one reader of metrics.csv (outputs::readMetricsCsv): columns as declared, text as
        // lists of str, numbers as float64 arrays; a corrupt file raises naming file, line, column.
        const CsvTable table = outputs::readMetricsCsv(path);
        py::dict columns;
        for (std::size_t c = 0; c < table.header().size(); ++c) {
          const auto declared = std::find_if(outputs::metricsCsvColumns().begin(), outputs::metricsCsvColumns().end(),
                                             [&](const DeclaredColumn& d) { return d.column.name == table.header()[c]; });
          if (declared->type == ColumnType::Text) {
            py::list cells;
            for (std::size_t row = 0; row < table.rowCount(); ++row) cells.append(table.cell(row, c));
            columns[py::str(table.header()[c])] = cells;
          } else {
            py::array_t<double> values(static_cast<py::ssize_t>(table.rowCount()));
            auto view = values.mutable_unchecked<1>();
            for (std::size_t row = 0; row < table.rowCount(); ++row) view(static_cast<py::ssize_t>(row)) = table.number(row, c);
            columns[py::str(table.header()[c])] = values;
          }
        }
        return columns;
      },
      "path"_a, "A trial's metrics.csv as {column: values} (docs/metrics.md lists the columns).");
  m.def(
      "metrics_columns",
      [] {
        py::list columns;
        for (const DeclaredColumn& c : outputs::metricsCsvColumns()) {
          columns.append(py::dict("name"_a = std::string(c.column.name), "unit"_a = std::string(c.column.unit),
                                  "type"_a = std::string(columnTypeName(c.type)), "description"_a = std::string(c.column.description)));
        }
        return columns;
      },
      "metrics.csv's columns as declared: name, unit, type and description of each, in file order.");

  py::class_<sim::CoverageEnvironment>(m, "_Environment")
      .def(py::init([](std::optional<std::string> scenario, std::optional<std::string> world, std::vector<std::string> model_path,
                       std::optional<std::string> planner, std::optional<double> budget, std::optional<std::uint64_t> seed,
                       std::optional<std::string> base, std::optional<std::string> config, std::vector<std::string> set,
                       std::string reward) {
             sim::TrialConfig trial = trialConfig(config, scenario, world, model_path, planner, budget, seed, base, set);
             py::gil_scoped_release release;
             return std::make_unique<sim::CoverageEnvironment>(std::move(trial), std::move(reward));
           }),
           py::kw_only(), "scenario"_a = std::nullopt, "world"_a = std::nullopt, "model_path"_a = std::vector<std::string>{},
           "planner"_a = std::nullopt, "budget"_a = std::nullopt, "seed"_a = std::nullopt, "base"_a = std::nullopt,
           "config"_a = std::nullopt, "set"_a = std::vector<std::string>{}, "reward"_a = "covered_roi_volume")
      .def("reset", &sim::CoverageEnvironment::reset, "seed"_a = std::nullopt, py::call_guard<py::gil_scoped_release>())
      .def("step_to", [](sim::CoverageEnvironment& env, const DoubleArray& pose) {
        const Pose camera = poseFrom(pose, "action");
        sim::EnvironmentStep step;
        {
          py::gil_scoped_release release;
          step = env.stepTo(camera);
        }
        return stepDict(step);
      }, "pose"_a)
      .def("step_candidate", [](sim::CoverageEnvironment& env, std::size_t index) {
        sim::EnvironmentStep step;
        {
          py::gil_scoped_release release;
          step = env.stepCandidate(index);
        }
        return stepDict(step);
      }, "index"_a)
      .def("step_planner", [](sim::CoverageEnvironment& env) {
        sim::EnvironmentStep step;
        {
          py::gil_scoped_release release;
          step = env.stepPlanner();
        }
        return stepDict(step);
      })
      .def("candidates", [](sim::CoverageEnvironment& env) {
        std::vector<planning::Viewpoint> list;
        {
          py::gil_scoped_release release;
          list = env.candidateList();
        }
        py::list out;
        for (const planning::Viewpoint& v : list) out.append(viewpointDict(v));
        return out;
      })
      .def("observation", [](const sim::CoverageEnvironment& env, bool images) {
        const planning::Observation& o = env.observation();
        const map::MapCounts counts = env.map().counts();
        py::dict out("pose"_a = poseArray(env.cameraPose()), "joints"_a = vecArray(env.configuration()),
                     "map"_a = py::dict("known_voxels"_a = counts.known_voxels, "occupied_voxels"_a = counts.occupied_voxels,
                                        "roi_voxels"_a = counts.roi_voxels));
        if (images) {
          out["color"] = rgbArray(o.frame.color);
          out["depth"] = matArray(o.frame.depth.clone());
        }
        return out;
      }, "images"_a = true)
      .def("metrics", [](const sim::CoverageEnvironment& env) { return metricsDict(env.metrics()); })
      .def_property_readonly("plan_duration", &sim::CoverageEnvironment::planDuration)
      .def_property_readonly("budget", [](const sim::CoverageEnvironment& env) { return env.config().trial.budget; })
      .def_property_readonly("truncated", &sim::CoverageEnvironment::truncated)
      .def_property_readonly("seed", &sim::CoverageEnvironment::seed)
      .def_property_readonly("map", &sim::CoverageEnvironment::fruitMap, py::return_value_policy::reference_internal)
      .def("config_yaml", [](const sim::CoverageEnvironment& env) { return sim::trialConfigYaml(env.config()); });
}

}  // namespace
}  // namespace fruitcover::python

PYBIND11_MODULE(_core, m) {
  m.doc() = "fruitcover's C++ core (use the fruitcover package).";
  py::register_exception<fruitcover::InputError>(m, "InputError", PyExc_ValueError);
  fruitcover::python::bindScene(m);
  fruitcover::python::bindRenderer(m);
  fruitcover::python::bindMap(m);
  fruitcover::python::bindRobot(m);
  fruitcover::python::bindPlanning(m);
}
