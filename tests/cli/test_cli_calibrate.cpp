// persona calibrate-tracker, calibrate-track and prep --calibration on a synthetic database
// whose .pts carry a tracker's bias (every point 2 % of the eye-corner distance off in the
// face's own frame, the inner lips pulled together): the calibration is fitted from the
// database's landmarks.json and .truth.json (or a folder of hand-placed .pts), prep puts the
// .pts through it, a track is calibrated once; a scan without truth is reported and the rest
// goes on; another tracker's points, a calibrated track and bad options are clear errors.
#include <QtTest>
#include <filesystem>

#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/geometry/procrustes.h"
#include "persona/scan/bosphorus.h"
#include "persona/synth/generator.h"
#include "persona/track/calibration.h"
#include "persona/track/scan_landmarks.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

namespace {
// The biased tracker: in the frame of the truth's eye corners (x along them, unit the
// eye-corner distance) every point 0.02 right and 0.015 down, the lower inner lips halfway
// to the upper ones.
Points2 biased(const Points2& t) {
  const Point2 x = (t[ibug::kLeftEyeOuter] - t[ibug::kRightEyeOuter]);
  const Point2 y(-x.y(), x.x());
  Points2 p = t;
  for (int i = 65; i <= 67; ++i) {
    const int upper = 61 + (67 - i);
    p[static_cast<std::size_t>(i)] =
        0.5 * (t[static_cast<std::size_t>(i)] + t[static_cast<std::size_t>(upper)]);
  }
  for (Point2& q : p) q += 0.02 * x + 0.015 * y;
  return p;
}

double meanError(const Points2& a, const Points2& t) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - t[i]).norm();
  return s / static_cast<double>(a.size()) / ibug::outerEyeDistance(t);
}
}  // namespace

