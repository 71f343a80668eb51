#include "persona/export/gltf.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/version.h"

namespace persona {

GltfContainer gltfContainerFor(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".gltf") return GltfContainer::Text;
  if (ext == ".glb") return GltfContainer::Binary;
  throw InvalidArgument("a glTF file name ends in .gltf or .glb, not '" + path.string() + "'");
}

Points3 vertexNormals(const Points3& positions, const std::vector<Triangle>& triangles) {
  Points3 n(positions.size(), Point3::Zero());
  for (const Triangle& t : triangles) {
    const Point3& a = positions[static_cast<std::size_t>(t[0])];
    const Point3 c = (positions[static_cast<std::size_t>(t[1])] - a)
                         .cross(positions[static_cast<std::size_t>(t[2])] - a);  // 2 × area
    for (int v : t) n[static_cast<std::size_t>(v)] += c;
  }
  for (auto& v : n) {
    const double len = v.norm();
    v = len > 0 && std::isfinite(len) ? Point3(v / len) : Point3(0, 0, 1);
  }
  return n;
}

namespace {
bool finite(const Points3& ps) {
  return std::all_of(ps.begin(), ps.end(), [](const Point3& p) { return p.allFinite(); });
}
}  // namespace

void checkScene(const GltfScene& s) {
  const std::size_t n = s.positions.size();
  if (n == 0) throw InvalidArgument("the mesh has no vertices", {}, -1, "positions");
  if (!finite(s.positions)) throw InvalidArgument("not finite", {}, -1, "positions");
  if (s.triangles.empty()) throw InvalidArgument("the mesh has no triangles", {}, -1, "triangles");
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    for (int v : s.triangles[i])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw InvalidArgument("triangle " + std::to_string(i) + " names vertex " +
                                  std::to_string(v) + " of " + std::to_string(n),
                              {}, -1, "triangles");
  if (!s.normals.empty() && (s.normals.size() != n || !finite(s.normals)))
    throw InvalidArgument("expected one finite normal per vertex", {}, -1, "normals");
  for (const auto& t : s.targets) {
    if (t.positions.size() != n || !finite(t.positions) ||
        (!t.normals.empty() && (t.normals.size() != n || !finite(t.normals))))
      throw InvalidArgument("morph target '" + t.name +
                                "' needs one finite displacement per vertex (" + std::to_string(n) +
                                ")",
                            {}, -1, "targets");
  }
  for (const auto& a : s.animations) {
    if (s.targets.empty())
      throw InvalidArgument("animation '" + a.name + "' has no morph targets to animate", {}, -1,
                            "animations");
    if (a.times.empty() || a.times.size() != a.weights.size())
      throw InvalidArgument("animation '" + a.name + "' needs one weight list per time", {}, -1,
                            "animations");
    for (std::size_t i = 0; i < a.times.size(); ++i) {
      if (!std::isfinite(a.times[i]) || (i > 0 && !(a.times[i] > a.times[i - 1])))
        throw InvalidArgument(
            "animation '" + a.name + "': times are not increasing at key " + std::to_string(i), {},
            -1, "animations");
      if (a.weights[i].size() != s.targets.size() ||
          !std::all_of(a.weights[i].begin(), a.weights[i].end(),
                       [](double w) { return std::isfinite(w); }))
        throw InvalidArgument("animation '" + a.name + "': key " + std::to_string(i) +
                                  " needs one finite weight per morph target",
                              {}, -1, "animations");
    }
  }
}

namespace {
// One buffer, views appended 4-byte aligned.
struct Builder {
  tinygltf::Model model;
  std::vector<unsigned char>& bytes() { return model.buffers[0].data; }

  int view(const void* data, std::size_t size, int target) {
    auto& b = bytes();
    while (b.size() % 4 != 0) b.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = size;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + size);
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }
  int accessor(int view, int componentType, std::size_t count, int type,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }
  // Float VEC3 attribute; with bounds (required for POSITION, also of morph targets).
  int vec3(const Points3& ps, double scale, bool bounds, int target) {
    std::vector<float> f;
    f.reserve(ps.size() * 3);
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()),
        hi(3, -std::numeric_limits<double>::infinity());
    for (const auto& p : ps)
      for (int k = 0; k < 3; ++k) {
        const float v = static_cast<float>(p[k] * scale);
        f.push_back(v);
        lo[static_cast<std::size_t>(k)] = std::min<double>(lo[static_cast<std::size_t>(k)], v);
        hi[static_cast<std::size_t>(k)] = std::max<double>(hi[static_cast<std::size_t>(k)], v);
      }
    const int v = view(f.data(), f.size() * sizeof(float), target);
    if (!bounds) lo.clear(), hi.clear();
    return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, ps.size(), TINYGLTF_TYPE_VEC3, lo, hi);
  }
};
}  // namespace

