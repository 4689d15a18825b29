#include "fruitcover/scene/sdf_loader.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"
#include "fruitcover/core/geometry.hpp"
#include "fruitcover/core/text.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>

namespace fruitcover::scene {
namespace fs = std::filesystem;
using tinyxml2::XMLElement;

ModelPath ModelPath::withEnvironment(const std::vector<fs::path>& extra) {
  ModelPath result{extra};
  if (const char* env = std::getenv("GAZEBO_MODEL_PATH"); env != nullptr) {
    std::stringstream stream(env);
    std::string folder;
    while (std::getline(stream, folder, ':')) {
      if (!folder.empty()) {
        result.folders.emplace_back(folder);
      }
    }
  }
  return result;
}

fs::path ModelPath::findModel(const std::string& name) const {
  std::error_code ec;
  for (const fs::path& folder : folders) {
    if (fs::is_directory(folder / name, ec)) {
      return folder / name;
    }
  }
  return {};
}

std::string ModelPath::describe() const {
  if (folders.empty()) {
    return "no folders: pass --model-path DIR or set GAZEBO_MODEL_PATH";
  }
  std::vector<std::string> names;
  for (const fs::path& folder : folders) {
    names.push_back(folder.string());
  }
  return fmt::format("{}", fmt::join(names, ", "));
}

namespace {

// One open SDF file: the document and its location, for resolving relative paths and messages.
struct SdfFile {
  fs::path path;
  tinyxml2::XMLDocument doc;
};

class SdfParser {
 public:
  SdfParser(const ModelPath& model_path, MeshLibrary& meshes) : model_path_(model_path), meshes_(meshes) {}

  Scene parseWorldFile(const fs::path& path) {
    std::error_code ec;
    include_chain_.push_back(fs::weakly_canonical(path, ec));
    const std::unique_ptr<SdfFile> file = open(path);
    const XMLElement* sdf = rootSdf(*file);
    Scene scene;
    scene.source = path.string();
    if (const XMLElement* world = sdf->FirstChildElement("world"); world != nullptr) {
      scene.name = attribute(world, "name", "world");
      parseWorld(*file, world, scene);
    } else if (const XMLElement* model = sdf->FirstChildElement("model"); model != nullptr) {
      scene.name = attribute(model, "name", "model");
      parseModel(*file, model, Pose::Identity(), "", scene);
    } else {
      fail(*file, sdf, "expected a <world> or <model> inside <sdf>");
    }
    return scene;
  }

 private:
  [[noreturn]] static void fail(const SdfFile& file, const XMLElement* element, const std::string& message) {
    throw InputError(fmt::format("{}:{}: <{}>: {}", file.path.string(), element->GetLineNum(), element->Name(), message));
  }

  static std::string attribute(const XMLElement* element, const char* name, const std::string& fallback) {
    const char* value = element->Attribute(name);
    return value != nullptr ? std::string(value) : fallback;
  }

  static std::string text(const XMLElement* element) {
    const char* t = element->GetText();
    return t != nullptr ? std::string(t) : std::string();
  }

  static std::unique_ptr<SdfFile> open(const fs::path& path) {
    auto file = std::make_unique<SdfFile>();
    file->path = path;
    requireReadableFile(path, "SDF file");
    const tinyxml2::XMLError loaded = file->doc.LoadFile(path.c_str());
    if (loaded == tinyxml2::XML_ERROR_FILE_NOT_FOUND || loaded == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED ||
        loaded == tinyxml2::XML_ERROR_FILE_READ_ERROR) {
      throw InputError(fmt::format("{}: cannot read the SDF file", path.string()));
    }
    if (loaded != tinyxml2::XML_SUCCESS) {
      throw InputError(fmt::format("{}:{}: malformed XML: {}", path.string(), file->doc.ErrorLineNum(),
                                   file->doc.ErrorStr()));
    }
    return file;
  }

