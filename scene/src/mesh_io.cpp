#include "fruitcover/scene/mesh_io.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>
#include <map>
#include <unistd.h>

namespace fruitcover::scene {
namespace fs = std::filesystem;
namespace {

Eigen::Affine3f toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4f mat;
  mat << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return Eigen::Affine3f(mat);
}

// Converts the assimp materials a file defines; textures are loaded once per path.
class MaterialConverter {
 public:
  MaterialConverter(const aiScene& scene, fs::path folder) : scene_(scene), folder_(std::move(folder)) {}

  Material convert(unsigned index) {
    const aiMaterial& in = *scene_.mMaterials[index];
    Material out;
    aiString name;
    if (in.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) {
      out.name = name.C_Str();
    }
    aiColor4D diffuse;
    if (in.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS) {
      out.diffuse = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b).cwiseMax(0.0f).cwiseMin(1.0f);
    }
    aiString texture_path;
    if (in.GetTextureCount(aiTextureType_DIFFUSE) > 0 &&
        in.GetTexture(aiTextureType_DIFFUSE, 0, &texture_path) == AI_SUCCESS) {
      std::string rel = texture_path.C_Str();
      if (rel.rfind("file://", 0) == 0) {
        rel = rel.substr(7);
      }
      if (!rel.empty() && rel[0] == '*') {
        spdlog::warn("{}: embedded texture '{}' is not supported; using the diffuse colour", folder_.string(), rel);
      } else {
        std::replace(rel.begin(), rel.end(), '\\', '/');
        const fs::path resolved = fs::path(rel).is_absolute() ? fs::path(rel) : folder_ / rel;
        out.texture_name = fs::path(rel).filename().string();
        out.texture = texture(resolved);
      }
    }
    return out;
  }

 private:
  std::shared_ptr<const Texture> texture(const fs::path& path) {
    auto it = textures_.find(path);
    if (it == textures_.end()) {
      it = textures_.emplace(path, loadTexture(path)).first;
    }
    return it->second;
  }

  const aiScene& scene_;
  fs::path folder_;
  std::map<fs::path, std::shared_ptr<const Texture>> textures_;
};

void appendNode(const aiScene& scene, const aiNode& node, const Eigen::Affine3f& parent,
                const std::vector<std::uint32_t>& material_map, TriangleMesh& out) {
  const Eigen::Affine3f world = parent * toEigen(node.mTransformation);
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    const bool has_uv = mesh.HasTextureCoords(0);
    if (has_uv && out.uvs.size() < out.positions.size()) {
      out.uvs.resize(out.positions.size(), Eigen::Vector2f::Zero());
    }
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      out.positions.push_back(world * Eigen::Vector3f(p.x, p.y, p.z));
      if (has_uv) {
        out.uvs.emplace_back(mesh.mTextureCoords[0][v].x, mesh.mTextureCoords[0][v].y);
      } else if (!out.uvs.empty()) {
        out.uvs.emplace_back(0.0f, 0.0f);
      }
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {
        continue;  // points and lines left over after triangulation
      }
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      out.triangle_materials.push_back(material_map[mesh.mMaterialIndex]);
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    appendNode(scene, *node.mChildren[c], world, material_map, out);
  }
}

std::string exportFormatId(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::map<std::string, std::string> kFormats = {
      {".obj", "obj"}, {".gltf", "gltf2"}, {".glb", "glb2"}, {".ply", "ply"}, {".stl", "stl"}};
  const auto it = kFormats.find(ext);
  if (it == kFormats.end()) {
    throw InputError(fmt::format("{}: unsupported export format '{}' (expected .obj, .gltf, .glb, .ply or .stl)",
                                 path.string(), ext));
  }
  return it->second;
}

