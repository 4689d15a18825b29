#include "fruitcover/sim/viewer.hpp"

#include "fruitcover/core/text.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/csv_table.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/eval/metrics.hpp"
#include "fruitcover/outputs/metrics_table.hpp"
#include "fruitcover/robot/collision.hpp"
#include "fruitcover/sim/trial.hpp"
#include "viewer_script.hpp"  // generated from sim/viewer/viewer.js

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <sstream>

namespace fruitcover::sim {
namespace {

using nlohmann::json;

// A checked CSV table as {column: [values]}: the text columns as strings, every other cell as
// the finite number CsvTable::number has checked it to be.
json csvColumns(const CsvTable& table, const std::vector<std::string_view>& text_columns) {
  json out = json::object();
  for (std::size_t c = 0; c < table.header().size(); ++c) {
    const std::string& name = table.header()[c];
    const bool text = std::find(text_columns.begin(), text_columns.end(), name) != text_columns.end();
    json values = json::array();
    for (std::size_t row = 0; row < table.rowCount(); ++row) {
      if (text) {
        values.push_back(table.cell(row, c));
      } else {
        values.push_back(table.number(row, c));
      }
    }
    out[name] = std::move(values);
  }
  return out;
}

// metrics.csv's text columns, as declared.
std::vector<std::string_view> metricsTextColumns() {
  std::vector<std::string_view> names;
  for (const DeclaredColumn& c : outputs::metricsCsvColumns()) {
    if (c.type == ColumnType::Text) names.push_back(c.column.name);
  }
  return names;
}

std::array<double, 3> triple(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// Voxels for the page, by their map keys (three little-endian uint16 each, base64): a voxel's centre
// is key_origin + key × resolution exactly, and the page hands the keys to WebGL as they are (the
// points' object transform scales them), so it decodes hundreds of thousands of voxels without a
// loop over them. The same centres as a JSON array of millimetres took Chromium a second to parse.
// Plain voxels come first, then ROI voxels; each kind ordered by the row after which the voxel was
// first occupied, so the slider shows a prefix of each (`plain_up_to[k]`, `roi_up_to[k]`: how many
// are occupied after row k).
json voxelData(const fruits::FruitMap& fruit_map, const std::vector<fruits::FruitInstance>& instances,
               const std::unordered_map<std::uint64_t, int>* first_row) {
  const map::RoiMap& map = fruit_map.roi();
  struct PageVoxel {
    map::Key key;
    int row = 0;
    bool roi = false;
    int instance = 0;
  };
  std::vector<PageVoxel> voxels;
  for (const fruits::FruitVoxel& v : fruit_map.fruitVoxels(instances)) {
    PageVoxel page{map::Key(0, 0, 0), 0, v.roi, v.instance};
    if (!map.keyOf(v.center, page.key)) continue;  // a leaf's centre is always inside the map
    if (first_row != nullptr) {
      const auto it = first_row->find(sim::viewerVoxelKey(page.key));
      page.row = it == first_row->end() ? 0 : std::max(it->second, 0);
    }
    voxels.push_back(page);
  }
  std::stable_sort(voxels.begin(), voxels.end(),
                   [](const PageVoxel& a, const PageVoxel& b) { return std::pair(a.roi, a.row) < std::pair(b.roi, b.row); });
  std::string keys;
  keys.reserve(voxels.size() * 6);
  json roi_instance = json::array();
  int rows = 0;
  std::array<Vec3, 2> lo{Vec3::Constant(kMaxWorldCoordinate), Vec3::Constant(kMaxWorldCoordinate)};
  std::array<Vec3, 2> hi{Vec3::Constant(-kMaxWorldCoordinate), Vec3::Constant(-kMaxWorldCoordinate)};
  std::size_t plain = 0;
  for (const PageVoxel& v : voxels) {
    for (int k = 0; k < 3; ++k) {
      keys += static_cast<char>(v.key[k] & 0xFFU);
      keys += static_cast<char>((v.key[k] >> 8U) & 0xFFU);
    }
    rows = std::max(rows, v.row + 1);
    const Vec3 center = map.centerOf(v.key);
    lo[v.roi] = lo[v.roi].cwiseMin(center);
    hi[v.roi] = hi[v.roi].cwiseMax(center);
    if (v.roi) {
      roi_instance.push_back(v.instance);
    } else {
      ++plain;
    }
  }
  json out = {{"resolution", map.resolution()}, {"key_origin", triple(map.centerOf(map::Key(0, 0, 0)))},
              {"count", voxels.size()},        {"plain_count", plain},
              {"keys_b64", base64(keys)},      {"roi_instance", roi_instance}};
  for (const bool roi : {false, true}) {
    const bool any = roi ? plain < voxels.size() : plain > 0;
    out[roi ? "roi_bounds" : "plain_bounds"] = any ? json{triple(lo[roi]), triple(hi[roi])} : json(nullptr);
  }
  if (first_row != nullptr) {
    std::vector<std::size_t> plain_up_to(rows, 0);
    std::vector<std::size_t> roi_up_to(rows, 0);
    for (const PageVoxel& v : voxels) ++(v.roi ? roi_up_to : plain_up_to)[v.row];
    std::partial_sum(plain_up_to.begin(), plain_up_to.end(), plain_up_to.begin());
    std::partial_sum(roi_up_to.begin(), roi_up_to.end(), roi_up_to.begin());
    out["plain_up_to"] = plain_up_to;
    out["roi_up_to"] = roi_up_to;
  }
  return out;
}

json instanceData(const std::vector<fruits::FruitInstance>& instances, const eval::Metrics* metrics) {
  json out = json::array();
  for (std::size_t k = 0; k < instances.size(); ++k) {
    const fruits::FruitInstance& f = instances[k];
    json rotation = json::array();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rotation.push_back(f.shape.rotation(r, c));
    }
    json entry = {{"id", f.id},         {"center", triple(f.shape.center)}, {"axes", triple(f.shape.axes)},
                  {"rotation", rotation}, {"volume_m3", f.volume},          {"voxels", f.voxels.size()},
                  {"surface_seen", f.surface_seen}};
    if (metrics != nullptr && k < metrics->instance_scores.size()) entry["fruit_id"] = metrics->instance_scores[k].fruit_id;
    out.push_back(std::move(entry));
  }
  return out;
}

json truthData(const scene::GroundTruth& truth, const eval::Metrics& metrics) {
  json out = json::array();
  for (std::size_t i = 0; i < truth.fruits.size(); ++i) {
    const scene::Fruit& f = truth.fruits[i];
    json entry = {{"id", f.id}, {"plant", f.plant}, {"box_min", triple(f.box.min)}, {"box_max", triple(f.box.max)}};
    if (i < metrics.fruits.size()) {
      const eval::FruitScore& s = metrics.fruits[i];
      entry["detected"] = s.instance != 0;
      entry["detected_roi"] = s.detected;
      entry["instance"] = s.instance;
      entry["surface_seen"] = s.surface_coverage;
      entry["center_error_m"] = s.instance != 0 ? json(s.instance_center_error) : json(nullptr);
      entry["volume_error"] = s.instance != 0 ? json(s.instance_volume_error) : json(nullptr);
    }
    out.push_back(std::move(entry));
  }
  return out;
}

// The robot at each trajectory row: its link capsules ([ax, ay, az, bx, by, bz, radius] per link)
// from the row's q columns, and its fixed structure (the pole as a box, the gantry's travel as a box
// of the arm base's reach). Rows without a full configuration get no arm.
json robotData(const std::vector<robot::RobotModel>& robots, const json& trajectory) {
  std::vector<robot::CollisionModel> collisions;
  for (const robot::RobotModel& robot : robots) collisions.emplace_back(robot);
  json poses = json::array();
  const std::size_t rows = trajectory.contains("step") ? trajectory["step"].size() : 0;
  for (std::size_t row = 0; row < rows; ++row) {
    std::size_t aisle = 0;
    if (trajectory.contains("aisle") && row < trajectory["aisle"].size() && trajectory["aisle"][row].is_number()) {
      aisle = static_cast<std::size_t>(std::max(0.0, trajectory["aisle"][row].get<double>()));
    }
    json links = json::array();
    if (aisle >= robots.size()) {
      poses.push_back(std::move(links));  // an aisle the configuration has no rail for: no arm
      continue;
    }
    const robot::RobotModel& robot = robots[aisle];
    robot::Configuration q(robot.dof());
    bool complete = true;
    for (int i = 0; i < robot.dof() && complete; ++i) {
      const std::string column = fmt::format("q{}", i + 1);
      complete = trajectory.contains(column) && row < trajectory[column].size() && trajectory[column][row].is_number();
      if (complete) q[i] = trajectory[column][row].get<double>();
    }
    if (complete) {
      for (const robot::Capsule& c : collisions[aisle].capsules(q)) {
        links.push_back({c.a.x(), c.a.y(), c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius});
      }
    }
    poses.push_back(std::move(links));
  }
  json boxes = json::array();
  for (const robot::RobotModel& robot : robots) {
    // The trolley's column stands wherever it is; drawn once, at the start, in the first aisle.
    if (&robot == &robots.front()) {
      for (const robot::StaticBox& b : robot::baseStructure(robot)) {
        boxes.push_back({{"center", triple(b.pose.translation())}, {"size", triple(b.size)}, {"kind", "pole"}});
      }
    }
    if (robot.hasGantry()) {
      const Vec3 lo = robot.base().gantry_lower;
      const Vec3 hi = robot.base().gantry_upper;
      boxes.push_back({{"center", triple(0.5 * (lo + hi))}, {"size", triple(hi - lo)}, {"kind", "gantry travel"}});
    } else if (robot.base().type == robot::BaseType::Rail) {
      // The rail on the floor under the trolley's path.
      const Vec3 start = robot.base().rail_origin;
      const double length = robot.base().rail_length;
      boxes.push_back({{"center", triple(Vec3(start.x() + 0.5 * length, start.y(), 0.05))},
                       {"size", triple(Vec3(length, 0.3, 0.1))},
                       {"kind", "rail"}});
    }
  }
  return {{"base", robots.front().base().name()}, {"aisles", robots.size()}, {"links_by_row", poses}, {"structure", boxes}};
}


std::string readText(const std::filesystem::path& path) {
  requireReadableFile(path, "three.js file");
  return readFile(path);
}

// "</script" inside inlined text would end the script element early.
std::string scriptSafe(std::string text) {
  for (std::size_t at = text.find("</script"); at != std::string::npos; at = text.find("</script", at + 2)) {
    text.replace(at, 2, "<\\/");
  }
  return text;
}

}  // namespace

std::filesystem::path threeJsDir() {
  if (const char* dir = std::getenv("FRUITCOVER_THREE_DIR"); dir != nullptr && *dir != '\0') return dir;
  const std::filesystem::path debian = "/usr/share/javascript/three";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(debian / "three.min.js", ec)) {
    throw InputError("the viewer needs three.js: install Debian's libjs-three (scripts/setup.sh does) or set "
                     "FRUITCOVER_THREE_DIR to a folder with three.min.js and examples/js/controls/OrbitControls.js");
  }
  return debian;
}