  static const XMLElement* rootSdf(const SdfFile& file) {
    const XMLElement* sdf = file.doc.FirstChildElement("sdf");
    if (sdf == nullptr) {
      const XMLElement* root = file.doc.RootElement();
      throw InputError(fmt::format("{}:{}: expected an <sdf> root element, got <{}>", file.path.string(),
                                   root != nullptr ? root->GetLineNum() : 1, root != nullptr ? root->Name() : ""));
    }
    const std::string version = attribute(sdf, "version", "");
    if (version.empty()) {
      spdlog::warn("{}: <sdf> has no version attribute; reading it as SDF 1.6", file.path.string());
    } else if (std::strtod(version.c_str(), nullptr) < 1.4 - 1e-9 || std::strtod(version.c_str(), nullptr) > 1.9 + 1e-9) {
      spdlog::warn("{}: SDF version {} is outside the tested range 1.4–1.7", file.path.string(), version);
    }
    return sdf;
  }

  static std::vector<double> numbers(const SdfFile& file, const XMLElement* element, std::size_t count) {
    const ParsedNumbers parsed = parseFiniteNumbers(text(element));
    if (parsed.bad_token) {
      fail(file, element, fmt::format("expected {} finite numbers, got '{}'", count, text(element)));
    }
    const std::vector<double>& values = parsed.values;
    if (values.size() != count) {
      fail(file, element, fmt::format("expected {} finite numbers, got '{}'", count, text(element)));
    }
    return values;
  }

  // An RGBA colour: four numbers in [0, 1], as YAML scenes take them (outside, they were clamped
  // without a word).
  static std::vector<double> colour(const SdfFile& file, const XMLElement* element) {
    const std::vector<double> c = numbers(file, element, 4);
    if (std::any_of(c.begin(), c.end(), [](double v) { return v < 0.0 || v > 1.0; })) {
      fail(file, element, fmt::format("expected an RGBA colour of 4 numbers in [0, 1], got '{}'", text(element)));
    }
    return c;
  }

  // Sizes of shapes and scales: above 0 and at most `most`.
  static double length(const SdfFile& file, const XMLElement* parent, const char* child, double most = kMaxShapeSize) {
    const XMLElement* element = parent->FirstChildElement(child);
    if (element == nullptr) {
      fail(file, parent, fmt::format("missing <{}>", child));
    }
    const double v = numbers(file, element, 1)[0];
    if (!(v > 0.0) || v > most) {
      fail(file, element, fmt::format("expected a length in (0, {}] m, got {}", most, v));
    }
    return v;
  }
  static constexpr double kMaxShapeSize = 1e4;  ///< the world's own extent
  static constexpr double kMaxScale = 1e3;

  // <pose> of `element` relative to its parent frame (identity when absent).
  static Pose pose(const SdfFile& file, const XMLElement* element) {
    const XMLElement* pose_element = element->FirstChildElement("pose");
    if (pose_element == nullptr) {
      return Pose::Identity();
    }
    for (const char* frame_attribute : {"frame", "relative_to"}) {
      const std::string frame = attribute(pose_element, frame_attribute, "");
      if (!frame.empty()) {
        fail(file, pose_element,
             fmt::format("{}='{}' is not supported: fruitcover reads poses relative to the parent element only",
                         frame_attribute, frame));
      }
    }
    const std::vector<double> v = numbers(file, pose_element, 6);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(v[static_cast<std::size_t>(i)]) > kMaxWorldCoordinate) {
        fail(file, pose_element, fmt::format("position {} is outside the world (within ±{} m)", v[static_cast<std::size_t>(i)],
                                             kMaxWorldCoordinate));
      }
      if (std::abs(v[static_cast<std::size_t>(i + 3)]) > 1e3) {
        fail(file, pose_element, fmt::format("angle {} rad is not plausible (within ±1000 rad)", v[static_cast<std::size_t>(i + 3)]));
      }
    }
    return poseFromXyzRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
  }

