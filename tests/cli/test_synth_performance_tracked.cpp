// The real tracker in the loop: `persona track` (face-api plugin) on a video rendered by
// `persona synth-performance` finds the face in every frame, near the generator's truth.
// Needs the plugin's npm packages (`npm ci` in plugins/faceapi).
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;
using persona::test::TempDir;

namespace {
QString str(const std::filesystem::path& p) { return QString::fromStdString(p.string()); }
}  // namespace

class TestSynthPerformanceTracked : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    if (!std::filesystem::exists(PERSONA_SOURCE_DIR "/plugins/faceapi/node_modules"))
      QSKIP("plugins/faceapi has no node_modules: run npm ci there");
  }

  void trackerFindsTheRenderedFace() {
    TempDir dir;
    const auto script = dir.path / "s.json";
    std::ofstream(script) << R"({"fps": 25, "duration": 4.0, "events": [
      {"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.9, "end": 2.2},
      {"class": "LFAU_26", "onset": 2.2, "apex": 2.5, "offset": 3.1, "end": 3.4}]})";
    const auto video = dir.path / "perf.avi", truth = dir.path / "truth.json",
               tracked = dir.path / "tracked.json";
    auto r = runCli({"synth-performance", "--subject", "3", "--script", str(script), "--video",
                     str(video), "--truth", str(truth), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"track", str(video), "--out", str(tracked), "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const Track t = readTrack(tracked);
    QCOMPARE(t.faces.size(), std::size_t(1));
    QCOMPARE(t.video.frameCount, 100);
    QFile f(str(truth));
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonArray frames = QJsonDocument::fromJson(f.readAll()).object()["frames"].toArray();
    // Per frame: is the tracked face the rendered one (centroid within 15 % of the
    // outer-eye-corner distance, spread within 0.8-1.25 of the truth's), and how far are
    // the points from the noise-free truth, in percent of that distance.
    std::vector<bool> onFace(100, false);
    double mouthError = 0, allError = 0;
    int errorFrames = 0;
    for (const auto& tf : t.faces[0].frames) {
      if (!tf.success) continue;
      const QJsonArray p = frames[tf.index].toObject()["landmarks_image"].toArray();
      Points2 truthPoints;
      for (const auto& q : p)
        truthPoints.emplace_back(q.toArray()[0].toDouble(), q.toArray()[1].toDouble());
      const double eyes = (truthPoints[36] - truthPoints[45]).norm();
      Point2 ct = Point2::Zero(), cp = Point2::Zero();
      for (int i = 0; i < ibug::kCount; ++i) {
        ct += truthPoints[i] / ibug::kCount;
        cp += tf.points[i] / ibug::kCount;
      }
      double st = 0, sp = 0, frameMouth = 0, frameAll = 0;
      for (int i = 0; i < ibug::kCount; ++i) {
        st += (truthPoints[i] - ct).squaredNorm();
        sp += (tf.points[i] - cp).squaredNorm();
        const double e = 100.0 * (tf.points[i] - truthPoints[i]).norm() / eyes;
        frameAll += e / ibug::kCount;
        if (i >= 48) frameMouth += e / 20;
      }
      const double spread = std::sqrt(sp / st);
      onFace[tf.index] = (cp - ct).norm() < 0.15 * eyes && spread > 0.8 && spread < 1.25;
      if (!onFace[tf.index]) continue;
      mouthError += frameMouth;
      allError += frameAll;
      ++errorFrames;
    }
    const int found = static_cast<int>(std::count(onFace.begin(), onFace.end(), true));
    qInfo(
        "face-api on the rendered performance: %d/100 frames with landmarks, %d on the rendered "
        "face; "
        "there, mean point error %.2f %% of the eye distance (mouth %.2f %%)",
        t.faces[0].successCount(), found, allError / std::max(1, errorFrames),
        mouthError / std::max(1, errorFrames));
    QVERIFY(t.faces[0].successCount() >= 95);
    // The neutral second and the smile (frames 0-55) are tracked on the face throughout.
    // (The wide jaw drop of LFAU_26 afterwards is where face-api can lose it.)
    QVERIFY(std::all_of(onFace.begin(), onFace.begin() + 56, [](bool b) { return b; }));
    QVERIFY2(mouthError / errorFrames < 8.0, qPrintable(QString::number(mouthError / errorFrames)));
  }

  // Subject 54's face fills the 480 x 600 render; face-api's tiny detector misses it on most
  // frames as they are (9 of 67 detection calls over the first 400 frames, measured), and
  // finds it inside the tracking loop's border (TrackOptions::detectPad) at every scheduled
  // re-detection.
  void detectorFindsAFaceThatFillsTheFrame() {
    TempDir dir;
    const auto script = dir.path / "s.json";
    std::ofstream(script) << R"({"fps": 25, "duration": 2.4, "events": [
      {"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.9, "end": 2.2}]})";
    const auto video = dir.path / "perf.avi";
    auto r = runCli({"synth-performance", "--subject", "54", "--script", str(script), "--video",
                     str(video), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto detected = [&](const QStringList& extra, QJsonObject& summary) {
      const auto out = dir.path / "t.json";
      const auto run = runCli(QStringList{"track", str(video), "--out", str(out), "--every", "10",
                                          "--json", "--quiet"} +
                              extra);
      if (run.exitCode != 0) qWarning("%s", qPrintable(run.err));
      summary = run.json();
      const Track t = readTrack(out);
      int n = 0;
      for (const auto& f : t.faces.at(0).frames)
        n += f.success && f.source == FrameSource::Detected;
      return n;
    };
    QJsonObject plain, bordered;
    const int without = detected({"--detect-pad", "0"}, plain);
    const int with = detected({}, bordered);
    qInfo(
        "subject 54, 60 frames: %d detected frames without the border, %d with it (%d found "
        "only inside it)",
        without, with, bordered["border_detections"].toInt());
    QCOMPARE(bordered["detect_pad"].toDouble(), 0.25);
    QCOMPARE(with, 6);  // frames 0, 10, ..., 50
    QVERIFY(bordered["border_detections"].toInt() >= 1);
    QCOMPARE(plain["border_detections"].toInt(), 0);
  }
};

QTEST_GUILESS_MAIN(TestSynthPerformanceTracked)
#include "test_synth_performance_tracked.moc"
