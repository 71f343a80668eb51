#include "persona/avatar/avatar.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "avatar/rbf.h"
#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/geometry/surface.h"
#include "persona/mask/mask_topology.h"

namespace persona::avatar {

using json = nlohmann::json;

namespace {
struct MeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Color);
};
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<MeshTraits>;
constexpr const char* kBindingFormat = "persona-avatar-binding";
constexpr const char* kPointsFormat = "persona-avatar-points";
std::mutex openMeshLock;  // OpenMesh's message streams are global
}  // namespace

double Avatar::size() const {
  if (vertices.rows() == 0) return 0.0;
  return (vertices.colwise().maxCoeff() - vertices.colwise().minCoeff()).norm();
}

Avatar loadAvatar(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".gltf" || ext == ".glb")
    return parseGltfAvatar(readBinaryFile(path, kMaxDataFileBytes), file, path.parent_path());
  if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl")
    throw FormatError("not a mesh file this program reads (OBJ, PLY, OFF, STL, glTF or GLB)", file);
  requireRegularFile(path);
  PolyMesh mesh;
  mesh.request_vertex_colors();
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexColor;
  std::ostringstream messages;
  bool ok = false;
  {
    std::lock_guard lock(openMeshLock);
    omlog().disable();
    // OpenMesh says why it drops a face on omerr (normally stderr): collect it instead.
    const bool toStderr = omerr().disconnect(std::cerr);
    omerr().connect(messages);
    ok = OpenMesh::IO::read_mesh(mesh, file, opt);
    omerr().flush();
    omerr().disconnect(messages);
    if (toStderr) omerr().connect(std::cerr);
  }
  if (!ok) throw FormatError("cannot read the mesh (unreadable or not a valid mesh file)", file);
  const std::string said = messages.str();
  const auto dropped = std::count(said.begin(), said.end(), '\n');
  if (said.find("complex") != std::string::npos)
    throw FormatError("not a manifold mesh: " + std::to_string(std::max<long>(1, dropped)) +
                          " face(s) share an edge with two others or pinch a vertex",
                      file);
  if (mesh.n_faces() == 0) throw FormatError("no faces: not a triangle mesh", file);
  Avatar a;
  a.name = file;
  a.vertices.resize(static_cast<Eigen::Index>(mesh.n_vertices()), 3);
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(p[c]))
        throw FormatError("vertex " + std::to_string(v.idx()) + " is not finite", file);
      a.vertices(v.idx(), c) = p[c];
    }
  }
  a.triangles.resize(static_cast<Eigen::Index>(mesh.n_faces()), 3);
  for (auto f : mesh.faces()) {
    int k = 0;
    for (auto v : mesh.fv_range(f)) {
      if (k == 3) break;
      a.triangles(f.idx(), k) = v.idx();
      ++k;
    }
    const int n = static_cast<int>(mesh.valence(f));
    if (n != 3)
      throw FormatError("face " + std::to_string(f.idx()) + " has " + std::to_string(n) +
                            " vertices: not a triangle mesh",
                        file);
  }
  if (opt.check(OpenMesh::IO::Options::VertexColor)) {
    a.colours.resize(a.vertices.rows(), 3);
    for (auto v : mesh.vertices()) {
      const auto c = mesh.color(v);
      for (int k = 0; k < 3; ++k) a.colours(v.idx(), k) = static_cast<float>(c[k]) / 255.0f;
    }
  }
  return a;
}

void saveAvatar(const std::filesystem::path& path, const Avatar& a) {
  PolyMesh mesh;
  const bool colours = a.colours.rows() == a.vertices.rows() && a.colours.rows() > 0;
  std::vector<PolyMesh::VertexHandle> vh;
  vh.reserve(static_cast<std::size_t>(a.vertices.rows()));
  for (Eigen::Index i = 0; i < a.vertices.rows(); ++i) {
    vh.push_back(mesh.add_vertex({a.vertices(i, 0), a.vertices(i, 1), a.vertices(i, 2)}));
    if (colours)
      mesh.set_color(
          vh.back(),
          PolyMesh::Color(static_cast<unsigned char>(std::lround(a.colours(i, 0) * 255)),
                          static_cast<unsigned char>(std::lround(a.colours(i, 1) * 255)),
                          static_cast<unsigned char>(std::lround(a.colours(i, 2) * 255))));
  }
  for (Eigen::Index t = 0; t < a.triangles.rows(); ++t)
    if (!mesh.add_face(vh[a.triangles(t, 0)], vh[a.triangles(t, 1)], vh[a.triangles(t, 2)])
             .is_valid())
      throw DataError("triangle " + std::to_string(t) + " is not manifold", a.name);
  std::ostringstream out;
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::Binary;
  if (colours) opt += OpenMesh::IO::Options::VertexColor;
  bool ok = false;
  {
    std::lock_guard lock(openMeshLock);
    omlog().disable();
    ok = OpenMesh::IO::write_mesh(mesh, out, "ply", opt);
  }
  if (!ok) throw IoError("cannot write the mesh", path.string());
  writeFileAtomic(path, out.str());
}

