// Exit codes and batch behaviour of the `persona` tool on hostile data (issue 12): data
// faults exit 3 with one line, bad command-line values exit 2, one bad file in a batch is
// reported and the rest goes on, --json stays valid JSON, work folders of interrupted
// runs are refused by train.
#include <sys/stat.h>

#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "persona/core/landmarks.h"
#include "persona/core/pts.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/bosphorus.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::CliResult;
using persona::test::runCli;

using persona::test::q;

namespace {

void writeWork(const fs::path& dir, int subjects) {
  SyntheticLandmarkOptions so;
  so.subjects = subjects;
  so.magnitude = 1.5;
  const WorkFolder work(dir);
  for (const auto& s : syntheticLandmarkResults(so)) writeScanResult(work.scanFile(s.id), s);
  writeFileAtomic(work.summaryFile(),
                  R"({"format": "persona-prep-summary", "version": 1, "state": "complete"})");
}

// One line on stderr (the `persona <command>: ` prefix, then the message).
void expectOneLine(const CliResult& r, const QString& part) {
  const QString err = r.err.trimmed();
  QVERIFY2(err.contains(part), qPrintable(err));
  QVERIFY2(!err.contains('\n'), qPrintable(err));
  QVERIFY2(!err.contains("internal error"), qPrintable(err));
}

const char* kTrainFast[] = {"--restarts", "1", "--max-epochs", "40", "--seed", "3"};
QStringList trainArgs(const fs::path& work, const fs::path& out) {
  QStringList a{"train", "--work", q(work), "--out", q(out)};
  for (const char* s : kTrainFast) a << s;
  return a;
}
}  // namespace

