// End to end on the synthetic generator's database (issue 2): preprocessing, through the
// real file readers, recovers the generator's ground truth.
#include <QtTest>
#include <algorithm>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "persona/prep/preprocessor.h"
#include "persona/scan/depth_map.h"
#include "persona/synth/generator.h"

using namespace persona;

namespace {
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}
}  // namespace

class TestPrepSynth : public QObject {
  Q_OBJECT
 private slots:
  void prepRecoversGroundTruth() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const std::filesystem::path work = tmp.filePath("work").toStdString();
    SynthOptions so;
    so.subjects = 2;
    so.seed = 5;
    so.ptsNoise = 0.0;  // a perfect tracker: what is left is prep's own error
    // The whole face in the photo: with the Bosphorus framing the contour's side rays end at
    // the photo's cut edge, where the middle of the dilated edge run lies up to a few cells
    // outside the measured band (README, "Scan databases from a tracker": known, not yet
    // fixed); the jaw fallback itself is checked in test_prep.
    so.crop = SynthCrop::Wide;
    generateDatabase(db, so);
    const ScanListing listing = listScans(db);
    const PrepSummary summary =
        preprocessDatabase(listing, WorkFolder(work), Preprocessor(), {}, 2);
    QCOMPARE(summary.count(PrepItem::Outcome::Failed), 0);
    QVERIFY(!summary.skipped.empty());  // YR and O scans are listed and skipped
    const int accepted = summary.count(PrepItem::Outcome::Accepted);
    QVERIFY2(accepted >= 0.9 * static_cast<double>(summary.items.size()),
             qPrintable(QString("%1 of %2 accepted").arg(accepted).arg(summary.items.size())));

    std::vector<double> errors, registrationRms;
    int contourChecked = 0, fallbackPoints = 0;
    for (const auto& item : summary.items) {
      const ScanId id = ScanId::parse(item.scan);
      const ScanResult r = readScanResult(WorkFolder(work).scanFile(id));
      // Hole filling leaves no hole inside the hull, in every scan.
      QCOMPARE(r.holesFilled, r.holesInHull);
      // Residuals are reported per scan.
      QVERIFY(std::isfinite(r.registrationRms) && r.registrationRms < 3.0);
      registrationRms.push_back(r.registrationRms);
      if (r.status != ScanStatus::Accepted) continue;
      const auto truth =
          nlohmann::json::parse(readTextFile(scanPathStem(db, id).string() + ".truth.json"));
      // Jaw points outside the photo (the Bosphorus framing cuts the cheeks) were moved onto
      // the face contour by design: their truth lies beyond the scanned area, so they are
      // counted, not measured.
      fallbackPoints += static_cast<int>(r.contourFallback.size());
      for (int i = 0; i < ibug::kCount; ++i) {
        if (std::find(r.contourFallback.begin(), r.contourFallback.end(), i) !=
            r.contourFallback.end())
          continue;
        const auto& t = truth["landmarks"][i];
        errors.push_back((r.landmarks[i] - Point3(t[0], t[1], t[2])).norm());
      }
      // The 16 contour points lie on the boundary of the face's depth band (on the grid as
      // prep saw it, holes in the mask hull filled): within 2 cells there are cells inside
      // the band and cells outside it (or holes).
      QCOMPARE(static_cast<int>(r.contour.size()), 16);
      DepthMap map(readBnt(scanPathStem(db, id).string() + ".bnt"));
      Points2 hull;
      for (const auto& p : r.mask) hull.push_back(p.head<2>());
      QCOMPARE(map.fillHoles(hull).left, 0);
      const double zHigh = r.landmarks[30].z() + 5.0;
      const double zLow = 0.5 * (r.landmarks[17].z() + r.landmarks[26].z()) - 10.0;
      const BntGrid& g = map.grid();
      for (const auto& p : r.contour) {
        const Point2 c = map.gridFromScan(p.head<2>());
        bool in = false, out = false;
        for (int dr = -2; dr <= 2; ++dr)
          for (int dc = -2; dc <= 2; ++dc) {
            const int row = static_cast<int>(std::lround(c.y())) + dr;
            const int col = static_cast<int>(std::lround(c.x())) + dc;
            if (row < 0 || col < 0 || row >= g.rows || col >= g.cols) {
              out = true;
              continue;
            }
            const std::size_t k = g.index(row, col);
            const bool band = !g.isHole(k) && g.z[k] < zHigh && g.z[k] > zLow;
            in = in || band;
            out = out || !band;
          }
        QVERIFY2(in && out, qPrintable(QString("%1: contour point (%2, %3) is not on the band edge")
                                           .arg(item.scan.c_str())
                                           .arg(p.x())
                                           .arg(p.y())));
      }
      ++contourChecked;
    }
    QVERIFY(contourChecked > 0);
    const double median = percentile(errors, 0.5), p95 = percentile(errors, 0.95);
    qInfo(
        "3D landmark error vs truth (%zu points of %d accepted scans): median %.3f mm, "
        "95th percentile %.3f mm, max %.3f mm; registration rms median %.3f mm; %d jaw points "
        "outside the photo moved onto the contour",
        errors.size(), accepted, median, p95, percentile(errors, 1.0),
        percentile(registrationRms, 0.5), fallbackPoints);
    QVERIFY2(median < 1.0, qPrintable(QString("median error %1 mm").arg(median)));
    QVERIFY2(p95 < 2.5, qPrintable(QString("95th percentile %1 mm").arg(p95)));
    // The summary reports the residuals of every accepted scan.
    const auto s = nlohmann::json::parse(readTextFile(work / "summary.json"));
    QCOMPARE(static_cast<int>(s["accepted"].size()), accepted);
    QVERIFY(s["accepted"][0].contains("registration_rms"));
  }
};

QTEST_APPLESS_MAIN(TestPrepSynth)
#include "test_prep_synth.moc"
