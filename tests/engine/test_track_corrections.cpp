// Hand corrections of a track's landmarks (persona/track/corrections.h): exact at keyframes,
// linear between two keyframes of the same face and point, a linear fade over `falloff`
// frames beyond the first and last one, faces and points kept apart, untracked frames left
// alone, and the file format's checks.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/track/corrections.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::expectError;

namespace {
constexpr int kFrames = 40;

// Point i of face `face` on frame f: every point moves every frame, so an offset carried from
// a keyframe differs from the keyframe's absolute position.
Point2 tracked(int face, int f, int i) {
  return {10.0 + 3.0 * i + 0.5 * f + 200.0 * face, 100.0 + 2.0 * i - 0.25 * f};
}

// Two faces over 40 frames; face 0 is not found on frames 13 and 14, face 1 only on frames
// 5..34.
Track twoFaces() {
  Track t;
  t.tracker = "test";
  t.video = {"clip.avi", 25.0, 640, 480, kFrames};
  for (int id = 0; id < 2; ++id) {
    FaceTrack face;
    face.id = id;
    face.label = "person " + std::to_string(id + 1);
    for (int f = 0; f < kFrames; ++f) {
      if (id == 1 && (f < 5 || f > 34)) continue;
      TrackFrame tf;
      tf.index = f;
      tf.time = f / 25.0;
      tf.success = !(id == 0 && (f == 13 || f == 14));
      tf.confidence = tf.success ? 0.9 : 0.0;
      if (tf.success)
        for (int i = 0; i < ibug::kCount; ++i) tf.points.push_back(tracked(id, f, i));
      face.frames.push_back(std::move(tf));
    }
    t.faces.push_back(std::move(face));
  }
  return t;
}

TrackCorrection at(int face, int frame, int point, Point2 position) {
  TrackCorrection c;
  c.face = face;
  c.frame = frame;
  c.point = point;
  c.position = position;
  return c;
}

const Point2& pointOf(const Track& t, int face, int frame, int i) {
  return t.faces[static_cast<std::size_t>(face)].find(frame)->points[static_cast<std::size_t>(i)];
}

void near(const Point2& a, const Point2& b) {
  QVERIFY2((a - b).norm() < 1e-9,
           qPrintable(QString("(%1, %2) vs (%3, %4)").arg(a.x()).arg(a.y()).arg(b.x()).arg(b.y())));
}
}  // namespace

class TestTrackCorrections : public QObject {
  Q_OBJECT
 private slots:
  // Point 30 of face 0 corrected on frames 10 (offset (4, -2)) and 20 (offset (-6, 8)).
  void exactAtKeyframesAndLinearBetween() {
    const Track t = twoFaces();
    TrackCorrections c;
    c.points = {at(0, 20, 30, tracked(0, 20, 30) + Point2(-6, 8)),
                at(0, 10, 30, tracked(0, 10, 30) + Point2(4, -2))};
    CorrectionSummary s;
    const Track out = correctTrack(t, c, &s);
    // Exactly the corrected position at the keyframes (the order of the list does not matter).
    QCOMPARE(pointOf(out, 0, 10, 30), c.points[1].position);
    QCOMPARE(pointOf(out, 0, 20, 30), c.points[0].position);
    // Midway: the mean of the two offsets, on that frame's tracked point.
    near(pointOf(out, 0, 15, 30), tracked(0, 15, 30) + Point2(-1, 3));
    // 2/10 of the way: 0.8 (4, -2) + 0.2 (-6, 8).
    near(pointOf(out, 0, 12, 30), tracked(0, 12, 30) + Point2(2, 0));
    near(pointOf(out, 0, 19, 30), tracked(0, 19, 30) + Point2(4, -2) * 0.1 + Point2(-6, 8) * 0.9);
    // Undetected frames between them are left alone.
    QVERIFY(!out.faces[0].find(13)->success);
    QVERIFY(out.faces[0].find(14)->points.empty());
    QCOMPARE(s.keyframes, 2);
    QCOMPARE(s.points, 2);
    // 10..20 without 13, 14 (9 frames), 9 frames before 10 (1..9) and 9 after 20 (21..29).
    QCOMPARE(s.frames, 9 + 9 + 9);
  }