class TestCliRobust : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;

 private slots:
  void trainOnOneSubjectExits3() {
    writeWork(tmp_.path / "one", 1);
    const CliResult r = runCli(trainArgs(tmp_.path / "one", tmp_.path / "one.json"));
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "two subjects");
  }

  void badOptionExits2NamingTheFlag() {
    writeWork(tmp_.path / "two", 2);
    QStringList a = trainArgs(tmp_.path / "two", tmp_.path / "two.json");
    a[a.indexOf("--restarts") + 1] = "0";
    const CliResult r = runCli(a);
    QCOMPARE(r.exitCode, 2);
    expectOneLine(r, "--restarts: must be at least 1");
    // Each refused with exit 2 and one line naming the flag the user typed.
    const auto refused = [&](const QStringList& extra, const QString& message) {
      const CliResult bad = runCli(trainArgs(tmp_.path / "two", tmp_.path / "two.json") + extra);
      QCOMPARE(bad.exitCode, 2);
      expectOneLine(bad, message);
    };
    // A nested option's member (augment.lipClosure) is named by its own flag, and closure
    // without augmented copies is refused rather than dropped unseen.
    refused({"--augment-lip-closure", "0.5"}, "--augment-lip-closure: needs augmented copies");
    refused({"--augment", "2", "--augment-rotation", "45"},
            "--augment-rotation: must be 0..30 degrees");
    refused({"--emotion-agreement", "2.5"}, "--emotion-agreement: must be in [0, 2]");
    QVERIFY(!fs::exists(tmp_.path / "two.json"));
  }

  void trainRefusesAnIncompleteWorkFolder() {
    writeWork(tmp_.path / "killed", 2);
    for (const char* state : {"running", "cancelled"}) {
      writeFileAtomic(
          tmp_.path / "killed" / "summary.json",
          std::string(R"({"format": "persona-prep-summary", "version": 1, "state": ")") + state +
              "\"}");
      const CliResult r = runCli(trainArgs(tmp_.path / "killed", tmp_.path / "killed.json"));
      QCOMPARE(r.exitCode, 3);
      expectOneLine(r, "incomplete");
      QVERIFY(!fs::exists(tmp_.path / "killed.json"));
    }
  }

  void oneBadFileDoesNotAbortTraining() {
    const fs::path work = tmp_.path / "six";
    writeWork(work, 6);
    fs::remove(work / "summary.json");  // scan files from elsewhere: a warning, then training
    // 1e400 overflows a double; a file name with a byte that is not UTF-8.
    const WorkFolder wf(work);
    const auto results = wf.loadAll();
    writeFileAtomic(wf.scanFile(results.at(3).id),
                    R"({"format": "persona-prep", "version": 1e400})");
    writeFileAtomic(work / "scans" / "bs001" / "bs001_N_N\xff_7.json", "{\"scan\": \"\xff\"}");
    QStringList a = trainArgs(work, tmp_.path / "six.json");
    a << "--json";
    const CliResult r = runCli(a);
    QVERIFY2(r.exitCode == 1, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());  // valid JSON despite the bytes
    QCOMPARE(j["read_errors"].size(), std::size_t(2));
    QCOMPARE(j["scans"].get<std::size_t>(), results.size() - 1);
    QCOMPARE(j["work_state"].get<std::string>(), std::string("missing"));
    QVERIFY(fs::exists(tmp_.path / "six.json"));
    QVERIFY(r.err.contains("summary.json is missing"));

    // classify: a frame whose 68 points coincide is bad data (exit 3), naming the file.
    writePts(tmp_.path / "same.pts", Points2(68, Point2(5, 5)));
    Points2 face;
    for (const auto& p : persona::ibug::meanFace())
      face.emplace_back(300 + 4 * p.x(), 350 - 4 * p.y());
    writePts(tmp_.path / "neutral.pts", face);
    const CliResult c =
        runCli({"classify", "--model", q(tmp_.path / "six.json"), "--pts",
                q(tmp_.path / "same.pts"), "--neutral", q(tmp_.path / "neutral.pts")});
    QCOMPARE(c.exitCode, 3);
    expectOneLine(c, "same.pts");
  }

  void hostileFilesGiveClearErrors() {
    const fs::path d = tmp_.path / "hostile";
    fs::create_directories(d / "out");
    // A FIFO as the data file: an error at once, not a hang.
    QCOMPARE(::mkfifo((d / "fifo.csv").c_str(), 0600), 0);
    CliResult r = runCli(
        {"import", "--from", "openface", q(d / "fifo.csv"), "--out", q(d / "t.json")}, 30000);
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "named pipe");
    // A pts list naming files outside its folder.
    writeFileAtomic(d / "list.txt", "../../../../etc/passwd\n");
    r = runCli({"import", "--from", "pts", q(d / "list.txt"), "--out", q(d / "t.json")});
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "leads out");
    // --out that is a directory.
    Points2 face;
    for (const auto& p : persona::ibug::meanFace())
      face.emplace_back(300 + 4 * p.x(), 350 - 4 * p.y());
    writePts(d / "f.pts", face);
    r = runCli({"import", "--from", "pts", q(d / "f.pts"), "--out", q(d / "out")});
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "is a directory");
    QVERIFY(!r.err.contains("Success"));
    // The photo named in a .bnt header, outside the scan's folder.
    BntGrid g;
    g.rows = g.cols = 1;
    g.x = g.y = g.z = g.u = g.v = {0.0};
    g.imageName = "../../../../etc/passwd";
    writeBnt(d / "s.bnt", g);
    r = runCli({"export-cloud", q(d / "s.bnt"), "--out", q(d / "s.ply")});
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "leads out");
    // A JSON number beyond double names the file.
    writeFileAtomic(d / "t1.json", R"({"format": "persona-track", "version": 1e400})");
    r = runCli({"track-info", q(d / "t1.json")});
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "t1.json");
  }

  void prepOnADatabaseWithoutScans() {
    fs::create_directories(tmp_.path / "empty" / "bs001");
    const CliResult r =
        runCli({"prep", "--db", q(tmp_.path / "empty"), "--out", q(tmp_.path / "w")});
    QCOMPARE(r.exitCode, 3);
    expectOneLine(r, "no scans");
  }

  void badBytesInOneScanDoNotAbortPrep() {
    const fs::path gen = tmp_.path / "gen";
    QCOMPARE(
        runCli({"synth", "--out", q(gen), "--subjects", "1", "--no-excluded", "--quiet"}).exitCode,
        0);
    // Three scans: one as generated, one whose .lm3 label has a byte that is not UTF-8,
    // one whose file names do.
    const fs::path db = tmp_.path / "db";
    fs::create_directories(db / "bs000");
    auto copyScan = [&](const std::string& stem, const std::string& as) {
      for (const char* ext : {".bnt", ".lm2", ".lm3", ".png", ".pts"})
        fs::copy_file(gen / "bs000" / (stem + ext), db / "bs000" / (as + ext));
    };
    copyScan("bs000_N_N_0", "bs000_N_N_0");
    copyScan("bs000_N_N_1", "bs000_N_N_1");
    copyScan("bs000_E_HAPPY_0", "bs000_E_HAPPY\xff_0");
    std::string lm3 = readTextFile(db / "bs000" / "bs000_N_N_1.lm3");
    bool replaced = false;
    for (int i = 0; i < bosphorus::kCount && !replaced; ++i) {
      const std::string label(bosphorus::label(i));
      if (const auto at = lm3.find("\n" + label + "\n"); at != std::string::npos) {
        lm3.replace(at + 1, label.size(), label + "\xff");
        replaced = true;
      }
    }
    QVERIFY(replaced);
    writeFileAtomic(db / "bs000" / "bs000_N_N_1.lm3", lm3);
    const CliResult r = runCli({"prep", "--db", q(db), "--out", q(tmp_.path / "work"), "--json"});
    QVERIFY2(r.exitCode == 1, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["failed"].get<int>(), 1);
    QCOMPARE(j["scans"].get<int>(), 2);
    const auto s = nlohmann::json::parse(readTextFile(tmp_.path / "work" / "summary.json"));
    QCOMPARE(s["state"].get<std::string>(), std::string("complete"));
    QCOMPARE(s["failed"][0]["scan"].get<std::string>(), std::string("bs000_N_N_1"));
    QCOMPARE(s["counts"]["accepted"].get<int>() + s["counts"]["rejected"].get<int>(), 1);
    bool skippedName = false;
    for (const auto& k : s["skipped"]) skippedName |= k["reason"] == "file name is not valid UTF-8";
    QVERIFY(skippedName);
  }
};

QTEST_GUILESS_MAIN(TestCliRobust)
#include "test_cli_robust.moc"
