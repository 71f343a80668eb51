// persona prep end to end on small databases made here: bad input of every kind is reported
// on one line naming the file and the fault, and the other scans are still processed.
#include <QtTest>
#include <nlohmann/json.hpp>

#include "../common/analytic_face.h"
#include "persona/core/error.h"
#include "persona/prep/work_folder.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;

namespace {
std::filesystem::path file(const std::filesystem::path& stem, const char* ext) {
  return stem.string() + ext;
}
}  // namespace

class TestCliPrep : public QObject {
  Q_OBJECT
 private slots:
  void badInputIsReportedAndTheRestProcessed() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const std::filesystem::path work = tmp.filePath("work").toStdString();
    const analytic::Face face = analytic::makeFace();
    auto scan = [&](const char* stem) {
      return analytic::writeScan(db, ScanId::parse(stem), face);
    };
    scan("bs001_N_N_0");
    scan("bs001_E_HAPPY_0");
    scan("bs001_YR_R10_0");  // excluded category: skipped with a reason
    {                        // truncated .bnt
      const auto s = scan("bs002_N_N_0");
      const std::string bytes = readBinaryFile(file(s, ".bnt"));
      writeFileAtomic(file(s, ".bnt"), std::string_view(bytes).substr(0, bytes.size() / 2));
    }
    {  // N != nrows*ncols*5
      const auto s = scan("bs003_N_N_0");
      std::string bytes = readBinaryFile(file(s, ".bnt"));
      std::uint16_t len = 0;
      std::memcpy(&len, bytes.data() + 12, 2);
      const std::uint32_t wrong = 12345;
      std::memcpy(bytes.data() + 14 + len, &wrong, 4);
      writeFileAtomic(file(s, ".bnt"), bytes);
    }
    {  // NaN coordinates
      analytic::Face bad = face;
      bad.grid.y[bad.grid.index(100, 100)] = std::numeric_limits<double>::quiet_NaN();
      analytic::writeScan(db, ScanId::parse("bs004_N_N_0"), bad);
    }
    std::filesystem::remove(file(scan("bs005_N_N_0"), ".lm2"));  // missing .lm2
    {                                                            // .pts with 67 points
      const auto s = scan("bs006_N_N_0");
      Points2 pts = face.ibugPx;
      pts.pop_back();
      writePts(file(s, ".pts"), pts);
    }
    writeFileAtomic(file(scan("bs007_N_N_0"), ".png"), "not a PNG at all");  // unreadable PNG
    {  // a grid of background only
      analytic::Face empty = face;
      for (auto* p : {&empty.grid.x, &empty.grid.y, &empty.grid.z})
        std::fill(p->begin(), p->end(), empty.grid.zmin);
      analytic::writeScan(db, ScanId::parse("bs008_N_N_0"), empty);
    }