// ------------------------------------------------------------------------ binding file
std::string serializeBinding(const Binding& b) {
  json controls = json::array();
  for (const auto& c : b.controls) {
    if (c.vertex >= 0)
      controls.push_back({{"vertex", c.vertex}});
    else
      controls.push_back({{"position", {c.position.x(), c.position.y(), c.position.z()}}});
  }
  json rot = json::array();
  for (int r = 0; r < 3; ++r)
    rot.push_back({b.avatarFromMask.rotation(r, 0), b.avatarFromMask.rotation(r, 1),
                   b.avatarFromMask.rotation(r, 2)});
  json rigid = json::array();
  for (const auto& r : b.rigid) rigid.push_back({{"first", r[0]}, {"count", r[1]}});
  json j;
  j["format"] = kBindingFormat;
  j["version"] = Binding::kFormatVersion;
  j["mesh"] = {{"file", b.mesh}, {"vertex_count", b.meshVertexCount}};
  j["mask_vertices"] = b.controls.size();
  j["avatar_from_mask"] = {{"scale", b.avatarFromMask.scale},
                           {"rotation", rot},
                           {"translation",
                            {b.avatarFromMask.translation.x(), b.avatarFromMask.translation.y(),
                             b.avatarFromMask.translation.z()}}};
  j["controls"] = controls;
  j["rigid"] = rigid;
  return detail::dumpJson(j, 1) + "\n";
}

Binding parseBinding(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(text, file, "not a binding file (corrupt or truncated JSON)");
    const detail::JsonFields r{file};
    r.formatVersion(j, kBindingFormat, Binding::kFormatVersion, "avatar binding");
    Binding b;
    const json& mesh = r.at(j, "mesh", "");
    b.mesh = r.string(r.at(mesh, "file", "mesh."), "mesh.file");
    b.meshVertexCount = r.integer(r.at(mesh, "vertex_count", "mesh."), "mesh.vertex_count", 1);
    const json& s = r.at(j, "avatar_from_mask", "");
    b.avatarFromMask.scale =
        r.number(r.at(s, "scale", "avatar_from_mask."), "avatar_from_mask.scale");
    if (!(b.avatarFromMask.scale > 0)) r.fail("avatar_from_mask.scale", "must be positive");
    b.avatarFromMask.translation =
        r.vector<3>(r.at(s, "translation", "avatar_from_mask."), "avatar_from_mask.translation");
    const auto rows = r.pointList<3, Points3>(r.at(s, "rotation", "avatar_from_mask."),
                                              "avatar_from_mask.rotation", 3, "rows");
    for (int i = 0; i < 3; ++i) b.avatarFromMask.rotation.row(i) = rows[i].transpose();
    const Eigen::Matrix3d& R = b.avatarFromMask.rotation;
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
      r.fail("avatar_from_mask.rotation", "not a rotation (orthonormal, determinant +1)");
    const int nv = MaskTopology::standard().vertexCount();
    const json& cs = r.at(j, "controls", "");
    if (!cs.is_array()) r.fail("controls", "not a list");
    if (static_cast<int>(cs.size()) != nv)
      r.fail("controls", "expected " + std::to_string(nv) +
                             " controls (the standard mask's vertices), found " +
                             std::to_string(cs.size()));
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const std::string field = "controls[" + std::to_string(i) + "]";
      const json& c = cs[i];
      if (!c.is_object()) r.fail(field, "not an object");
      Binding::Control ctl;
      if (c.contains("vertex")) {
        ctl.vertex = r.integer(c["vertex"], field + ".vertex", 0);
        if (ctl.vertex >= b.meshVertexCount)
          r.fail(field + ".vertex", "names vertex " + std::to_string(ctl.vertex) +
                                        ", the mesh has " + std::to_string(b.meshVertexCount));
      } else if (c.contains("position")) {
        ctl.position = r.vector<3>(c["position"], field + ".position");
      } else {
        r.fail(field, "needs \"vertex\" or \"position\"");
      }
      b.controls.push_back(ctl);
    }
    if (j.contains("rigid")) {
      const json& rg = j["rigid"];
      if (!rg.is_array()) r.fail("rigid", "not a list");
      for (std::size_t i = 0; i < rg.size(); ++i) {
        const std::string field = "rigid[" + std::to_string(i) + "]";
        const int first = r.integer(r.at(rg[i], "first", field + "."), field + ".first", 0);
        const int count = r.integer(r.at(rg[i], "count", field + "."), field + ".count", 0);
        if (static_cast<long long>(first) + count > b.meshVertexCount)
          r.fail(field, "runs past the mesh's " + std::to_string(b.meshVertexCount) + " vertices");
        b.rigid.push_back({first, count});
      }
    }
    return b;
  });
}