  void fadesOverTheFalloff_data() {
    QTest::addColumn<int>("falloff");
    QTest::newRow("default 10") << TrackCorrections::kDefaultFalloff;
    QTest::newRow("3") << 3;
  }
  // One keyframe (frame 20, offset (10, -5)): at distance d the offset is (1 - d / N) of it;
  // from N on nothing. Checked at N - 1, N and N + 1 on both sides.
  void fadesOverTheFalloff() {
    QFETCH(int, falloff);
    const Track t = twoFaces();
    TrackCorrections c;
    c.falloff = falloff;
    const Point2 offset(10, -5);
    c.points = {at(0, 20, 48, tracked(0, 20, 48) + offset)};
    const Track out = correctTrack(t, c);
    const double n = falloff;
    for (int side : {-1, 1}) {
      near(pointOf(out, 0, 20 + side * (falloff - 1), 48),
           tracked(0, 20 + side * (falloff - 1), 48) + offset * (1.0 / n));
      QCOMPARE(pointOf(out, 0, 20 + side * falloff, 48), tracked(0, 20 + side * falloff, 48));
      QCOMPARE(pointOf(out, 0, 20 + side * (falloff + 1), 48),
               tracked(0, 20 + side * (falloff + 1), 48));
      near(pointOf(out, 0, 20 + side, 48), tracked(0, 20 + side, 48) + offset * (1.0 - 1.0 / n));
    }
  }

  // falloff 0: only the keyframe moves.
  void zeroFalloffMovesOnlyTheKeyframe() {
    const Track t = twoFaces();
    TrackCorrections c;
    c.falloff = 0;
    c.points = {at(0, 20, 48, {1, 2})};
    CorrectionSummary s;
    const Track out = correctTrack(t, c, &s);
    QCOMPARE(pointOf(out, 0, 20, 48), Point2(1, 2));
    QCOMPARE(pointOf(out, 0, 19, 48), tracked(0, 19, 48));
    QCOMPARE(pointOf(out, 0, 21, 48), tracked(0, 21, 48));
    QCOMPARE(s.frames, 1);
  }

  // The same point and frame corrected differently on two faces: each face gets its own,
  // and every point never corrected is unchanged on every frame of both faces.
  void facesAndPointsApart() {
    const Track t = twoFaces();
    TrackCorrections c;
    c.points = {at(0, 8, 33, tracked(0, 8, 33) + Point2(5, 0)),
                at(1, 8, 33, tracked(1, 8, 33) + Point2(0, -7))};
    const Track out = correctTrack(t, c);
    near(pointOf(out, 0, 10, 33), tracked(0, 10, 33) + Point2(5, 0) * 0.8);
    near(pointOf(out, 1, 10, 33), tracked(1, 10, 33) + Point2(0, -7) * 0.8);
    // Face 1 starts at frame 5: its fade stops there; face 0's goes on to frame 0 (d = 8).
    near(pointOf(out, 0, 0, 33), tracked(0, 0, 33) + Point2(5, 0) * 0.2);
    QVERIFY(!out.faces[1].find(4));
    for (std::size_t k = 0; k < 2; ++k)
      for (std::size_t f = 0; f < t.faces[k].frames.size(); ++f) {
        const TrackFrame& a = t.faces[k].frames[f];
        const TrackFrame& b = out.faces[k].frames[f];
        QCOMPARE(b.index, a.index);
        QCOMPARE(b.success, a.success);
        QCOMPARE(b.points.size(), a.points.size());
        for (std::size_t i = 0; i < a.points.size(); ++i)
          if (i != 33) QCOMPARE(b.points[i], a.points[i]);
      }
    // The input track is not touched.
    QCOMPARE(pointOf(t, 0, 8, 33), tracked(0, 8, 33));
  }

