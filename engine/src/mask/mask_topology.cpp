#include "persona/mask/mask_topology.h"

#include <Eigen/Dense>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/mask/mask_depth.h"

namespace persona {

using nlohmann::json;
// Double-precision positions: K0 round-trips through its files without float rounding.
struct MaskMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using MeshT = OpenMesh::TriMesh_ArrayKernelT<MaskMeshTraits>;

namespace {
constexpr const char* kFormat = "persona-mask";
constexpr int kVersion = 1;

// ---------------------------------------------------------------- rule builders
MaskVertex derived(std::string name, std::string mpeg4, std::string rule, std::vector<MaskTerm> x,
                   std::vector<MaskTerm> y) {
  MaskVertex v;
  v.name = std::move(name);
  v.mpeg4 = std::move(mpeg4);
  v.rule = std::move(rule);
  v.x = std::move(x);
  v.y = std::move(y);
  return v;
}
std::vector<MaskTerm> one(int a) { return {{a, 1.0}}; }
std::vector<MaskTerm> mid(int a, int b) { return {{a, 0.5}, {b, 0.5}}; }
MaskVertex midpoint(std::string name, std::string mpeg4, int a, int b) {
  return derived(std::move(name), std::move(mpeg4),
                 "midpoint of " + std::to_string(a) + " and " + std::to_string(b), mid(a, b),
                 mid(a, b));
}
}  // namespace

// The derived vertices. Sides: "right" is the subject's right (iBUG 17..21, 36..41; image
// left, scan x < 0). Each rule uses 2D points only.
std::vector<MaskVertex> standardMaskVertices() {
  std::vector<MaskVertex> v;
  for (int i = 0; i < ibug::kCount; ++i) {
    MaskVertex t;
    t.name = ibug::pointName(i);
    t.mpeg4 = std::string(ibug::mpeg4Of(i));
    t.ibug = i;
    t.x = one(i);
    t.y = one(i);
    v.push_back(t);
  }
  // Forehead row: one brow-to-upper-lid height above the middle of each brow (reflection of
  // the upper lid through the brow middle), at the x of the outer, middle and inner brow points.
  const std::vector<MaskTerm> rightRow = {{19, 2.0}, {37, -1.0}};  // 2·y19 − y37
  const std::vector<MaskTerm> leftRow = {{24, 2.0}, {44, -1.0}};   // 2·y24 − y44
  v.push_back(midpoint("glabella", "", 21, 22));
  v.push_back(derived("forehead_right_outer", "", "x of 17, y = 2·y19 − y37", one(17), rightRow));
  v.push_back(derived("forehead_right_middle", "", "x of 19, y = 2·y19 − y37", one(19), rightRow));
  v.push_back(derived("forehead_right_inner", "", "x of 21, y = 2·y19 − y37", one(21), rightRow));
  v.push_back(derived("forehead_centre", "11.1", "x midway 21-22, y = y19 + y24 − (y37 + y44)/2",
                      mid(21, 22), {{19, 1.0}, {24, 1.0}, {37, -0.5}, {44, -0.5}}));
  v.push_back(derived("forehead_left_inner", "", "x of 22, y = 2·y24 − y44", one(22), leftRow));
  v.push_back(derived("forehead_left_middle", "", "x of 24, y = 2·y24 − y44", one(24), leftRow));
  v.push_back(derived("forehead_left_outer", "", "x of 26, y = 2·y24 − y44", one(26), leftRow));
  v.push_back(derived("temple_right", "", "x of 0, y of 17", one(0), one(17)));
  v.push_back(derived("temple_left", "", "x of 16, y of 26", one(16), one(26)));
  // Eyelid crease: halfway between the middle of the brow and the middle of the upper lid.
  v.push_back(derived("eyelid_crease_right", "", "x midway 37-38, y midway between 19 and that",
                      mid(37, 38), {{19, 0.5}, {37, 0.25}, {38, 0.25}}));
  v.push_back(derived("eyelid_crease_left", "", "x midway 43-44, y midway between 24 and that",
                      mid(43, 44), {{24, 0.5}, {43, 0.25}, {44, 0.25}}));
  // Below the lower lid by the eye's height: lower lid reflected away from the upper lid.
  v.push_back(derived("infraorbital_right", "", "x midway 40-41, y = (y40 + y41) − (y37 + y38)/2",
                      mid(40, 41), {{40, 1.0}, {41, 1.0}, {37, -0.5}, {38, -0.5}}));
  v.push_back(derived("infraorbital_left", "", "x midway 46-47, y = (y46 + y47) − (y43 + y44)/2",
                      mid(46, 47), {{46, 1.0}, {47, 1.0}, {43, -0.5}, {44, -0.5}}));
  v.push_back(midpoint("cheekbone_right", "5.4", 1, 36));
  v.push_back(midpoint("cheekbone_left", "5.3", 15, 45));
  v.push_back(midpoint("cheek_right", "5.2", 2, 31));
  v.push_back(midpoint("cheek_left", "5.1", 14, 35));
  v.push_back(midpoint("nasolabial_right", "", 31, 48));
  v.push_back(midpoint("nasolabial_left", "", 35, 54));
  v.push_back(midpoint("lower_cheek_right", "", 4, 48));
  v.push_back(midpoint("lower_cheek_left", "", 12, 54));
  v.push_back(midpoint("chin_boss", "2.10", 57, 8));
  v.push_back(midpoint("chin_right", "", 7, 59));
  v.push_back(midpoint("chin_left", "", 9, 55));
  v.push_back(midpoint("nose_side_right", "", 31, 39));
  v.push_back(midpoint("nose_side_left", "", 35, 42));
  return v;
}

// ---------------------------------------------------------------- the class

MaskTopology::MaskTopology(std::vector<MaskVertex> vertices, std::vector<Triangle> triangles,
                           Points3 neutral)
    : vertices_(std::move(vertices)),
      triangles_(std::move(triangles)),
      neutral_(std::move(neutral)) {
  validate("mask");
}

void MaskTopology::validate(const std::string& where) const {
  const int n = vertexCount();
  if (n < ibug::kCount)
    throw FormatError("a mask needs at least the 68 iBUG vertices, has " + std::to_string(n), where,
                      -1, "vertices");
  for (int i = 0; i < n; ++i) {
    const auto& v = vertices_[i];
    const std::string field = "vertices[" + std::to_string(i) + "]";
    if (i < ibug::kCount && v.ibug != i)
      throw FormatError("vertex " + std::to_string(i) + " must be iBUG point " + std::to_string(i),
                        where, -1, field);
    if (i >= ibug::kCount && !v.derived())
      throw FormatError("vertices after 67 must be derived by a rule", where, -1, field);
    for (const auto* terms : {&v.x, &v.y}) {
      double sum = 0;
      if (terms->empty()) throw FormatError("empty rule", where, -1, field);
      for (const auto& t : *terms) {
        if (t.ibug < 0 || t.ibug >= ibug::kCount)
          throw FormatError("rule names iBUG point " + std::to_string(t.ibug), where, -1, field);
        if (!std::isfinite(t.weight))
          throw FormatError("rule weight is not finite", where, -1, field);
        sum += t.weight;
      }
      if (std::abs(sum - 1.0) > 1e-9)
        throw FormatError(
            "rule weights must sum to 1 (affine combination), sum is " + std::to_string(sum), where,
            -1, field);
    }
  }
  if (static_cast<int>(neutral_.size()) != n)
    throw FormatError(
        "mesh has " + std::to_string(neutral_.size()) + " vertices, labels " + std::to_string(n),
        where, -1, "vertices");
  for (const auto& t : triangles_)
    for (int k : t)
      if (k < 0 || k >= n) throw FormatError("triangle names vertex " + std::to_string(k), where);
}

int MaskTopology::indexOf(const std::string& name) const {
  for (int i = 0; i < vertexCount(); ++i)
    if (vertices_[i].name == name) return i;
  return -1;
}

Points2 MaskTopology::derive2D(const Points2& p) const {
  if (p.size() != static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("mask derivation needs the 68 iBUG points, got " +
                          std::to_string(p.size()));
  Points2 out(vertices_.size());
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    double x = 0, y = 0;
    for (const auto& t : vertices_[i].x) x += t.weight * p[t.ibug].x();
    for (const auto& t : vertices_[i].y) y += t.weight * p[t.ibug].y();
    out[i] = Point2(x, y);
  }
  return out;
}

Points3 MaskTopology::build3D(const Points2& xy,
                              const std::function<std::optional<double>(const Point2&)>& depth,
                              std::vector<int>* missing) const {
  if (xy.size() != vertices_.size())
    throw InvalidArgument("mask has " + std::to_string(vertices_.size()) + " vertices, got " +
                          std::to_string(xy.size()) + " points");
  Points3 out(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const auto z = depth(xy[i]);
    if (!z && missing) missing->push_back(static_cast<int>(i));
    out[i] = Point3(xy[i].x(), xy[i].y(), z ? *z : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

// ---------------------------------------------------------------- files

namespace {
json terms(const std::vector<MaskTerm>& ts) {
  json a = json::array();
  for (const auto& t : ts) a.push_back({t.ibug, t.weight});
  return a;
}
std::vector<MaskTerm> parseTerms(const json& j, const std::string& file, const std::string& field) {
  if (!j.is_array()) throw FormatError("expected a list of [ibug, weight]", file, -1, field);
  std::vector<MaskTerm> out;
  for (const auto& t : j) {
    if (!t.is_array() || t.size() != 2 || !t[1].is_number())
      throw FormatError("expected [ibug, weight]", file, -1, field);
    out.push_back(
        {detail::JsonFields{file}.integer(t[0], field, 0, ibug::kCount - 1), t[1].get<double>()});
  }
  return out;
}
}  // namespace

MaskTopology MaskTopology::parse(const std::string& meshText, const std::string& ext,
                                 const std::string& labelsText, const std::string& meshName,
                                 const std::string& labelsName) {
  MeshT mesh;
  {
    std::istringstream in(meshText);
    OpenMesh::IO::Options opt;
    if (!OpenMesh::IO::read_mesh(mesh, in, ext, opt))
      throw FormatError("cannot read mesh (not a valid " + ext + " file?)", meshName);
  }
  json j;
  try {
    j = json::parse(labelsText);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e400
    throw FormatError(std::string("not valid JSON: ") + e.what(), labelsName);
  }
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw FormatError("not a mask label file (format is not 'persona-mask')", labelsName);
  const detail::JsonFields rd{labelsName};
  const int version = rd.integer(rd.at(j, "version", ""), "version", 1);
  if (version > kVersion)
    throw VersionError(
        "written by a newer version (format version " + std::to_string(version) + ")", labelsName,
        -1, "version");
  if (!j.contains("vertices") || !j["vertices"].is_array())
    throw FormatError("missing or not a list", labelsName, -1, "vertices");
  std::vector<MaskVertex> vertices;
  for (std::size_t i = 0; i < j["vertices"].size(); ++i) {
    const json& e = j["vertices"][i];
    const std::string field = "vertices[" + std::to_string(i) + "]";
    if (!e.is_object()) throw FormatError("not an object", labelsName, -1, field);
    MaskVertex v;
    v.name = e.value("name", "");
    v.mpeg4 = e.value("mpeg4", "");
    const std::string source = e.value("source", "");
    if (source == "ibug") {
      if (!e.contains("ibug"))
        throw FormatError("missing iBUG index", labelsName, -1, field + ".ibug");
      v.ibug = rd.integer(e["ibug"], field + ".ibug", 0, ibug::kCount - 1);
      v.x = v.y = {{v.ibug, 1.0}};
    } else if (source == "rule") {
      v.rule = e.value("rule", "");
      if (!e.contains("x") || !e.contains("y"))
        throw FormatError("a rule needs 'x' and 'y'", labelsName, -1, field);
      v.x = parseTerms(e["x"], labelsName, field + ".x");
      v.y = parseTerms(e["y"], labelsName, field + ".y");
    } else {
      throw FormatError("source must be 'ibug' or 'rule'", labelsName, -1, field + ".source");
    }
    vertices.push_back(std::move(v));
  }
  Points3 neutral;
  for (const auto& vh : mesh.vertices()) {
    const auto p = mesh.point(vh);
    neutral.emplace_back(p[0], p[1], p[2]);
  }
  std::vector<Triangle> triangles;
  for (const auto& fh : mesh.faces()) {
    Triangle t{};
    int k = 0;
    for (const auto& vh : mesh.fv_range(fh)) {
      if (k >= 3) throw FormatError("mask faces must be triangles", meshName);
      t[k++] = vh.idx();
    }
    if (k != 3) throw FormatError("mask faces must be triangles", meshName);
    triangles.push_back(t);
  }
  if (j.contains("triangle_count") &&
      rd.integer(j["triangle_count"], "triangle_count", 0) != static_cast<int>(triangles.size()))
    throw FormatError("mesh has " + std::to_string(triangles.size()) + " triangles, labels say " +
                          j["triangle_count"].dump() + " (a face was dropped as non-manifold?)",
                      meshName);
  MaskTopology m;
  m.vertices_ = std::move(vertices);
  m.triangles_ = std::move(triangles);
  m.neutral_ = std::move(neutral);
  m.validate(labelsName);
  return m;
}

MaskTopology MaskTopology::load(const std::filesystem::path& mesh,
                                const std::filesystem::path& labels) {
  std::string ext = mesh.extension().string();
  if (!ext.empty() && ext[0] == '.') ext = ext.substr(1);
  return parse(readBinaryFile(mesh), ext, readTextFile(labels), mesh.string(), labels.string());
}

const MaskTopology& MaskTopology::standard() {
  static const MaskTopology mask =
      parse(std::string(resource("masks/standard_mask.obj")), "obj",
            std::string(resource("masks/standard_mask.json")), "resource masks/standard_mask.obj",
            "resource masks/standard_mask.json");
  return mask;
}

void MaskTopology::save(const std::filesystem::path& meshPath,
                        const std::filesystem::path& labelsPath) const {
  MeshT mesh;
  std::vector<MeshT::VertexHandle> handles;
  for (const auto& p : neutral_)
    handles.push_back(mesh.add_vertex(MeshT::Point(p.x(), p.y(), p.z())));
  for (const auto& t : triangles_) {
    if (!mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]).is_valid())
      throw InvalidArgument("mask triangle " + std::to_string(t[0]) + " " + std::to_string(t[1]) +
                                " " + std::to_string(t[2]) + " is not manifold",
                            meshPath);
  }
  std::string ext = meshPath.extension().string();
  std::ostringstream out;
  omlog().disable();  // OpenMesh's writers chat on stdout ("[OBJWriter] : write file")
  omout().disable();
  if (!OpenMesh::IO::write_mesh(mesh, out, ext, OpenMesh::IO::Options::Default, 12))
    throw IoError("cannot write mesh format '" + ext + "'", meshPath);
  json vs = json::array();
  for (int i = 0; i < vertexCount(); ++i) {
    const auto& v = vertices_[i];
    json e = {{"index", i}, {"name", v.name}, {"mpeg4", v.mpeg4}};
    if (!v.derived()) {
      e["source"] = "ibug";
      e["ibug"] = v.ibug;
    } else {
      e["source"] = "rule";
      e["rule"] = v.rule;
      e["x"] = terms(v.x);
      e["y"] = terms(v.y);
    }
    vs.push_back(e);
  }
  const json j = {
      {"format", kFormat},
      {"version", kVersion},
      {"mesh", meshPath.filename().string()},
      {"frame",
       "mm, the scan frame of the mean face: x = subject's left, y up, z towards the viewer"},
      {"vertex_count", vertexCount()},
      {"triangle_count", triangles_.size()},
      {"stable_points", kStablePoints},
      {"vertices", vs}};
  writeFileAtomic(meshPath, out.str());
  writeFileAtomic(labelsPath, j.dump(1) + "\n");
}

// ---------------------------------------------------------------- building K0

namespace {
// z = quadratic(x, y) + regularised thin-plate spline of the residuals. Outside the box of
// the fitted points the surface is continued along x and y unchanged (evaluated at the
// clamped position): nothing measured says how the forehead recedes above the brows, and a
// polynomial extrapolated there bulges forwards.
struct SmoothSurface {
  Points2 centres;
  Point2 lo = Point2::Constant(1e300), hi = Point2::Constant(-1e300);
  Eigen::VectorXd w;
  Eigen::Matrix<double, 6, 1> q;
  Eigen::Vector3d a;
  static Eigen::Matrix<double, 6, 1> basis(const Point2& p) {
    Eigen::Matrix<double, 6, 1> b;
    b << 1, p.x(), p.y(), p.x() * p.x(), p.x() * p.y(), p.y() * p.y();
    return b;
  }
  static double kernel(double r) { return r > 1e-12 ? r * r * std::log(r) : 0.0; }
  SmoothSurface(const Points3& pts, double lambda) {
    const int n = static_cast<int>(pts.size());
    Eigen::MatrixXd B(n, 6);
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i) {
      centres.push_back(pts[i].head<2>());
      lo = lo.cwiseMin(centres.back());
      hi = hi.cwiseMax(centres.back());
      B.row(i) = basis(centres[i]).transpose();
      z[i] = pts[i].z();
    }
    q = B.colPivHouseholderQr().solve(z);
    const Eigen::VectorXd res = z - B * q;
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n + 3, n + 3);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < n; ++k) L(i, k) = kernel((centres[i] - centres[k]).norm());
      L(i, i) += lambda;
      L(i, n) = L(n, i) = 1;
      L(i, n + 1) = L(n + 1, i) = centres[i].x();
      L(i, n + 2) = L(n + 2, i) = centres[i].y();
    }
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 3);
    rhs.head(n) = res;
    const Eigen::VectorXd sol = L.fullPivLu().solve(rhs);
    w = sol.head(n);
    a = sol.tail<3>();
  }
  double operator()(const Point2& at) const {
    const Point2 p = at.cwiseMax(lo).cwiseMin(hi);
    double z = basis(p).dot(q) + a[0] + a[1] * p.x() + a[2] * p.y();
    for (std::size_t i = 0; i < centres.size(); ++i) z += w[i] * kernel((p - centres[i]).norm());
    return z;
  }
};

