// The human plugin (plugins/human, @vladmandic/human) end to end: `persona track --plugin
// human` on the first Megamind frames keeps the 478 mesh points and the head pose, its 68
// points are the mesh mapped by the MediaPipe map and lie on the face face-api finds; by
// identity it finds Megamind's two characters, each where face-api's identity track has it
// (human's own identity threshold); and a real human plugin that dies half-way is reported
// with the frames done kept.
// Needs the plugin's npm packages (`npm ci` in plugins/human) and opencv-doc's Megamind.avi.
#include <QDir>
#include <QFile>
#include <QtTest>
#include <filesystem>
#include <fstream>

#include "persona/track/importers.h"
#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;
using persona::test::TempDir;

namespace {
const QString kVideo = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";
const std::filesystem::path kHuman = PERSONA_SOURCE_DIR "/plugins/human";
QString str(const std::filesystem::path& p) { return QString::fromStdString(p.string()); }
}  // namespace

class TestTrackHuman : public QObject {
  Q_OBJECT
 private slots:
  void init() {
    if (!std::filesystem::exists(kHuman / "node_modules"))
      QSKIP("plugins/human has no node_modules: run npm ci there");
    if (!QFile::exists(kVideo)) QSKIP("Megamind.avi not installed (Debian package opencv-doc)");
  }

