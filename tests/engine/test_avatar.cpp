// The avatar layer: the shipped default avatar and its binding, deformation (rest pose,
// one control moved, a wide-open jaw without lips crossing), rendering, and bad meshes and
// bindings.
#include <QtTest>
#include <fstream>

#include "persona/avatar/default_avatar.h"
#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"
#include "persona/synth/performance.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
const std::filesystem::path kDefaultMesh =
    std::filesystem::path(PERSONA_SOURCE_DIR) / "resources" / "avatars" / "default.ply";

void writeText(const std::filesystem::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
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
    expectError([&] { avatar::loadAvatar(tmp_ / "mesh.fbx"); }, "mesh.fbx", "OBJ, PLY, OFF or STL");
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

  void bindFromPickedPoints() {
    // Picks taken from the default avatar's own controls give back a binding whose controls
    // lie on those positions' nearest vertices.
    const Points3 c = avatar::controlPositions(ba_.avatar, ba_.binding);
    std::string j = "{\"format\": \"persona-avatar-points\", \"version\": 1, \"points\": {";
    bool first = true;
    for (int i : avatar::requiredPickedPoints()) {
      j += std::string(first ? "" : ", ") + "\"" + std::to_string(i) + "\": [" +
           std::to_string(c[i].x()) + ", " + std::to_string(c[i].y()) + ", " +
           std::to_string(c[i].z()) + "]";
      first = false;
    }
    j += "}}";
    writeText(tmp_ / "picks.json", j);
    const avatar::PickedPoints picks = avatar::readPickedPoints(tmp_ / "picks.json");
    const avatar::Binding b = avatar::bindFromPicks(ba_.avatar, picks, "default.ply");
    avatar::checkBinding(ba_.avatar, b, "bound.json");
    const Points3 bc = avatar::controlPositions(ba_.avatar, b);
    double mean = 0;
    for (std::size_t i = 0; i < bc.size(); ++i) mean += (bc[i] - c[i]).norm();
    mean /= static_cast<double>(bc.size());
    QVERIFY2(mean < 4.0, qPrintable(QString::number(mean)));
    QVERIFY((bc[30] - c[30]).norm() < 1.5);
    writeText(
        tmp_ / "few.json",
        "{\"format\": \"persona-avatar-points\", \"version\": 1, \"points\": {\"30\": [0, 0, 0]}}");
    expectError([&] { avatar::readPickedPoints(tmp_ / "few.json"); }, "few.json", "points.39");
  }
};

QTEST_APPLESS_MAIN(TestAvatar)
#include "test_avatar.moc"