class TestCliCalibrate : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path db_, hand_;
  std::vector<ScanFiles> scans_;

  void writeRecord(const std::string& tracker) {
    ScanLandmarkRun run;
    run.tracker = tracker;
    run.trackerVersion = "test 1";
    run.readyInfo = "{}";
    for (const ScanFiles& f : scans_)
      run.items.push_back({f.id.stem(), f.pts, LandmarkSource::Detected, 0.9, ""});
    writeLandmarkRecord(db_, run, {});
  }

 private slots:
  void initTestCase() {
    db_ = tmp_.path / "db";
    hand_ = tmp_.path / "hand";
    auto r = runCli(
        {"synth", "--out", q(db_), "--subjects", "3", "--seed", "5", "--no-excluded", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    scans_ = listScans(db_).scans;
    QVERIFY(scans_.size() > 60);
    ensureDirectory(hand_);
    for (const ScanFiles& f : scans_) {
      const Points2 t = readTruthImageLandmarks(truthFileOf(f));
      writePts(f.pts, biased(t));
      writePts(hand_ / (f.id.stem() + ".pts"), t);
    }
    writeRecord("faceapi");
  }

  void fitsAndCalibratesTheDatabase() {
    const fs::path cal = tmp_.path / "faceapi.json";
    auto r = runCli({"calibrate-tracker", "--db", q(db_), "--out", q(cal), "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const QJsonObject j = r.json();
    QCOMPARE(j["photos"].toInt(), static_cast<int>(scans_.size()));
    QCOMPARE(j["subjects"].toInt(), 3);
    QCOMPARE(j["tracker"].toString(), QString("faceapi"));
    const double before = j["error_before"].toObject()["median"].toDouble();
    const double after = j["error_held_out"].toObject()["median"].toDouble();
    QVERIFY2(before > 2.0 && after < before / 5,
             qPrintable(QString("%1 -> %2").arg(before).arg(after)));
    const TrackerCalibration c = readCalibration(cal);
    QCOMPARE(QString::fromStdString(j["identity"].toString().toStdString()),
             QString::fromStdString(c.identity()));

    // Hand-placed truth in a folder of its own gives the same calibration's figures.
    const fs::path cal2 = tmp_.path / "faceapi-hand.json";
    r = runCli({"calibrate-tracker", "--db", q(db_), "--truth", q(hand_), "--out", q(cal2),
                "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(r.json()["error_held_out"].toObject()["median"].toDouble(), after);

    // prep puts the .pts through it: every scan's points end nearer the truth.
    const fs::path work = tmp_.path / "work";
    r = runCli(
        {"prep", "--db", q(db_), "--out", q(work), "--calibration", q(cal), "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(r.json()["calibration"].toString(), q(cal));
    int nearer = 0;
    for (const ScanFiles& f : scans_) {
      const Points2 t = readPts(hand_ / (f.id.stem() + ".pts"));
      const Points2 p = readPts(work / "calibrated_landmarks" / (f.id.stem() + ".pts"));
      nearer += meanError(p, t) < meanError(readPts(f.pts), t) / 3;
    }
    QCOMPARE(nearer, static_cast<int>(scans_.size()));
    QCOMPARE(r.json()["accepted"].toInt() + r.json()["rejected"].toInt(),
             static_cast<int>(scans_.size()));
  }

  void calibratesATrackOnce() {
    const fs::path cal = tmp_.path / "faceapi.json";
    Track t;
    t.tracker = "faceapi";
    t.video = {"clip.avi", 25.0, 640, 480, 2};
    FaceTrack face;
    for (int k = 0; k < 2; ++k) {
      TrackFrame f;
      f.index = k;
      f.success = true;
      f.confidence = 0.9;
      f.points = readPts(scans_[static_cast<std::size_t>(k)].pts);
      face.frames.push_back(f);
    }
    t.faces.push_back(face);
    const fs::path in = tmp_.path / "in.track.json", out = tmp_.path / "out.track.json";
    writeTrack(in, t);
    auto r = runCli({"calibrate-track", "--track", q(in), "--calibration", q(cal), "--out", q(out),
                     "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(r.json()["frames"].toInt(), 2);
    const Track c = readTrack(out);
    const TrackerCalibration cal0 = readCalibration(cal);
    QCOMPARE(c.calibration, cal0.identity());
    const Points2 want = calibratePoints(cal0, t.faces[0].frames[1].points);
    // (the track file keeps points to the thousandth of a pixel)
    QVERIFY((c.faces[0].frames[1].points[30] - want[30]).norm() < 1e-3);
    QVERIFY((c.faces[0].frames[1].points[30] - t.faces[0].frames[1].points[30]).norm() > 0.1);
    // Again: refused, and nothing written.
    const fs::path again = tmp_.path / "again.track.json";
    r = runCli({"calibrate-track", "--track", q(out), "--calibration", q(cal), "--out", q(again)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("calibrated already"), qPrintable(r.err));
    QVERIFY(!fs::exists(again));
    // Another tracker's track.
    t.tracker = "human";
    writeTrack(in, t);
    r = runCli({"calibrate-track", "--track", q(in), "--calibration", q(cal), "--out", q(again)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("faceapi") && r.err.contains("human") && r.err.contains(q(cal)),
             qPrintable(r.err));
  }

  void badInput() {
    const fs::path cal = tmp_.path / "faceapi.json";
    // A scan whose truth is gone: reported by name, the others still fit (exit 1).
    const fs::path truth = truthFileOf(scans_[3]);
    const fs::path moved = tmp_.path / "moved.truth.json";
    fs::rename(truth, moved);
    auto r = runCli({"calibrate-tracker", "--db", q(db_), "--out", q(tmp_.path / "partial.json"),
                     "--json", "--quiet"});
    fs::rename(moved, truth);
    QCOMPARE(r.exitCode, 1);
    QVERIFY2(r.err.contains(q(truth)), qPrintable(r.err));
    QCOMPARE(r.json()["photos"].toInt(), static_cast<int>(scans_.size()) - 1);
    QCOMPARE(r.json()["skipped_with_errors"].toInt(), 1);
    // Points of another tracker than the calibration's: prep refuses before it starts.
    writeRecord("human");
    r = runCli({"prep", "--db", q(db_), "--out", q(tmp_.path / "w2"), "--calibration", q(cal)});
    writeRecord("faceapi");
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("'faceapi'") && r.err.contains("human's") && r.err.contains(q(cal)),
             qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "w2" / "summary.json"));
    // The truth and a calibration do not go together.
    r = runCli({"prep", "--db", q(db_), "--out", q(tmp_.path / "w3"), "--landmarks-from", "truth",
                "--calibration", q(cal)});
    QCOMPARE(r.exitCode, 2);
    // A database never tracked has no record.
    const fs::path bare = tmp_.path / "bare";
    ensureDirectory(bare);
    r = runCli({"calibrate-tracker", "--db", q(bare), "--out", q(tmp_.path / "x.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("landmarks.json"), qPrintable(r.err));
    r = runCli(
        {"calibrate-tracker", "--db", q(db_), "--out", q(tmp_.path / "x.json"), "--folds", "1"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("folds"), qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "x.json"));
  }
};

QTEST_GUILESS_MAIN(TestCliCalibrate)
#include "test_cli_calibrate.moc"
