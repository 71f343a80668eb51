// A glTF 2.0 file as an avatar mesh, through Debian's tinygltf (README.md, "Avatar and
// preview": "glTF meshes"). tinygltf parses the JSON and decodes the buffers; every index,
// range and count it hands over is checked here before a byte is read, since it checks few.
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "persona/avatar/avatar.h"
#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona::avatar {

namespace {

// glTF's unit is the metre; the avatar frame of this program is in millimetres (the unit the
// exports write back as metres).
constexpr double kMillimetresPerMetre = 1000.0;

// What the file-system callbacks refused, for the message (tinygltf only says "not found").
struct FsContext {
  std::filesystem::path folder;  // empty: the file came from memory, no external files
  std::string file;
  std::string refusal, refusedUri;  // the last refusal (an image's only warns: check the URI)
};

std::string firstLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  const auto nl = s.find('\n');
  if (nl != std::string::npos) s = s.substr(0, nl) + " …";
  return s;
}

bool refuse(FsContext& ctx, std::string uri, const std::string& why) {
  if (uri.rfind("./", 0) == 0) uri.erase(0, 2);  // tinygltf's base folder "." prefixed
  ctx.refusal = "names the external file '" + uri + "', which " + why;
  ctx.refusedUri = uri;
  return false;
}

// The external file a URI names, inside the glTF file's folder; records why not.
bool resolveExternal(FsContext& ctx, const std::string& uri, std::filesystem::path& out) {
  if (ctx.folder.empty()) return refuse(ctx, uri, "is not read from memory");
  try {
    out = resolveInside(ctx.folder, uri, ctx.file, "uri");
  } catch (const Error&) {
    return refuse(ctx, uri, "leads out of the glTF file's folder (refused)");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(out, ec))
    return refuse(ctx, uri, "is missing (looked for " + out.string() + ")");
  return true;
}

bool fsExists(const std::string& uri, void* user) {
  std::filesystem::path p;
  return resolveExternal(*static_cast<FsContext*>(user), uri, p);
}
std::string fsExpand(const std::string& path, void*) { return path; }  // no shell expansion
bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& uri, void* user) {
  auto& ctx = *static_cast<FsContext*>(user);
  std::filesystem::path p;
  if (!resolveExternal(ctx, uri, p)) return false;
  try {
    const std::string bytes = readBinaryFile(p, kMaxDataFileBytes);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    refuse(ctx, uri, std::string("cannot be read: ") + e.what());
    if (err) *err = ctx.refusal;
    return false;
  }
}
bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is not allowed while reading an avatar";
  return false;
}
// Images are not used: accept them without decoding.
bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                 const unsigned char*, int, void*) {
  return true;
}

double linearToSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

// Reads accessors with every range checked.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& m, std::string file) : m_(m), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw FormatError(where + ": " + what, file_);
  }

  // The accessor's elements as doubles, `components` per element (normalized integers mapped
  // to [0, 1]). `allowed`: the component types the attribute may have.
  std::vector<double> read(int index, const std::string& where, std::vector<int> types,
                           const std::vector<int>& allowed, int* componentsOut = nullptr) const {
    if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size())
      fail(where, "names accessor " + std::to_string(index) + ", the file has " +
                      std::to_string(m_.accessors.size()));
    const tinygltf::Accessor& a = m_.accessors[static_cast<std::size_t>(index)];
    const std::string at = where + " (accessor " + std::to_string(index) + ")";
    if (std::find(types.begin(), types.end(), a.type) == types.end())
      fail(at, "has the wrong element type");
    if (std::find(allowed.begin(), allowed.end(), a.componentType) == allowed.end())
      fail(at, "has a component type this reader does not take (" +
                   std::to_string(a.componentType) + ")");
    if (a.sparse.isSparse) fail(at, "is sparse, which this reader does not take");
    const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (componentsOut) *componentsOut = n;
    const std::size_t count = a.count;
    std::vector<double> out;
    if (count == 0) return out;
    if (a.bufferView < 0) fail(at, "has no buffer view (all zeros), which makes no mesh");
    if (static_cast<std::size_t>(a.bufferView) >= m_.bufferViews.size())
      fail(at, "names buffer view " + std::to_string(a.bufferView) + ", the file has " +
                   std::to_string(m_.bufferViews.size()));
    const tinygltf::BufferView& v = m_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m_.buffers.size())
      fail(at, "its buffer view names buffer " + std::to_string(v.buffer) + ", the file has " +
                   std::to_string(m_.buffers.size()));
    const std::vector<unsigned char>& data = m_.buffers[static_cast<std::size_t>(v.buffer)].data;
    const std::size_t element = static_cast<std::size_t>(n) * static_cast<std::size_t>(size);
    const std::size_t stride = v.byteStride ? v.byteStride : element;
    if (stride < element || stride % static_cast<std::size_t>(size) != 0)
      fail(at, "its buffer view's byte stride " + std::to_string(v.byteStride) +
                   " does not fit its elements");
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      fail(at, "its buffer view runs past the end of its buffer");
    // count - 1 strides plus one element, from the accessor's offset, inside the view; the
    // divisions keep the products from overflowing.
    if (a.byteOffset > v.byteLength || element > v.byteLength - a.byteOffset ||
        count - 1 > (v.byteLength - a.byteOffset - element) / stride)
      fail(at, "its " + std::to_string(count) + " elements run past the end of its buffer view");
    const unsigned char* base = data.data() + v.byteOffset + a.byteOffset;
    out.resize(count * static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < count; ++i)
      for (int k = 0; k < n; ++k) {
        const unsigned char* p = base + i * stride + static_cast<std::size_t>(k * size);
        double x = 0.0;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            x = f;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            x = *p;
            if (a.normalized) x /= 255.0;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t u;
            std::memcpy(&u, p, 2);
            x = a.normalized ? u / 65535.0 : u;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            std::uint32_t u;
            std::memcpy(&u, p, 4);
            x = u;
            break;
          }
          default:
            fail(at, "has an unknown component type");
        }
        out[i * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)] = x;
      }
    return out;
  }

 private:
  const tinygltf::Model& m_;
  std::string file_;
};