Binding readBinding(const std::filesystem::path& path) {
  return parseBinding(readTextFile(path, kMaxModelFileBytes), path.string());
}

void writeBinding(const std::filesystem::path& path, const Binding& b) {
  writeFileAtomic(path, serializeBinding(b));
}

void checkBinding(const Avatar& a, const Binding& b, const std::string& file) {
  if (b.meshVertexCount != a.vertexCount())
    throw FormatError("made for a mesh of " + std::to_string(b.meshVertexCount) + " vertices, " +
                          a.name + " has " + std::to_string(a.vertexCount()),
                      file, -1, "mesh.vertex_count");
  // Edges used by more than two triangles, and each vertex's triangles.
  std::map<std::pair<int, int>, int> edgeUse;
  std::vector<std::vector<int>> around(static_cast<std::size_t>(a.vertexCount()));
  for (Eigen::Index t = 0; t < a.triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int u = a.triangles(t, k), w = a.triangles(t, (k + 1) % 3);
      ++edgeUse[{std::min(u, w), std::max(u, w)}];
      around[static_cast<std::size_t>(u)].push_back(static_cast<int>(t));
    }
  // Bound vertices: given ones, and the nearest vertex to a given position.
  const Points3 pos = controlPositions(a, b);
  for (std::size_t i = 0; i < b.controls.size(); ++i) {
    int v = b.controls[i].vertex;
    if (v < 0) (a.vertices.rowwise() - pos[i].transpose()).rowwise().squaredNorm().minCoeff(&v);
    const auto& tris = around[static_cast<std::size_t>(v)];
    const std::string field = "controls[" + std::to_string(i) + "]";
    if (tris.empty())
      throw FormatError("bound to vertex " + std::to_string(v) + ", which is in no triangle", file,
                        -1, field);
    // One fan: the triangles around v connected through shared edges at v, and no edge at
    // v in more than two triangles.
    std::vector<int> seen{tris.front()};
    for (std::size_t s = 0; s < seen.size(); ++s)
      for (int t : tris) {
        if (std::find(seen.begin(), seen.end(), t) != seen.end()) continue;
        int shared = 0;
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < 3; ++q)
            shared += a.triangles(seen[s], p) == a.triangles(t, q) && a.triangles(t, q) != v;
        if (shared > 0) seen.push_back(t);
      }
    bool complex = seen.size() != tris.size();
    for (int t : tris)
      for (int k = 0; k < 3; ++k) {
        const int u = a.triangles(t, k), w = a.triangles(t, (k + 1) % 3);
        if ((u == v || w == v) && edgeUse[{std::min(u, w), std::max(u, w)}] > 2) complex = true;
      }
    if (complex)
      throw FormatError("the mesh " + a.name + " is not manifold at vertex " + std::to_string(v) +
                            ", where this control is bound",
                        file, -1, field);
  }
}

Points3 controlPositions(const Avatar& a, const Binding& b) {
  Points3 out;
  out.reserve(b.controls.size());
  for (const auto& c : b.controls)
    out.push_back(c.vertex >= 0 ? Eigen::Vector3d(a.vertices.row(c.vertex).transpose())
                                : c.position);
  return out;
}