// Builds an assimp scene with one aiMesh per used material. The aiScene destructor frees
// everything allocated here with new[] (assimp's ownership rules).
std::unique_ptr<aiScene> toAssimp(const TriangleMesh& mesh) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("fruitcover");
  std::vector<std::vector<std::size_t>> by_material(mesh.materials.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    by_material[mesh.triangle_materials[t]].push_back(t);
  }
  std::vector<std::size_t> used;
  for (std::size_t m = 0; m < by_material.size(); ++m) {
    if (!by_material[m].empty()) {
      used.push_back(m);
    }
  }
  scene->mNumMaterials = static_cast<unsigned>(used.size());
  scene->mMaterials = new aiMaterial*[used.size()];
  scene->mNumMeshes = static_cast<unsigned>(used.size());
  scene->mMeshes = new aiMesh*[used.size()];
  scene->mRootNode->mNumMeshes = static_cast<unsigned>(used.size());
  scene->mRootNode->mMeshes = new unsigned[used.size()];
  for (std::size_t k = 0; k < used.size(); ++k) {
    const Material& material = mesh.materials[used[k]];
    auto* out_material = new aiMaterial();
    const aiString name(material.name.empty() ? fmt::format("material_{}", used[k]) : material.name);
    out_material->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor3D diffuse(material.diffuse.x(), material.diffuse.y(), material.diffuse.z());
    out_material->AddProperty(&diffuse, 1, AI_MATKEY_COLOR_DIFFUSE);
    if (!material.texture_name.empty()) {
      const aiString tex(material.texture_name);
      out_material->AddProperty(&tex, AI_MATKEY_TEXTURE_DIFFUSE(0));
    }
    scene->mMaterials[k] = out_material;

    const std::vector<std::size_t>& tris = by_material[used[k]];
    auto* out_mesh = new aiMesh();
    out_mesh->mMaterialIndex = static_cast<unsigned>(k);
    out_mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    out_mesh->mNumVertices = static_cast<unsigned>(3 * tris.size());
    out_mesh->mVertices = new aiVector3D[3 * tris.size()];
    if (mesh.hasUvs()) {
      out_mesh->mTextureCoords[0] = new aiVector3D[3 * tris.size()];
      out_mesh->mNumUVComponents[0] = 2;
    }
    out_mesh->mNumFaces = static_cast<unsigned>(tris.size());
    out_mesh->mFaces = new aiFace[tris.size()];
    for (std::size_t f = 0; f < tris.size(); ++f) {
      aiFace& face = out_mesh->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (unsigned c = 0; c < 3; ++c) {
        const std::uint32_t v = mesh.triangles[tris[f]][c];
        const unsigned out_v = static_cast<unsigned>(3 * f + c);
        out_mesh->mVertices[out_v] = aiVector3D(mesh.positions[v].x(), mesh.positions[v].y(), mesh.positions[v].z());
        if (mesh.hasUvs()) {
          out_mesh->mTextureCoords[0][out_v] = aiVector3D(mesh.uvs[v].x(), mesh.uvs[v].y(), 0.0f);
        }
        face.mIndices[c] = out_v;
      }
    }
    scene->mMeshes[k] = out_mesh;
    scene->mRootNode->mMeshes[k] = static_cast<unsigned>(k);
  }
  return scene;
}

// The Collada elements that list primitives by indices into their inputs.
constexpr std::array<std::string_view, 7> kColladaPrimitives = {"lines",     "linestrips", "polygons", "polylist",
                                                                 "triangles", "trifans",    "tristrips"};

