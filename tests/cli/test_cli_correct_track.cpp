// persona correct-track: the engine's correctTrack on files (same track bytes), --falloff,
// the --json summary, and exit codes for bad corrections (3, naming the file and field) and
// bad command lines (2); build's --falloff without --corrections is a usage error; the studio
// workspace's corrections of a track (--workspace), as the studio applies them.
#include <QtTest>
#include <filesystem>

#include "persona/core/files.h"
#include "persona/track/corrections.h"
#include "persona/workspace/workspace.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

namespace {
Track smallTrack() {
  Track t;
  t.tracker = "test";
  t.video = {"clip.avi", 25.0, 320, 240, 30};
  FaceTrack face;
  face.id = 0;
  face.label = "person 1";
  for (int f = 0; f < 30; ++f) {
    TrackFrame tf;
    tf.index = f;
    tf.time = f / 25.0;
    tf.success = f != 7;
    tf.confidence = tf.success ? 0.8 : 0.0;
    if (tf.success)
      for (int i = 0; i < ibug::kCount; ++i) tf.points.emplace_back(50.0 + 2 * i + f, 60.0 + i);
    face.frames.push_back(std::move(tf));
  }
  t.faces.push_back(std::move(face));
  return t;
}
}  // namespace

class TestCliCorrectTrack : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path track_, fix_;
  TrackCorrections corrections_;

 private slots:
  void initTestCase() {
    track_ = tmp_.path / "t.track.json";
    fix_ = tmp_.path / "fix.json";
    writeTrack(track_, smallTrack());
    TrackCorrection a;
    a.face = 0;
    a.frame = 5;
    a.point = 36;
    a.position = {130.5, 90.25};
    TrackCorrection b = a;
    b.frame = 15;
    b.position = {140.0, 100.0};
    corrections_.points = {a, b};
    writeCorrections(fix_, corrections_);
  }

  void sameAsTheEngine() {
    for (int falloff : {-1, 2}) {
      const fs::path out = tmp_.path / ("out" + std::to_string(falloff) + ".track.json");
      QStringList args = {"correct-track", "--track", q(track_), "--corrections",
                          q(fix_),         "--out",   q(out),    "--json"};
      if (falloff >= 0) args << "--falloff" << QString::number(falloff);
      const auto r = runCli(args);
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
      TrackCorrections c = corrections_;
      if (falloff >= 0) c.falloff = falloff;
      CorrectionSummary s;
      const Track expected = correctTrack(readTrack(track_), c, &s);
      QVERIFY(readTextFile(out) == serializeTrack(expected));
      const auto j = r.json();
      QCOMPARE(j["falloff"].toInt(), c.falloff);
      QCOMPARE(j["points"].toInt(), 2);
      QCOMPARE(j["keyframes"].toInt(), 2);
      QCOMPARE(j["frames_changed"].toInt(), s.frames);
      QCOMPARE(j["out"].toString(), q(out));
      // Frames 5..15 without the untracked 7, and the fades: before frame 5 only frames 0..4
      // exist (falloff 10) or frame 4 (falloff 2); after 15 frames 16..24 or 16.
      QCOMPARE(s.frames, 10 + (falloff < 0 ? 5 + 9 : 1 + 1));
    }
  }

  // The studio keeps corrections in its workspace: --workspace applies those of this track that
  // still fit it (Workspace::currentTrackCorrections, what the studio's Build and Drive take),
  // and --write-corrections writes them out for build/drive --corrections.
  void fromTheStudioWorkspace() {
    const fs::path ws = tmp_.path / "w.persona-ws", out = tmp_.path / "ws.track.json",
                   written = tmp_.path / "ws.corrections.json";
    const Track t = readTrack(track_);
    {
      Workspace w = Workspace::create(ws, "ana");
      const Point2 p5 = t.faces[0].frames[5].points[36], p9 = t.faces[0].frames[9].points[40];
      w.correctTrackPoint(track_, 0, 5, 36, {130.5, 90.25}, std::nullopt, p5);
      // Made on an earlier tracking of the file: its tracked point is not this track's.
      w.correctTrackPoint(track_, 0, 9, 40, {10, 10}, std::nullopt, p9 + Point2(4, 0));
    }
    auto r = runCli({"correct-track", "--track", q(track_), "--workspace", q(ws),
                     "--write-corrections", q(written), "--out", q(out), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("frame 9, point 40") && r.err.contains("left out"), qPrintable(r.err));
    const TrackCorrections c = readCorrections(written);
    QCOMPARE(c.points.size(), std::size_t(1));
    QCOMPARE(c.points[0].frame, 5);
    QCOMPARE(c.points[0].author, std::string("ana"));
    QVERIFY(readTextFile(out) == serializeTrack(correctTrack(t, c)));
    QCOMPARE(r.json()["points"].toInt(), 1);
    QCOMPARE(r.json()["workspace"].toString(), q(ws));
    r = runCli({"correct-track", "--track", q(track_), "--workspace", q(ws), "--corrections",
                q(fix_), "--out", q(out)});
    QCOMPARE(r.exitCode, 2);  // one source of corrections
    r = runCli({"correct-track", "--track", q(track_), "--out", q(out)});
    QCOMPARE(r.exitCode, 2);
  }

  void errors() {
    const fs::path out = tmp_.path / "bad.track.json";
    auto run = [&](const std::string& text) {
      const fs::path bad = tmp_.path / "bad.json";
      writeFileAtomic(bad, text);
      return runCli({"correct-track", "--track", q(track_), "--corrections", q(bad), "--out",
                     q(out), "--quiet"});
    };
    const std::string head = R"({"format": "persona-track-corrections", "version": 1, "points": [)";
    auto r = run(head + R"({"face": 0, "frame": 5, "point": 68, "position": [1, 2]}]})");
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("bad.json") && r.err.contains("points[0].point"), qPrintable(r.err));
    r = run(head + R"({"face": 3, "frame": 5, "point": 6, "position": [1, 2]}]})");
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("points[0].face") && r.err.contains("no face 3"), qPrintable(r.err));
    r = run(head + R"({"face": 0, "frame": 30, "point": 6, "position": [1, 2]}]})");
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("points[0].frame") && r.err.contains("30 frames"), qPrintable(r.err));
    r = run(head + R"({"face": 0, "frame": 7, "point": 6, "position": [1, 2]}]})");
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("not tracked on frame 7"), qPrintable(r.err));
    r = run("{\"format\": \"persona-track-corrections\", \"vers");
    QCOMPARE(r.exitCode, 3);
    QVERIFY(!fs::exists(out));

    r = runCli({"correct-track", "--track", q(track_), "--corrections", q(fix_)});
    QCOMPARE(r.exitCode, 2);  // no --out
    r = runCli({"correct-track", "--track", q(track_), "--corrections", q(fix_), "--out", q(out),
                "--falloff", "-1"});
    QCOMPARE(r.exitCode, 2);
    r = runCli({"correct-track", "--help"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(r.out.contains("--falloff"));
    r = runCli({"build", "--help"});
    QVERIFY(r.out.contains("--corrections"));
    r = runCli({"build", "--model", q(fix_), "--track", q(track_), "--out", q(out), "--falloff",
                "3", "--quiet"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--falloff needs --corrections"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCliCorrectTrack)
#include "test_cli_correct_track.moc"
