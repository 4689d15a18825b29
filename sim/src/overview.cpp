#include "fruitcover/sim/overview.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>

// Drawn by hand with OpenCV rather than rendered with Embree: the views are orthographic (a
// plan and an elevation a person can read distances from), which the pinhole renderer is not,
// and a painter's algorithm over the plant triangles is fast enough (≈ 0.3 s for 350k).

namespace fruitcover::sim {
namespace {

constexpr int kPanelWidth = 800;
constexpr int kPanelHeight = 640;
constexpr int kLegendHeight = 60;

// An orthographic projection of world axes (u, v) onto a panel, v pointing up.
struct Projection {
  int u_axis = 0;
  int v_axis = 1;
  int depth_axis = 2;     ///< towards the viewer
  double depth_sign = 1;  ///< larger depth_sign · p[depth_axis] is nearer the viewer
  double u_min = 0, v_min = 0, scale = 1;
  int offset_x = 0;
  std::string title;

  cv::Point2f pixel(const Vec3& p) const {
    return {static_cast<float>(offset_x + 20 + (p[u_axis] - u_min) * scale),
            static_cast<float>(kPanelHeight - 20 - (p[v_axis] - v_min) * scale)};
  }
  double depth(const Vec3& p) const { return depth_sign * p[depth_axis]; }
};

Projection fit(int u_axis, int v_axis, int depth_axis, double depth_sign, const Aabb& region, int offset_x,
               std::string title) {
  Projection p{u_axis, v_axis, depth_axis, depth_sign, region.min[u_axis], region.min[v_axis], 1.0, offset_x, std::move(title)};
  const double u_extent = std::max(1e-3, region.max[u_axis] - region.min[u_axis]);
  const double v_extent = std::max(1e-3, region.max[v_axis] - region.min[v_axis]);
  p.scale = std::min((kPanelWidth - 40) / u_extent, (kPanelHeight - 60) / v_extent);
  // Centre the region in the panel.
  p.u_min -= ((kPanelWidth - 40) / p.scale - u_extent) / 2.0;
  p.v_min -= ((kPanelHeight - 60) / p.scale - v_extent) / 2.0;
  return p;
}

struct FlatTriangle {
  std::array<Vec3, 3> corners;
  cv::Scalar colour;
};

// The plants' triangles in world coordinates with a shaded colour (Lambert, light from above).
std::vector<FlatTriangle> plantTriangles(const scene::Scene& scene) {
  std::vector<FlatTriangle> out;
  const Vec3 light = Vec3(0.3, 0.2, 1.0).normalized();
  for (const scene::VisualInstance& instance : scene.visualInstances()) {
    if (!scene.models[instance.model_index].is_plant) continue;
    const scene::TriangleMesh& mesh = *instance.mesh;
    std::vector<Eigen::Vector3f> material_rgb;
    for (const scene::Material& m : mesh.materials) material_rgb.push_back(m.texture ? m.texture->meanRgb() : m.diffuse);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      FlatTriangle tri;
      for (int k = 0; k < 3; ++k) {
        tri.corners[static_cast<std::size_t>(k)] = instance.world_from_mesh * mesh.positions[mesh.triangles[t][static_cast<std::size_t>(k)]].cast<double>();
      }
      const Vec3 normal = (tri.corners[1] - tri.corners[0]).cross(tri.corners[2] - tri.corners[0]).normalized();
      const double shade = 0.45 + 0.55 * std::abs(normal.dot(light));
      const Eigen::Vector3f rgb = mesh.triangle_materials.empty() ? Eigen::Vector3f(0.4f, 0.5f, 0.2f)
                                                                  : material_rgb[mesh.triangle_materials[t]];
      tri.colour = cv::Scalar(255 * rgb.z() * shade, 255 * rgb.y() * shade, 255 * rgb.x() * shade);
      out.push_back(tri);
    }
  }
  return out;
}

void drawBox(cv::Mat& image, const Projection& p, const Aabb& box, const cv::Scalar& colour, int thickness) {
  const cv::Point2f a = p.pixel(box.min);
  const cv::Point2f b = p.pixel(box.max);
  cv::rectangle(image, cv::Point(static_cast<int>(std::min(a.x, b.x)), static_cast<int>(std::min(a.y, b.y))),
                cv::Point(static_cast<int>(std::max(a.x, b.x)), static_cast<int>(std::max(a.y, b.y))), colour, thickness,
                cv::LINE_AA);
}

cv::Scalar kindColour(const std::string& kind) {
  if (kind == "roi") return {0, 140, 255};          // orange
  if (kind == "exploration") return {200, 120, 30};  // blue
  if (kind == "m2s") return {200, 40, 200};          // magenta
  if (kind == "random") return {120, 120, 120};
  if (kind == "retreat") return {40, 160, 40};       // green
  if (kind == "sweep") return {150, 60, 170};        // purple
  return {0, 0, 0};                                  // start
}

void drawPanel(cv::Mat& image, const Projection& p, std::vector<FlatTriangle> triangles, const scene::GroundTruth& truth,
               const std::vector<bool>& detected, const std::vector<map::RoiCluster>& clusters, const TrialResult& result) {
  std::sort(triangles.begin(), triangles.end(), [&](const FlatTriangle& a, const FlatTriangle& b) {
    return p.depth(a.corners[0] + a.corners[1] + a.corners[2]) < p.depth(b.corners[0] + b.corners[1] + b.corners[2]);
  });
  for (const FlatTriangle& t : triangles) {
    std::array<cv::Point, 3> corners;
    for (std::size_t k = 0; k < 3; ++k) corners[k] = p.pixel(t.corners[k]);
    cv::fillConvexPoly(image, corners.data(), 3, t.colour, cv::LINE_8);
  }
  for (std::size_t f = 0; f < truth.fruits.size(); ++f) {
    drawBox(image, p, truth.fruits[f].box, detected[f] ? cv::Scalar(60, 180, 60) : cv::Scalar(0, 220, 255), 2);
  }
  for (const map::RoiCluster& c : clusters) drawBox(image, p, c.box, cv::Scalar(40, 40, 230), 1);
  for (std::size_t i = 1; i < result.rows.size(); ++i) {
    cv::line(image, p.pixel(result.rows[i - 1].camera.translation()), p.pixel(result.rows[i].camera.translation()),
             cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  for (const TrialRow& row : result.rows) {
    const Vec3 eye = row.camera.translation();
    const Vec3 ahead = eye + 0.08 * row.camera.linear().col(0);  // viewing direction (body x)
    cv::line(image, p.pixel(eye), p.pixel(ahead), kindColour(row.kind), 1, cv::LINE_AA);
    cv::circle(image, p.pixel(eye), row.kind == "start" ? 6 : 4, kindColour(row.kind), cv::FILLED, cv::LINE_AA);
  }
  cv::putText(image, p.title, cv::Point(p.offset_x + 20, 28), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  // A 10 cm scale bar.
  const int x0 = p.offset_x + kPanelWidth - 40 - static_cast<int>(0.1 * p.scale);
  cv::line(image, cv::Point(x0, kPanelHeight - 10), cv::Point(x0 + static_cast<int>(0.1 * p.scale), kPanelHeight - 10),
           cv::Scalar(0, 0, 0), 2);
  cv::putText(image, "10 cm", cv::Point(x0, kPanelHeight - 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void drawLegend(cv::Mat& image, const TrialResult& result) {
  const int y = kPanelHeight + 25;
  int x = 20;
  const auto item = [&](const cv::Scalar& colour, bool box, const std::string& text) {
    if (box) {
      cv::rectangle(image, cv::Point(x, y - 10), cv::Point(x + 14, y + 4), colour, 2);
    } else {
      cv::circle(image, cv::Point(x + 7, y - 3), 5, colour, cv::FILLED, cv::LINE_AA);
    }
    cv::putText(image, text, cv::Point(x + 20, y), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 30 + static_cast<int>(text.size()) * 9;
  };
  for (const char* kind : {"start", "roi", "exploration", "m2s", "random", "retreat", "sweep"}) item(kindColour(kind), false, std::string(kind) + " view");
  item(cv::Scalar(60, 180, 60), true, "true fruit (detected)");
  item(cv::Scalar(0, 220, 255), true, "true fruit (missed)");
  item(cv::Scalar(40, 40, 230), true, "ROI cluster");
  const TrialRow& last = result.rows.back();
  cv::putText(image,
              fmt::format("{} motions, {:.1f} s plan time: detected ROIs {} / {}, covered ROI volume {:.3f}, surface coverage {:.3f}",
                          result.rows.size() - 1, last.plan_duration_s, last.metrics.detected_rois, last.metrics.gt_fruits,
                          last.metrics.covered_roi_volume, last.metrics.mean_surface_coverage),
              cv::Point(20, y + 26), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

cv::Mat drawOverview(const scene::Scene& scene, const scene::GroundTruth& truth, const TrialResult& result,
                     const fruits::FruitMap& fruit_map, const eval::MetricParams& metric_params) {
  const map::RoiMap& map = fruit_map.roi();
  Aabb region = scene.plantBounds();
  for (const TrialRow& row : result.rows) region.extend(row.camera.translation());
  region = Aabb{region.min - Vec3::Constant(0.05), region.max + Vec3::Constant(0.05)};
  const std::vector<map::RoiCluster> clusters = map.clusters(metric_params.min_cluster_voxels);
  // Detected by the same evaluation as the trial's metrics (the authors' matching).
  std::vector<bool> detected(truth.fruits.size(), false);
  const eval::Metrics metrics = eval::evaluate(fruit_map, truth, metric_params);
  for (std::size_t f = 0; f < metrics.fruits.size() && f < detected.size(); ++f) detected[f] = metrics.fruits[f].detected;
  // Side view along the plants' longer horizontal extent, seen from the smaller-coordinate side.
  const Aabb plants = scene.plantBounds();
  const bool along_x = plants.max.x() - plants.min.x() >= plants.max.y() - plants.min.y();
  const std::vector<FlatTriangle> triangles = plantTriangles(scene);
  cv::Mat image(kPanelHeight + kLegendHeight, 2 * kPanelWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  drawPanel(image, fit(0, 1, 2, 1.0, region, 0, "from above (x right, y up)"), triangles, truth, detected, clusters, result);
  drawPanel(image,
            along_x ? fit(0, 2, 1, -1.0, region, kPanelWidth, "from the side (x right, z up)")
                    : fit(1, 2, 0, 1.0, region, kPanelWidth, "from the side (y right, z up)"),
            triangles, truth, detected, clusters, result);
  cv::line(image, cv::Point(kPanelWidth, 0), cv::Point(kPanelWidth, kPanelHeight), cv::Scalar(200, 200, 200), 1);
  drawLegend(image, result);
  return image;
}

}  // namespace fruitcover::sim