// The whitespace-separated tokens of an element's text.
std::vector<std::string> colladaTokens(const tinyxml2::XMLElement* element) {
  std::istringstream in(element->GetText() != nullptr ? element->GetText() : "");
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

// A primitive's index lists hold whole numbers only (assimp reads a letter as an index of its
// own making and allocated 3 GB for one, seen by fuzzing), and a <triangles>, <lines> or
// <polylist> holds the indices its count says, one per input offset per vertex.
template <class Bad>
void checkColladaPrimitive(const tinyxml2::XMLElement* primitive, const Bad& bad) {
  unsigned count = 0;
  if (primitive->QueryUnsignedAttribute("count", &count) != tinyxml2::XML_SUCCESS) throw bad(primitive, "has no count");
  unsigned offsets = 1;
  for (const tinyxml2::XMLElement* input = primitive->FirstChildElement("input"); input != nullptr;
       input = input->NextSiblingElement("input")) {
    unsigned offset = 0;
    if (input->QueryUnsignedAttribute("offset", &offset) != tinyxml2::XML_SUCCESS || offset > 64) {
      throw bad(input, "needs an offset from 0 to 64");
    }
    offsets = std::max(offsets, offset + 1);
  }
  std::uint64_t indices = 0;
  std::uint64_t polygon_vertices = 0;
  for (const tinyxml2::XMLElement* list = primitive->FirstChildElement(); list != nullptr; list = list->NextSiblingElement()) {
    const std::string list_name = list->Name();
    if (list_name != "p" && list_name != "vcount" && list_name != "v" && list_name != "h") continue;
    const std::vector<std::string> tokens = colladaTokens(list);
    for (const std::string& token : tokens) {
      if (token.empty() || token.size() > 9 || !std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        throw bad(list, fmt::format("holds '{}' where a whole number (an index or a count) belongs", token.substr(0, 20)));
      }
      if (list_name == "vcount") polygon_vertices += std::stoull(token);
    }
    if (list_name == "vcount" && tokens.size() != count) {
      throw bad(list, fmt::format("holds {} polygon sizes where the count says {}", tokens.size(), count));
    }
    if (list_name == "p") indices += tokens.size();
  }
  const std::string name = primitive->Name();
  const std::uint64_t expected = name == "triangles" ? std::uint64_t{count} * 3 * offsets
                                 : name == "lines"   ? std::uint64_t{count} * 2 * offsets
                                 : name == "polylist" ? polygon_vertices * offsets
                                                      : indices;
  if (indices != expected) {
    throw bad(primitive, fmt::format("holds {} indices where its count and inputs need {}", indices, expected));
  }
}

// Assimp 5.2's Collada reader trusts the file's counts: it dereferences null on an <*_array>
// element without a readable `count` (seen by fuzzing: a float_array whose attribute name was
// corrupted), and allocates without bound for an <accessor> whose count it cannot read (an
// accessor with a corrupted count attribute: gigabytes, then out of memory). No library checks
// a Collada file's arrays before assimp reads it, so this does, with tinyxml2: every array
// element needs a count that matches the values it holds, and every accessor a count, stride and
// offset that stay inside the array it names.
void checkColladaArrays(const fs::path& path, const std::string& bytes) {
  tinyxml2::XMLDocument document;
  if (document.Parse(bytes.data(), bytes.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(fmt::format("{}: malformed Collada file: {} (line {})", path.string(), document.ErrorStr(),
                                 document.ErrorLineNum()));
  }
  const auto bad = [&](const tinyxml2::XMLElement* element, const std::string& what) {
    return InputError(fmt::format("{}: malformed Collada file: <{}> on line {} {}", path.string(), element->Name(),
                                  element->GetLineNum(), what));
  };
  std::unordered_map<std::string, std::uint64_t> array_counts;  // id → values
  std::vector<const tinyxml2::XMLElement*> accessors;
  std::vector<const tinyxml2::XMLElement*> stack{document.RootElement()};
  while (!stack.empty()) {
    const tinyxml2::XMLElement* element = stack.back();
    stack.pop_back();
    if (element == nullptr) continue;
    const std::string name = element->Name();
    if (name.size() > 6 && name.compare(name.size() - 6, 6, "_array") == 0) {
      unsigned count = 0;
      if (element->QueryUnsignedAttribute("count", &count) != tinyxml2::XML_SUCCESS) throw bad(element, "has no count");
      std::istringstream values(element->GetText() != nullptr ? element->GetText() : "");
      const auto held = static_cast<std::size_t>(std::distance(std::istream_iterator<std::string>(values),
                                                               std::istream_iterator<std::string>()));
      if (held != count) throw bad(element, fmt::format("says count {} but holds {} values", count, held));
      if (const char* id = element->Attribute("id")) array_counts[id] = count;
    } else if (name == "accessor") {
      accessors.push_back(element);
    } else if (name == "unit" && element->Attribute("meter") != nullptr) {
      // assimp takes "abc" as 1 and a negative unit as a scale that mirrors the mesh.
      const std::string text = element->Attribute("meter");
      char* end = nullptr;
      const double meter = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(meter) || meter <= 0.0) {
        throw bad(element, fmt::format("has meter=\"{}\"; expected a positive number of metres per unit", text));
      }
    } else if (std::find(kColladaPrimitives.begin(), kColladaPrimitives.end(), name) != kColladaPrimitives.end()) {
      checkColladaPrimitive(element, bad);
    }
    for (const tinyxml2::XMLElement* child = element->FirstChildElement(); child != nullptr;
         child = child->NextSiblingElement()) {
      stack.push_back(child);
    }
  }
  for (const tinyxml2::XMLElement* accessor : accessors) {
    unsigned count = 0;
    unsigned stride = 1;
    unsigned offset = 0;
    if (accessor->QueryUnsignedAttribute("count", &count) != tinyxml2::XML_SUCCESS) throw bad(accessor, "has no count");
    if (accessor->QueryUnsignedAttribute("stride", &stride) == tinyxml2::XML_WRONG_ATTRIBUTE_TYPE || stride == 0) {
      throw bad(accessor, "has a stride that is not a positive whole number");
    }
    if (accessor->QueryUnsignedAttribute("offset", &offset) == tinyxml2::XML_WRONG_ATTRIBUTE_TYPE) {
      throw bad(accessor, "has an offset that is not a whole number");
    }
    const char* source = accessor->Attribute("source");
    const auto array = source != nullptr && source[0] == '#' ? array_counts.find(source + 1) : array_counts.end();
    if (array == array_counts.end()) throw bad(accessor, "names no array of the file as its source");
    const std::uint64_t needed = std::uint64_t{offset} + std::uint64_t{count} * stride;
    if (needed > array->second) {
      throw bad(accessor, fmt::format("reads {} values of '{}', which holds {}", needed, source + 1, array->second));
    }
  }
}

// Assimp 5.2's PLY reader can loop forever on a malformed file (seen by fuzzing: a header whose
// end_header line is misspelt). No library checks a PLY file's header and records, so this does,
// before assimp sees the file: the header must end, every element's records must be there, and an
// ASCII record must hold as many numbers as its properties say.
struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  int scalars = 0;         ///< scalar properties
  int lists = 0;           ///< list properties
  int binary_bytes = 0;    ///< bytes of the scalars and the list counts, in a binary file
};

