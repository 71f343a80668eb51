// Preprocessing: depth map and hole filling, contour, control mask rules, the per-scan
// pipeline and the result files.
#include <Eigen/Geometry>
#include <QtTest>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "../common/analytic_face.h"
#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/preprocessor.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/contour.h"
#include "persona/scan/depth_map.h"

using namespace persona;

namespace {
// A regular grid: x = col·step, y = −row·step, z from f; holes where hole(row, col).
template <typename Z, typename H>
BntGrid makeGrid(int rows, int cols, double step, Z f, H hole) {
  BntGrid g;
  g.rows = rows;
  g.cols = cols;
  for (auto* p : {&g.x, &g.y, &g.z, &g.u, &g.v}) p->assign(g.size(), 0.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = g.index(r, c);
      g.u[i] = c / double(cols);
      g.v[i] = r / double(rows);
      if (hole(r, c)) {
        g.x[i] = g.y[i] = g.z[i] = g.zmin;
      } else {
        g.x[i] = c * step;
        g.y[i] = -r * step;
        g.z[i] = f(c * step, -r * step);
      }
    }
  return g;
}
ScanInputs inputsOf(const analytic::Face& f, const char* stem) {
  ScanInputs in;
  in.id = ScanId::parse(stem);
  in.grid = f.grid;
  in.lm2 = f.lm2;
  in.lm3 = f.lm3;
  in.pts = f.ibugPx;
  in.imageWidth = f.width;
  in.imageHeight = f.height;
  return in;
}
Points2 box(double x0, double y0, double x1, double y1) {
  return {Point2(x0, y0), Point2(x1, y0), Point2(x1, y1), Point2(x0, y1)};
}
}  // namespace

namespace {
// Measured cells (on the analytic surface) of makeFace's grid within 3 mm of height y and
// between xFrom and xTo mm, where the face itself has holes.
void measureCells(ScanInputs& in, double y, double xFrom, double xTo) {
  for (int r = 0; r < in.grid.rows; ++r)
    for (int c = 0; c < in.grid.cols; ++c) {
      const double gx = -95.0 + c * 0.8, gy = 115.0 - r * 0.8;
      if (std::abs(gy - y) > 3.0 || gx < xFrom - 1e-9 || gx > xTo + 1e-9) continue;
      const std::size_t i = in.grid.index(r, c);
      in.grid.x[i] = gx;
      in.grid.y[i] = gy;
      in.grid.z[i] = analytic::surfaceZ(gx, gy);
    }
}
}  // namespace

class TestPrep : public QObject {
  Q_OBJECT
 private slots:
  // Thesis Figure 4.8: a 4x4 map (y = 4 is the top row) with holes at (2, 3) and (2, 2).
  void holeFillingFigure48() {
    const double z[4][4] = {{10, 12, 11, 12}, {10, 0, 12, 14}, {10, 0, 11, 14}, {11, 10, 12, 13}};
    BntGrid g = makeGrid(
        4, 4, 1.0, [](double, double) { return 0.0; },
        [](int r, int c) { return c == 1 && (r == 1 || r == 2); });
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        if (!g.isHole(g.index(r, c))) g.z[g.index(r, c)] = z[r][c];
    DepthMap map(g);
    const HoleFillReport rep = map.fillHoles(box(-0.5, 0.5, 3.5, -3.5));
    QCOMPARE(rep.holesInRegion, 2);
    QCOMPARE(rep.filled, 2);
    QCOMPARE(rep.left, 0);
    QCOMPARE(rep.waves, 1);  // both holes touch measured cells
    // (2, 3): mean of its 7 measured neighbours = 76/7 (the thesis shows it rounded, 11).
    QVERIFY(std::abs(map.grid().z[map.grid().index(1, 1)] - 76.0 / 7.0) < 1e-12);
    // (2, 2): the thesis's 10.9 (its 8 neighbours with (2, 3) filled give the same mean).
    QVERIFY(std::abs(map.grid().z[map.grid().index(2, 1)] - 76.0 / 7.0) < 1e-12);
    QCOMPARE(std::round(map.grid().z[map.grid().index(2, 1)] * 10) / 10, 10.9);
    QVERIFY(map.isFilled(map.grid().index(1, 1)));
    QVERIFY(!map.isFilled(map.grid().index(0, 0)));
    QCOMPARE(map.grid().z[map.grid().index(0, 0)], 10.0);  // measured cells untouched
    // The filled cell sits on the raster.
    QVERIFY(std::abs(map.grid().x[map.grid().index(1, 1)] - 1.0) < 1e-12);
    QVERIFY(std::abs(map.grid().y[map.grid().index(1, 1)] + 1.0) < 1e-12);
  }