Points3 readControlMask(const std::filesystem::path& path) {
  const std::string file = path.string();
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(readTextFile(path, kMaxModelFileBytes), file);
    const detail::JsonFields r{file};
    const std::size_t n = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
    if (j.is_object()) return r.pointList<3, Points3>(r.at(j, "mask", ""), "mask", n, "vertices");
    return r.pointList<3, Points3>(j, "(top level)", n, "vertices");
  });
}

// ------------------------------------------------------------------------ picked points
const std::vector<int>& requiredPickedPoints() {
  static const std::vector<int> kRequired = [] {
    std::vector<int> v(MaskTopology::kStablePoints.begin(), MaskTopology::kStablePoints.end());
    for (int i : {48, 54, 36, 45}) v.push_back(i);
    return v;
  }();
  return kRequired;
}

PickedPoints readPickedPoints(const std::filesystem::path& path) {
  const std::string file = path.string();
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(readTextFile(path, kMaxLandmarkFileBytes), file);
    const detail::JsonFields r{file};
    r.formatVersion(j, kPointsFormat, 1, "picked points");
    const json& pts = r.at(j, "points", "");
    if (!pts.is_object()) r.fail("points", "not an object of iBUG index → [x, y, z]");
    PickedPoints p;
    p.file = file;
    for (const auto& [key, value] : pts.items()) {
      const std::string field = "points." + key;
      char* end = nullptr;
      const long idx = std::strtol(key.c_str(), &end, 10);
      if (key.empty() || *end != '\0' || idx < 0 || idx >= ibug::kCount)
        r.fail(field, "not an iBUG index 0..67");
      p.ibug.push_back(static_cast<int>(idx));
      p.positions.push_back(r.vector<3>(value, field));
    }
    for (int need : requiredPickedPoints())
      if (std::find(p.ibug.begin(), p.ibug.end(), need) == p.ibug.end())
        r.fail("points." + std::to_string(need),
               "missing (needed: the six stable points 39, 42, 30, 31, 35, 51, mouth corners 48, "
               "54 and outer eye corners 36, 45)");
    return p;
  });
}

