// Tracker calibration (persona/track/calibration.h): a tracker whose points carry a shared bias
// (an offset per point and a lip gap it under-reports) is calibrated on one set of faces and
// brings new faces, seen at other positions, scales and rolls, back to their truth; the
// calibration follows the face when it moves; the ridge is chosen on held-out subjects;
// bad samples, a track of another tracker or one calibrated already, and corrupt files are
// clear errors; the landmark record of a database reads back what persona landmarks writes.
#include <QtTest>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/random.h"
#include "persona/geometry/procrustes.h"
#include "persona/track/calibration.h"
#include "persona/track/scan_landmarks.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
// A face: the mean face in image orientation with a random identity (each point moved up to
// 1.5 mm), a mouth opened by `open` mm, then placed in a photo by a random similarity.
struct Face {
  Points2 truth;
  Similarity2 photoFromFace;
};

Face makeFace(Rng& rng, double open) {
  Face f;
  Points2 face;
  for (const Point2& p : ibug::meanFace()) {
    Point2 q = flipImageY(p);
    q += Point2(uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5));
    face.push_back(q);
  }
  for (int i = 57; i <= 59; ++i) face[static_cast<std::size_t>(i)].y() += open;  // lower lip
  for (int i = 65; i <= 67; ++i) face[static_cast<std::size_t>(i)].y() += open;
  const double a = uniform(rng, -0.3, 0.3);
  f.photoFromFace.scale = uniform(rng, 2.5, 6.0);  // pixels per mm
  f.photoFromFace.rotation << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  f.photoFromFace.translation = Point2(uniform(rng, 100, 500), uniform(rng, 100, 400));
  for (const Point2& p : face) f.truth.push_back(f.photoFromFace.apply(p));
  return f;
}

// The tracker: in the face's own frame (mm) every point sits 3 mm right of and 2 mm below
// the truth, the outer brow ends 3 mm further out, and the inner lips show only 60 % of the
// opening; plus 0.05 mm of noise.
Points2 track(Rng& rng, const Face& f) {
  const Similarity2 faceFromPhoto = f.photoFromFace.inverse();
  Points2 face;
  for (const Point2& p : f.truth) face.push_back(faceFromPhoto.apply(p));
  const double upper = (face[61].y() + face[62].y() + face[63].y()) / 3;
  for (int i = 65; i <= 67; ++i) {
    Point2& p = face[static_cast<std::size_t>(i)];
    p.y() = upper + 0.6 * (p.y() - upper);
  }
  for (std::size_t i = 0; i < face.size(); ++i) {
    face[i] += Point2(3.0, 2.0) + Point2(normal(rng, 0, 0.05), normal(rng, 0, 0.05));
    if (i == 17) face[i].x() -= 3.0;
    if (i == 26) face[i].x() += 3.0;
  }
  Points2 out;
  for (const Point2& p : face) out.push_back(f.photoFromFace.apply(p));
  return out;
}

std::vector<CalibrationSample> samples(Rng& rng, int subjects, int perSubject) {
  std::vector<CalibrationSample> out;
  for (int s = 0; s < subjects; ++s)
    for (int k = 0; k < perSubject; ++k) {
      const Face f = makeFace(rng, uniform(rng, 0.0, 12.0));
      out.push_back({track(rng, f), f.truth, s});
    }
  return out;
}

double meanDistance(const Points2& a, const Points2& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).norm();
  return sum / static_cast<double>(a.size());
}

TrackerCalibration fitted() {
  Rng rng(7);
  TrackerCalibration c = fitTrackerCalibration(samples(rng, 8, 30));
  c.tracker = "faceapi";
  c.trackerVersion = "face-api 1.7.15";
  c.source = "db";
  return c;
}

Track trackOf(const std::vector<Points2>& frames, const std::string& tracker) {
  Track t;
  t.tracker = tracker;
  t.video = {"clip.avi", 25.0, 640, 480, static_cast<int>(frames.size()) + 1};
  FaceTrack face;
  for (std::size_t i = 0; i <= frames.size(); ++i) {
    TrackFrame f;
    f.index = static_cast<int>(i);
    f.time = static_cast<double>(i) / 25.0;
    f.success = i < frames.size();  // the last frame: no face
    f.confidence = f.success ? 0.9 : 0.0;
    if (f.success) f.points = frames[i];
    face.frames.push_back(std::move(f));
  }
  t.faces.push_back(std::move(face));
  return t;
}
}  // namespace

class TestTrackCalibration : public QObject {
  Q_OBJECT