// The openings that no triangle may cover or bridge: ring (in order), upper and lower parts.
struct Opening {
  std::vector<int> ring, upper, lower;
};
const std::vector<Opening>& openings() {
  static const std::vector<Opening> o = {
      {{60, 61, 62, 63, 64, 65, 66, 67}, {61, 62, 63}, {65, 66, 67}},
      {{36, 37, 38, 39, 40, 41}, {37, 38}, {40, 41}},
      {{42, 43, 44, 45, 46, 47}, {43, 44}, {46, 47}},
  };
  return o;
}

bool segmentsCross(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  auto cross = [](const Point2& o, const Point2& p, const Point2& q) {
    return (p - o).x() * (q - o).y() - (p - o).y() * (q - o).x();
  };
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

double minAngleDeg(const Point2& a, const Point2& b, const Point2& c) {
  auto angle = [](const Point2& o, const Point2& p, const Point2& q) {
    const Point2 u = (p - o).normalized(), v = (q - o).normalized();
    return std::acos(std::clamp(u.dot(v), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}
}  // namespace

Points3 maskFromFace3D(const Points3& face68) {
  if (face68.size() != static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("the face needs 68 iBUG points, got " + std::to_string(face68.size()));
  const std::vector<MaskVertex> vertices = standardMaskVertices();
  Points2 face2(face68.size());
  for (std::size_t i = 0; i < face68.size(); ++i) face2[i] = face68[i].head<2>();
  const MaskTopology rules(vertices, {}, Points3(vertices.size(), Point3::Zero()));
  const Points2 xy = rules.derive2D(face2);
  // The nose (28..35) stands out of the face: a smooth surface through it would lift the
  // cheeks and forehead around it, so it is left out of the fit.
  Points3 smoothPart;
  for (int i = 0; i < ibug::kCount; ++i)
    if (i < 28 || i > 35) smoothPart.push_back(face68[static_cast<std::size_t>(i)]);
  const SmoothSurface surface(smoothPart, 1.0);
  Points3 out(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i)
    out[i] = i < face68.size() ? face68[i] : Point3(xy[i].x(), xy[i].y(), surface(xy[i]));
  return out;
}

MaskTopology buildStandardMask(const Points3& meanFace) {
  if (meanFace.size() != static_cast<std::size_t>(ibug::kCount))
    throw InvalidArgument("the mean face needs 68 iBUG points, got " +
                          std::to_string(meanFace.size()));
  std::vector<MaskVertex> vertices = standardMaskVertices();
  Points3 neutral = maskFromFace3D(meanFace);
  Points2 xy(neutral.size());
  for (std::size_t i = 0; i < neutral.size(); ++i) xy[i] = neutral[i].head<2>();

  // Topology from the face with its openings held open (4 mm mouth, 13 mm eyes), so that the
  // opening rings become edges of the Delaunay triangulation.
  Points2 open = xy;
  for (int i : {65, 66, 67}) open[i].y() -= 4.0;
  for (int i : {37, 38, 43, 44}) open[i].y() += 2.0;
  for (int i : {40, 41, 46, 47}) open[i].y() -= 2.0;
  cv::Rect2f box;
  {
    std::vector<cv::Point2f> cv2;
    for (const auto& p : open)
      cv2.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    box = cv::boundingRect(cv2);
  }
  cv::Subdiv2D subdiv(
      cv::Rect(static_cast<int>(std::floor(box.x)) - 10, static_cast<int>(std::floor(box.y)) - 10,
               static_cast<int>(box.width) + 21, static_cast<int>(box.height) + 21));
  for (const auto& p : open)
    subdiv.insert(cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())));
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  auto vertexAt = [&](float x, float y) {
    int best = -1;
    double bestD = 1e-3;
    for (std::size_t i = 0; i < open.size(); ++i) {
      const double d = std::hypot(open[i].x() - x, open[i].y() - y);
      if (d < bestD) {
        bestD = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  };
  std::vector<Triangle> tris;
  for (const auto& t : list) {
    Triangle tri{vertexAt(t[0], t[1]), vertexAt(t[2], t[3]), vertexAt(t[4], t[5])};
    if (tri[0] < 0 || tri[1] < 0 || tri[2] < 0) continue;  // touches Subdiv2D's outer frame
    const Point2 centroid = (open[tri[0]] + open[tri[1]] + open[tri[2]]) / 3.0;
    bool keep = true;
    for (const auto& o : openings()) {
      std::vector<cv::Point2f> poly;
      for (int k : o.ring)
        poly.emplace_back(static_cast<float>(open[k].x()), static_cast<float>(open[k].y()));
      if (cv::pointPolygonTest(
              poly, cv::Point2f(static_cast<float>(centroid.x()), static_cast<float>(centroid.y())),
              false) > 0)
        keep = false;
      const auto has = [&](const std::vector<int>& set) {
        for (int k : tri)
          if (std::find(set.begin(), set.end(), k) != set.end()) return true;
        return false;
      };
      if (has(o.upper) && has(o.lower)) keep = false;
      for (int e = 0; e < 3 && keep; ++e)
        for (std::size_t r = 0; r < o.ring.size() && keep; ++r)
          if (segmentsCross(open[tri[e]], open[tri[(e + 1) % 3]], open[o.ring[r]],
                            open[o.ring[(r + 1) % o.ring.size()]]))
            keep = false;
    }
    if (!keep) continue;
    // Counter-clockwise seen from the camera (+z): the normal points at the viewer.
    const Point2 u = open[tri[1]] - open[tri[0]], w = open[tri[2]] - open[tri[0]];
    if (u.x() * w.y() - u.y() * w.x() < 0) std::swap(tri[1], tri[2]);
    tris.push_back(tri);
  }
  // Thin triangles on the outer border are Delaunay's filling of the convex hull, not face:
  // peel them while no vertex loses its last triangle.
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::pair<int, int>, int> edgeUse;
    std::vector<int> vertexUse(open.size(), 0);
    for (const auto& t : tris)
      for (int e = 0; e < 3; ++e) {
        ++edgeUse[std::minmax(t[e], t[(e + 1) % 3])];
        ++vertexUse[t[e]];
      }
    for (std::size_t k = 0; k < tris.size(); ++k) {
      const auto& t = tris[k];
      bool border = false;
      for (int e = 0; e < 3; ++e) border |= edgeUse[std::minmax(t[e], t[(e + 1) % 3])] == 1;
      if (!border || minAngleDeg(xy[t[0]], xy[t[1]], xy[t[2]]) >= 12.0) continue;
      if (vertexUse[t[0]] < 2 || vertexUse[t[1]] < 2 || vertexUse[t[2]] < 2) continue;
      tris.erase(tris.begin() + static_cast<long>(k));
      changed = true;
      break;
    }
  }
  // The closed (neutral) face must keep every triangle's orientation.
  for (const auto& t : tris) {
    const Point2 u = xy[t[1]] - xy[t[0]], w = xy[t[2]] - xy[t[0]];
    if (u.x() * w.y() - u.y() * w.x() <= 0)
      throw InvalidArgument("mask triangle " + std::to_string(t[0]) + " " + std::to_string(t[1]) +
                            " " + std::to_string(t[2]) + " folds over on the mean face");
  }
  return MaskTopology(std::move(vertices), std::move(tris), std::move(neutral));
}

}  // namespace persona