std::string serializeGltf(const GltfScene& s, GltfContainer container) {
  checkScene(s);
  Builder b;
  tinygltf::Model& m = b.model;
  m.asset.version = "2.0";
  m.asset.generator = std::string("Persona Studio ") + PERSONA_VERSION_STRING + " (tinygltf)";
  m.asset.copyright = s.copyright;
  m.buffers.emplace_back();

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = b.vec3(s.positions, 1.0, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["NORMAL"] =
      b.vec3(s.normals.empty() ? vertexNormals(s.positions, s.triangles) : s.normals, 1.0, false,
             TINYGLTF_TARGET_ARRAY_BUFFER);
  const std::size_t indexCount = s.triangles.size() * 3;
  if (s.positions.size() <= 65535) {
    std::vector<std::uint16_t> idx;
    idx.reserve(indexCount);
    for (const auto& t : s.triangles)
      for (int v : t) idx.push_back(static_cast<std::uint16_t>(v));
    prim.indices =
        b.accessor(b.view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, indexCount, TINYGLTF_TYPE_SCALAR);
  } else {
    std::vector<std::uint32_t> idx;
    idx.reserve(indexCount);
    for (const auto& t : s.triangles)
      for (int v : t) idx.push_back(static_cast<std::uint32_t>(v));
    prim.indices =
        b.accessor(b.view(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, indexCount, TINYGLTF_TYPE_SCALAR);
  }
  tinygltf::Value::Array names;
  for (const auto& t : s.targets) {
    std::map<std::string, int> attrs;
    attrs["POSITION"] = b.vec3(t.positions, 1.0, true, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!t.normals.empty())
      attrs["NORMAL"] = b.vec3(t.normals, 1.0, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.targets.push_back(std::move(attrs));
    names.emplace_back(t.name);
  }
  // A plain skin-coloured material, lit from both sides (the mask is an open surface).
  tinygltf::Material mat;
  mat.name = "skin";
  mat.pbrMetallicRoughness.baseColorFactor = {0.86, 0.67, 0.56, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  mat.doubleSided = true;
  m.materials.push_back(mat);
  prim.material = 0;

  tinygltf::Mesh mesh;
  mesh.name = s.name;
  mesh.primitives.push_back(std::move(prim));
  if (!s.targets.empty()) {
    mesh.weights.assign(s.targets.size(), 0.0);
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(names);
    mesh.extras = tinygltf::Value(extras);
  }
  m.meshes.push_back(std::move(mesh));
  tinygltf::Node node;
  node.name = s.name;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = s.name;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  for (const auto& a : s.animations) {
    std::vector<float> times(a.times.begin(), a.times.end()), weights;
    weights.reserve(a.times.size() * s.targets.size());
    for (const auto& w : a.weights)
      for (double x : w) weights.push_back(static_cast<float>(x));
    tinygltf::AnimationSampler sampler;
    sampler.input = b.accessor(b.view(times.data(), times.size() * sizeof(float), 0),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, times.size(), TINYGLTF_TYPE_SCALAR,
                               {times.front()}, {times.back()});
    sampler.output =
        b.accessor(b.view(weights.data(), weights.size() * sizeof(float), 0),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, weights.size(), TINYGLTF_TYPE_SCALAR);
    sampler.interpolation = a.step ? "STEP" : "LINEAR";
    tinygltf::AnimationChannel channel;
    channel.sampler = 0;
    channel.target_node = 0;
    channel.target_path = "weights";
    tinygltf::Animation anim;
    anim.name = a.name;
    anim.samplers.push_back(sampler);
    anim.channels.push_back(channel);
    m.animations.push_back(std::move(anim));
  }
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, container == GltfContainer::Text,
                                     container == GltfContainer::Binary))
    throw DataError("tinygltf could not serialise the scene '" + s.name + "'");
  return out.str();
}

void writeGltf(const std::filesystem::path& path, const GltfScene& scene) {
  writeFileAtomic(path, serializeGltf(scene, gltfContainerFor(path)));
}

}  // namespace persona