  void refusesWhatDoesNotFitTheTrack() {
    const Track t = twoFaces();
    auto with = [&](TrackCorrection x) {
      TrackCorrections c;
      c.file = "fix.json";
      c.points = {at(0, 1, 1, {1, 1}), x};
      return c;
    };
    expectError(
        [&] {
          correctTrack(t, with(at(2, 3, 4, {1, 1})));
        },
        "fix.json", "points[1].face: the track has no face 2");
    expectError(
        [&] {
          correctTrack(t, with(at(0, kFrames, 4, {1, 1})));
        },
        "points[1].frame", "beyond the video's 40 frames");
    expectError(
        [&] {
          correctTrack(t, with(at(0, 13, 4, {1, 1})));
        },
        "points[1].frame", "face 0 is not tracked on frame 13");
    expectError(
        [&] {
          correctTrack(t, with(at(1, 2, 4, {1, 1})));
        },
        "points[1].frame", "face 1 is not tracked on frame 2");
    expectError(
        [&] {
          correctTrack(t, with(at(0, 3, 68, {1, 1})));
        },
        "points[1].point", "not one of the 68");
    expectError(
        [&] {
          correctTrack(t, with(at(0, 3, 4, {std::nan(""), 1})));
        },
        "points[1].position", "not finite");
    expectError(
        [&] {
          correctTrack(t, with(at(0, 1, 1, {2, 2})));
        },
        "points[1].point", "corrected twice");
  }

  void fileRoundTripAndErrors() {
    QTemporaryDir d;
    const QString qfile = d.filePath("fix.json");
    const std::string file = qfile.toStdString();
    TrackCorrections c;
    c.track = "actor.track.json";
    c.falloff = 7;
    c.points = {at(0, 3, 5, {1.25, -2.5}), at(1, 9, 67, {640.125, 0.0})};
    c.points[0].author = "ana";
    c.points[0].at = "2026-12-15T10:00:00.000Z";
    writeCorrections(file, c);
    const TrackCorrections r = readCorrections(file);
    QCOMPARE(r.file, file);
    QCOMPARE(r.track, c.track);
    QCOMPARE(r.falloff, 7);
    QCOMPARE(r.points.size(), std::size_t(2));
    QCOMPARE(r.points[0].position, c.points[0].position);
    QCOMPARE(r.points[0].author, std::string("ana"));
    QCOMPARE(r.points[1].point, 67);
    QCOMPARE(r.points[1].at, std::string());
    QCOMPARE(serializeCorrections(r), serializeCorrections(c));

    const std::string head = R"({"format": "persona-track-corrections", "version": 1, "points": [)";
    auto parse = [&](const std::string& points) { parseCorrections(head + points + "]}", file); };
    expectError([&] { parse(R"({"face": 0, "frame": 1, "point": 68, "position": [1, 2]})"); },
                "points[0].point", "0..67");
    expectError([&] { parse(R"({"face": 0, "frame": -1, "point": 3, "position": [1, 2]})"); },
                "points[0].frame");
    expectError([&] { parse(R"({"face": 0, "frame": 1, "point": 3, "position": [1]})"); },
                "points[0].position", "expected 2 numbers");
    expectError([&] { parse(R"({"face": 0, "frame": 1, "point": 3, "position": [1, 1e400]})"); },
                qfile);
    expectError([&] { parse(R"({"face": 0, "point": 3, "position": [1, 2]})"); }, "points[0].frame",
                "missing");
    expectError(
        [&] {
          parseCorrections(R"({"format": "persona-track-corrections", "version": 2, "points": []})",
                           file);
        },
        "newer version", "version 2");
    expectError([&] { parseCorrections(R"({"format": "persona-track", "version": 1})", file); },
                "not a track corrections file");
    expectError([&] { parseCorrections("{\"format\": \"persona-track-corr", file); }, qfile,
                "not valid JSON");
    // A NaN never reaches a file.
    c.points[1].position.x() = std::nan("");
    expectError([&] { writeCorrections(file, c); }, "points[1].position", "not finite");
    QCOMPARE(readCorrections(file).points.size(), std::size_t(2));
  }
};

QTEST_GUILESS_MAIN(TestTrackCorrections)
#include "test_track_corrections.moc"