 private slots:
  void removesTheSharedBiasOnNewFaces() {
    const TrackerCalibration c = fitted();
    QCOMPARE(c.samples, 240);
    QCOMPARE(c.subjects, 8);
    // The bias is several % of the eye-corner distance; held out, the calibration leaves
    // little more than the noise.
    QVERIFY2(c.before.median > 3.0, qPrintable(QString::number(c.before.median)));
    QVERIFY2(c.heldOut.median < c.before.median / 6, qPrintable(QString::number(c.heldOut.median)));
    Rng rng(99);  // faces never seen in the fit
    std::vector<Points2> raw, calibrated, truth;
    for (int k = 0; k < 40; ++k) {
      const Face f = makeFace(rng, uniform(rng, 0.0, 12.0));
      raw.push_back(track(rng, f));
      calibrated.push_back(calibratePoints(c, raw.back()));
      truth.push_back(f.truth);
    }
    const CalibrationError before = pointError(raw, truth), after = pointError(calibrated, truth);
    QVERIFY2(after.p90 < before.median / 5,
             qPrintable(QString("%1 -> %2").arg(before.median).arg(after.p90)));
    // The lip gap it under-reports is given back: a 10 mm opening reads as 6 before.
    const Face open = makeFace(rng, 10.0);
    const Points2 raw10 = track(rng, open), cal10 = calibratePoints(c, raw10);
    const double trueGap = ibug::innerLipGap(open.truth);
    QVERIFY(std::abs(ibug::innerLipGap(raw10) - trueGap) > 0.3 * trueGap);
    QVERIFY2(std::abs(ibug::innerLipGap(cal10) - trueGap) < 0.05 * trueGap,
             qPrintable(QString("%1 vs %2").arg(ibug::innerLipGap(cal10)).arg(trueGap)));
  }

  void followsTheFaceInThePhoto() {
    // Moving, scaling and rolling the tracked points moves the calibrated ones the same way.
    const TrackerCalibration c = fitted();
    Rng rng(5);
    const Face f = makeFace(rng, 4.0);
    const Points2 raw = track(rng, f);
    Similarity2 move;
    move.scale = 1.7;
    move.rotation << std::cos(0.4), -std::sin(0.4), std::sin(0.4), std::cos(0.4);
    move.translation = Point2(-80, 35);
    Points2 moved;
    for (const Point2& p : raw) moved.push_back(move.apply(p));
    const Points2 a = calibratePoints(c, raw), b = calibratePoints(c, moved);
    for (std::size_t i = 0; i < a.size(); ++i)
      QVERIFY2((move.apply(a[i]) - b[i]).norm() < 1e-6, qPrintable(QString::number(i)));
  }

  void choosesTheRidgeOnHeldOutSubjects() {
    // With few photos and noisy points, the least-squares map overfits: the cross-validation
    // prefers a heavier ridge than it does with plenty of clean photos.
    Rng rng(11);
    std::vector<CalibrationSample> few = samples(rng, 4, 6);
    for (CalibrationSample& s : few)
      for (Point2& p : s.tracked) p += Point2(normal(rng, 0, 3), normal(rng, 0, 3));
    CalibrationOptions o;
    const TrackerCalibration small = fitTrackerCalibration(few, o);
    const TrackerCalibration large = fitted();
    QVERIFY2(small.ridge > large.ridge,
             qPrintable(QString("%1 vs %2").arg(small.ridge).arg(large.ridge)));
    o.ridges = {1e-3};
    QCOMPARE(fitTrackerCalibration(few, o).ridge, 1e-3);
  }

  void badSamplesAndOptions() {
    Rng rng(3);
    expectError([&] { fitTrackerCalibration(samples(rng, 2, 9)); }, "at least 20 photos", "got 18");
    expectError([&] { fitTrackerCalibration(samples(rng, 1, 30)); }, "at least 2 subjects");
    std::vector<CalibrationSample> s = samples(rng, 3, 10);
    s[4].tracked[30].x() = std::nan("");
    expectError([&] { fitTrackerCalibration(s); }, "sample 4", "68 finite");
    s[4].tracked.pop_back();
    expectError([&] { fitTrackerCalibration(s); }, "sample 4");
    CalibrationOptions o;
    o.folds = 1;
    expectError([&] { fitTrackerCalibration(samples(rng, 3, 10), o); }, "folds");
    o = {};
    o.ridges = {0.1, -1};
    expectError([&] { fitTrackerCalibration(samples(rng, 3, 10), o); }, "ridges");
    const TrackerCalibration c = fitted();
    Points2 p(68, Point2(1, 2));
    p[3].y() = std::numeric_limits<double>::infinity();
    expectError([&] { calibratePoints(c, p); }, "68 finite");
  }