  void tracksMegamindWithMeshAndPose() {
    TempDir dir;
    const auto human = dir.path / "human.json", faceapi = dir.path / "faceapi.json";
    auto r = runCli({"track", kVideo, "--plugin", "human", "--max-frames", "24", "--out",
                     str(human), "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("\"plugin\":\"human\"") || r.out.contains("\"plugin\": \"human\""),
             qPrintable(r.out));
    r = runCli({"track", kVideo, "--plugin", "faceapi", "--max-frames", "24", "--out", str(faceapi),
                "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const Track t = readTrack(human), ref = readTrack(faceapi);
    QCOMPARE(t.tracker, std::string("human"));
    QCOMPARE(t.meshScheme, std::string(kMediaPipeMeshScheme));
    QCOMPARE(t.faces.size(), std::size_t(1));
    int success = 0, followed = 0, compared = 0;
    for (const TrackFrame& f : t.faces[0].frames) {
      if (!f.success) continue;
      ++success;
      followed += f.source == FrameSource::Followed;
      QCOMPARE(f.mesh.size(), std::size_t(478));
      QCOMPARE(ibugFromMediaPipe(f.mesh), f.points);
      QVERIFY2(f.pose && f.pose->source == "human", "every tracked frame carries human's pose");
      QVERIFY2(f.pose->rotation.cwiseAbs().maxCoeff() < 1.6, "angles in radians");
      // On the face face-api finds: centroids within a fifth of face-api's eye-corner distance.
      const TrackFrame* g = ref.faces.empty() ? nullptr : ref.faces[0].find(f.index);
      if (!g || !g->success) continue;
      Point2 a = Point2::Zero(), b = Point2::Zero();
      for (int k = 0; k < 68; ++k) {
        a += f.points[static_cast<std::size_t>(k)] / 68.0;
        b += g->points[static_cast<std::size_t>(k)] / 68.0;
      }
      const double eyes = (g->points[36] - g->points[45]).norm();
      QVERIFY2((a - b).norm() < 0.2 * eyes, qPrintable(QString("frame %1: %2 px apart (eyes %3 px)")
                                                           .arg(f.index)
                                                           .arg((a - b).norm())
                                                           .arg(eyes)));
      ++compared;
    }
    QVERIFY2(success >= 20, qPrintable(QString::number(success)));
    QVERIFY2(followed >= success / 2, "human follows between detections");
    QVERIFY2(compared >= 15, qPrintable(QString::number(compared)));
  }

  // The two characters by human's 1024-d descriptors: with face-api's threshold (0.55,
  // --identity-threshold 0.55) they split into several persons, with the manifest's own two;
  // each person's frames are those of one of face-api's two persons (the box centres within
  // half the eye distance of its points' centre).
  void identityFindsTheTwoCharacters() {
    TempDir dir;
    const auto human = dir.path / "human.json", faceapi = dir.path / "faceapi.json",
               strict = dir.path / "strict.json";
    auto r = runCli({"track", kVideo, "--plugin", "human", "--face", "identity", "--out",
                     str(human), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"track", kVideo, "--plugin", "faceapi", "--face", "identity", "--out", str(faceapi),
                "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"track", kVideo, "--plugin", "human", "--face", "identity", "--identity-threshold",
                "0.55", "--out", str(strict), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(readTrack(strict).faces.size() > 2,
             qPrintable(QString::number(readTrack(strict).faces.size())));
    const Track t = readTrack(human), ref = readTrack(faceapi);
    QCOMPARE(ref.faces.size(), std::size_t(2));
    QCOMPARE(t.faces.size(), std::size_t(2));
    std::vector<int> matchedTo;
    for (const FaceTrack& person : t.faces) {
      std::vector<int> votes(ref.faces.size(), 0);
      int tracked = 0;
      for (const TrackFrame& f : person.frames) {
        if (!f.success) continue;
        ++tracked;
        const Point2 c = Box::around(f.points).center();
        for (std::size_t k = 0; k < ref.faces.size(); ++k) {
          const TrackFrame* g = ref.faces[k].find(f.index);
          if (!g || !g->success) continue;
          const double eyes = (g->points[36] - g->points[45]).norm();
          votes[k] += (Box::around(g->points).center() - c).norm() < 0.5 * eyes;
        }
      }
      const auto best = std::max_element(votes.begin(), votes.end()) - votes.begin();
      const QString what = QString("%1: %2 frames, %3 and %4 on face-api's persons")
                               .arg(QString::fromStdString(person.label))
                               .arg(tracked)
                               .arg(votes[0])
                               .arg(votes[1]);
      qInfo("%s", qPrintable(what));
      QVERIFY2(tracked >= 90, qPrintable(what));
      QVERIFY2(votes[static_cast<std::size_t>(best)] >= 0.95 * tracked, qPrintable(what));
      QVERIFY2(votes[static_cast<std::size_t>(1 - best)] == 0, qPrintable(what));
      matchedTo.push_back(static_cast<int>(best));
    }
    QVERIFY2(matchedTo[0] != matchedTo[1], "both persons are one character");
  }

  // The real plugin, wrapped so that it exits after its fifth answer (ready + 4 frames).
  void pluginDyingHalfWayIsReported() {
    TempDir dir;
    const auto plugin = dir.path / "plugins" / "dying";
    std::filesystem::create_directories(plugin);
    std::ofstream(plugin / "plugin.json") << R"({"name": "dying", "kind": "tracker",
      "protocol": 1, "command": ["node", "wrap.js"], "operations": ["detect", "landmarks"],
      "outputs": {"scheme": "mediapipe478", "points": 478}, "crop_size": 256})";
    std::ofstream(plugin / "wrap.js")
        << "'use strict';\nlet n = 0;\nconst write = process.stdout.write.bind(process.stdout);\n"
           "process.stdout.write = (s, ...a) => {\n"
           "  if (++n > 5) { process.stderr.write('dying on purpose\\n'); process.exit(9); }\n"
           "  return write(s, ...a);\n};\nrequire("
        << jsQuote((kHuman / "tracker.js").string()) << ");\n";
    const auto out = dir.path / "t.json";
    const auto r = runCli({"track", kVideo, "--plugins", str(dir.path / "plugins"), "--plugin",
                           "dying", "--max-frames", "20", "--every", "1", "--out", str(out)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("plugin 'dying' at frame") && r.err.contains("crashed") &&
                 r.err.contains("exit code 9") && r.err.contains("dying on purpose"),
             qPrintable(r.err));
    const Track t = readTrack(out);
    QVERIFY2(!t.incomplete.empty(), "the track says where it stopped");
    // --every 1: a detection and a refinement per frame, so 2 or 3 frames are done.
    QVERIFY2(t.faces[0].frames.size() >= 2 && t.faces[0].frames.size() <= 4,
             qPrintable(QString::number(t.faces[0].frames.size())));
  }

 private:
  static std::string jsQuote(const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      q += c;
    }
    return q + "\"";
  }
};

QTEST_GUILESS_MAIN(TestTrackHuman)
#include "test_track_human.moc"