  // A block of holes inside the polygon and one outside it: the first is filled completely
  // over several waves, the second left alone; filled values stay within the known range.
  void holeFillingRegion() {
    auto hole = [](int r, int c) {
      return (r >= 20 && r < 32 && c >= 15 && c < 30) || (r >= 50 && r < 55 && c >= 50 && c < 55);
    };
    auto plane = [](double x, double y) { return 0.3 * x - 0.2 * y; };
    DepthMap map(makeGrid(60, 60, 1.0, plane, hole));
    const HoleFillReport rep = map.fillHoles(box(5, -5, 40, -40));  // scan frame, y up
    QCOMPARE(rep.holesInRegion, 12 * 15);
    QCOMPARE(rep.filled, 12 * 15);
    QCOMPARE(rep.left, 0);
    QVERIFY(rep.waves >= 6);  // the block is 12 cells high: fronts from both sides meet
    const BntGrid& g = map.grid();
    for (int r = 0; r < 60; ++r)
      for (int c = 0; c < 60; ++c) {
        const std::size_t i = g.index(r, c);
        if (r >= 50 && c >= 50 && r < 55 && c < 55) {
          QVERIFY(g.isHole(i));
          QVERIFY(!map.isFilled(i));
        } else if (hole(r, c)) {
          QVERIFY(map.isFilled(i));
          QVERIFY(g.z[i] >= plane(14, -19) - 1e-9 && g.z[i] <= plane(30, -32) + 1e-9);
          QVERIFY(std::abs(g.x[i] - c) < 1e-9 && std::abs(g.y[i] + r) < 1e-9);
        }
      }
    // Depth look-up on the filled grid: bilinear, exact for the plane on measured cells.
    QVERIFY(std::abs(*map.depthAt(Point2(3.25, -7.5)) - plane(3.25, -7.5)) < 1e-9);
    QVERIFY(map.depthAt(Point2(49.5, -49.5)).has_value());   // corners partly measured
    QVERIFY(!map.depthAt(Point2(52.5, -52.5)).has_value());  // all four corners holes
    QVERIFY(!map.depthAt(Point2(-3, 0)).has_value());        // off the grid
  }

  // A polygon inside a hole region that touches no measured cell leaves holes, reported.
  void holeFillingReportsUnreachable() {
    auto hole = [](int r, int c) { return r >= 10 && r < 40 && c >= 10 && c < 40; };
    DepthMap map(makeGrid(
        50, 50, 1.0, [](double, double) { return 1.0; }, hole));
    const HoleFillReport rep = map.fillHoles(box(20, -20, 30, -30));
    QVERIFY(rep.holesInRegion > 90);
    QCOMPARE(rep.filled, 0);
    QCOMPARE(rep.left, rep.holesInRegion);
  }

