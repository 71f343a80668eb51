// End-to-end: the tracking subcommands of the persona tool (import, track-info, track,
// overlay) run as a user runs them, with exit codes, --json keys and files written.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "persona/track/calibration.h"
#include "persona/track/track.h"
#include "support/calibration_fixture.h"
#include "support/fake_plugin.h"
#include "support/test_support.h"

namespace {
const QString kData = QString(PERSONA_TEST_DATA) + "/track/";

using persona::test::CliResult;
using persona::test::runCli;

// A small real video file (MJPG .avi) of grey frames.
QString writeVideo(const QString& dir, int frames) {
  const QString path = dir + "/grey.avi";
  cv::VideoWriter w(path.toStdString(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                    {400, 300});
  for (int i = 0; i < frames; ++i) w.write(cv::Mat(300, 400, CV_8UC3, cv::Scalar(90, 100, 110)));
  return path;
}
}  // namespace

class TestTrackCli : public QObject {
  Q_OBJECT
 private slots:
  void importEachFormatThenInfo_data() {
    QTest::addColumn<QString>("kind");
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("faces");
    QTest::addColumn<int>("success");
    QTest::newRow("openface") << "openface"
                              << "openface.csv" << 1 << 2;
    QTest::newRow("mediapipe") << "mediapipe"
                               << "mediapipe.json" << 1 << 2;
    QTest::newRow("pts") << "pts"
                         << "pts_seq" << 1 << 3;
    QTest::newRow("faceapi") << "faceapi"
                             << "faceapi.json" << 2 << 3;
  }
  void importEachFormatThenInfo() {
    QFETCH(QString, kind);
    QFETCH(QString, file);
    QFETCH(int, faces);
    QFETCH(int, success);
    QTemporaryDir dir;
    const QString out = dir.path() + "/t.json";
    const CliResult r = runCli({"import", "--from", kind, kData + file, "--out", out, "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    QCOMPARE(r.json()["faces"].toArray().size(), faces);
    QCOMPARE(r.json()["faces"].toArray()[0].toObject()["success"].toInt(), success);
    const CliResult info = runCli({"track-info", out, "--json"});
    QVERIFY2(info.exitCode == 0, info.err.toUtf8().constData());
    const QJsonObject j = info.json();
    QCOMPARE(j["tracker"].toString(), kind);
    QVERIFY(j["complete"].toBool());
    const QJsonObject f0 = j["faces"].toArray()[0].toObject();
    for (const char* key : {"id", "label", "frames", "success", "success_rate", "detected",
                            "followed", "imported", "mean_confidence", "jitter", "jitter_samples"})
      QVERIFY2(f0.contains(key), key);
    QCOMPARE(f0["success"].toInt(), success);
    QVERIFY(runCli({"track-info", out, "--smooth", "--json"}).json()["smoothed"].toBool());
  }

  void malformedImportNamesLineAndColumn() {
    QTemporaryDir dir;
    const CliResult r =
        runCli({"import", "--from", "openface", kData + "openface_text_in_number.csv", "--out",
                dir.path() + "/t.json"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("openface_text_in_number.csv:4:") && r.err.contains("'x_3'"),
             r.err.toUtf8().constData());
    QVERIFY(!QFile::exists(dir.path() + "/t.json"));
  }

  void badCommandLinesExit2() {
    QTemporaryDir dir;
    const QString video = writeVideo(dir.path(), 2);
    QCOMPARE(
        runCli({"track", video, "--out", dir.path() + "/t.json", "--face", "tallest"}).exitCode, 2);
    QCOMPARE(
        runCli({"track", video, "--out", dir.path() + "/t.json", "--face", "box=1,2,0,4"}).exitCode,
        2);
    // A frame to follow from needs the face chosen by its box there.
    const CliResult at =
        runCli({"track", video, "--out", dir.path() + "/t.json", "--face-at", "1"});
    QCOMPARE(at.exitCode, 2);
    QVERIFY2(at.err.contains("--face-at") && at.err.contains("NearestBox"), qPrintable(at.err));
    QCOMPARE(
        runCli({"import", "--from", "dlib", kData + "openface.csv", "--out", "x.json"}).exitCode,
        2);
  }

  void trackWithAPluginAndOverlay() {
    QTemporaryDir dir;
    persona::test::writeFakePlugin(dir.path() + "/plugins", "fake", "ok", -1);
    const QString video = writeVideo(dir.path(), 6);
    const QString out = dir.path() + "/t.json";
    const CliResult r =
        runCli({"track", video, "--out", out, "--plugins", dir.path() + "/plugins", "--plugin",
                "fake", "--face", "box=90,70,220,160", "--every", "4", "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    const QJsonObject j = r.json();
    QCOMPARE(j["frames"].toInt(), 6);
    QCOMPARE(j["detect_calls"].toInt(), 2);
    QCOMPARE(j["landmark_calls"].toInt(),
             4 + 2);  // followed frames + refinement after each detection
    QVERIFY(j["complete"].toBool());
    for (const char* key :
         {"video", "out", "plugin", "faces", "scene_cuts", "lost", "seconds", "fps",
          "kept_undetected", "followed_back", "border_detections", "unconfirmed"})
      QVERIFY2(j.contains(key), key);
    QCOMPARE(j["detect_pad"].toDouble(), 0.25);
    QCOMPARE(j["max_undetected"].toDouble(), 3.0);
    QVERIFY(!j["mirror"].toBool());
    const persona::Track t = persona::readTrack(out.toStdString());
    QCOMPARE(t.video.frameCount, 6);
    QCOMPARE(t.faces[0].successCount(), 6);
    // The loop's options reach it from the command line. (--mirror's averaging is checked in
    // test_track; the fake plugin's ring of points is no face, so its mirror points scramble
    // it: here only that every landmark call is made twice.)
    const CliResult m = runCli({"track", video, "--out", dir.path() + "/m.json", "--plugins",
                                dir.path() + "/plugins", "--plugin", "fake", "--face",
                                "box=90,70,220,160", "--every", "4", "--mirror", "--detect-pad",
                                "0", "--max-undetected", "1.5", "--json"});
    QVERIFY2(m.exitCode == 0, m.err.toUtf8().constData());
    QVERIFY(m.json()["landmark_calls"].toInt() % 2 == 0);
    QVERIFY(m.json()["landmark_calls"].toInt() >= 2 * (4 + 2));
    QVERIFY(m.json()["mirror"].toBool());
    QCOMPARE(m.json()["detect_pad"].toDouble(), 0.0);
    QCOMPARE(m.json()["max_undetected"].toDouble(), 1.5);
    for (const QStringList& bad : {QStringList{"--detect-pad", "3"}, {"--max-undetected", "-1"}}) {
      const CliResult b =
          runCli(QStringList{"track", video, "--out", dir.path() + "/b.json", "--plugins",
                             dir.path() + "/plugins", "--plugin", "fake"} +
                 bad);
      QCOMPARE(b.exitCode, 2);
      QVERIFY2(b.err.contains(bad[0]), qPrintable(b.err));
    }
    // Chosen in frame 3: followed from there both ways, the same six frames.
    const QString out3 = dir.path() + "/t3.json";
    const CliResult r3 =
        runCli({"track", video, "--out", out3, "--plugins", dir.path() + "/plugins", "--plugin",
                "fake", "--face", "box=90,70,220,160", "--face-at", "3", "--json"});
    QVERIFY2(r3.exitCode == 0, r3.err.toUtf8().constData());
    QCOMPARE(r3.json()["face_at"].toInt(), 3);
    QCOMPARE(r3.json()["frames"].toInt(), 6);
    const persona::Track t3 = persona::readTrack(out3.toStdString());
    QCOMPARE(t3.faces[0].successCount(), 6);
    QVERIFY(t3.faces[0].frames[3].source == persona::FrameSource::Detected);
    QVERIFY(t3.faces[0].frames[0].source == persona::FrameSource::Followed);
    // A frame the video does not have: bad data, named.
    const CliResult r9 =
        runCli({"track", video, "--out", out3, "--plugins", dir.path() + "/plugins", "--plugin",
                "fake", "--face", "box=90,70,220,160", "--face-at", "9"});
    QCOMPARE(r9.exitCode, 3);
    QVERIFY2(r9.err.contains("no frame 9") && r9.err.contains("it has 6"), qPrintable(r9.err));
    const CliResult o =
        runCli({"overlay", out, "--out", dir.path() + "/frames", "--frames", "1-4:3", "--json"});
    QVERIFY2(o.exitCode == 0, o.err.toUtf8().constData());
    QCOMPARE(o.json()["frames_written"].toInt(), 2);
    QVERIFY(QFile::exists(dir.path() + "/frames/frame_000001.png"));
    QVERIFY(QFile::exists(dir.path() + "/frames/frame_000004.png"));
    const CliResult v = runCli({"overlay", out, "--out", dir.path() + "/overlay.avi", "--json"});
    QVERIFY2(v.exitCode == 0, v.err.toUtf8().constData());
    QCOMPARE(v.json()["frames_written"].toInt(), 6);
    cv::VideoCapture back((dir.path() + "/overlay.avi").toStdString());
    QVERIFY(back.isOpened());
    QCOMPARE(static_cast<int>(back.get(cv::CAP_PROP_FRAME_COUNT)), 6);
  }

  void trackThroughACalibration() {
    // A calibration of the fake tracker; the tracked points go through it.
    QTemporaryDir dir;
    persona::test::writeFakePlugin(dir.path() + "/plugins", "fake", "ok", -1);
    persona::TrackerCalibration cal = persona::test::fakeTrackerCalibration("fake");
    const std::string calFile = (dir.path() + "/fake.cal.json").toStdString();
    persona::writeCalibration(calFile, cal);
    const QString video = writeVideo(dir.path(), 3);
    const QString raw = dir.path() + "/raw.json", out = dir.path() + "/cal.json";
    const QStringList common = {"--plugins", dir.path() + "/plugins", "--plugin", "fake",
                                "--face",    "box=90,70,220,160"};
    QCOMPARE(runCli(QStringList{"track", video, "--out", raw} + common).exitCode, 0);
    const CliResult r = runCli(QStringList{"track", video, "--out", out, "--calibration",
                                           QString::fromStdString(calFile), "--json"} +
                               common);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(r.json()["calibration"].toString().toStdString(), cal.identity());
    const persona::Track a = persona::readTrack(raw.toStdString());
    const persona::Track b = persona::readTrack(out.toStdString());
    QCOMPARE(b.calibration, cal.identity());
    for (std::size_t f = 0; f < a.faces[0].frames.size(); ++f) {
      const persona::Points2 want = persona::calibratePoints(cal, a.faces[0].frames[f].points);
      for (std::size_t i = 0; i < want.size(); ++i)
        QVERIFY((b.faces[0].frames[f].points[i] - want[i]).norm() < 2e-3);
      QVERIFY((b.faces[0].frames[f].points[30] - a.faces[0].frames[f].points[30]).norm() > 0.1);
    }
    // Another plugin's calibration: refused before any frame is tracked.
    cal.tracker = "faceapi";
    persona::writeCalibration(calFile, cal);
    const QString none = dir.path() + "/none.json";
    const CliResult bad = runCli(QStringList{"track", video, "--out", none, "--calibration",
                                             QString::fromStdString(calFile)} +
                                 common);
    QCOMPARE(bad.exitCode, 3);
    QVERIFY2(bad.err.contains("'faceapi'") && bad.err.contains("fake's"), qPrintable(bad.err));
    QVERIFY(!QFile::exists(none));
  }

  void crashingPluginKeepsTheFramesDone() {
    QTemporaryDir dir;
    persona::test::writeFakePlugin(dir.path(), "crashy", "crash", 3);
    const QString video = writeVideo(dir.path(), 8);
    const QString out = dir.path() + "/t.json";
    const CliResult r =
        runCli({"track", video, "--out", out, "--plugins", dir.path(), "--plugin", "crashy"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("plugin 'crashy' at frame 3") && r.err.contains("crashed"),
             r.err.toUtf8().constData());
    const persona::Track t = persona::readTrack(out.toStdString());
    QCOMPARE(t.faces[0].frames.size(), std::size_t(3));
    QCOMPARE(t.faces[0].successCount(), 3);
    QVERIFY(!t.incomplete.empty());
    const CliResult info = runCli({"track-info", out, "--json"});
    QVERIFY(!info.json()["complete"].toBool());
  }

  void interruptKeepsTheFramesDone() {
    QTemporaryDir dir;
    persona::test::writeFakePlugin(dir.path(), "stuck", "hang", 3);
    const QString video = writeVideo(dir.path(), 8);
    const QString out = dir.path() + "/t.json";
    QProcess p;
    p.start(persona::test::cliPath(), {"track", video, "--out", out, "--plugins", dir.path(),
                                       "--plugin", "stuck", "--timeout", "60"});
    QVERIFY(p.waitForStarted());
    // Frames 0-2 take a fraction of a second (more on a loaded machine); then the plugin
    // hangs until we interrupt.
    QTRY_VERIFY_WITH_TIMEOUT(QFile::exists(dir.path() + "/stuck/hanging"), 120000);
    p.terminate();  // SIGTERM: handled like Ctrl-C
    QVERIFY(p.waitForFinished(10000));
    QCOMPARE(p.exitCode(), 130);
    const persona::Track t = persona::readTrack(out.toStdString());
    QCOMPARE(t.faces[0].successCount(), 3);
  }
};

QTEST_GUILESS_MAIN(TestTrackCli)
#include "test_track_cli.moc"
