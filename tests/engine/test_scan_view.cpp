// ScanView: what the studio shows of a scan, and the look-ups its corrections rely on.
#include <QTemporaryDir>
#include <QtTest>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/preprocessor.h"
#include "persona/prep/work_folder.h"
#include "persona/workspace/review_listing.h"
#include "persona/workspace/scan_view.h"
#include "tiny_database.h"

using namespace persona;

class TestScanView : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  std::filesystem::path root_;
  ScanListing listing_;

  const ScanFiles& files(const std::string& stem) const {
    for (const auto& f : listing_.scans)
      if (f.id.stem() == stem) return f;
    throw std::runtime_error("no scan " + stem);
  }

 private slots:
  void initTestCase() {
    root_ = tmp_.path().toStdString();
    tiny::write(root_ / "db", root_ / "work");
    listing_ = listScans(root_ / "db");
    QCOMPARE(listing_.scans.size(), std::size_t(6));
  }

  void preprocessedScan() {
    const ScanView v = loadScanView(files("bs001_N_N_0"), root_ / "work");
    QVERIFY(v.warnings.empty());
    QCOMPARE(v.landmarkSource, LandmarkSource::Preprocessing);
    QCOMPARE(v.valid.size(), v.grid.validCount());
    QCOMPARE(v.colors.size(), 3 * v.valid.size());
    QCOMPARE(v.landmarks.size(), std::size_t(68));
    QCOMPARE(v.contour.size(), std::size_t(16));
    QCOMPARE(v.mask.size(), std::size_t(68 + 7));
    QVERIFY(v.zHigh > v.zLow);
    // The three dropouts of the tiny database are the interior holes: beside the nose and
    // in the mouth inside the mask's hull, the forehead one outside it.
    QVERIFY(!v.holes.empty());
    for (std::size_t k = 0; k < v.holes.size(); ++k) {
      const Point3& p = v.holePositions[k];
      QVERIFY(v.grid.isHole(v.holes[k]));
      QVERIFY(std::isfinite(p.z()) && p.z() < 0);
      const bool forehead = p.y() > 70;
      QCOMPARE(bool(v.holeInHull[k]), !forehead);
    }
    // A colour comes from the photo through U, V.
    const std::size_t c = v.valid[v.valid.size() / 2];
    const Point2 px = v.cellPixel(c);
    const auto* rgb = v.image.pixel(int(px.x()), int(px.y()));
    QCOMPARE(v.colors[3 * (v.valid.size() / 2)], rgb[0]);
  }

  void snapping() {
    const ScanView v = loadScanView(files("bs001_N_N_0"), root_ / "work");
    // Every surface cell is its own nearest cell, by pixel and by x, y.
    for (std::size_t k = 0; k < v.valid.size(); k += 97) {
      const std::size_t c = v.valid[k];
      QCOMPARE(*v.nearestToPixel(v.cellPixel(c)), c);
      QCOMPARE(*v.nearestToXY(v.cellPoint(c).head<2>()), c);
    }
    // A pixel over a hole snaps to a surface cell next to it, never into the hole.
    const std::size_t hole = v.holes.front();
    const Point2 overHole(v.grid.u[hole] * v.image.width, v.grid.v[hole] * v.image.height);
    const auto s = v.nearestToPixel(overHole);
    QVERIFY(s && !v.grid.isHole(*s));
    QVERIFY((v.cellPixel(*s) - overHole).norm() < 3 * 2.5 * 2.0);  // within a few cells
    QCOMPARE(*v.snapPixel(overHole), v.cellPoint(*s));
    // pixelOf and snapPixel agree for points on the surface.
    const Point3 nose = v.landmarks[30];
    QCOMPARE(*v.snapPixel(v.pixelOf(nose)), nose);
  }

  void reviewOverridesAutomatic() {
    ScanView v = loadScanView(files("bs001_N_N_0"), root_ / "work");
    ScanReview r;
    r.landmarks[48] = v.cellPoint(v.valid[10]);
    r.contour[2] = v.cellPoint(v.valid[20]);
    v.applyReview(r);
    QVERIFY(v.landmarkCorrected[48] && !v.landmarkCorrected[47]);
    QCOMPARE(v.landmarks[48], r.landmarks[48]);
    QCOMPARE(v.mask[48], r.landmarks[48]);
    QCOMPARE(v.mask[49], v.automaticLandmarks[49]);
    QVERIFY(v.contourCorrected[2]);
    v.applyReview({});
    QCOMPARE(v.landmarks[48], v.automaticLandmarks[48]);
    QCOMPARE(v.mask[48], v.automaticLandmarks[48]);
  }

  void maskFollowsCorrectedLandmarks() {
    // A result from the real preprocessor has the standard mask; correcting an iBUG point
    // re-derives exactly the derived vertices whose rule uses it.
    const ScanFiles& f = files("bs001_N_N_0");
    const auto work = root_ / "prepped";
    writeScanResult(WorkFolder(work).scanFile(f.id), Preprocessor().run(f));
    ScanView v = loadScanView(f, work);
    const MaskTopology& topo = MaskTopology::standard();
    QCOMPARE(int(v.mask.size()), topo.vertexCount());
    QVERIFY(!v.maskTriangles.empty());
    const int k = topo.vertices()[ibug::kCount].x.front().ibug;  // used by the first derived vertex
    const Points3 before = v.mask;
    ScanReview r;
    const auto cell = v.nearestToXY(v.landmarks[k].head<2>() + Point2(4, -3));
    r.landmarks[k] = v.cellPoint(*cell);
    v.applyReview(r);
    QCOMPARE(v.mask[k], r.landmarks[k]);
    Points2 xy68;
    for (const auto& p : v.landmarks) xy68.push_back(p.head<2>());
    const Points2 derived = topo.derive2D(xy68);
    int moved = 0, kept = 0;
    for (int i = ibug::kCount; i < topo.vertexCount(); ++i) {
      bool uses = false;
      for (const auto* terms : {&topo.vertices()[i].x, &topo.vertices()[i].y})
        for (const auto& t : *terms) uses = uses || t.ibug == k;
      if (uses) {
        ++moved;
        QVERIFY((v.mask[i].head<2>() - derived[i]).norm() < 1e-9);
      } else {
        ++kept;
        QCOMPARE(v.mask[i], before[i]);
      }
    }
    QVERIFY(moved > 0);
    QVERIFY(kept > 0);
  }

  void trackerLandmarksWithoutPreprocessing() {
    const ScanView v = loadScanView(files("bs002_N_N_0"), root_ / "work");
    QCOMPARE(v.landmarkSource, LandmarkSource::Tracker);
    QCOMPARE(v.landmarks.size(), std::size_t(68));
    QVERIFY(v.contour.empty());
    QVERIFY(v.mask.empty());
    for (const auto& p : v.landmarks) QVERIFY(v.grid.z[*v.nearestToXY(p.head<2>())] == p.z());
  }

  void damagedFilesAreReportedNotFatal() {
    const auto dir = root_ / "damaged";
    std::filesystem::create_directories(dir);
    ScanFiles f = files("bs002_LFAU_12_0");
    for (auto* p : {&f.png, &f.lm2, &f.pts}) {
      const auto copy = dir / p->filename();
      std::filesystem::copy_file(*p, copy);
      std::filesystem::resize_file(copy, 20);  // truncated
      *p = copy;
    }
    const ScanView v = loadScanView(f, {});
    QCOMPARE(v.warnings.size(), std::size_t(3));
    QVERIFY(v.image.empty());
    QCOMPARE(v.landmarkSource, LandmarkSource::None);
    QVERIFY(!v.valid.empty());
    ScanFiles noBnt = f;
    noBnt.bnt.clear();
    QVERIFY_THROWS_EXCEPTION(Error, loadScanView(noBnt, {}));
  }

  // The review listing: every scan of the database, with preprocessing's residual and verdict
  // where the work folder has a readable result; an unreadable one is reported, not fatal.
  void reviewListingJoinsResults() {
    const auto work = root_ / "listing-work";
    std::filesystem::copy(root_ / "work", work, std::filesystem::copy_options::recursive);
    const WorkFolder folder(work);
    const ScanId broken = files("bs001_E_HAPPY_0").id;
    writeFileAtomic(folder.scanFile(broken), "{\"format\": \"persona-prep\"");
    const ReviewListing l = listForReview(root_ / "db", work);
    QCOMPARE(l.scans.size(), listing_.scans.size());
    QCOMPARE(l.preprocessed, std::size_t(2));
    QCOMPARE(l.errors.size(), std::size_t(1));
    QVERIFY(l.errors[0].find(folder.scanFile(broken).filename().string()) != std::string::npos);
    for (const auto& e : l.scans) {
      const bool hasResult = e.files.id.subjectName() == "bs001" && !(e.files.id == broken);
      QCOMPARE(e.registrationResidual.has_value(), hasResult);
      QCOMPARE(e.prep.has_value(), hasResult);
      if (hasResult)
        QCOMPARE(*e.registrationResidual,
                 readScanResult(folder.scanFile(e.files.id)).registrationResidual);
    }
    // No work folder (or none yet): every scan, no result.
    const ReviewListing bare = listForReview(root_ / "db", root_ / "no-such-work");
    QCOMPARE(bare.scans.size(), listing_.scans.size());
    QCOMPARE(bare.preprocessed, std::size_t(0));
    QVERIFY_THROWS_EXCEPTION(IoError, listForReview(root_ / "no-such-db", {}));
  }

  // The review status rule: a decision wins over corrections, corrections over nothing.
  void reviewStatusRule() {
    ScanReview r;
    QVERIFY(reviewStatus(r) == ReviewStatus::Automatic);
    r.notes.push_back("looked at it");
    QVERIFY(reviewStatus(r) == ReviewStatus::Automatic);
    r.contour[3] = Point3(1, 2, 3);
    QVERIFY(reviewStatus(r) == ReviewStatus::Corrected);
    QVERIFY(unreviewed(reviewStatus(r)));
    r.accepted = false;
    QVERIFY(reviewStatus(r) == ReviewStatus::Rejected);
    r.accepted = true;
    QVERIFY(reviewStatus(r) == ReviewStatus::Accepted);
    QVERIFY(!unreviewed(reviewStatus(r)));
    QCOMPARE(std::string(reviewStatusName(ReviewStatus::Corrected)), std::string("corrected"));
  }
};

QTEST_APPLESS_MAIN(TestScanView)
#include "test_scan_view.moc"
