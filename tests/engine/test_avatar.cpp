// The avatar layer: the shipped default avatar and its binding, deformation (rest pose,
// one control moved, a wide-open jaw without lips crossing), rendering, and bad meshes and
// bindings.
#include <Eigen/Geometry>
#include <QtTest>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "persona/avatar/default_avatar.h"
#include "persona/avatar/preview.h"
#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/export/gltf.h"
#include "persona/geometry/surface.h"
#include "persona/mask/mask_topology.h"
#include "persona/synth/performance.h"
#include "support/test_support.h"

using namespace persona;
using persona::TriangleSurface;
using persona::test::expectError;

namespace {
const std::filesystem::path kDefaultMesh =
    std::filesystem::path(PERSONA_SOURCE_DIR) / "resources" / "avatars" / "default.ply";

void writeText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

// A small glTF with an external buffer: a pyramid of 5 vertices (metres) and 6 triangles,
// under a parent node that moves it by +1 m in x, its own node scaling it by 2.
struct TinyGltf {
  nlohmann::json j;
  std::vector<float> positions{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 0.5f, 1};
  std::vector<std::uint16_t> indices{0, 2, 1, 0, 3, 2, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  TinyGltf() {
    j = {{"asset", {{"version", "2.0"}}},
         {"buffers", {{{"uri", "tiny.bin"}, {"byteLength", 96}}}},
         {"bufferViews",
          {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 60}},
           {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 36}}}},
         {"accessors",
          {{{"bufferView", 0},
            {"componentType", 5126},
            {"count", 5},
            {"type", "VEC3"},
            {"min", {0, 0, 0}},
            {"max", {1, 1, 1}}},
           {{"bufferView", 1}, {"componentType", 5123}, {"count", 18}, {"type", "SCALAR"}}}},
         {"materials", {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}}}}}},
         {"meshes",
          {{{"name", "pyramid"},
            {"primitives",
             {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}}}}}},
         {"nodes",
          {{{"children", {1}}, {"translation", {1, 0, 0}}}, {{"mesh", 0}, {"scale", {2, 2, 2}}}}},
         {"scenes", {{{"nodes", {0}}}}}};
  }
  // Writes DIR/NAME.gltf and its buffer DIR/tiny.bin.
  std::filesystem::path write(const std::filesystem::path& dir, const std::string& name) const {
    std::string bin(96, '\0');
    std::memcpy(bin.data(), positions.data(), 60);
    std::memcpy(bin.data() + 60, indices.data(), 36);
    std::ofstream(dir / "tiny.bin", std::ios::binary) << bin;
    const auto file = dir / (name + ".gltf");
    std::ofstream(file, std::ios::binary) << j.dump();
    return file;
  }
};

// Whether p lies on a triangle of the avatar (inside it, within tol of its plane): a check
// independent of TriangleSurface.
bool onSurface(const avatar::Avatar& a, const Eigen::Vector3d& p, double tol) {
  for (Eigen::Index t = 0; t < a.triangles.rows(); ++t) {
    const Eigen::Vector3d A = a.vertices.row(a.triangles(t, 0)).transpose(),
                          B = a.vertices.row(a.triangles(t, 1)).transpose(),
                          C = a.vertices.row(a.triangles(t, 2)).transpose();
    const Eigen::Vector3d n = (B - A).cross(C - A);
    if (n.norm() < 1e-12) continue;
    if (std::abs((p - A).dot(n.normalized())) > tol) continue;
    const double area = n.norm();
    const double u = (C - B).cross(p - B).dot(n) / (area * area),
                 v = (A - C).cross(p - C).dot(n) / (area * area);
    const double eps = tol / std::max((B - A).norm(), (C - A).norm());
    if (u >= -eps && v >= -eps && 1.0 - u - v >= -eps) return true;
  }
  return false;
}

std::string picksJson(const std::vector<int>& ibug, const Points3& at) {
  std::string j = "{\"format\": \"persona-avatar-points\", \"version\": 1, \"points\": {";
  bool first = true;
  char buf[128];
  for (int i : ibug) {
    std::snprintf(buf, sizeof buf, "\"%d\": [%.17g, %.17g, %.17g]", i, at[i].x(), at[i].y(),
                  at[i].z());
    j += std::string(first ? "" : ", ") + buf;
    first = false;
  }
  return j + "}}";
}