  void parseWorld(const SdfFile& file, const XMLElement* world, Scene& scene) {
    if (const XMLElement* scene_element = world->FirstChildElement("scene"); scene_element != nullptr) {
      if (const XMLElement* bg = scene_element->FirstChildElement("background"); bg != nullptr) {
        const auto c = numbers(file, bg, 4);
        scene.background = Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      }
      if (const XMLElement* ambient = scene_element->FirstChildElement("ambient"); ambient != nullptr) {
        const auto c = colour(file, ambient);
        scene.ambient = Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      }
    }
    for (const XMLElement* e = world->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (tag == "model") {
        parseModel(file, e, Pose::Identity(), "", scene);
      } else if (tag == "include") {
        parseInclude(file, e, Pose::Identity(), "", scene);
      }
    }
    // Gazebo applies the <state> block on load: its model poses are the ones that count.
    for (const XMLElement* state = world->FirstChildElement("state"); state != nullptr;
         state = state->NextSiblingElement("state")) {
      applyState(file, state, scene);
    }
  }

  void applyState(const SdfFile& file, const XMLElement* state, Scene& scene) {
    for (const XMLElement* m = state->FirstChildElement("model"); m != nullptr; m = m->NextSiblingElement("model")) {
      const std::string name = attribute(m, "name", "");
      const int index = scene.findModel(name);
      if (index < 0) {
        spdlog::warn("{}:{}: <state> names model '{}' that the world does not define; ignored", file.path.string(),
                     m->GetLineNum(), name);
        continue;
      }
      if (m->FirstChildElement("pose") != nullptr) {
        const Pose new_pose = pose(file, m);
        Model& model = scene.models[static_cast<std::size_t>(index)];
        const Pose change = new_pose * model.world_from_model.inverse();
        // Nested models ("name::child") move with their parent.
        for (Model& other : scene.models) {
          if (other.name == name || other.name.rfind(name + "::", 0) == 0) {
            other.world_from_model = change * other.world_from_model;
          }
        }
      }
      if (const XMLElement* scale = m->FirstChildElement("scale"); scale != nullptr) {
        const auto s = numbers(file, scale, 3);
        if (std::abs(s[0] - 1) > 1e-9 || std::abs(s[1] - 1) > 1e-9 || std::abs(s[2] - 1) > 1e-9) {
          fail(file, scale, "model scaling in <state> is not supported (only 1 1 1)");
        }
      }
    }
  }

  // The chain of files being included, outermost first: a model that includes itself, directly or
  // through others, would recurse until the stack overflows.
  std::vector<fs::path> include_chain_;
  int model_depth_ = 0;
  static constexpr std::size_t kMaxIncludeDepth = 32;
  static constexpr int kMaxModelDepth = 64;

  std::string chainText(const fs::path& last) const {
    std::string text;
    for (const fs::path& p : include_chain_) text += p.string() + " → ";
    return text + last.string();
  }

