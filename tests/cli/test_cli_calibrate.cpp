// persona calibrate-tracker, calibrate-track and prep --calibration on a synthetic database
// whose .pts carry a tracker's bias (every point 2 % of the eye-corner distance off in the
// face's own frame, the inner lips pulled together): the calibration is fitted from the
// database's landmarks.json and .truth.json (or a folder of hand-placed .pts), prep puts the
// .pts through it, a track is calibrated once; a scan without truth is reported and the rest
// goes on; another tracker's points, a calibrated track and bad options are clear errors. The
// same fit on tracked performances (their tracks against their truth files).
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

  // Tracked renders of performances: the frames of each track against its truth file's image
  // points, alone or with the database's photos; a bad performance is reported by name and the
  // others still fit.
  void fitsOnPerformances() {
    const fs::path script = tmp_.path / "script.json", shortScript = tmp_.path / "short.json";
    writeFileAtomic(script, R"({"format": "persona-performance-script", "version": 1, "fps": 25,
 "duration": 4.0, "events": [
  {"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.7, "end": 2.0},
  {"class": "LFAU_26", "onset": 2.0, "apex": 2.3, "offset": 2.7, "end": 3.0},
  {"class": "UFAU_1", "onset": 3.0, "apex": 3.3, "offset": 3.7, "end": 3.9}]})");
    writeFileAtomic(shortScript, R"({"format": "persona-performance-script", "version": 1,
 "fps": 25, "duration": 2.0,
 "events": [{"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.7, "end": 1.9}]})");
    QStringList args = {"calibrate-tracker"};
    std::vector<fs::path> tracks, truths;
    for (int subject : {40, 41, 42}) {
      const std::string name = "perf" + std::to_string(subject);
      const fs::path gen = tmp_.path / (name + ".gen.track.json");
      tracks.push_back(tmp_.path / (name + ".track.json"));
      truths.push_back(tmp_.path / (name + ".truth.json"));
      auto r = runCli({"synth-performance", "--subject", QString::number(subject), "--seed", "5",
                       "--script", q(script), "--pts-noise", "0", "--out-track", q(gen), "--truth",
                       q(truths.back()), "--quiet"});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
      // The biased tracker's points on the rendered frames.
      Track t = readTrack(gen);
      t.tracker = "faceapi";
      for (TrackFrame& f : t.faces.at(0).frames)
        if (f.success) f.points = biased(f.points);
      writeTrack(tracks.back(), t);
      args << "--performance" << q(tracks.back()) << q(truths.back());
    }
    args << "--every"
         << "2"
         << "--json"
         << "--quiet";
    auto with = [&](const QStringList& more) { return args + more; };
    auto r = runCli(with({"--out", q(tmp_.path / "perf.cal.json")}));
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QJsonObject j = r.json();
    QCOMPARE(j["photos"].toInt(), 0);
    QCOMPARE(j["performance_frames"].toInt(), 3 * 50);  // frames 0, 2, ..., 98 of each
    QCOMPARE(j["subjects"].toInt(), 3);
    const double before = j["error_before"].toObject()["median"].toDouble();
    const double after = j["error_held_out"].toObject()["median"].toDouble();
    QVERIFY2(before > 2.0 && after < before / 5,
             qPrintable(QString("%1 -> %2").arg(before).arg(after)));
    QCOMPARE(readCalibration(tmp_.path / "perf.cal.json").tracker, std::string("faceapi"));

    // With the database: its photos and subjects, and the performances as subjects of their own.
    r = runCli(with({"--db", q(db_), "--out", q(tmp_.path / "both.cal.json")}));
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(r.json()["photos"].toInt(), static_cast<int>(scans_.size()));
    QCOMPARE(r.json()["performance_frames"].toInt(), 150);
    QCOMPARE(r.json()["subjects"].toInt(), 6);

    // A calibrated track, the truth of another (shorter) performance, another tracker's track:
    // each reported by its file, the other performances still fit (exit 1).
    const TrackerCalibration cal = readCalibration(tmp_.path / "perf.cal.json");
    writeTrack(tmp_.path / "calibrated.track.json", calibrateTrack(readTrack(tracks[0]), cal));
    const fs::path shortTruth = tmp_.path / "short.truth.json";
    r = runCli({"synth-performance", "--subject", "43", "--seed", "5", "--script", q(shortScript),
                "--truth", q(shortTruth), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    Track human = readTrack(tracks[2]);
    human.tracker = "human";
    writeTrack(tmp_.path / "human.track.json", human);
    r = runCli(with({"--performance", q(tmp_.path / "calibrated.track.json"), q(truths[0]),
                     "--performance", q(tracks[1]), q(shortTruth), "--performance",
                     q(tmp_.path / "human.track.json"), q(truths[2]), "--out",
                     q(tmp_.path / "partial.cal.json")}));
    QCOMPARE(r.exitCode, 1);
    QCOMPARE(r.json()["skipped_with_errors"].toInt(), 3);
    QCOMPARE(r.json()["performance_frames"].toInt(), 150);
    QVERIFY2(r.err.contains(q(tmp_.path / "calibrated.track.json")) &&
                 r.err.contains("calibrated already"),
             qPrintable(r.err));
    QVERIFY2(r.err.contains("a video of 100 frames at 25 fps, the truth of 50 frames at 25 fps") &&
                 r.err.contains(q(shortTruth)) && r.err.contains(q(tracks[1])),
             qPrintable(r.err));
    QVERIFY2(r.err.contains(q(tmp_.path / "human.track.json")) && r.err.contains("'human'"),
             qPrintable(r.err));

    // Neither a database nor a performance.
    r = runCli({"calibrate-tracker", "--out", q(tmp_.path / "none.cal.json")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--performance"), qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "none.cal.json"));
  }
};

QTEST_GUILESS_MAIN(TestCliCalibrate)
#include "test_cli_calibrate.moc"