    const persona::test::CliResult r =
        runCli({"prep", "--db", QString::fromStdString(db.string()), "--out",
                QString::fromStdString(work.string()), "--json", "-j", "2"});
    QCOMPARE(r.exitCode, 1);
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["scans"].get<int>(), 9);
    QCOMPARE(j["accepted"].get<int>() + j["rejected"].get<int>(), 2);
    QCOMPARE(j["failed"].get<int>(), 7);
    QCOMPARE(j["skipped"].get<int>(), 1);
    // scan → (file named in the error, words that say what is wrong)
    const std::map<std::string, std::pair<std::string, std::string>> expected = {
        {"bs002_N_N_0", {"bs002_N_N_0.bnt", "truncated"}},
        {"bs003_N_N_0", {"bs003_N_N_0.bnt", "nrows*ncols*5"}},
        {"bs004_N_N_0", {"bs004_N_N_0.bnt", "NaN"}},
        {"bs005_N_N_0", {"bs005_N_N_0.lm2", "missing"}},
        {"bs006_N_N_0", {"bs006_N_N_0.pts", "67"}},
        {"bs007_N_N_0", {"bs007_N_N_0.png", "decode"}},
        {"bs008_N_N_0", {"bs008_N_N_0.bnt", "measured cells"}},
    };
    QCOMPARE(j["failures"].size(), expected.size());
    for (const auto& f : j["failures"]) {
      const std::string scan = f["scan"], error = f["error"];
      QVERIFY2(expected.count(scan), scan.c_str());
      QVERIFY2(error.find(expected.at(scan).first) != std::string::npos, error.c_str());
      QVERIFY2(error.find(expected.at(scan).second) != std::string::npos, error.c_str());
      QVERIFY2(error.find('\n') == std::string::npos, error.c_str());
      // The same line on stderr.
      QVERIFY2(r.err.contains(QString::fromStdString("error: " + error + "\n")), qPrintable(r.err));
      QVERIFY(!std::filesystem::exists(work / "scans" / scan.substr(0, 5) / (scan + ".json")));
    }
    // The good scans were processed and written; the summary lists everything.
    const ScanResult good = readScanResult(work / "scans" / "bs001" / "bs001_N_N_0.json");
    QCOMPARE(good.landmarks.size(), std::size_t(68));
    QVERIFY(std::filesystem::exists(work / "scans" / "bs001" / "bs001_E_HAPPY_0.json"));
    const auto summary = nlohmann::json::parse(readTextFile(work / "summary.json"));
    QCOMPARE(summary["format"].get<std::string>(), std::string("persona-prep-summary"));
    QCOMPARE(summary["failed"].size(), std::size_t(7));
    QCOMPARE(summary["skipped"][0]["scan"].get<std::string>(), std::string("bs001_YR_R10_0"));
    QVERIFY(summary["skipped"][0]["reason"].get<std::string>().find("excluded") !=
            std::string::npos);
    QCOMPARE(summary["accepted"].size() + summary["rejected"].size(), std::size_t(2));
  }

  void cleanDatabaseExitsZero() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    const auto stem = analytic::writeScan(db, ScanId::parse("bs001_N_N_0"), analytic::makeFace());
    const persona::test::CliResult r = runCli({"prep", "--db", QString::fromStdString(db.string()),
                                               "--out", tmp.filePath("work"), "--quiet"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY2(r.out.contains("1 accepted"), qPrintable(r.out + r.err));
    // Tracker output kept in another folder: --landmarks finds it, without it the scan fails.
    const std::filesystem::path lms = tmp.filePath("tracker").toStdString();
    ensureDirectory(lms);
    std::filesystem::rename(file(stem, ".pts"), lms / "bs001_N_N_0.pts");
    const persona::test::CliResult without =
        runCli({"prep", "--db", QString::fromStdString(db.string()), "--out", tmp.filePath("work2"),
                "--quiet"});
    QCOMPARE(without.exitCode, 1);
    QVERIFY2(without.err.contains("bs001_N_N_0.pts: missing iBUG landmark file"),
             qPrintable(without.err));
    const persona::test::CliResult with =
        runCli({"prep", "--db", QString::fromStdString(db.string()), "--out", tmp.filePath("work3"),
                "--landmarks", QString::fromStdString(lms.string()), "--quiet"});
    QCOMPARE(with.exitCode, 0);
    const persona::test::CliResult usage = runCli({"prep", "--out", tmp.filePath("work")});
    QCOMPARE(usage.exitCode, 2);
    QCOMPARE(runCli({"prep", "--help"}).exitCode, 0);
  }

  // A brow end a few pixels beyond the photo: within the edge margin the scan is accepted
  // and the warning counted; --edge-margin 0 rejects it; a margin out of range is a usage
  // error.
  void browEndJustOutsideThePhoto() {
    QTemporaryDir tmp;
    const std::filesystem::path db = tmp.filePath("db").toStdString();
    analytic::Options narrow;
    narrow.pxPerMm = 3.2;  // the photo (150 mm wide) inside the scanned area at the brows
    analytic::Face face = analytic::makeFace(narrow);
    face.ibugPx[26].x() = face.width + 3.0;  // the left brow's outer end, beyond the right side
    analytic::writeScan(db, ScanId::parse("bs001_UFAU_2_0"), face);
    const QString dbArg = QString::fromStdString(db.string());
    const persona::test::CliResult r =
        runCli({"prep", "--db", dbArg, "--out", tmp.filePath("work"), "--quiet", "--json"});
    QCOMPARE(r.exitCode, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["accepted"].get<int>(), 1);
    QCOMPARE(j["edge_margin_scans"].get<int>(), 1);
    QCOMPARE(j["edge_margin"].get<double>(), 0.05);
    const nlohmann::json summary = nlohmann::json::parse(
        readTextFile(std::filesystem::path(tmp.filePath("work").toStdString()) / "summary.json"));
    QCOMPARE(summary["warnings"]["landmarks_just_outside_image"].get<int>(), 1);

    const persona::test::CliResult strict =
        runCli({"prep", "--db", dbArg, "--out", tmp.filePath("strict"), "--edge-margin", "0",
                "--quiet", "--json"});
    QCOMPARE(nlohmann::json::parse(strict.out.toStdString())["rejected"].get<int>(), 1);
    QCOMPARE(runCli({"prep", "--db", dbArg, "--out", tmp.filePath("bad"), "--edge-margin", "0.5"})
                 .exitCode,
             2);
  }
};

QTEST_GUILESS_MAIN(TestCliPrep)
#include "test_cli_prep.moc"