int plyTypeBytes(const std::string& type) {
  static const std::map<std::string, int> kBytes = {
      {"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2}, {"int16", 2},
      {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4}, {"float", 4}, {"float32", 4},
      {"double", 8}, {"float64", 8}};
  const auto it = kBytes.find(type);
  return it == kBytes.end() ? -1 : it->second;
}

// The header is held to the PLY specification, line by line: assimp's own header parser is
// lenient (it skips what it does not understand, takes counts from the middle of tokens and
// several format lines), so a header this check read one way could make assimp allocate for
// records the file does not hold (found by CI's mesh fuzzing: a 15 KB file, 4.5 GB of allocation).
void checkPlyRecords(const fs::path& path, const std::string& bytes) {
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("{}: malformed PLY file: {}", path.string(), why));
  };
  const auto printable = [](const std::string& text) {
    return std::all_of(text.begin(), text.end(), [](char c) { return c == '\t' || c == '\r' || (c >= 32 && c < 127); });
  };
  const auto digits = [](const std::string& text) {
    return !text.empty() && text.size() <= 12 && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  std::istringstream in(bytes);
  std::string line;
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  int number = 0;
  while (!ended && std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!printable(line)) fail(fmt::format("header line {} holds bytes that are not text", number));
    std::istringstream words(line);
    const std::vector<std::string> tokens{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    const std::string keyword = tokens.empty() ? "" : tokens[0];
    const auto bad = [&](const std::string& expected) {
      fail(fmt::format("header line {} '{}': expected {}", number, line, expected));
    };
    if (number == 1) {
      if (line != "ply") bad("ply");
    } else if (number == 2) {
      if (tokens.size() != 3 || keyword != "format" ||
          (tokens[1] != "ascii" && tokens[1] != "binary_little_endian" && tokens[1] != "binary_big_endian") ||
          tokens[2] != "1.0") {
        bad("format ascii|binary_little_endian|binary_big_endian 1.0");
      }
      format = tokens[1];
    } else if (keyword == "comment" || keyword == "obj_info") {
      continue;
    } else if (keyword == "element") {
      if (tokens.size() != 3 || !digits(tokens[2])) bad("element NAME COUNT");
      PlyElement e;
      e.name = tokens[1];
      e.count = std::stoll(tokens[2]);
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) fail(fmt::format("header line {}: a property before any element", number));
      PlyElement& e = elements.back();
      if (tokens.size() == 5 && tokens[1] == "list") {
        if (plyTypeBytes(tokens[2]) < 0 || plyTypeBytes(tokens[3]) < 0) bad("property list COUNT_TYPE TYPE NAME");
        ++e.lists;
        e.binary_bytes += plyTypeBytes(tokens[2]);
      } else if (tokens.size() == 3 && plyTypeBytes(tokens[1]) > 0) {
        ++e.scalars;
        e.binary_bytes += plyTypeBytes(tokens[1]);
      } else {
        bad("property TYPE NAME or property list COUNT_TYPE TYPE NAME");
      }
    } else if (keyword == "end_header" && tokens.size() == 1) {
      ended = true;
    } else {
      bad("comment, obj_info, element, property or end_header");
    }
  }
  if (!ended) fail("no end_header line");
  if (format != "ascii") {
    // Binary: every record needs at least its scalars and list counts.
    const auto remaining = static_cast<std::int64_t>(bytes.size()) - static_cast<std::int64_t>(in.tellg());
    std::int64_t needed = 0;
    for (const PlyElement& e : elements) {
      if (e.binary_bytes > 0 && e.count > remaining / e.binary_bytes) fail(fmt::format("the header's {} '{}' records do not fit in the file", e.count, e.name));
      needed += e.count * e.binary_bytes;
      if (needed > remaining) fail("the header's records do not fit in the file");
    }
    return;
  }
  for (const PlyElement& e : elements) {
    for (std::int64_t k = 0; k < e.count; ++k) {
      if (!std::getline(in, line)) fail(fmt::format("the file ends after {} of {} '{}' records", k, e.count, e.name));
      std::istringstream words(line);
      std::vector<std::string> tokens{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
      const auto n = static_cast<std::int64_t>(tokens.size());
      bool ok = n >= e.scalars + e.lists;
      if (ok && e.lists == 1) {
        // One list (the usual face "vertex_indices"): scalars, then its count and entries.
        char* end = nullptr;
        const long long entries = std::strtoll(tokens[static_cast<std::size_t>(e.scalars)].c_str(), &end, 10);
        ok = end != nullptr && *end == '\0' && entries >= 0 && entries <= 1000 && n == e.scalars + 1 + entries;
      } else if (ok && e.lists == 0) {
        ok = n == e.scalars;
      }
      if (!ok) fail(fmt::format("'{}' record {} has {} values, which its properties do not allow", e.name, k, n));
    }
  }
}

