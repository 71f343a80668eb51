// persona landmarks end to end on a tiny database (four analytic scans) with fake tracker
// plugins: .pts sidecars written and recorded, existing ones kept, the .lm2 crop when the
// detector misses, an unreadable photo reported while the rest goes on, and a plugin that
// dies half-way keeping the .pts done and saying where it stopped.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>

#include "../common/analytic_face.h"
#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/pts.h"
#include "support/fake_plugin.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::CliResult;
using persona::test::q;
using persona::test::runCli;

namespace {
const char* const kStems[] = {"bs001_N_N_0", "bs001_E_HAPPY_0", "bs002_N_N_0", "bs002_LFAU_12_0"};

// The four scans, without .pts (a real database has none).
std::vector<std::filesystem::path> writeDatabase(const std::filesystem::path& db) {
  const analytic::Face face = analytic::makeFace({});
  std::vector<std::filesystem::path> pts;
  for (const char* stem : kStems) {
    const auto s = analytic::writeScan(db, ScanId::parse(stem), face);
    pts.push_back(s.string() + ".pts");
    std::filesystem::remove(pts.back());
  }
  return pts;
}

QJsonObject record(const std::filesystem::path& db) {
  return QJsonDocument::fromJson(QByteArray::fromStdString(readTextFile(db / "landmarks.json")))
      .object();
}
QString sourceOf(const QJsonObject& rec, const QString& scan) {
  for (const auto& v : rec["scans"].toArray())
    if (v.toObject()["scan"].toString() == scan) return v.toObject()["source"].toString();
  return {};
}
}  // namespace

class TestCliLandmarks : public QObject {
  Q_OBJECT
 private slots:
  void tracksEveryScanAndRecordsTheTracker() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    const CliResult r = runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin",
                                "fake", "-j", "2", "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    QCOMPARE(r.json()["scans"].toInt(), 4);
    QCOMPARE(r.json()["detect"].toInt(), 4);
    QCOMPARE(r.json()["tracker"].toString(), QString("fake"));
    QCOMPARE(r.json()["tracker_version"].toString(), QString("fake 1"));
    for (const auto& p : pts) QCOMPARE(readPts(p).size(), std::size_t(68));
    const QJsonObject rec = record(db);
    QCOMPARE(rec["format"].toString(), QString("persona-landmarks"));
    QCOMPARE(rec["tracker"].toString(), QString("fake"));
    QVERIFY(rec["complete"].toBool());
    QCOMPARE(sourceOf(rec, "bs001_E_HAPPY_0"), QString("detect"));

