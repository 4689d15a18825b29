#include "common.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/scene/ground_truth.hpp"
#include "fruitcover/sensor/image_io.hpp"
#include "fruitcover/renderer/renderer.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>

namespace fruitcover::cli {
namespace {

nlohmann::json cameraJson(const Pose& pose, const sensor::CameraIntrinsics& k) {
  const auto p = xyzRpyFromPose(pose);
  const Eigen::Quaterniond q(pose.linear());
  return {{"pose_xyz_rpy", {p[0], p[1], p[2], p[3], p[4], p[5]}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"frame", "camera body: x forward, y left, z up"},
          {"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"min_depth", k.min_depth},
          {"max_depth", k.max_depth}};
}

}  // namespace

CommandRunner addRenderCommand(CLI::App& app) {
  CLI::App* command = app.add_subcommand(
      "render", "Render the RGB-D camera (and the 3×3 camera array) from one pose into PNG files");
  auto options = std::make_shared<SceneOptions>();
  auto look_at = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto array = std::make_shared<bool>(false);
  auto noise = std::make_shared<double>(0.0);
  options->add(*command);
  command->add_option("--look-at", *look_at, "camera eye and target in the world frame: \"ex ey ez tx ty tz\"")
      ->required();
  command->add_option("--out", *out, "output folder for color.png, depth.png (16-bit mm), labels.png (16-bit ids)")
      ->required();
  command->add_flag("--array", *array, "also write array_0.png … array_8.png (centre camera = array_4.png)");
  command->add_option("--depth-noise", *noise, "depth noise σ at 1 m in metres (grows with depth²); default none")
      ->check(finiteRange(0.0, 0.1));
  return [options, look_at, out, array, noise]() {
    const Pose pose = parseLookAt(*look_at, "--look-at");
    scene::MeshLibrary meshes;
    const scene::Scene s = scene::loadScene(options->request(), meshes);
    const scene::GroundTruth truth = scene::extractGroundTruth(s);
    sensor::RenderOptions render_options;
    render_options.depth_noise_at_1m = *noise;
    const sensor::Renderer renderer(s, truth, render_options);
    const auto start = std::chrono::steady_clock::now();
    const sensor::RenderedFrame rendered = renderer.renderRgbd(pose);
    const sensor::RgbdFrame& frame = rendered.frame;
    const double frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::filesystem::path folder(*out);
    sensor::writeColorPng(folder / "color.png", frame.color);
    sensor::writeDepthPng(folder / "depth.png", frame.depth);
    sensor::writeLabelPng(folder / "labels.png", rendered.labels);
    nlohmann::json meta = {{"scene", s.name}, {"camera", cameraJson(pose, frame.intrinsics)}};
    if (*array) {
      const sensor::ArrayImages images = renderer.renderArray(pose);
      nlohmann::json cameras = nlohmann::json::array();
      for (int i = 0; i < sensor::kArrayCameras; ++i) {
        sensor::writeColorPng(folder / fmt::format("array_{}.png", i), images.color[static_cast<std::size_t>(i)]);
        cameras.push_back(cameraJson(images.poses[static_cast<std::size_t>(i)], frame.intrinsics));
      }
      meta["array"] = cameras;
    }
    writeFileAtomic(folder / "camera.json", meta.dump(2) + "\n");
    const int fruit_pixels = cv::countNonZero(rendered.labels);
    spdlog::info("rendered {}×{} in {:.1f} ms: {} fruit pixels, {} with depth; wrote {}", frame.intrinsics.width,
                 frame.intrinsics.height, frame_ms, fruit_pixels,
                 frame.depth.total() - static_cast<std::size_t>(cv::countNonZero(frame.depth != frame.depth)),
                 folder.string());
    return 0;
  };
}

}  // namespace fruitcover::cli