// The mask's K0-frame position of every avatar vertex, for region tests.
Eigen::Vector3d inMask(const avatar::Binding& b, const Eigen::Vector3d& p) {
  return b.avatarFromMask.inverse().apply(p);
}
}  // namespace

class TestAvatar : public QObject {
  Q_OBJECT
  avatar::BoundAvatar ba_;
  std::unique_ptr<avatar::Deformer> deformer_;
  std::filesystem::path tmp_;

 private slots:
  void initTestCase() {
    ba_ = avatar::loadBoundAvatar(kDefaultMesh);
    deformer_ = std::make_unique<avatar::Deformer>(ba_.avatar, ba_.binding);
    tmp_ = std::filesystem::path(PERSONA_BINARY_DIR) / "tests" / "avatar_tmp";
    std::filesystem::create_directories(tmp_);
  }

  void defaultAvatarIsClosedAndBound() {
    QVERIFY(ba_.avatar.vertexCount() > 10000);
    QCOMPARE(ba_.avatar.colours.rows(), ba_.avatar.vertices.rows());
    QCOMPARE(static_cast<int>(ba_.binding.controls.size()), MaskTopology::standard().vertexCount());
    // The committed files are what avatar-make writes today.
    auto [a, b] = avatar::makeParametricAvatar({}, "default.ply");
    QCOMPARE(a.vertexCount(), ba_.avatar.vertexCount());
    QCOMPARE(a.triangles.rows(), ba_.avatar.triangles.rows());
    QVERIFY((a.vertices - ba_.avatar.vertices).cwiseAbs().maxCoeff() < 1e-4);
  }

  void neutralMaskGivesRestMesh() {
    const avatar::Vertices v = deformer_->deform(MaskTopology::standard().neutral());
    const double shift = (v - ba_.avatar.vertices).rowwise().norm().maxCoeff();
    QVERIFY2(shift < 1e-6 * ba_.avatar.size(), qPrintable(QString::number(shift)));
  }