std::string viewerHtml(const ViewerInput& input) {
  if (input.map == nullptr) throw std::invalid_argument("viewerHtml: no map");
  const std::vector<fruits::FruitInstance> instances = input.map->fruitInstances();
  json data = {{"title", input.title}, {"voxels", voxelData(*input.map, instances, input.voxel_first_row)}};
  std::optional<eval::Metrics> metrics;
  if (input.truth != nullptr) {
    metrics = eval::Evaluator(*input.truth, input.map->roi().resolution()).evaluate(*input.map);
    data["truth"] = truthData(*input.truth, *metrics);
  }
  data["instances"] = instanceData(instances, metrics ? &*metrics : nullptr);
  if (!input.metrics_csv.empty()) {
    data["metrics"] = csvColumns(outputs::parseMetricsCsv(input.metrics_csv, input.metrics_source), metricsTextColumns());
  }
  if (!input.trajectory_csv.empty()) {
    data["trajectory"] = csvColumns(CsvTable::parse(input.trajectory_csv, input.trajectory_source), {"kind"});
  }
  if (!input.robots.empty()) data["robot"] = robotData(input.robots, data.value("trajectory", json::object()));
  const std::filesystem::path three = threeJsDir();
  const std::string title = htmlEscape(input.title);
  std::string html = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + title +
                     " — fruitcover</title>\n<style>body{margin:0;font:13px sans-serif;display:flex;height:100vh}"
                     "#view{flex:1}#side{width:330px;padding:8px;overflow:auto;background:#fff}"
                     "#layers label{display:block}#state{display:none}canvas#chart{border:1px solid #ccc}</style></head>\n"
                     "<body><div id=\"view\"></div><div id=\"side\"><h3>" + title + "</h3>"
                     "<div id=\"layers\"></div><p><input id=\"step\" type=\"range\" min=\"0\" value=\"0\" style=\"width:100%\">"
                     "<br><span id=\"readout\"></span></p><canvas id=\"chart\" width=\"310\" height=\"160\"></canvas>"
                     "<p style=\"color:#666\">red: covered ROI volume; green: detected fruits. Boxes: true fruits, green "
                     "detected, blue missed; orange shapes: fruit instances. Frusta: orange ROI, blue exploration, green retreat, purple sweep, teal "
                     "3D Move to See. Grey: the robot (its collision capsules). Click a box for its fruit.</p><p id=\"fruit\"></p><pre id=\"state\"></pre></div>\n";
  // First: collect uncaught errors and console warnings/errors, so a test (or a user) can read them
  // from the page's reported state.
  html += "<script>window.fruitcoverErrors = [];window.addEventListener('error', function (e) { "
          "window.fruitcoverErrors.push(String(e.message)); });['error', 'warn'].forEach(function (level) { "
          "const original = console[level]; console[level] = function () { window.fruitcoverErrors.push(level + ': ' + "
          "Array.prototype.join.call(arguments, ' ')); original.apply(console, arguments); }; });</script>\n";
  html += "<script>" + scriptSafe(readText(three / "three.min.js")) + "</script>\n";
  html += "<script>" + scriptSafe(readText(three / "examples/js/controls/OrbitControls.js")) + "</script>\n";
  html += "<script>window.FRUITCOVER_DATA = " + scriptSafe(data.dump()) + ";</script>\n";
  html += "<script>" + std::string(kViewerScript) + "</script>\n</body></html>\n";  // sim/viewer/viewer.js
  return html;
}

}  // namespace fruitcover::sim