Eigen::Matrix4d localTransform(const tinygltf::Node& n, const std::string& where,
                               const std::string& file) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) t(r, c) = n.matrix[static_cast<std::size_t>(c * 4 + r)];
  } else {
    if (!n.matrix.empty()) throw FormatError(where + ".matrix: expected 16 numbers", file);
    Eigen::Matrix3d rs = Eigen::Matrix3d::Identity();
    if (n.rotation.size() == 4) {
      Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
      if (!(q.norm() > 1e-12)) throw FormatError(where + ".rotation: not a rotation", file);
      rs = q.normalized().toRotationMatrix();
    } else if (!n.rotation.empty()) {
      throw FormatError(where + ".rotation: expected 4 numbers", file);
    }
    if (n.scale.size() == 3)
      rs = rs * Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]).asDiagonal();
    else if (!n.scale.empty())
      throw FormatError(where + ".scale: expected 3 numbers", file);
    t.topLeftCorner<3, 3>() = rs;
    if (n.translation.size() == 3)
      t.topRightCorner<3, 1>() =
          Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
    else if (!n.translation.empty())
      throw FormatError(where + ".translation: expected 3 numbers", file);
  }
  if (!t.allFinite()) throw FormatError(where + ": its transform is not finite", file);
  return t;
}

// The transform from mesh 0's coordinates to the scene's: the first node that uses it,
// composed with its parents'. Identity when no node uses it.
Eigen::Matrix4d meshTransform(const tinygltf::Model& m, const std::string& file) {
  const std::size_t nn = m.nodes.size();
  std::vector<int> parent(nn, -1);
  for (std::size_t i = 0; i < nn; ++i)
    for (int c : m.nodes[i].children) {
      const std::string where = "nodes[" + std::to_string(i) + "].children";
      if (c < 0 || static_cast<std::size_t>(c) >= nn)
        throw FormatError(
            where + ": names node " + std::to_string(c) + ", the file has " + std::to_string(nn),
            file);
      if (parent[static_cast<std::size_t>(c)] >= 0 || static_cast<std::size_t>(c) == i)
        throw FormatError(where + ": node " + std::to_string(c) + " has two parents", file);
      parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
  for (std::size_t i = 0; i < nn; ++i) {
    if (m.nodes[i].mesh != 0) continue;
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    std::size_t steps = 0;
    for (int k = static_cast<int>(i); k >= 0; k = parent[static_cast<std::size_t>(k)]) {
      if (++steps > nn) throw FormatError("the node hierarchy has a cycle", file);
      t = localTransform(m.nodes[static_cast<std::size_t>(k)], "nodes[" + std::to_string(k) + "]",
                         file) *
          t;
    }
    return t;
  }
  return Eigen::Matrix4d::Identity();
}

}  // namespace

