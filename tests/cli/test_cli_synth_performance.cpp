// `persona synth-performance` end to end: usage and exit codes, byte-identical files for the
// same arguments, script errors naming the file and field, the --json summary, and a video
// that decodes with the frame count and size the track names.
#include <QCryptographicHash>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>
#include <filesystem>
#include <fstream>

#include "persona/track/follow.h"
#include "persona/track/track.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;
using persona::test::TempDir;

namespace {
QString str(const std::filesystem::path& p) { return QString::fromStdString(p.string()); }
void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }
QByteArray sha(const std::filesystem::path& p) {
  QFile f(str(p));
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QCryptographicHash::hash(f.readAll(), QCryptographicHash::Sha256);
}
// A smile, then both eyes closed: 1 s neutral, 3 s in all.
const char* kScript = R"({"format": "persona-performance-script", "version": 1, "fps": 25,
 "duration": 3.0,
 "events": [{"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.7, "end": 2.0},
            {"class": "UFAU_43", "label": "eyes closed", "onset": 2.0, "apex": 2.2, "offset": 2.5, "end": 2.8}]})";
}  // namespace

class TestCliSynthPerformance : public QObject {
  Q_OBJECT
 private slots:
  void helpAndUsage() {
    auto r = runCli({"synth-performance", "--help"});
    QCOMPARE(r.exitCode, 0);
    for (const char* o : {"--subject", "--seed", "--script", "--fps", "--out-track", "--truth",
                          "--video", "--pts-noise", "--json"})
      QVERIFY2(r.out.contains(o), o);
    r = runCli({"synth-performance", "--out-track", "t.json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--subject"));
    r = runCli({"synth-performance", "--subject", "1"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("nothing to write"), qPrintable(r.err));
    r = runCli({"synth-performance", "--subject", "1", "--fps", "500", "--out-track", "t.json"});
    QCOMPARE(r.exitCode, 2);
    r = runCli({"synth-performance", "--subject", "1000", "--out-track", "t.json"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--subject: must be 0..999"), qPrintable(r.err));
    // The default script prints as a script file that reads back.
    r = runCli({"synth-performance", "--subject", "1", "--print-script"});
    QCOMPARE(r.exitCode, 0);
    const QJsonObject script = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(script["format"].toString(), QString("persona-performance-script"));
    QCOMPARE(script["events"].toArray().size(), 31);
  }

  void badScriptNamesFileAndField() {
    TempDir dir;
    const auto file = dir.path / "bad.json";
    write(
        file,
        R"({"events": [{"class": "LFAU_12", "onset": 0.2, "apex": 0.5, "offset": 1, "end": 1.5}]})");
    const auto r = runCli({"synth-performance", "--subject", "1", "--script", str(file),
                           "--out-track", str(dir.path / "t.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains(str(file) + ": events[0].onset:"), qPrintable(r.err));
    QVERIFY(!r.err.trimmed().contains('\n'));
    QVERIFY(!std::filesystem::exists(dir.path / "t.json"));
  }

  void sameArgumentsSameBytes() {
    TempDir dir;
    const auto script = dir.path / "s.json";
    write(script, kScript);
    auto runTo = [&](const std::string& name, const QString& seed, const QString& threads) {
      return runCli({"synth-performance", "--subject", "4", "--seed", seed, "--script", str(script),
                     "--out-track", str(dir.path / (name + ".track.json")), "--truth",
                     str(dir.path / (name + ".truth.json")), "--threads", threads, "--json"});
    };
    const auto ra = runTo("a", "3", "2"), rb = runTo("b", "3", "1"), rc = runTo("c", "4", "2");
    for (const auto* r : {&ra, &rb, &rc}) QVERIFY2(r->exitCode == 0, qPrintable(r->err));
    const QJsonObject j = QJsonDocument::fromJson(ra.out.toUtf8()).object();
    for (const char* key :
         {"subject", "seed", "take", "script", "fps", "frames", "duration", "events", "track",
          "truth", "video", "video_frames", "complete", "seconds"})
      QVERIFY2(j.contains(key), key);
    QCOMPARE(j["frames"].toInt(), 75);
    QCOMPARE(sha(dir.path / "a.track.json"), sha(dir.path / "b.track.json"));
    QCOMPARE(sha(dir.path / "a.truth.json"), sha(dir.path / "b.truth.json"));
    QVERIFY(sha(dir.path / "a.truth.json") != sha(dir.path / "c.truth.json"));  // another person

    // The files read back: a track of 75 successful frames, a truth of 75 frames.
    const Track t = readTrack(dir.path / "a.track.json");
    QCOMPARE(t.tracker, std::string("synth"));
    QCOMPARE(t.faces.size(), std::size_t(1));
    QCOMPARE(t.faces[0].successCount(), 75);
    QCOMPARE(t.faces[0].label, std::string("bs004"));
    QFile f(str(dir.path / "a.truth.json"));
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QJsonObject truth = QJsonDocument::fromJson(f.readAll()).object();
    QCOMPARE(truth["format"].toString(), QString("persona-performance-truth"));
    const QJsonArray frames = truth["frames"].toArray();
    QCOMPARE(frames.size(), 75);
    const QJsonObject apex = frames[35].toObject();  // 1.4 s: the smile's apex
    QCOMPARE(apex["class"].toString(), QString("LFAU_12"));
    QCOMPARE(apex["landmarks_image"].toArray().size(), 68);
    QCOMPARE(apex["mask"].toArray().size(), truth["mask_vertices"].toInt());
    QCOMPARE(frames[56].toObject()["active"].toArray()[0].toObject()["label"].toString(),
             QString("eyes closed"));
  }

  void videoDecodesWithTheFrameCountAndSize() {
    TempDir dir;
    const auto script = dir.path / "s.json";
    write(script, kScript);
    const auto video = dir.path / "perf.avi", track = dir.path / "t.json";
    const auto r = runCli({"synth-performance", "--subject", "2", "--script", str(script),
                           "--video", str(video), "--out-track", str(track), "--image-width", "360",
                           "--image-height", "448", "--json", "--threads", "2"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QCOMPARE(QJsonDocument::fromJson(r.out.toUtf8()).object()["video_frames"].toInt(), 75);
    const Track t = readTrack(track);
    QCOMPARE(t.video.path, video.string());
    QCOMPARE(t.video.width, 360);
    QCOMPARE(t.video.height, 448);
    QCOMPARE(t.video.frameCount, 75);
    QCOMPARE(t.video.fps, 25.0);
    auto reader = openVideo(video);
    QCOMPARE(reader->info().width, 360);
    QCOMPARE(reader->info().height, 448);
    QCOMPARE(reader->info().frameCount, 75);
    QVERIFY(std::abs(reader->info().fps - 25.0) < 1e-6);
    RgbImage frame;
    int n = 0;
    while (reader->read(frame)) ++n;
    QCOMPARE(n, 75);
  }
};

QTEST_GUILESS_MAIN(TestCliSynthPerformance)
#include "test_cli_synth_performance.moc"