    // Again: every .pts exists, so all are kept and none is rewritten.
    writePts(pts[1], Points2(68, Point2(1, 2)));
    const CliResult again =
        runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin", "fake", "--json"});
    QVERIFY2(again.exitCode == 0, again.err.toUtf8().constData());
    QCOMPARE(again.json()["kept"].toInt(), 4);
    QCOMPARE(readPts(pts[1])[0], Point2(1, 2));
    // --overwrite tracks them again.
    const CliResult over = runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin",
                                   "fake", "--overwrite", "--json"});
    QCOMPARE(over.json()["detect"].toInt(), 4);
    QVERIFY(readPts(pts[1])[0] != Point2(1, 2));
  }

  // The detector misses: the landmark operation on a crop around the .lm2 points.
  void detectorMissFallsBackToTheLm2Crop() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "blind", "no-face", -1);
    const CliResult r = runCli(
        {"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin", "blind", "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    QCOMPARE(r.json()["lm2_crop"].toInt(), 4);
    QCOMPARE(sourceOf(record(db), "bs002_N_N_0"), QString("lm2_crop"));
    // The fake answers a ring spanning its crop, centred on it: the crop was cut around the
    // .lm2 points, so the ring's centre lies inside their box.
    const Points2 p = readPts(pts[0]);
    const Bosphorus2 lm2 = readLm2(std::filesystem::path(pts[0]).replace_extension(".lm2"));
    Point2 mean = Point2::Zero();
    for (const auto& x : p) mean += x / 68.0;
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (const auto& h : lm2)
      if (h) {
        x0 = std::min(x0, h->x()), x1 = std::max(x1, h->x());
        y0 = std::min(y0, h->y()), y1 = std::max(y1, h->y());
      }
    QVERIFY2(mean.x() > x0 && mean.x() < x1 && mean.y() > y0 && mean.y() < y1,
             qPrintable(QString("ring centre %1, %2").arg(mean.x()).arg(mean.y())));
  }

  // The photo is tracked inside a border and the points mapped back. The fake detects a face
  // of side min(W', H') / 2 at (W' / 4, H' / 4) of the image it is sent (W' x H'), its ring
  // centred on the box.
  void paddedPhotoPointsMapBackToThePhoto() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    int w = 0, h = 0;
    readImageSize(std::filesystem::path(pts[0]).replace_extension(".png"), w, h);
    for (const double pad : {0.0, 0.5}) {
      const CliResult r =
          runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin", "fake",
                  "--overwrite", "--pad", QString::number(pad), "--pad-fill", "grey", "--json"});
      QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
      const double dx = std::lround(pad * w), dy = std::lround(pad * h);
      const double wp = w + 2 * dx, hp = h + 2 * dy, side = std::min(wp, hp) / 2;
      const Point2 expected(wp / 4 + side / 2 - dx, hp / 4 + side / 2 - dy);
      Point2 mean = Point2::Zero();
      for (const auto& x : readPts(pts[0])) mean += x / 68.0;
      QVERIFY2((mean - expected).norm() < 1.0,
               qPrintable(QString("pad %1: ring centre %2, %3, expected %4, %5")
                              .arg(pad)
                              .arg(mean.x())
                              .arg(mean.y())
                              .arg(expected.x())
                              .arg(expected.y())));
      const QJsonObject rec = record(db);
      QCOMPARE(rec["pad"].toDouble(), pad);
      QCOMPARE(rec["pad_fill"].toString(), QString("grey"));
    }
    QCOMPARE(runCli({"landmarks", "--db", q(db), "--pad-fill", "blue"}).exitCode, 2);
    QCOMPARE(runCli({"landmarks", "--db", q(db), "--pad", "-1"}).exitCode, 2);
  }

  // The manifest's photo_settings reach the plugin under any --set; a malformed one makes
  // the plugin unusable, with a message naming the manifest and the field.
  void photoSettingsApplyUnderSet() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    const std::filesystem::path manifest = tmp.filePath("fake/plugin.json").toStdString();
    const std::string text = readTextFile(manifest);
    auto withPhotoSettings = [&](const std::string& value) {
      writeFileAtomic(manifest,
                      text.substr(0, text.rfind('}')) + ", \"photo_settings\": " + value + "}");
    };
    withPhotoSettings(R"({"detector": "ssd", "size": "2"})");
    const CliResult r = runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin",
                                "fake", "--overwrite", "--set", "size=3", "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    const QJsonObject settings = record(db)["tracker_ready"].toObject()["settings"].toObject();
    QCOMPARE(settings["detector"].toString(), QString("ssd"));
    QCOMPARE(settings["size"].toString(), QString("3"));
    withPhotoSettings(R"({"detector": 1})");
    const CliResult bad = runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin",
                                  "fake", "--overwrite", "--json"});
    QCOMPARE(bad.exitCode, 2);  // the plugin is not found, and the message says why
    QVERIFY2(bad.err.contains("plugin.json") && bad.err.contains("photo_settings.detector"),
             bad.err.toUtf8().constData());
  }

  void unreadablePhotoIsReportedAndTheRestGoesOn() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    writeFileAtomic(std::filesystem::path(pts[2]).replace_extension(".png"), "not a png");
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    const CliResult r =
        runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin", "fake", "--json"});
    QCOMPARE(r.exitCode, 1);
    QCOMPARE(r.json()["failed"].toInt(), 1);
    QCOMPARE(r.json()["detect"].toInt(), 3);
    const QJsonObject f = r.json()["failures"].toArray()[0].toObject();
    QCOMPARE(f["scan"].toString(), QString("bs002_N_N_0"));
    QVERIFY2(f["error"].toString().contains("bs002_N_N_0.png"), qPrintable(f["error"].toString()));
    QVERIFY(r.err.contains("bs002_N_N_0.png"));
    QVERIFY(!std::filesystem::exists(pts[2]));
    QVERIFY(std::filesystem::exists(pts[3]));
    QCOMPARE(sourceOf(record(db), "bs002_N_N_0"), QString("failed"));
  }

  // A plugin dying at its third scan: two .pts written and kept, the run says where it stopped.
  void pluginCrashingHalfWayKeepsThePtsDone() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "crashy", "crash", 2);
    const CliResult r = runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin",
                                "crashy", "-j", "1", "--json"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("crashed") && r.err.contains("stopped at"), r.err.toUtf8().constData());
    QCOMPARE(r.json()["detect"].toInt(), 2);
    QCOMPARE(r.json()["not_run"].toInt(), 2);
    QVERIFY(!r.json()["complete"].toBool());
    // Scans in listing order (by subject, then category: neutral first), as in kStems.
    QCOMPARE(r.json()["stopped_at"].toString(), QString("bs002_N_N_0"));
    QVERIFY(std::filesystem::exists(pts[0]) && std::filesystem::exists(pts[1]));
    QVERIFY(!std::filesystem::exists(pts[2]) && !std::filesystem::exists(pts[3]));
    const QJsonObject rec = record(db);
    QVERIFY(!rec["complete"].toBool());
    QCOMPARE(rec["stopped_at"].toString(), QString("bs002_N_N_0"));
    QCOMPARE(sourceOf(rec, "bs002_LFAU_12_0"), QString("not_run"));
    // A second run with a working tracker finishes the rest and keeps the two.
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    const CliResult rest =
        runCli({"landmarks", "--db", q(db), "--plugins", tmp.path(), "--plugin", "fake", "--json"});
    QCOMPARE(rest.exitCode, 0);
    QCOMPARE(rest.json()["kept"].toInt(), 2);
    QCOMPARE(rest.json()["detect"].toInt(), 2);
  }

  void benchPrintsScansPerSecond() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto pts = writeDatabase(db);
    persona::test::writeFakePlugin(tmp.path(), "fake", "ok", -1);
    const CliResult r = runCli({"bench", "landmarks", "--db", q(db), "--plugins", tmp.path(),
                                "--plugin", "fake", "--json"});
    QVERIFY2(r.exitCode == 0, r.err.toUtf8().constData());
    QCOMPARE(r.json()["scans"].toInt(), 4);
    QVERIFY(r.json()["scans_per_second"].toDouble() > 0);
    for (const auto& p : pts) QVERIFY(!std::filesystem::exists(p));  // nothing written
  }

  void badCommandLines() {
    QCOMPARE(runCli({"landmarks"}).exitCode, 2);
    QTemporaryDir tmp;
    QCOMPARE(runCli({"landmarks", "--db", tmp.path(), "--min-score", "2"}).exitCode, 2);
    // A database without scans cannot serve the command.
    QCOMPARE(runCli({"landmarks", "--db", tmp.path()}).exitCode, 3);
  }
};

QTEST_GUILESS_MAIN(TestCliLandmarks)
#include "test_cli_landmarks.moc"