  void parseInclude(const SdfFile& file, const XMLElement* include, const Pose& parent, const std::string& prefix,
                    Scene& scene) {
    const XMLElement* uri_element = include->FirstChildElement("uri");
    if (uri_element == nullptr) {
      fail(file, include, "missing <uri>");
    }
    const std::string uri = text(uri_element);
    const fs::path model_dir = resolveModelFolder(file, uri_element, uri);
    const fs::path sdf_path = modelSdfFile(file, uri_element, model_dir);
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(sdf_path, ec);
    if (std::find(include_chain_.begin(), include_chain_.end(), canonical) != include_chain_.end()) {
      fail(file, uri_element, fmt::format("include cycle: {}", chainText(canonical)));
    }
    if (include_chain_.size() >= kMaxIncludeDepth) {
      fail(file, uri_element, fmt::format("includes nested deeper than {}: {}", kMaxIncludeDepth, chainText(canonical)));
    }
    include_chain_.push_back(canonical);
    struct PopOnExit {
      std::vector<fs::path>& chain;
      ~PopOnExit() { chain.pop_back(); }
    } pop{include_chain_};
    const std::unique_ptr<SdfFile> included = open(sdf_path);
    const XMLElement* sdf = rootSdf(*included);
    const XMLElement* model = sdf->FirstChildElement("model");
    if (model == nullptr) {
      fail(*included, sdf, "expected a <model> inside <sdf>");
    }
    const std::size_t first = scene.models.size();
    const std::string original_name = attribute(model, "name", "model");
    parseModel(*included, model, parent, prefix, scene);
    // <include> overrides the name, pose and static flag of the included model.
    const XMLElement* name_element = include->FirstChildElement("name");
    const std::string name = name_element != nullptr ? text(name_element) : original_name;
    const Pose include_pose = pose(file, include);
    const Pose model_pose = pose(*included, model);
    const XMLElement* static_element = include->FirstChildElement("static");
    for (std::size_t i = first; i < scene.models.size(); ++i) {
      Model& m = scene.models[i];
      m.name = prefix + name + m.name.substr(prefix.size() + original_name.size());
      if (include->FirstChildElement("pose") != nullptr) {
        // Replace the model's own pose by the include's: world = parent ∘ include ∘ (rest).
        m.world_from_model = parent * include_pose * model_pose.inverse() * parent.inverse() * m.world_from_model;
      }
      if (static_element != nullptr) {
        m.is_static = text(static_element) == "1" || text(static_element) == "true";
      }
    }
  }

  fs::path resolveModelFolder(const SdfFile& file, const XMLElement* element, const std::string& uri) const {
    if (uri.rfind("model://", 0) == 0) {
      const std::string rest = uri.substr(8);
      const std::string name = rest.substr(0, rest.find('/'));
      const fs::path folder = model_path_.findModel(name);
      if (folder.empty()) {
        fail(file, element,
             fmt::format("cannot resolve '{}': model '{}' not found in the model path (searched: {})", uri, name,
                         model_path_.describe()));
      }
      return folder;
    }
    fs::path local = uri.rfind("file://", 0) == 0 ? fs::path(uri.substr(7)) : fs::path(uri);
    if (local.is_relative()) {
      local = file.path.parent_path() / local;
    }
    std::error_code ec;
    if (!fs::exists(local, ec)) {
      fail(file, element, fmt::format("cannot resolve '{}': {} does not exist", uri, local.string()));
    }
    return local;
  }

  // model.config names the SDF file of a model folder; model.sdf is the fallback.
  static fs::path modelSdfFile(const SdfFile& file, const XMLElement* element, const fs::path& model_dir) {
    std::error_code ec;
    if (fs::is_regular_file(model_dir, ec)) {
      return model_dir;
    }
    tinyxml2::XMLDocument config;
    const fs::path config_path = model_dir / "model.config";
    if (fs::is_regular_file(config_path, ec) && config.LoadFile(config_path.c_str()) == tinyxml2::XML_SUCCESS) {
      const XMLElement* model = config.FirstChildElement("model");
      fs::path best;
      double best_version = -1.0;
      for (const XMLElement* sdf = model != nullptr ? model->FirstChildElement("sdf") : nullptr; sdf != nullptr;
           sdf = sdf->NextSiblingElement("sdf")) {
        const double version = std::strtod(attribute(sdf, "version", "0").c_str(), nullptr);
        if (version <= 1.7 + 1e-9 && version > best_version && !text(sdf).empty()) {
          best_version = version;
          best = model_dir / text(sdf);
        }
      }
      if (!best.empty()) {
        return best;
      }
    }
    if (fs::is_regular_file(model_dir / "model.sdf", ec)) {
      return model_dir / "model.sdf";
    }
    fail(file, element, fmt::format("model folder {} has neither a usable model.config nor model.sdf",
                                     model_dir.string()));
  }