// The assertion assimp failed during the current thread's load, if any.
thread_local std::string assimp_assertion;

}  // namespace
}  // namespace fruitcover::scene

// Debian's assimp 5.2 is built with ASSIMP_BUILD_DEBUG: a malformed file can fail one of its
// internal assertions (seen: TriangulateProcess on a truncated PLY), whose handler prints and
// calls abort(). Assimp 5.3 added setAiAssertHandler for this; 5.2 has none. This definition takes
// the handler's place (the executable's definition interposes the library's; scene/CMakeLists.txt
// exports it from every executable) and throws, which Importer::ReadFile catches: the load then
// fails like that of any other malformed file, and loadMesh names the assertion.
namespace Assimp {
__attribute__((visibility("default"))) void aiAssertViolation(const char* expression, const char* file, int line);
void aiAssertViolation(const char* expression, const char* file, int line) {
  fruitcover::scene::assimp_assertion = fmt::format("assimp's check '{}' failed ({}:{})", expression, file, line);
  throw std::runtime_error(fruitcover::scene::assimp_assertion);
}
}  // namespace Assimp

namespace fruitcover::scene {

TriangleMesh loadMesh(const fs::path& path) {
  requireReadableFile(path, "mesh file");
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  // By content or by name: assimp reads a .ply file as PLY whatever its first bytes (seen by
  // fuzzing: a blank line before "ply" went past the check into the reader's endless loop).
  if (const std::string bytes = readFile(path); bytes.rfind("ply", 0) == 0 || extension == ".ply") {
    checkPlyRecords(path, bytes);
  } else if (bytes.find("<COLLADA") < 4096) {  // npos when absent
    checkColladaArrays(path, bytes);
  }
  Assimp::Importer importer;
  // The shared Collada plants are Z-up like Gazebo's world: keep their axes (REFERENCE §1).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  assimp_assertion.clear();
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!assimp_assertion.empty()) {
    throw InputError(fmt::format("{}: cannot read mesh: malformed file ({})", path.string(), assimp_assertion));
  }
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(fmt::format("{}: cannot read mesh: {}", path.string(), importer.GetErrorString()));
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mNumMeshes == 0) {
    throw InputError(fmt::format("{}: mesh has no triangles (the file holds no geometry)", path.string()));
  }
  TriangleMesh mesh;
  MaterialConverter converter(*scene, path.parent_path());
  std::vector<std::uint32_t> material_map;
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    material_map.push_back(mesh.addMaterial(converter.convert(m)));
  }
  if (material_map.empty()) {
    material_map.push_back(mesh.addMaterial(neutralGrey()));
  }
  appendNode(*scene, *scene->mRootNode, Eigen::Affine3f::Identity(), material_map, mesh);
  if (mesh.hasUvs() && mesh.uvs.size() < mesh.positions.size()) {
    mesh.uvs.resize(mesh.positions.size(), Eigen::Vector2f::Zero());
  }
  mesh.validate(path.string());
  return mesh;
}