  void calibratesTracksOnce() {
    const TrackerCalibration c = fitted();
    Rng rng(21);
    std::vector<Points2> frames;
    for (int k = 0; k < 3; ++k) frames.push_back(track(rng, makeFace(rng, 2.0 * k)));
    const Track t = trackOf(frames, "faceapi");
    const Track out = calibrateTrack(t, c);
    QCOMPARE(out.calibration, c.identity());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Points2 want = calibratePoints(c, frames[k]);
      QVERIFY(meanDistance(out.faces[0].frames[k].points, want) < 1e-12);
      QVERIFY(meanDistance(out.faces[0].frames[k].points, frames[k]) > 0.1);
    }
    QVERIFY(out.faces[0].frames.back().points.empty());
    // The mark survives the file, and a calibrated track is not calibrated again.
    persona::test::TempDir tmp;
    writeTrack(tmp.path / "c.track.json", out);
    const Track back = readTrack(tmp.path / "c.track.json");
    QCOMPARE(back.calibration, c.identity());
    expectError([&] { calibrateTrack(back, c); }, "calibrated already", c.identity().c_str());
    expectError([&] { calibrateTrack(trackOf(frames, "human"), c); }, "'faceapi'", "human's");
    // An uncalibrated track writes no mark.
    QVERIFY(serializeTrack(t).find("calibration") == std::string::npos);
  }

  void fileRoundTripAndCorruptFiles() {
    persona::test::TempDir tmp;
    const TrackerCalibration c = fitted();
    const auto path = tmp.path / "faceapi.calibration.json";
    writeCalibration(path, c);
    const TrackerCalibration back = readCalibration(path);
    QCOMPARE(back.file, path.string());
    QCOMPARE(serializeCalibration(back), serializeCalibration(c));
    QCOMPARE(back.identity(), c.identity());
    QCOMPARE(back.tracker, std::string("faceapi"));
    const std::string text = readTextFile(path);
    // Truncated, another format, a newer version, a map of the wrong size, a NaN.
    expectError([&] { parseCalibration(text.substr(0, text.size() / 2), "cut.json"); }, "cut.json",
                "not valid JSON");
    expectError([&] { parseCalibration(R"({"format": "persona-track", "version": 1})", "t.json"); },
                "t.json", "tracker calibration");
    auto j = nlohmann::json::parse(text);
    j["version"] = 2;
    expectError([&] { parseCalibration(j.dump(), "new.json"); }, "new.json", "version");
    j = nlohmann::json::parse(text);
    j["map"].erase(j["map"].begin());
    expectError([&] { parseCalibration(j.dump(), "map.json"); }, "map.json", "map");
    j = nlohmann::json::parse(text);
    j["input_mean"][7] = "x";
    expectError([&] { parseCalibration(j.dump(), "mean.json"); }, "mean.json", "input_mean[7]");
    j = nlohmann::json::parse(text);
    j["reference"][36] = j["reference"][45];
    expectError([&] { parseCalibration(j.dump(), "ref.json"); }, "ref.json", "reference");
    // A failed write leaves the old file alone.
    TrackerCalibration bad = c;
    bad.map(3, 4) = std::nan("");
    expectError([&] { writeCalibration(path, bad); }, "map");
    QCOMPARE(readTextFile(path), text);
  }

  void landmarkRecordReadsBack() {
    persona::test::TempDir tmp;
    ScanLandmarkRun run;
    run.tracker = "faceapi";
    run.trackerVersion = "face-api 1.7.15";
    run.readyInfo = "{}";
    ScanLandmarkItem a, b, f;
    a = {"bs000_N_N_0", tmp.path / "bs000" / "bs000_N_N_0.pts", LandmarkSource::Detected, 0.7, ""};
    b = {"bs000_E_HAPPY_0", tmp.path / "bs000" / "bs000_E_HAPPY_0.pts", LandmarkSource::Lm2Crop, 0,
         ""};
    f = {"bs001_N_N_0", {}, LandmarkSource::Failed, 0, "bs001_N_N_0.png: unreadable"};
    run.items = {a, b, f};
    writeLandmarkRecord(tmp.path, run, {});
    const ScanLandmarkRun back = readLandmarkRecord(tmp.path);
    QCOMPARE(back.tracker, run.tracker);
    QCOMPARE(back.trackerVersion, run.trackerVersion);
    QCOMPARE(back.items.size(), std::size_t{3});
    QCOMPARE(back.items[0].scan, a.scan);
    QCOMPARE(back.items[0].pts, std::filesystem::path("bs000_N_N_0.pts"));
    QVERIFY(back.items[1].source == LandmarkSource::Lm2Crop);
    QVERIFY(back.items[2].source == LandmarkSource::Failed);
    QCOMPARE(back.items[2].error, f.error);
    auto j = nlohmann::json::parse(readTextFile(landmarkRecordFile(tmp.path)));
    j["scans"][1]["source"] = "guess";
    writeFileAtomic(landmarkRecordFile(tmp.path), j.dump());
    expectError([&] { readLandmarkRecord(tmp.path); }, "landmarks.json", "scans[1].source");
    expectError([&] { readLandmarkRecord(tmp.path / "none"); }, "landmarks.json");
  }
};

QTEST_APPLESS_MAIN(TestTrackCalibration)
#include "test_track_calibration.moc"