  fs::path resolveMeshPath(const SdfFile& file, const XMLElement* element, const std::string& uri) const {
    if (uri.rfind("model://", 0) == 0) {
      const std::string rest = uri.substr(8);
      const std::size_t slash = rest.find('/');
      const fs::path folder = resolveModelFolder(file, element, uri);
      return slash == std::string::npos ? folder : folder / rest.substr(slash + 1);
    }
    return resolveModelFolder(file, element, uri);
  }

  void parseModel(const SdfFile& file, const XMLElement* element, const Pose& parent, const std::string& prefix,
                  Scene& scene) {
    if (model_depth_ >= kMaxModelDepth) {
      fail(file, element, fmt::format("models nested deeper than {}", kMaxModelDepth));
    }
    ++model_depth_;
    struct LeaveOnExit {
      int& depth;
      ~LeaveOnExit() { --depth; }
    } leave{model_depth_};
    Model model;
    model.name = prefix + attribute(element, "name", fmt::format("model_{}", scene.models.size()));
    model.world_from_model = parent * pose(file, element);
    if (const XMLElement* s = element->FirstChildElement("static"); s != nullptr) {
      model.is_static = text(s) == "1" || text(s) == "true";
    } else {
      model.is_static = false;
    }
    for (const XMLElement* link = element->FirstChildElement("link"); link != nullptr;
         link = link->NextSiblingElement("link")) {
      const Pose model_from_link = pose(file, link);
      for (const XMLElement* v = link->FirstChildElement("visual"); v != nullptr; v = v->NextSiblingElement("visual")) {
        if (auto visual = parseElement(file, v, model_from_link, true)) {
          model.is_plant = model.is_plant || visual->shape.kind == ShapeKind::Mesh;
          model.visuals.push_back(std::move(*visual));
        }
      }
      for (const XMLElement* c = link->FirstChildElement("collision"); c != nullptr;
           c = c->NextSiblingElement("collision")) {
        if (auto collision = parseElement(file, c, model_from_link, false)) {
          model.collisions.push_back(std::move(*collision));
        }
      }
    }
    const Pose world_from_model = model.world_from_model;
    const std::string child_prefix = model.name + "::";
    scene.models.push_back(std::move(model));
    for (const XMLElement* e = element->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      if (tag == "model") {
        parseModel(file, e, world_from_model, child_prefix, scene);
      } else if (tag == "include") {
        parseInclude(file, e, world_from_model, child_prefix, scene);
      }
    }
  }