  void depthMapOnIrregularPoint() {
    // The kd-tree look-up works for a rotated, offset raster too.
    const double a = 0.3;
    BntGrid g = makeGrid(
        30, 30, 1.0, [](double, double) { return 0.0; }, [](int, int) { return false; });
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double x = g.x[i], y = g.y[i];
      g.x[i] = 10 + std::cos(a) * x - std::sin(a) * y;
      g.y[i] = 5 + std::sin(a) * x + std::cos(a) * y;
      g.z[i] = 2 * x + y;  // linear in (col, -row)
    }
    DepthMap map(g);
    const Point2 colRow(12.25, 7.5);
    const Point2 xy = map.scanFromGrid(colRow);
    QVERIFY((map.gridFromScan(xy) - colRow).norm() < 1e-9);
    QVERIFY(std::abs(*map.depthAt(xy) - (2 * 12.25 - 7.5)) < 1e-9);
    QVERIFY(std::abs(map.cellSize() - 1.0) < 1e-9);
  }

  // Contour on the analytic dome: every point lies on the band boundary, rays in order.
  void contourOnAnalyticSurface() {
    analytic::Options o;
    o.holes = false;
    const analytic::Face f = analytic::makeFace(o);
    DepthMap map(f.grid);
    const Point3 nose(0, 5, analytic::surfaceZ(0, 5));
    const double zBrow = analytic::surfaceZ(58, 44);
    const FaceContour c = estimateContour(map, nose, zBrow);
    QVERIFY2(c.ok, c.failure.c_str());
    QCOMPARE(static_cast<int>(c.points.size()), 16);
    const double zLow = zBrow - 10.0;
    for (int k = 0; k < 16; ++k) {
      const Point3& p = c.points[k];
      // On the boundary z = zLow (the dome falls about 1 mm per mm there: 1.5 mm ≈ 2 cells).
      QVERIFY2(std::abs(analytic::surfaceZ(p.x(), p.y()) - zLow) < 1.5,
               qPrintable(QString("point %1 at z %2, band edge %3").arg(k).arg(p.z()).arg(zLow)));
      QVERIFY(std::abs(p.z() - analytic::surfaceZ(p.x(), p.y())) < 0.5);
      double angle = std::atan2(p.y() - c.centroid.y(), p.x() - c.centroid.x());
      if (angle < -1e-9) angle += 2 * std::numbers::pi;
      const double expected = k * std::numbers::pi / 8;
      double d = std::abs(angle - expected);
      d = std::min(d, 2 * std::numbers::pi - d);
      QVERIFY2(d < 0.02, qPrintable(QString("ray %1 at angle %2").arg(k).arg(angle)));
    }
    // The centroid of an up-down symmetric band is near the middle.
    QVERIFY(std::abs(c.centroid.x()) < 1.0);
  }

  // Inner holes (an open mouth) and a separate blob inside the band do not change it.
  void contourIgnoresInnerHolesAndBlobs() {
    analytic::Options o;
    o.holes = false;
    analytic::Face f = analytic::makeFace(o);
    const Point3 nose(0, 5, analytic::surfaceZ(0, 5));
    const double zBrow = analytic::surfaceZ(58, 44);
    const FaceContour ref = estimateContour(DepthMap(f.grid), nose, zBrow);
    BntGrid& g = f.grid;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g.isHole(i)) continue;
      const double x = g.x[i], y = g.y[i];
      if (std::abs(x) < 20 && std::abs(y + 40) < 6) g.x[i] = g.y[i] = g.z[i] = g.zmin;  // mouth
    }
    for (int r = 2; r < 10; ++r)  // a blob at band depth in the top right corner (hair, a hand)
      for (int col = 228; col < 236; ++col) {
        const std::size_t i = g.index(r, col);
        g.x[i] = -95 + col * 0.8;
        g.y[i] = 115 - r * 0.8;
        g.z[i] = zBrow - 5;
      }
    const FaceContour c = estimateContour(DepthMap(g), nose, zBrow);
    QVERIFY2(c.ok, c.failure.c_str());
    for (int k = 0; k < 16; ++k) QVERIFY((c.points[k] - ref.points[k]).head<2>().norm() < 1e-9);
    // Nose tip behind the brows: no depth band at all.
    const FaceContour none = estimateContour(DepthMap(g), Point3(0, 5, zBrow - 20), zBrow);
    QVERIFY(!none.ok);
    QVERIFY(!none.failure.empty());
  }

  void standardMaskDesign() {
    const MaskTopology& m = MaskTopology::standard();
    QVERIFY(m.vertexCount() >= 86);
    int derived = 0;
    for (int i = 0; i < m.vertexCount(); ++i) {
      const auto& v = m.vertices()[i];
      if (i < ibug::kCount) {
        QCOMPARE(v.ibug, i);
        QCOMPARE(v.mpeg4, std::string(ibug::mpeg4Of(i)));
      } else {
        QVERIFY(v.derived());
        QVERIFY(!v.rule.empty());
        ++derived;
      }
    }
    QVERIFY(derived >= 18);
    // Every vertex is in a triangle; every triangle faces the camera on K0; none covers or
    // bridges the mouth or an eye opening.
    std::vector<int> used(m.vertexCount(), 0);
    const std::vector<std::vector<int>> upper = {{61, 62, 63}, {37, 38}, {43, 44}};
    const std::vector<std::vector<int>> lower = {{65, 66, 67}, {40, 41}, {46, 47}};
    for (const auto& t : m.triangles()) {
      for (int k : t) ++used[k];
      const Point3 n =
          (m.neutral()[t[1]] - m.neutral()[t[0]]).cross(m.neutral()[t[2]] - m.neutral()[t[0]]);
      QVERIFY(n.z() > 0);
      for (std::size_t o = 0; o < upper.size(); ++o) {
        bool up = false, low = false;
        for (int k : t) {
          up = up || std::count(upper[o].begin(), upper[o].end(), k);
          low = low || std::count(lower[o].begin(), lower[o].end(), k);
        }
        QVERIFY2(
            !(up && low),
            qPrintable(
                QString("triangle %1 %2 %3 bridges an opening").arg(t[0]).arg(t[1]).arg(t[2])));
      }
    }
    for (int i = 0; i < m.vertexCount(); ++i) QVERIFY2(used[i] > 0, qPrintable(QString::number(i)));
    // K0 is in the scan frame of the mean face: nose tip at x = z = 0, in front of the rest.
    QVERIFY(std::abs(m.neutral()[30].x()) < 1e-9 && std::abs(m.neutral()[30].z()) < 1e-9);
    for (int i = 0; i < m.vertexCount(); ++i)
      if (i != 30) QVERIFY(m.neutral()[i].z() < 0);
    // ... and its 68 points are the generator's input, resources/masks/mean_face_ibug68.txt.
    const std::string text =
        readTextFile(PERSONA_SOURCE_DIR "/resources/masks/mean_face_ibug68.txt");
    std::istringstream in(text);
    std::string line;
    int i = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream l(line);
      Point3 p;
      l >> p.x() >> p.y() >> p.z();
      QVERIFY((p - m.neutral()[i++]).norm() < 1e-4);  // OpenMesh writes OBJ in float
    }
    QCOMPARE(i, 68);
  }

  void maskRulesOnKnownPoints() {
    const MaskTopology& m = MaskTopology::standard();
    Rng rng(3);
    Points2 p(ibug::kCount);
    for (auto& q : p) q = Point2(uniform(rng, -50, 50), uniform(rng, -60, 60));
    const Points2 d = m.derive2D(p);
    for (int i = 0; i < ibug::kCount; ++i) QCOMPARE(d[i], p[i]);
    auto at = [&](const char* name) { return d[m.indexOf(name)]; };
    QVERIFY((at("glabella") - (p[21] + p[22]) / 2).norm() < 1e-12);
    QVERIFY((at("chin_boss") - (p[57] + p[8]) / 2).norm() < 1e-12);
    QVERIFY(std::abs(at("temple_right").x() - p[0].x()) < 1e-12);
    QVERIFY(std::abs(at("temple_right").y() - p[17].y()) < 1e-12);
    QVERIFY(std::abs(at("forehead_left_middle").y() - (2 * p[24].y() - p[44].y())) < 1e-12);
    // Image pixels (y down) and scan mm (y up) give the same vertices: per-coordinate affine
    // rules commute with flipping and scaling an axis.
    Points2 flipped = p;
    for (auto& q : flipped) q = Point2(3 * q.x() + 7, -2 * q.y() + 100);
    const Points2 df = m.derive2D(flipped);
    for (int i = 0; i < m.vertexCount(); ++i)
      QVERIFY((df[i] - Point2(3 * d[i].x() + 7, -2 * d[i].y() + 100)).norm() < 1e-9);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, m.derive2D(Points2(67)));
  }

  void maskFilesRoundTrip_data() {
    QTest::addColumn<QString>("ext");
    QTest::newRow("obj") << "obj";
    QTest::newRow("off") << "off";
    QTest::newRow("ply") << "ply";
  }
  void maskFilesRoundTrip() {
    QFETCH(QString, ext);
    QTemporaryDir dir;
    const std::filesystem::path mesh = dir.filePath("m." + ext).toStdString();
    const std::filesystem::path labels = dir.filePath("m.json").toStdString();
    const MaskTopology& m = MaskTopology::standard();
    m.save(mesh, labels);
    const MaskTopology back = MaskTopology::load(mesh, labels);
    QCOMPARE(back.vertexCount(), m.vertexCount());
    QCOMPARE(back.triangles().size(), m.triangles().size());
    for (int i = 0; i < m.vertexCount(); ++i) {
      QVERIFY((back.neutral()[i] - m.neutral()[i]).norm() < 1e-4);
      QCOMPARE(back.vertices()[i].name, m.vertices()[i].name);
      QCOMPARE(back.vertices()[i].x.size(), m.vertices()[i].x.size());
    }
    for (std::size_t t = 0; t < m.triangles().size(); ++t) {
      // Same triangle, possibly starting at another corner.
      auto a = m.triangles()[t], b = back.triangles()[t];
      std::rotate(b.begin(), std::find(b.begin(), b.end(), a[0]), b.end());
      QCOMPARE(a, b);
    }
  }

  void maskLabelsRejectBadRules() {
    const std::string mesh(resource("masks/standard_mask.obj"));
    std::string labels(resource("masks/standard_mask.json"));
    const std::string key = "[\n     21,\n     0.5";
    const auto pos = labels.find(key);
    QVERIFY(pos != std::string::npos);
    std::string bad = labels;
    bad.replace(pos, key.size(), "[\n     21,\n     0.7");
    try {
      MaskTopology::parse(mesh, "obj", bad, "m.obj", "m.json");
      QFAIL("weights not summing to 1 accepted");
    } catch (const FormatError& e) {
      QVERIFY(std::string(e.what()).find("m.json") != std::string::npos);
      QVERIFY(std::string(e.what()).find("sum to 1") != std::string::npos);
    }
    std::string newer = labels;
    newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 9");
    QVERIFY_THROWS_EXCEPTION(VersionError,
                             MaskTopology::parse(mesh, "obj", newer, "m.obj", "m.json"));
  }

  // The pipeline on an analytic scan: registration recovers the image similarity, the
  // landmarks land on the surface, every hole in the hull is filled and none outside.
  void preprocessAnalyticScan() {
    const analytic::Face f = analytic::makeFace();
    const ScanInputs in = inputsOf(f, "bs001_LFAU_12_0");
    const Preprocessor prep;
    const ScanResult r = prep.run(in);
    for (const auto& fl : r.flags) qWarning("%s: %s", fl.code.c_str(), fl.message.c_str());
    QVERIFY(r.status == ScanStatus::Accepted);
    QCOMPARE(r.registrationPoints, 22);
    QVERIFY(r.registrationRms < 1e-6);
    const Similarity2 truth = f.imageFromScan.inverse();
    QVERIFY(std::abs(r.scan_from_image.scale - truth.scale) < 1e-9);
    QVERIFY((r.scan_from_image.rotation - truth.rotation).norm() < 1e-9);
    QVERIFY((r.scan_from_image.translation - truth.translation).norm() < 1e-6);
    double worst = 0;
    for (int i = 0; i < ibug::kCount; ++i)
      worst = std::max(worst, (r.landmarks[i] - f.ibug3[i]).norm());
    QVERIFY2(worst < 0.5, qPrintable(QString("worst 3D landmark error %1 mm").arg(worst)));
    QVERIFY(r.holesInHull > 50);  // the cheek disc and dropouts
    QCOMPARE(r.holesFilled, r.holesInHull);
    QCOMPARE(static_cast<int>(r.contour.size()), 16);
    QCOMPARE(static_cast<int>(r.mask.size()), MaskTopology::standard().vertexCount());
    // Derived vertices also lie on the surface (their hole, if any, was filled).
    for (std::size_t i = ibug::kCount; i < r.mask.size(); ++i)
      QVERIFY(std::abs(r.mask[i].z() - analytic::surfaceZ(r.mask[i].x(), r.mask[i].y())) < 1.0);
    // K0 registration: the stable points of the dome-face fit K0 within a few mm.
    QVERIFY(r.maskRms < 6.0);
    QVERIFY((r.maskRegistered[30] - MaskTopology::standard().neutral()[30]).norm() < 6.0);
  }

  // Real photos cut the jaw line: points no component uses, outside the photo, are flagged
  // and moved onto the face contour (the scan is accepted); a mouth point outside still
  // rejects the scan.
  void jawPointsOutsideThePhotoAreFlaggedNotRejected() {
    const analytic::Face f = analytic::makeFace();
    ScanInputs in = inputsOf(f, "bs001_LFAU_12_0");
    for (int k : {0, 1, 2}) in.pts[k].x() = -15.0 - k;  // beyond the left edge of the photo
    for (int k : {14, 15, 16}) in.pts[k].x() = in.imageWidth + 10.0 + k;
    const Preprocessor prep;
    const ScanResult r = prep.run(in);
    for (const auto& fl : r.flags) qWarning("%s: %s", fl.code.c_str(), fl.message.c_str());
    QVERIFY(r.status == ScanStatus::Accepted);
    auto has = [&](const ScanResult& s, const char* code) {
      return std::any_of(s.flags.begin(), s.flags.end(),
                         [&](const QualityFlag& q) { return q.code == code; });
    };
    QVERIFY(has(r, "unused_landmarks_outside_image"));
    QVERIFY(!has(r, "landmarks_outside_image"));
    QCOMPARE(r.contourFallback, (std::vector<int>{0, 1, 2, 14, 15, 16}));
    // Moved onto the contour: no farther from its centroid than the contour there, and on the
    // surface.
    double maxContour = 0;
    for (const auto& c : r.contour)
      maxContour = std::max(maxContour, (c - r.contourCentroid).head<2>().norm());
    for (int k : r.contourFallback) {
      QVERIFY((r.landmarks[k] - r.contourCentroid).head<2>().norm() <= maxContour + 1e-6);
      QVERIFY(std::abs(r.landmarks[k].z() -
                       analytic::surfaceZ(r.landmarks[k].x(), r.landmarks[k].y())) < 1.5);
    }
    // The vertices derived from them follow (temple_right is "x of 0, y of 17").
    const int temple = MaskTopology::standard().indexOf("temple_right");
    QVERIFY(temple > 0);
    QCOMPARE(r.mask[temple].x(), r.landmarks[0].x());
    // The result file keeps the list.
    QTemporaryDir tmp;
    const std::filesystem::path file = tmp.filePath("r.json").toStdString();
    writeScanResult(file, r);
    QCOMPARE(readScanResult(file).contourFallback, r.contourFallback);

    ScanInputs mouth = inputsOf(f, "bs001_LFAU_12_0");
    mouth.pts[48].x() = -40.0;  // a point the mouth component uses, beyond the edge margin
    const ScanResult m = prep.run(mouth);
    QVERIFY(m.status == ScanStatus::Rejected);
    QVERIFY(has(m, "landmarks_outside_image"));
  }

  // A point a component uses just beyond the photo's edge (within the edge margin, a fraction
  // of the outer-eye-corner distance) is flagged and kept; a pixel farther it rejects the
  // scan; with a margin of 0 every such point rejects.
  void componentPointsJustOutsideThePhoto() {
    analytic::Options narrow;
    narrow.pxPerMm = 3.0;  // the photo spans 160 mm, inside the 190 mm grid
    const analytic::Face f = analytic::makeFace(narrow);
    const PreprocessOptions defaults;
    const double eyes = (f.ibugPx[36] - f.ibugPx[45]).norm();
    const double margin = defaults.edgeMargin * eyes;
    QVERIFY(margin > 5.0);  // the test below needs room either side of the boundary
    auto has = [](const ScanResult& s, const char* code) {
      return std::any_of(s.flags.begin(), s.flags.end(),
                         [&](const QualityFlag& q) { return q.code == code; });
    };
    auto withBrowEndAt = [&](double beyond) {
      ScanInputs in = inputsOf(f, "bs001_UFAU_2_0");
      in.pts[17].x() = -beyond;  // the right brow's outer end, beyond the left edge
      measureCells(in, f.ibug3[17].y(), -95.0, -60.0);  // the scan goes on past the photo
      return in;
    };
    const ScanResult inside = Preprocessor().run(withBrowEndAt(margin - 0.5));
    for (const auto& fl : inside.flags) qWarning("%s: %s", fl.code.c_str(), fl.message.c_str());
    QVERIFY(inside.status == ScanStatus::Accepted);
    QVERIFY(has(inside, "landmarks_just_outside_image"));
    QVERIFY(!has(inside, "landmarks_outside_image"));
    QVERIFY(!has(inside, "landmarks_off_grid"));
    // Kept where the tracker put it, with the depth of the nearest measured cell.
    const Point2 xy =
        inside.scan_from_image.apply(flipImageY(Point2(-(margin - 0.5), f.ibugPx[17].y())));
    QVERIFY((inside.landmarks[17].head<2>() - xy).norm() < 1e-9);
    QVERIFY(std::isfinite(inside.landmarks[17].z()));

    const ScanResult beyond = Preprocessor().run(withBrowEndAt(margin + 0.5));
    QVERIFY(beyond.status == ScanStatus::Rejected);
    QVERIFY(has(beyond, "landmarks_outside_image"));
    QVERIFY(!has(beyond, "landmarks_just_outside_image"));

    // Within the photo's margin but with no measured cell near (the scan ends well inside the
    // photo there): its depth would come from far away, so it rejects the scan.
    ScanInputs bare = withBrowEndAt(margin - 0.5);
    const double marginMm = defaults.edgeMargin * (f.ibug3[36] - f.ibug3[45]).head<2>().norm();
    const double xKeep = inside.landmarks[17].x() + 3.0 * marginMm;
    for (std::size_t i = 0; i < bare.grid.size(); ++i)
      if (!bare.grid.isHole(i) && bare.grid.x[i] < xKeep)
        bare.grid.x[i] = bare.grid.y[i] = bare.grid.z[i] = bare.grid.zmin;
    const ScanResult farFromGrid = Preprocessor().run(bare);
    QVERIFY(farFromGrid.status == ScanStatus::Rejected);
    QVERIFY(has(farFromGrid, "landmarks_just_outside_image"));
    QVERIFY(has(farFromGrid, "landmarks_off_grid"));

    PreprocessOptions strict;
    strict.edgeMargin = 0;
    const ScanResult none = Preprocessor(strict).run(withBrowEndAt(0.5));
    QVERIFY(none.status == ScanStatus::Rejected);
    QVERIFY(has(none, "landmarks_outside_image"));
  }

  // The same boundary for the scanned area: a brow end inside the photo but beyond the
  // grid's last column is kept when a measured cell lies within the margin (in mm), and
  // rejects the scan when none does.
  void componentPointsJustOffTheGrid() {
    analytic::Options wide;
    wide.pxPerMm = 2.0;  // the photo spans 240 mm, wider than the 190 mm grid
    const analytic::Face f = analytic::makeFace(wide);
    const double eyes = (f.ibug3[36] - f.ibug3[45]).head<2>().norm();
    const double margin = PreprocessOptions{}.edgeMargin * eyes;
    const double y17 = f.ibug3[17].y(), gridLeft = -95.0;  // makeFace's first column
    auto run = [&](double beyond) {
      ScanInputs in = inputsOf(f, "bs001_UFAU_2_0");
      // Measured cells in the first columns at the brow's height, so the nearest measured
      // cell is the grid's edge.
      measureCells(in, y17, gridLeft, gridLeft + 2 * 0.8);
      in.pts[17] = f.pixel(Point2(gridLeft - beyond, y17));
      return Preprocessor().run(in);
    };
    auto has = [](const ScanResult& s, const char* code) {
      return std::any_of(s.flags.begin(), s.flags.end(),
                         [&](const QualityFlag& q) { return q.code == code; });
    };
    const ScanResult near = run(margin - 0.3);
    for (const auto& fl : near.flags) qWarning("%s: %s", fl.code.c_str(), fl.message.c_str());
    QVERIFY(!has(near, "landmarks_outside_image"));
    QVERIFY(has(near, "landmarks_just_off_grid"));
    QVERIFY(!has(near, "landmarks_off_grid"));
    const ScanResult far = run(margin + 0.3);
    QVERIFY(has(far, "landmarks_off_grid"));
    QVERIFY(far.status == ScanStatus::Rejected);
  }

  void correctionsOverride() {
    const analytic::Face f = analytic::makeFace();
    const ScanInputs in = inputsOf(f, "bs001_N_N_0");
    ScanCorrection c;
    c.landmarks[48] = Point2(-27, -36);
    c.contour[4] = Point2(0, 60);
    c.accepted = false;
    c.reason = "landmarks on the hair";
    const ScanResult r = Preprocessor().run(in, &c);
    QVERIFY((r.landmarks[48].head<2>() - Point2(-27, -36)).norm() < 1e-12);
    QVERIFY(std::abs(r.landmarks[48].z() - analytic::surfaceZ(-27, -36)) < 0.2);
    QVERIFY(std::abs(r.contour[4].z() - analytic::surfaceZ(0, 60)) < 0.2);
    QVERIFY(r.status == ScanStatus::Rejected);
    QCOMPARE(r.flags.back().code, std::string("manual_reject"));
    QCOMPARE(r.corrections.size(), std::size_t(3));
  }

  void scanResultJsonRoundTrip() {
    const analytic::Face f = analytic::makeFace();
    const ScanInputs in = inputsOf(f, "bs002_E_HAPPY_0");
    const ScanResult r = Preprocessor().run(in);
    const ScanResult back = parseScanResult(serializeScanResult(r), "x.json");
    QCOMPARE(back.id.stem(), r.id.stem());
    QCOMPARE(back.className, std::string("E_HAPPY"));
    QCOMPARE(back.mask.size(), r.mask.size());
    for (std::size_t i = 0; i < r.mask.size(); ++i)
      QCOMPARE(back.maskRegistered[i], r.maskRegistered[i]);
    QCOMPARE(back.contour.size(), r.contour.size());
    QCOMPARE(back.mask_from_scan.scale, r.mask_from_scan.scale);
    QCOMPARE(back.holesFilled, r.holesFilled);
    QCOMPARE(back.registrationResidual, r.registrationResidual);
    std::string newer = serializeScanResult(r);
    newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 2");
    try {
      parseScanResult(newer, "new.json");
      QFAIL("a newer file was read");
    } catch (const VersionError& e) {
      QVERIFY(std::string(e.what()).find("new.json") != std::string::npos);
    }
  }

  // Ctrl-C during a batch: the scans done are kept, the summary says which were not run.
  void batchCancelKeepsWhatIsDone() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const analytic::Face f = analytic::makeFace();
    for (const char* stem : {"bs001_N_N_0", "bs001_N_N_1", "bs002_N_N_0", "bs003_N_N_0"})
      analytic::writeScan(db, ScanId::parse(stem), f);
    const WorkFolder work(tmp.filePath("work").toStdString());
    auto cancel = std::make_shared<std::atomic<bool>>(false);
    const Progress progress(
        [&](double fraction, const std::string&) {
          if (fraction >= 0.5) cancel->store(true);  // the user presses Ctrl-C after two scans
        },
        cancel);
    QVERIFY_THROWS_EXCEPTION(
        Cancelled, preprocessDatabase(listScans(db), work, Preprocessor(), {}, 1, progress));
    const auto summary = nlohmann::json::parse(readTextFile(work.summaryFile()));
    QVERIFY(summary["cancelled"].get<bool>());
    QCOMPARE(summary["counts"]["accepted"].get<int>(), 2);
    QCOMPARE(summary["not_run"].size(), std::size_t(2));
    QCOMPARE(work.loadAll().size(), std::size_t(2));
  }

  // One scan into the work folder: its result is written; when it later cannot be
  // preprocessed (its .pts damaged) it is reported Failed naming the file, and its earlier
  // result is gone (no stale result a reader would take for the new run's).
  void preprocessScanRemovesStaleResult() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    analytic::writeScan(db, ScanId::parse("bs001_N_N_0"), analytic::makeFace());
    const ScanFiles files = listScans(db).scans.at(0);
    const WorkFolder work(tmp.filePath("work").toStdString());
    const PrepItem ok = preprocessScan(files, work, Preprocessor());
    QVERIFY(ok.outcome == PrepItem::Outcome::Accepted);
    QCOMPARE(ok.scan, std::string("bs001_N_N_0"));
    QVERIFY(std::filesystem::exists(work.scanFile(files.id)));
    QCOMPARE(readScanResult(work.scanFile(files.id)).registrationResidual, ok.registrationResidual);
    writeFileAtomic(files.pts, "version: 1\nn_points: 3\n{\n1 2\n3 4\n5 6\n}\n");
    const PrepItem bad = preprocessScan(files, work, Preprocessor());
    QVERIFY(bad.outcome == PrepItem::Outcome::Failed);
    QVERIFY2(bad.error.find(files.pts.filename().string()) != std::string::npos, bad.error.c_str());
    QVERIFY(!std::filesystem::exists(work.scanFile(files.id)));
  }

  // preprocessDatabase is preprocessScan per scan: the same item and the same file bytes.
  void batchItemIsTheScanItem() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    analytic::writeScan(db, ScanId::parse("bs001_LFAU_12_0"), analytic::makeFace());
    const ScanListing listing = listScans(db);
    const WorkFolder one(tmp.filePath("one").toStdString()), all(tmp.filePath("all").toStdString());
    ScanCorrection c;
    c.accepted = false;
    const Corrections corrections{{"bs001_LFAU_12_0", c}};
    const PrepItem item = preprocessScan(listing.scans[0], one, Preprocessor(), corrections);
    const PrepSummary s = preprocessDatabase(listing, all, Preprocessor(), corrections, 1);
    QCOMPARE(s.items.size(), std::size_t(1));
    QVERIFY(s.items[0].outcome == item.outcome);
    QVERIFY(item.outcome == PrepItem::Outcome::Rejected);
    QCOMPARE(s.items[0].flags.front().code, item.flags.front().code);
    QCOMPARE(readTextFile(all.scanFile(listing.scans[0].id)),
             readTextFile(one.scanFile(listing.scans[0].id)));
  }

  void optionsCheck() {
    PreprocessOptions o;
    o.maxRegistrationResidual = 0;
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, Preprocessor{o});
    ContourOptions c;
    c.rays = 2;
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, c.check());
  }
};

QTEST_APPLESS_MAIN(TestPrep)
#include "test_prep.moc"