BindFit bindFromPicks(const Avatar& a, const PickedPoints& picks, const std::string& meshName) {
  const MaskTopology& k0 = MaskTopology::standard();
  const Points3& K = k0.neutral();
  const int nc = k0.vertexCount();
  const std::size_t np = picks.ibug.size();
  Points3 from;
  for (int i : picks.ibug) from.push_back(K[static_cast<std::size_t>(i)]);
  ProcrustesFit<3> fit;
  try {
    fit = procrustes(from, picks.positions);
  } catch (const InvalidArgument& e) {
    throw DataError(std::string("the picked points fix no similarity: ") + e.what(), picks.file, -1,
                    "points");
  }
  BindFit r;
  Binding& b = r.binding;
  b.mesh = meshName;
  b.meshVertexCount = a.vertexCount();
  b.avatarFromMask = fit.to_from_from;
  r.similarityRms = fit.rms;
  Points3 s;  // K0 in the avatar frame
  for (const auto& p : K) s.push_back(b.avatarFromMask.apply(p));
  for (std::size_t j = 0; j < np; ++j) {
    const double e = (s[static_cast<std::size_t>(picks.ibug[j])] - picks.positions[j]).norm();
    if (e > r.similarityMax || r.similarityMaxPoint < 0) {
      r.similarityMax = e;
      r.similarityMaxPoint = picks.ibug[j];
    }
  }

  // The warp: the picked points' misses carried to every control, exact at the picks.
  const rbf::RbfSystem warp = rbf::solveRbf(s, picks.ibug, 0.0);
  Eigen::MatrixXd miss = Eigen::MatrixXd::Zero(nc, 3);
  for (std::size_t j = 0; j < np; ++j)
    miss.row(picks.ibug[j]) =
        (picks.positions[j] - s[static_cast<std::size_t>(picks.ibug[j])]).transpose();
  Points3 warped;
  for (int v = 0; v < nc; ++v)
    warped.push_back(s[static_cast<std::size_t>(v)] +
                     (rbf::rbfRow(warp, s, s[static_cast<std::size_t>(v)], nc) * miss).transpose());
  double spread = 0.0;
  for (const auto& p : picks.positions) spread = std::max(spread, (p - picks.positions[0]).norm());
  for (std::size_t j = 0; j < np; ++j)
    r.warpMax = std::max(
        r.warpMax, (warped[static_cast<std::size_t>(picks.ibug[j])] - picks.positions[j]).norm());
  bool finite = true;
  for (const auto& w : warped) finite = finite && w.allFinite();
  if (!finite || !(r.warpMax <= 1e-6 * spread))
    throw DataError(
        "the picked points do not fix a warp of the control mask (are some of them "
        "at one place, or all in one plane?)",
        picks.file, -1, "points");

  // Onto the surface.
  const TriangleSurface surface(a.vertices, a.triangles);
  const Eigen::Vector3d depth = b.avatarFromMask.rotation.col(2);  // K0's z in the avatar frame
  std::vector<char> picked(static_cast<std::size_t>(nc), 0);
  for (int i : picks.ibug) picked[static_cast<std::size_t>(i)] = 1;
  b.controls.resize(static_cast<std::size_t>(nc));
  int projected = 0;
  for (int v = 0; v < nc; ++v) {
    Binding::Control& c = b.controls[static_cast<std::size_t>(v)];
    if (picked[static_cast<std::size_t>(v)]) {
      c.position = warped[static_cast<std::size_t>(v)];
      continue;
    }
    // Along the mask's depth axis where the surface faces it (no steeper than 60°: the
    // line's hit at most twice as far as the closest point), else the closest point.
    const Eigen::Vector3d& w = warped[static_cast<std::size_t>(v)];
    TriangleSurface::Hit hit = surface.closest(w);
    const TriangleSurface::Hit line = surface.alongLine(w, depth);
    if (line.triangle >= 0 && line.distance <= 2.0 * hit.distance) {
      hit = line;
      ++r.alongDepth;
    }
    c.position = hit.point;
    r.projectionMean += hit.distance;
    ++projected;
    if (hit.distance > r.projectionMax || r.projectionMaxControl < 0) {
      r.projectionMax = hit.distance;
      r.projectionMaxControl = v;
    }
  }
  if (projected > 0) r.projectionMean /= projected;
  for (std::size_t j = 0; j < np; ++j) {
    // Exactly the picked position (the warp meets it up to rounding).
    b.controls[static_cast<std::size_t>(picks.ibug[j])].position = picks.positions[j];
    const double d = surface.closest(picks.positions[j]).distance;
    if (d > r.pickedOffSurfaceMax || r.pickedOffSurfaceMaxPoint < 0) {
      r.pickedOffSurfaceMax = d;
      r.pickedOffSurfaceMaxPoint = picks.ibug[j];
    }
  }
  return r;
}

// ------------------------------------------------------------------------ intersections
namespace {
// Whether segment p→q crosses triangle a, b, c (Möller–Trumbore, open segment).
bool segmentHitsTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = inv * e2.dot(qv);
  return t > 1e-9 && t < 1.0 - 1e-9;
}
}  // namespace

int countTriangleIntersections(const Vertices& V, const Triangles& F,
                               const std::vector<int>& subset) {
  const std::size_t n = subset.size();
  std::vector<Eigen::Vector3d> lo(n), hi(n);
  for (std::size_t i = 0; i < n; ++i) {
    lo[i] = hi[i] = V.row(F(subset[i], 0)).transpose();
    for (int k = 1; k < 3; ++k) {
      lo[i] = lo[i].cwiseMin(V.row(F(subset[i], k)).transpose());
      hi[i] = hi[i].cwiseMax(V.row(F(subset[i], k)).transpose());
    }
  }
  int count = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if ((lo[i].array() > hi[j].array()).any() || (lo[j].array() > hi[i].array()).any()) continue;
      const int ti = subset[i], tj = subset[j];
      bool shares = false;
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) shares |= F(ti, p) == F(tj, q);
      if (shares) continue;
      auto crosses = [&](int s, int t) {
        for (int k = 0; k < 3; ++k)
          if (segmentHitsTriangle(V.row(F(s, k)).transpose(), V.row(F(s, (k + 1) % 3)).transpose(),
                                  V.row(F(t, 0)).transpose(), V.row(F(t, 1)).transpose(),
                                  V.row(F(t, 2)).transpose()))
            return true;
        return false;
      };
      if (crosses(ti, tj) || crosses(tj, ti)) ++count;
    }
  return count;
}

}  // namespace persona::avatar