  std::optional<Element> parseElement(const SdfFile& file, const XMLElement* element, const Pose& model_from_link,
                                      bool is_visual) {
    Element out;
    out.name = attribute(element, "name", "");
    out.model_from_element = model_from_link * pose(file, element);
    const XMLElement* geometry = element->FirstChildElement("geometry");
    if (geometry == nullptr) {
      fail(file, element, "missing <geometry>");
    }
    const XMLElement* shape = geometry->FirstChildElement();
    if (shape == nullptr) {
      fail(file, geometry, "expected a shape inside (box, cylinder, sphere, plane, mesh or empty)");
    }
    if (std::string(shape->Name()) == "empty") {
      return std::nullopt;
    }
    if (const XMLElement* second = shape->NextSiblingElement(); second != nullptr) {
      fail(file, second, fmt::format("a second shape <{}> in one <geometry> (after <{}>); one shape is expected",
                                     second->Name(), shape->Name()));
    }
    const std::string kind = shape->Name();
    if (kind == "box") {
      out.shape.kind = ShapeKind::Box;
      out.shape.size = vec3(file, shape, "size");
      if ((out.shape.size.array() <= 0).any() || (out.shape.size.array() > kMaxShapeSize).any()) {
        fail(file, shape->FirstChildElement("size"), fmt::format("box sizes must be in (0, {}] m", kMaxShapeSize));
      }
    } else if (kind == "cylinder") {
      out.shape.kind = ShapeKind::Cylinder;
      out.shape.radius = length(file, shape, "radius");
      out.shape.length = length(file, shape, "length");
    } else if (kind == "sphere") {
      out.shape.kind = ShapeKind::Sphere;
      out.shape.radius = length(file, shape, "radius");
    } else if (kind == "plane") {
      out.shape.kind = ShapeKind::Plane;
      out.shape.normal = shape->FirstChildElement("normal") != nullptr ? vec3(file, shape, "normal") : Vec3::UnitZ();
      if (out.shape.normal.norm() < 1e-9) {
        fail(file, shape->FirstChildElement("normal"), "plane normal must not be zero");
      }
      const XMLElement* size = shape->FirstChildElement("size");
      const auto s = size != nullptr ? numbers(file, size, 2) : std::vector<double>{100.0, 100.0};
      if (s[0] <= 0.0 || s[1] <= 0.0 || s[0] > 1e5 || s[1] > 1e5) {
        fail(file, size, fmt::format("plane sizes must be in (0, 100000] m, got {} {}", s[0], s[1]));
      }
      out.shape.size = Vec3(s[0], s[1], 0.0);
    } else if (kind == "mesh") {
      out.shape.kind = ShapeKind::Mesh;
      const XMLElement* uri = shape->FirstChildElement("uri");
      if (uri == nullptr || text(uri).empty()) {
        fail(file, shape, "missing <uri>");
      }
      out.shape.uri = text(uri);
      if (shape->FirstChildElement("scale") != nullptr) {
        out.shape.scale = vec3(file, shape, "scale");
        if ((out.shape.scale.array() <= 0).any() || (out.shape.scale.array() > kMaxScale).any()) {
          fail(file, shape->FirstChildElement("scale"),
               fmt::format("scale factors must be in (0, {}] (mirroring and collapsing scales are not supported), got {}",
                           kMaxScale, formatVec(out.shape.scale)));
        }
      }
      if (shape->FirstChildElement("submesh") != nullptr) {
        spdlog::warn("{}:{}: <submesh> is not supported; the whole mesh is used", file.path.string(),
                     shape->GetLineNum());
      }
      if (is_visual) {
        const fs::path mesh_path = resolveMeshPath(file, uri, out.shape.uri);
        try {
          out.shape.mesh = meshes_.load(mesh_path);
        } catch (const InputError& e) {
          fail(file, uri, e.what());
        }
      }
      return out;
    } else {
      fail(file, shape,
           fmt::format("unknown geometry type '{}' (expected box, cylinder, sphere, plane or mesh)", kind));
    }
    if (is_visual) {
      out.shape.mesh = tessellate(out.shape, material(file, element));
    }
    return out;
  }

  Vec3 vec3(const SdfFile& file, const XMLElement* parent, const char* child) const {
    const XMLElement* element = parent->FirstChildElement(child);
    if (element == nullptr) {
      fail(file, parent, fmt::format("missing <{}>", child));
    }
    const auto v = numbers(file, element, 3);
    return {v[0], v[1], v[2]};
  }

  Material material(const SdfFile& file, const XMLElement* visual) {
    Material result = neutralGrey();
    const XMLElement* material_element = visual->FirstChildElement("material");
    if (material_element == nullptr) {
      return result;
    }
    if (const XMLElement* diffuse = material_element->FirstChildElement("diffuse"); diffuse != nullptr) {
      const auto c = colour(file, diffuse);
      result.name = "sdf_diffuse";
      result.diffuse = Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    } else if (material_element->FirstChildElement("script") != nullptr && !warned_scripts_[file.path]) {
      warned_scripts_[file.path] = true;
      spdlog::warn("{}: Ogre material scripts cannot be resolved; their surfaces are neutral grey",
                   file.path.string());
    }
    return result;
  }

  const ModelPath& model_path_;
  MeshLibrary& meshes_;
  std::map<fs::path, bool> warned_scripts_;
};

}  // namespace

Scene loadSdfWorld(const fs::path& path, const ModelPath& model_path, MeshLibrary& meshes) {
  SdfParser parser(model_path, meshes);
  return parser.parseWorldFile(path);
}

}  // namespace fruitcover::scene