  void mouthCornerMovesNeighboursSmoothlyAndNotTheBack() {
    Points3 mask = MaskTopology::standard().neutral();
    // The left mouth corner (its outer and inner lip points), outwards and up.
    mask[54] += Eigen::Vector3d(4.0, 2.0, 0.0);
    mask[64] += Eigen::Vector3d(4.0, 2.0, 0.0);
    const avatar::Vertices v = deformer_->deform(mask);
    const avatar::Vertices d = v - ba_.avatar.vertices;
    const Points3 c = avatar::controlPositions(ba_.avatar, ba_.binding);
    const double moved = (ba_.binding.avatarFromMask.scale * Eigen::Vector2d(4, 2)).norm();
    int near = 0, back = 0;
    for (int i = 0; i < ba_.avatar.vertexCount(); ++i) {
      const Eigen::Vector3d p = ba_.avatar.vertices.row(i).transpose();
      const double r = (p - c[54]).norm();
      if (r < 2.5) {
        ++near;
        QVERIFY2(d.row(i).norm() > 0.6 * moved && d.row(i).norm() < 1.4 * moved,
                 qPrintable(QString("vertex %1 moved %2").arg(i).arg(d.row(i).norm())));
      }
      // The back of the head: behind the ears' depth, far from every control.
      if (inMask(ba_.binding, p).z() < -120.0) {
        ++back;
        QCOMPARE(d.row(i).norm(), 0.0);
      }
    }
    QVERIFY(near >= 3);
    QVERIFY(back > 1000);
    // Smooth: along every edge near the corner the displacement changes by a bounded
    // fraction of the edge length, and it falls off with the distance to the corner.
    double worst = 0.0;
    for (Eigen::Index t = 0; t < ba_.avatar.triangles.rows(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = ba_.avatar.triangles(t, k), b = ba_.avatar.triangles(t, (k + 1) % 3);
        const Eigen::Vector3d pa = ba_.avatar.vertices.row(a).transpose();
        if ((pa - c[54]).norm() > 30.0) continue;
        const double len = (ba_.avatar.vertices.row(a) - ba_.avatar.vertices.row(b)).norm();
        worst = std::max(worst, (d.row(a) - d.row(b)).norm() / len);
      }
    qInfo("largest displacement gradient near the corner: %.3f", worst);
    QVERIFY2(worst < 1.5, qPrintable(QString("displacement gradient %1").arg(worst)));
    double ring10 = 0, ring25 = 0;
    int n10 = 0, n25 = 0;
    for (int i = 0; i < ba_.avatar.vertexCount(); ++i) {
      const double r = (ba_.avatar.vertices.row(i).transpose() - c[54]).norm();
      if (r > 9 && r < 11) ring10 += d.row(i).norm(), ++n10;
      if (r > 24 && r < 26) ring25 += d.row(i).norm(), ++n25;
    }
    QVERIFY(n10 > 0 && n25 > 0);
    QVERIFY(ring10 / n10 < 0.9 * moved);
    QVERIFY(ring25 / n25 < ring10 / n10);
  }

  void wideOpenJawKeepsLipsApart() {
    // A generated subject's own mask at the apex of AU26 + AU27 (jaw drop, mouth stretch).
    PerformanceScript script;
    PerformanceEvent e;
    e.actionUnits = {{"AU26", 1.0}, {"AU27", 1.2}};
    e.onset = 1.0;
    e.apex = 1.2;
    e.offset = 1.6;
    e.end = 1.8;
    script.events.push_back(e);
    PerformanceOptions po;
    po.subject = 2;
    const SyntheticPerformer performer(script, po);
    const PerformanceFrame f = performer.frame(35);  // t = 1.4 s, at the apex
    const double jaw =
        (f.mask[57] - f.mask[51]).norm() -
        (MaskTopology::standard().neutral()[57] - MaskTopology::standard().neutral()[51]).norm();
    QVERIFY2(jaw > 10.0, qPrintable(QString("the mouth opens by %1 mm").arg(jaw)));
    const avatar::Vertices v = deformer_->deform(f.mask);
    // Mouth region: skin triangles (not the rigid cavity) between nose base and chin, within
    // 12 mm of the mouth corners' span.
    const Points3 k = MaskTopology::standard().neutral();
    const double x0 = k[48].x() - 12, x1 = k[54].x() + 12, y0 = k[8].y(), y1 = k[33].y();
    const int rigidFirst = ba_.binding.rigid.front()[0];
    std::vector<int> mouth;
    for (Eigen::Index t = 0; t < ba_.avatar.triangles.rows(); ++t) {
      bool in = true;
      for (int c = 0; c < 3; ++c) {
        const int i = ba_.avatar.triangles(t, c);
        const Eigen::Vector3d p = inMask(ba_.binding, ba_.avatar.vertices.row(i).transpose());
        in &= i < rigidFirst && p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1 && p.z() > -40;
      }
      if (in) mouth.push_back(static_cast<int>(t));
    }
    QVERIFY(mouth.size() > 500);
    QCOMPARE(avatar::countTriangleIntersections(v, ba_.avatar.triangles, mouth), 0);
  }

  void intersectionCounterFindsCrossings() {
    avatar::Vertices v(9, 3);
    v << 0, 0, 0, 2, 0, 0, 0, 2, 0,              // in the z = 0 plane
        0.5, 0.5, -1, 0.5, 0.5, 1, 1.5, 1.5, 1,  // pierces the first
        5, 5, 5, 6, 5, 5, 5, 6, 5;               // far away
    avatar::Triangles f(4, 3);
    f << 0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 3, 4;  // the last shares vertex 0 with the first
    QCOMPARE(avatar::countTriangleIntersections(v, f, {0, 1}), 1);
    QCOMPARE(avatar::countTriangleIntersections(v, f, {0, 2}), 0);
    QCOMPARE(avatar::countTriangleIntersections(v, f, {0, 3}), 0);
    QCOMPARE(avatar::countTriangleIntersections(v, f, {0, 1, 2, 3}), 1);
  }

  void rendersTheFace() {
    const int size = 256;
    avatar::AvatarRenderer r(ba_.avatar, avatar::faceCamera(ba_.avatar, ba_.binding, size, size),
                             size, size);
    RgbImage img;
    r.render(ba_.avatar.vertices, img);
    QCOMPARE(img.width, size);
    // The face covers the middle and is skin coloured (red above blue), the corners are
    // background.
    int skin = 0;
    for (int y = size / 4; y < 3 * size / 4; ++y)
      for (int x = size / 4; x < 3 * size / 4; ++x)
        skin += img.pixel(x, y)[0] > img.pixel(x, y)[2] + 20;
    QVERIFY2(skin > size * size / 8, qPrintable(QString::number(skin)));
    QVERIFY(img.pixel(0, 0)[2] > img.pixel(0, 0)[0]);
  }

  void badMeshes() {
    writeText(tmp_ / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    expectError([&] { avatar::loadAvatar(tmp_ / "quad.obj"); }, "quad.obj", "not a triangle mesh");
    writeText(tmp_ / "fin.obj",
              "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
    expectError([&] { avatar::loadAvatar(tmp_ / "fin.obj"); }, "fin.obj", "not a manifold");
    writeText(tmp_ / "junk.ply", "ply\nformat nonsense\n");
    expectError([&] { avatar::loadAvatar(tmp_ / "junk.ply"); }, "junk.ply", "cannot read");
    expectError([&] { avatar::loadAvatar(tmp_ / "absent.obj"); }, "absent.obj");
    expectError([&] { avatar::loadAvatar(tmp_ / "mesh.fbx"); }, "mesh.fbx",
                "OBJ, PLY, OFF, STL, glTF or GLB");
  }

  void badBindings() {
    std::string text = avatar::serializeBinding(ba_.binding);
    // A control naming a vertex the mesh does not have.
    avatar::Binding b = ba_.binding;
    b.controls[54].vertex = ba_.avatar.vertexCount() + 5;
    const std::string bad = avatar::serializeBinding(b);
    expectError([&] { avatar::parseBinding(bad, "b.json"); }, "b.json", "controls[54].vertex");
    // Made for another mesh.
    b = ba_.binding;
    b.meshVertexCount = 12;
    b.controls[54].vertex = -1;
    expectError([&] { avatar::checkBinding(ba_.avatar, b, "b.json"); }, "b.json",
                "mesh.vertex_count");
    // Too few controls, not a binding.
    b = ba_.binding;
    b.controls.pop_back();
    const std::string few = avatar::serializeBinding(b);
    expectError([&] { avatar::parseBinding(few, "b.json"); }, "b.json", "expected 95 controls");
    expectError([&] { avatar::parseBinding("{\"format\": \"x\"}", "b.json"); }, "b.json",
                "not a avatar binding file");
    // Bound where the mesh is not manifold: a fin on the vertex the mouth corner is bound to.
    avatar::Avatar fin;
    fin.name = "fin.obj";
    fin.vertices.resize(5, 3);
    fin.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
    fin.triangles.resize(3, 3);
    fin.triangles << 0, 1, 2, 1, 0, 3, 0, 1, 4;
    avatar::Binding fb;
    fb.meshVertexCount = 5;
    fb.controls.assign(95, {});
    for (auto& c : fb.controls) c.vertex = 2;
    fb.controls[54].vertex = 0;
    expectError([&] { avatar::checkBinding(fin, fb, "fin.binding.json"); },
                "not manifold at vertex 0", "controls[54]");
    QVERIFY(!text.empty());
  }

  // The preview's user pane names the user's classes on every tracked frame, keyframe or not.
  void userPaneLinesOnEveryFrame() {
    DriveResult kf;
    kf.components = {"mouth", "eyes"};
    DrivenFrame f;
    f.tracked = true;
    f.components.resize(2);
    f.components[0].label = "AU26";
    f.components[0].score = 0.834;
    kf.frames.push_back(f);  // no keyframe: the Persona had no AU26 mask
    f.index = 1;
    f.components[0].maskIndex = 2;
    f.components[0].matchedClass = "AU26";
    kf.frames.push_back(f);  // a keyframe of the mouth
    DrivenFrame lost;
    lost.index = 2;
    kf.frames.push_back(lost);
    QCOMPARE(avatar::userComponentLine(kf, 0, 0), std::string("mouth: AU26 0.83 (no mask)"));
    QCOMPARE(avatar::userComponentLine(kf, 0, 1), std::string("eyes: unknown"));
    QCOMPARE(avatar::userComponentLine(kf, 1, 0), std::string("mouth: AU26 0.83"));
    QCOMPARE(avatar::userComponentLine(kf, 2, 1), std::string("eyes: not tracked"));
  }

  // glTF: the first mesh's primitives, the node's world transform, metres to mm, the
  // material's colour; the same scene written by the export layer's writer reads back.
  void gltfMeshes() {
    const auto dir = tmp_ / "gltf";
    std::filesystem::create_directories(dir);
    const TinyGltf g;
    const avatar::Avatar a = avatar::loadAvatar(g.write(dir, "tiny"));
    QCOMPARE(a.vertexCount(), 5);
    QCOMPARE(a.triangles.rows(), Eigen::Index{6});
    QVERIFY((a.vertices.row(4) - Eigen::RowVector3d(2000, 1000, 2000)).norm() < 1e-9);
    QVERIFY((a.vertices.row(1) - Eigen::RowVector3d(3000, 0, 0)).norm() < 1e-9);
    QCOMPARE(a.triangles(0, 1), 2);
    QCOMPARE(a.colours.rows(), Eigen::Index{5});
    QVERIFY(std::abs(a.colours(0, 0) - 0.7354f) < 1e-3f);  // sRGB of linear 0.5
    QVERIFY(std::abs(a.colours(0, 1) - 0.5371f) < 1e-3f);
    // A mirroring transform keeps the triangles counter-clockwise.
    TinyGltf mirrored;
    mirrored.j["nodes"][1]["scale"] = {-2, 2, 2};
    const avatar::Avatar m = avatar::loadAvatar(mirrored.write(dir, "mirrored"));
    QCOMPARE(m.triangles(0, 1), 1);
    QCOMPARE(m.triangles(0, 2), 2);

    // The exporters' writer (metres) → the same positions in mm, as .gltf and .glb.
    GltfScene scene;
    scene.name = "tetra";
    scene.positions = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1234567}};
    scene.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    for (const std::string ext : {".gltf", ".glb"}) {
      writeGltf(dir / ("tetra" + ext), scene);
      const avatar::Avatar t = avatar::loadAvatar(dir / ("tetra" + ext));
      QCOMPARE(t.vertexCount(), 4);
      for (int v = 0; v < 4; ++v)
        QVERIFY((t.vertices.row(v).transpose() - 1000.0 * scene.positions[v]).norm() < 1e-4);
    }
  }

  void badGltf() {
    const auto dir = tmp_ / "gltf_bad";
    std::filesystem::create_directories(dir / "inner");
    auto check = [&](const std::string& name, const std::function<void(TinyGltf&)>& edit,
                     const QString& what) {
      TinyGltf g;
      edit(g);
      const auto file = g.write(dir / "inner", name);
      expectError([&] { avatar::loadAvatar(file); }, QString::fromStdString(name + ".gltf"), what);
    };
    check(
        "nomesh", [](TinyGltf& g) { g.j.erase("meshes"), g.j["nodes"][1].erase("mesh"); },
        "no mesh");
    check(
        "lines", [](TinyGltf& g) { g.j["meshes"][0]["primitives"][0]["mode"] = 1; },
        "not TRIANGLES");
    check(
        "noposition",
        [](TinyGltf& g) {
          g.j["meshes"][0]["primitives"][0]["attributes"] = {{"TEXCOORD_0", 0}};
        },
        "no POSITION");
    check(
        "index", [](TinyGltf& g) { g.indices[7] = 9; }, "names vertex 9");
    check(
        "count", [](TinyGltf& g) { g.j["accessors"][0]["count"] = 500; }, "run past the end");
    check(
        "view", [](TinyGltf& g) { g.j["accessors"][1]["bufferView"] = 7; }, "bufferView");
    check(
        "missing", [](TinyGltf& g) { g.j["buffers"][0]["uri"] = "absent.bin"; }, "missing");
    // A buffer outside the file's folder is refused even where it exists.
    std::filesystem::copy_file(TinyGltf().write(dir / "inner", "copy").parent_path() / "tiny.bin",
                               dir / "outside.bin",
                               std::filesystem::copy_options::overwrite_existing);
    check(
        "escape", [](TinyGltf& g) { g.j["buffers"][0]["uri"] = "../outside.bin"; },
        "leads out of the glTF file's folder");
    // An absolute URI is taken inside the folder too (tinygltf makes it ./…): not read.
    check(
        "absolute", [&](TinyGltf& g) { g.j["buffers"][0]["uri"] = (dir / "outside.bin").string(); },
        "missing");
    writeText(dir / "junk.glb", "glTF\x02\0\0\0junk junk junk junk");
    expectError([&] { avatar::loadAvatar(dir / "junk.glb"); }, "junk.glb", "not a glTF 2.0 file");
    writeText(dir / "junk.gltf", "{\"asset\": ");
    expectError([&] { avatar::loadAvatar(dir / "junk.gltf"); }, "junk.gltf", "not a glTF 2.0 file");
    // From memory (the fuzz target's entry point) no external file is read.
    expectError([&] { avatar::parseGltfAvatar(TinyGltf().j.dump(), "mem.gltf"); }, "mem.gltf",
                "not read from memory");
  }

  void closestPointOnTriangle() {
    const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
    // Inside, beyond an edge, beyond a corner, and a degenerate triangle.
    QVERIFY((persona::closestPointOnTriangle({0.5, 0.5, 3}, a, b, c) - Eigen::Vector3d(0.5, 0.5, 0))
                .norm() < 1e-12);
    QVERIFY(
        (persona::closestPointOnTriangle({1, -1, 1}, a, b, c) - Eigen::Vector3d(1, 0, 0)).norm() <
        1e-12);
    QVERIFY(
        (persona::closestPointOnTriangle({3, 3, 0}, a, b, c) - Eigen::Vector3d(1, 1, 0)).norm() <
        1e-12);
    QVERIFY((persona::closestPointOnTriangle({-1, -1, 0}, a, b, c) - a).norm() < 1e-12);
    QVERIFY(
        (persona::closestPointOnTriangle({1, 1, 0}, a, b, b) - Eigen::Vector3d(1, 0, 0)).norm() <
        1e-12);
    // A line through a two-triangle square meets it where expected, either way along it.
    TriangleSurface::Vertices sv(4, 3);
    sv << 0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0;
    TriangleSurface::Triangles st(2, 3);
    st << 0, 1, 2, 0, 2, 3;
    const TriangleSurface square(sv, st);
    const auto up = square.alongLine({1.5, 0.5, -3}, {0, 0, 1});
    QVERIFY(up.triangle == 0 && (up.point - Eigen::Vector3d(1.5, 0.5, 0)).norm() < 1e-12);
    QVERIFY(std::abs(up.distance - 3) < 1e-12);
    const auto down = square.alongLine({0.5, 1.5, 2}, {0, 0, 1});
    QVERIFY(down.triangle == 1 && std::abs(down.distance - 2) < 1e-12);
    QCOMPARE(square.alongLine({3, 3, 1}, {0, 0, 1}).triangle, -1);
    const auto near = square.closest({3, 1, 1});
    QVERIFY((near.point - Eigen::Vector3d(2, 1, 0)).norm() < 1e-12);
    // Against sampling the triangle densely.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-3, 3);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      const double d = (persona::closestPointOnTriangle(p, a, b, c) - p).norm();
      double sampled = 1e9;
      for (int i = 0; i <= 100; ++i)
        for (int j = 0; i + j <= 100; ++j)
          sampled = std::min(sampled, (a + (b - a) * i / 100.0 + (c - a) * j / 100.0 - p).norm());
      QVERIFY(d <= sampled + 1e-12);
      QVERIFY(sampled - d < 0.03);
    }
  }