Avatar parseGltfAvatar(const std::string& bytes, const std::string& file,
                       const std::filesystem::path& folder) {
  if (bytes.size() >= std::numeric_limits<unsigned int>::max())
    throw FormatError("too large for a glTF file", file);
  FsContext ctx{folder, file, {}, {}};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fsExists, &fsExpand, &fsRead, &fsWrite, &ctx});
  loader.SetImageLoader(&ignoreImage, nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&m, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), "")
             : loader.LoadASCIIFromString(&m, &err, &warn, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), "");
  if (!ok) {
    if (!ctx.refusal.empty() && err.find(ctx.refusedUri) != std::string::npos)
      throw FormatError("a buffer " + ctx.refusal, file);
    throw FormatError(std::string("not a glTF 2.0 file (") + (binary ? "binary" : "text") +
                          "): " + firstLine(err.empty() ? "tinygltf could not read it" : err),
                      file);
  }
  if (m.meshes.empty()) throw FormatError("no mesh: the glTF file holds no meshes", file);
  const tinygltf::Mesh& mesh = m.meshes[0];
  const std::string meshName = "meshes[0]" + (mesh.name.empty() ? "" : " '" + mesh.name + "'");
  if (mesh.primitives.empty()) throw FormatError(meshName + ": no primitives", file);
  const AccessorReader reader(m, file);
  const Eigen::Matrix4d t = meshTransform(m, file);
  const Eigen::Matrix3d linear = t.topLeftCorner<3, 3>();
  const Eigen::Vector3d shift = t.topRightCorner<3, 1>();

  Avatar a;
  a.name = file;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> colours;
  std::vector<Eigen::Vector3i> triangles;
  bool anyColour = false;
  constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT,
                kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const tinygltf::Primitive& p = mesh.primitives[pi];
    const std::string where = meshName + ".primitives[" + std::to_string(pi) + "]";
    if (p.mode != TINYGLTF_MODE_TRIANGLES)
      throw FormatError(
          where + ": mode " + std::to_string(p.mode) + " is not TRIANGLES (4): not a triangle mesh",
          file);
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end()) throw FormatError(where + ": no POSITION attribute", file);
    const std::vector<double> xyz =
        reader.read(pos->second, where + ".POSITION", {TINYGLTF_TYPE_VEC3}, {kFloat});
    const std::size_t n = xyz.size() / 3, first = positions.size();
    if (n == 0) throw FormatError(where + ".POSITION: no vertices", file);
    if (first + n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw FormatError(where + ": too many vertices", file);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d v =
          kMillimetresPerMetre *
          (linear * Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]) + shift);
      if (!v.allFinite())
        throw FormatError(where + ".POSITION: vertex " + std::to_string(i) + " is not finite",
                          file);
      positions.push_back(v);
    }
    // Base colour: COLOR_0 times the material's baseColorFactor (glTF's default material: 1).
    Eigen::Vector3d factor = Eigen::Vector3d::Ones();
    if (p.material >= 0) {
      if (static_cast<std::size_t>(p.material) >= m.materials.size())
        throw FormatError(where + ".material: names material " + std::to_string(p.material) +
                              ", the file has " + std::to_string(m.materials.size()),
                          file);
      const auto& f =
          m.materials[static_cast<std::size_t>(p.material)].pbrMetallicRoughness.baseColorFactor;
      if (f.size() >= 3) factor = Eigen::Vector3d(f[0], f[1], f[2]);
      anyColour = true;
    }
    std::vector<double> rgb;
    int channels = 0;
    const auto col = p.attributes.find("COLOR_0");
    if (col != p.attributes.end()) {
      rgb = reader.read(col->second, where + ".COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4},
                        {kFloat, kUByte, kUShort}, &channels);
      if (rgb.size() / static_cast<std::size_t>(channels) != n)
        throw FormatError(
            where + ".COLOR_0: " + std::to_string(rgb.size() / static_cast<std::size_t>(channels)) +
                " colours for " + std::to_string(n) + " vertices",
            file);
      anyColour = true;
    }
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector3f c;
      for (int k = 0; k < 3; ++k) {
        const double vertex = rgb.empty() ? 1.0 : rgb[i * static_cast<std::size_t>(channels) + k];
        c[k] = static_cast<float>(linearToSrgb(vertex * factor[k]));
      }
      colours.push_back(c);
    }
    std::vector<double> idx;
    if (p.indices >= 0) {
      idx = reader.read(p.indices, where + ".indices", {TINYGLTF_TYPE_SCALAR},
                        {kUByte, kUShort, kUInt});
    } else {
      idx.resize(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<double>(i);
    }
    if (idx.size() % 3 != 0)
      throw FormatError(
          where + ": " + std::to_string(idx.size()) + " indices, not a whole number of triangles",
          file);
    for (std::size_t i = 0; i < idx.size(); ++i)
      if (idx[i] >= static_cast<double>(n))
        throw FormatError(where + ".indices: index " + std::to_string(i) + " names vertex " +
                              std::to_string(static_cast<std::uint64_t>(idx[i])) +
                              ", the primitive has " + std::to_string(n),
                          file);
    for (std::size_t i = 0; i < idx.size(); i += 3)
      triangles.emplace_back(static_cast<int>(first + static_cast<std::size_t>(idx[i])),
                             static_cast<int>(first + static_cast<std::size_t>(idx[i + 1])),
                             static_cast<int>(first + static_cast<std::size_t>(idx[i + 2])));
  }
  if (triangles.empty()) throw FormatError(meshName + ": no triangles", file);
  // A mirroring node transform turns the triangles inside out: keep them counter-clockwise.
  if (linear.determinant() < 0)
    for (auto& tri : triangles) std::swap(tri[1], tri[2]);
  a.vertices.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t i = 0; i < positions.size(); ++i)
    a.vertices.row(static_cast<Eigen::Index>(i)) = positions[i].transpose();
  a.triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t i = 0; i < triangles.size(); ++i)
    a.triangles.row(static_cast<Eigen::Index>(i)) = triangles[i].transpose();
  if (anyColour) {
    a.colours.resize(a.vertices.rows(), 3);
    for (std::size_t i = 0; i < colours.size(); ++i)
      a.colours.row(static_cast<Eigen::Index>(i)) = colours[i].transpose();
  }
  return a;
}

}  // namespace persona::avatar