namespace {

// One file an exporter writes, held in memory.
class MemoryStream final : public Assimp::IOStream {
 public:
  explicit MemoryStream(std::string& bytes) : bytes_(bytes) {}
  std::size_t Read(void* /*buffer*/, std::size_t /*size*/, std::size_t /*count*/) override { return 0; }
  std::size_t Write(const void* data, std::size_t size, std::size_t count) override {
    const std::size_t n = size * count;
    if (bytes_.size() < position_ + n) bytes_.resize(position_ + n);
    std::memcpy(bytes_.data() + position_, data, n);
    position_ += n;
    return count;
  }
  // Past the end is allowed, as for a file (the GLB writer leaves room for its header and
  // writes it last); the gap is zeros once something is written after it.
  aiReturn Seek(std::size_t offset, aiOrigin origin) override {
    const std::size_t base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? position_ : bytes_.size();
    position_ = base + offset;
    return aiReturn_SUCCESS;
  }
  std::size_t Tell() const override { return position_; }
  std::size_t FileSize() const override { return bytes_.size(); }
  void Flush() override {}

 private:
  std::string& bytes_;
  std::size_t position_ = 0;
};

// Assimp's exporters write through an IOSystem; this one keeps every file they open (the mesh,
// an OBJ's .mtl, a glTF's .bin) in memory, so that each is then written by writeFileAtomic, with
// every write, the fsync and the close checked. Assimp's own file streams ignore a full disk: an
// export reported success with a cut file. Written only when the whole export succeeded.
class MemoryIoSystem final : public Assimp::IOSystem {
 public:
  explicit MemoryIoSystem(std::map<std::string, std::string>& files) : files_(files) {}
  bool Exists(const char* file) const override { return files_.count(file) > 0; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (std::string_view(mode).find_first_of("wa") == std::string_view::npos) return nullptr;  // exporters only write
    std::string& bytes = files_[file];
    bytes.clear();
    return new MemoryStream(bytes);  // assimp's interface: the stream is handed back to Close
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

 private:
  std::map<std::string, std::string>& files_;
};

}  // namespace

void requireWritableMesh(const fs::path& path) {
  (void)exportFormatId(path);
  requireWritableFile(path);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".obj") requireWritableFile(fs::path(path).replace_extension(".mtl"));
  if (ext == ".gltf") requireWritableFile(fs::path(path).replace_extension(".bin"));
}

void exportMesh(const TriangleMesh& mesh, const fs::path& path) {
  const std::string format = exportFormatId(path);
  mesh.validate(path.string());
  const std::unique_ptr<aiScene> scene = toAssimp(mesh);
  std::map<std::string, std::string> files;
  {
    Assimp::Exporter exporter;
    exporter.SetIOHandler(new MemoryIoSystem(files));  // the exporter owns and deletes it
    if (exporter.Export(scene.get(), format, path.string()) != AI_SUCCESS) {
      throw InputError(fmt::format("{}: export failed: {}", path.string(), exporter.GetErrorString()));
    }
  }
  // The side files first, the mesh that names them last.
  for (const auto& [name, bytes] : files) {
    if (fs::path(name) != path) writeFileAtomic(name, bytes);
  }
  const auto main = files.find(path.string());
  if (main == files.end()) throw InputError(fmt::format("{}: export failed: assimp wrote no such file", path.string()));
  writeFileAtomic(path, main->second);
}

std::shared_ptr<const TriangleMesh> MeshLibrary::load(const fs::path& path) {
  std::error_code ec;
  fs::path key = fs::weakly_canonical(path, ec);
  if (ec) {
    key = path;
  }
  auto it = meshes_.find(key);
  if (it == meshes_.end()) {
    it = meshes_.emplace(key, std::make_shared<const TriangleMesh>(loadMesh(path))).first;
  }
  return it->second;
}

}  // namespace fruitcover::scene