  void bindFromPickedPoints() {
    // Picks taken from the default avatar's own controls (its binding) give back controls
    // near its binding's. The default face is not K0 (its own control mask at rest, which
    // differs from K0 by ~1 mm, its forehead row 0.9 mm higher over the brows): with the ten
    // required picks the fit follows it to 0.63 mm on average (2.1 mm at worst, the forehead
    // row), with all 68 iBUG points every iBUG control is exact and all but the forehead row
    // (69–75) come within 0.5 mm, that row within 1 mm.
    const Points3 c = avatar::controlPositions(ba_.avatar, ba_.binding);
    std::vector<int> all68(68);
    std::iota(all68.begin(), all68.end(), 0);
    for (const auto& picked : {avatar::requiredPickedPoints(), all68}) {
      writeText(tmp_ / "picks.json", picksJson(picked, c));
      const avatar::PickedPoints picks = avatar::readPickedPoints(tmp_ / "picks.json");
      const avatar::BindFit fit = avatar::bindFromPicks(ba_.avatar, picks, "default.ply");
      const avatar::Binding& b = fit.binding;
      avatar::checkBinding(ba_.avatar, b, "bound.json");
      const Points3 bc = avatar::controlPositions(ba_.avatar, b);
      double worst = 0, mean = 0, worstOutsideForehead = 0;
      int at = -1;
      for (std::size_t i = 0; i < bc.size(); ++i) {
        const double d = (bc[i] - c[i]).norm();
        mean += d / static_cast<double>(bc.size());
        if (d > worst) worst = d, at = static_cast<int>(i);
        if (i < 69 || i > 75) worstOutsideForehead = std::max(worstOutsideForehead, d);
      }
      qInfo(
          "re-bound default avatar from %zu picks: controls from the default binding's mean "
          "%.3f mm, max %.3f mm (control %d), outside the forehead row max %.3f mm; "
          "similarity rms %.3f mm; %d of %zu moved along the depth axis",
          picked.size(), mean, worst, at, worstOutsideForehead, fit.similarityRms, fit.alongDepth,
          95 - picked.size());
      QVERIFY(fit.warpMax < 1e-9);
      for (int i : picked) QCOMPARE(bc[i], c[i]);
      if (picked.size() == 10) {
        QVERIFY2(mean < 0.7 && worst < 2.5, qPrintable(QString::number(worst)));
      } else {
        QVERIFY2(worst < 1.0, qPrintable(QString::number(worst)));
        QVERIFY2(worstOutsideForehead < 0.5, qPrintable(QString::number(worstOutsideForehead)));
      }
    }
    writeText(
        tmp_ / "few.json",
        "{\"format\": \"persona-avatar-points\", \"version\": 1, \"points\": {\"30\": [0, 0, 0]}}");
    expectError([&] { avatar::readPickedPoints(tmp_ / "few.json"); }, "few.json", "points.39");
    // Picks at one place fix nothing.
    writeText(tmp_ / "same.json", picksJson(avatar::requiredPickedPoints(), Points3(95, c[30])));
    expectError(
        [&] {
          avatar::bindFromPicks(ba_.avatar, avatar::readPickedPoints(tmp_ / "same.json"), "x");
        },
        "same.json", "picked points");
  }

