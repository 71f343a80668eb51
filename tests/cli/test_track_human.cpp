// The human plugin (plugins/human, @vladmandic/human) end to end: `persona track --plugin
// human` on the first Megamind frames keeps the 478 mesh points and the head pose, its 68
// points are the mesh mapped by the MediaPipe map and lie on the face face-api finds; and a
// real human plugin that dies half-way is reported with the frames done kept.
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