  // Another face: the default avatar scaled by 1.3 and 10 % wider. The picked points are
  // met exactly, every other control lies on the surface.
  void bindFollowsAnotherFace() {
    avatar::Avatar wide = ba_.avatar;
    const Eigen::Vector3d stretch(1.3 * 1.1, 1.3, 1.3);
    for (Eigen::Index v = 0; v < wide.vertices.rows(); ++v)
      wide.vertices.row(v) = wide.vertices.row(v).cwiseProduct(stretch.transpose());
    Points3 c = avatar::controlPositions(ba_.avatar, ba_.binding);
    for (auto& p : c) p = p.cwiseProduct(stretch);
    writeText(tmp_ / "wide.json", picksJson(avatar::requiredPickedPoints(), c));
    const avatar::BindFit fit =
        avatar::bindFromPicks(wide, avatar::readPickedPoints(tmp_ / "wide.json"), "wide.ply");
    avatar::checkBinding(wide, fit.binding, "wide.binding.json");
    const Points3 bc = avatar::controlPositions(wide, fit.binding);
    const double tol = 1e-6 * wide.size();
    std::vector<char> picked(95, 0);
    for (int i : avatar::requiredPickedPoints()) {
      picked[i] = 1;
      QCOMPARE(bc[i], c[i]);
    }
    QVERIFY(fit.similarityMax > 1.0);  // a similarity alone cannot follow the stretch
    QVERIFY(fit.warpMax < 1e-9 * wide.size());
    for (int i = 0; i < 95; ++i)
      if (!picked[i]) QVERIFY2(onSurface(wide, bc[i], tol), qPrintable(QString::number(i)));
    qInfo(
        "wide face: similarity rms %.3f max %.3f mm (point %d), projection mean %.3f max %.3f "
        "mm (control %d)",
        fit.similarityRms, fit.similarityMax, fit.similarityMaxPoint, fit.projectionMean,
        fit.projectionMax, fit.projectionMaxControl);
  }
};

QTEST_APPLESS_MAIN(TestAvatar)
#include "test_avatar.moc"
