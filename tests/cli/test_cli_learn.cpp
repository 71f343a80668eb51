// End-to-end: persona train / classify / bench train on a work folder of parametric scans.
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::runCli;

using persona::test::q;

class TestCliLearn : public QObject {
  Q_OBJECT
  fs::path dir_;
  std::vector<ScanResult> scans_;

 private slots:
  void initTestCase() {
    dir_ = fs::temp_directory_path() /
           ("persona_cli_learn_" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(dir_);
    SyntheticLandmarkOptions so;
    so.subjects = 15;
    so.magnitude = 1.5;
    scans_ = syntheticLandmarkResults(so);
    const WorkFolder work(dir_ / "work");
    for (const auto& s : scans_) {
      ensureDirectory(work.scanFile(s.id).parent_path());
      writeScanResult(work.scanFile(s.id), s);
    }
  }
  void cleanupTestCase() { fs::remove_all(dir_); }

  void trainWritesModelAndReport() {
    const QStringList args{
        "train",    "--work",           q(dir_ / "work"), "--out", q(dir_ / "model.json"),
        "--report", q(dir_ / "report"), "--restarts",     "2",     "--max-epochs",
        "200",      "--json",           "--seed",         "5"};
    const persona::test::CliResult r = runCli(args);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["scans"].get<int>(), 15 * 33);
    QCOMPARE(j["components"].size(), std::size_t(5));
    QCOMPARE(j["test_subjects"].get<int>(), 3);
    QVERIFY(j["acceptance_met"].get<bool>());
    for (const auto& c : j["components"]) QVERIFY(c["accuracy"].get<double>() >= 0.6);
    QVERIFY(fs::exists(dir_ / "report" / "report.html"));
    const auto rep = nlohmann::json::parse(readTextFile(dir_ / "report" / "report.json"));
    QCOMPARE(rep["components"][0]["component"].get<std::string>(), std::string("mouth"));
    QCOMPARE(rep["components"][0]["confusion"].size(), std::size_t(27));
    QVERIFY(readTextFile(dir_ / "report" / "report.html").find("<svg") != std::string::npos);
    // Same data and seed: the same model file, byte for byte.
    QStringList again = args;
    again[4] = q(dir_ / "model2.json");
    again[6] = q(dir_ / "report2");
    QCOMPARE(runCli(again).exitCode, 0);
    QVERIFY(readBinaryFile(dir_ / "model.json") == readBinaryFile(dir_ / "model2.json"));
  }

  // Another run's report beside this one: each column says how its run was trained, so two
  // runs that differ only in augmentation or interpretation are told apart.
  void compareRunsShowsTheirTraining() {
    const QString plain = q(dir_ / "report" / "report.json");  // trainWritesModelAndReport's
    QVERIFY(fs::exists(dir_ / "report" / "report.json"));
    const QStringList args{"train",
                           "--work",
                           q(dir_ / "work"),
                           "--out",
                           q(dir_ / "augmented.json"),
                           "--report",
                           q(dir_ / "augmented-report"),
                           "--restarts",
                           "1",
                           "--max-epochs",
                           "50",
                           "--augment",
                           "1",
                           "--augment-lip-closure",
                           "0.5",
                           "--emotion-agreement",
                           "0",
                           "--label",
                           "closure",
                           "--compare",
                           "plain=" + plain};
    const persona::test::CliResult r = runCli(args);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto rep = nlohmann::json::parse(readTextFile(dir_ / "augmented-report" / "report.json"));
    QCOMPARE(rep["compared"].size(), std::size_t(1));
    QCOMPARE(rep["compared"][0]["label"].get<std::string>(), std::string("plain"));
    QCOMPARE(rep["compared"][0]["settings"].get<std::string>(),
             std::string("no augmentation, emotion agreement 1"));
    QCOMPARE(rep["mouth_nose"].get<bool>(), false);
    const std::string html = readTextFile(dir_ / "augmented-report" / "report.html");
    QVERIFY(html.find("<th>plain</th>") != std::string::npos);
    QVERIFY(html.find("<th>closure</th>") != std::string::npos);
    QVERIFY2(html.find("<td>augment 1 (rotation 4°, noise 0.0042, lip closure 0.5), emotion "
                       "agreement 0</td>") != std::string::npos,
             html.c_str());
    // A report that is not one is refused naming the file, and nothing is written.
    QStringList bad = args;
    bad[4] = q(dir_ / "never.json");
    bad.last() = "plain=" + q(dir_ / "model.json");
    const persona::test::CliResult e = runCli(bad);
    QCOMPARE(e.exitCode, 3);
    QVERIFY2(e.err.contains("model.json") && e.err.contains("not a training report"),
             qPrintable(e.err));
    QVERIFY(!fs::exists(dir_ / "never.json"));
  }

  void classifyOneFrame() {
    // A smile of subject 1 and its neutral, as image pixels (x right, y down).
    auto pixels = [](const ScanResult& s) {
      Points2 p;
      for (int i = 0; i < 68; ++i)
        p.emplace_back(300 + 4 * s.maskRegistered[i].x(), 350 - 4 * s.maskRegistered[i].y());
      return p;
    };
    const ScanResult* smile = nullptr;
    const ScanResult* neutral = nullptr;
    for (const auto& s : scans_) {
      if (s.id.subject == 1 && s.className == "LFAU_12") smile = &s;
      if (s.id.subject == 1 && s.className == "N" && !neutral) neutral = &s;
    }
    QVERIFY(smile && neutral);
    writePts(dir_ / "smile.pts", pixels(*smile));
    writePts(dir_ / "neutral.pts", pixels(*neutral));
    const persona::test::CliResult r =
        runCli({"classify", "--model", q(dir_ / "model.json"), "--pts", q(dir_ / "smile.pts"),
                "--neutral", q(dir_ / "neutral.pts"), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["components"].size(), std::size_t(5));
    QCOMPARE(j["components"][0]["component"].get<std::string>(), std::string("mouth"));
    QCOMPARE(j["components"][0]["first"].get<std::string>(), std::string("LFAU_12"));
    QCOMPARE(j["components"][0]["scores"].size(), std::size_t(27));
    QCOMPARE(j["components"][1]["first"].get<std::string>(), std::string("N"));
    QCOMPARE(j["components"][0]["agreed"].get<bool>(), false);  // no emotion to agree on
    // Human-readable form names the class and its score.
    const persona::test::CliResult h =
        runCli({"classify", "--model", q(dir_ / "model.json"), "--pts", q(dir_ / "smile.pts"),
                "--neutral", q(dir_ / "neutral.pts")});
    QVERIFY(h.out.contains("mouth: ") && h.out.contains("LFAU_12"));
  }

  void badModelFiles() {
    auto text = nlohmann::json::parse(readTextFile(dir_ / "model.json"));
    text["version"] = 99;
    writeFileAtomic(dir_ / "newer.json", text.dump());
    persona::test::CliResult r =
        runCli({"classify", "--model", q(dir_ / "newer.json"), "--pts", q(dir_ / "smile.pts"),
                "--neutral", q(dir_ / "neutral.pts")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("newer.json") && r.err.contains("newer version"), qPrintable(r.err));
    writeFileAtomic(dir_ / "corrupt.json", "{\"format\": \"persona-model\", \"vers");
    r = runCli({"classify", "--model", q(dir_ / "corrupt.json"), "--pts", q(dir_ / "smile.pts"),
                "--neutral", q(dir_ / "neutral.pts")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("corrupt.json") && r.err.contains("corrupt JSON"), qPrintable(r.err));
    // Bad options are usage errors.
    r = runCli(
        {"train", "--work", q(dir_ / "work"), "--out", q(dir_ / "x.json"), "--classifier", "knn"});
    QCOMPARE(r.exitCode, 2);
    r = runCli(
        {"train", "--work", q(dir_ / "work"), "--out", q(dir_ / "x.json"), "--restarts", "0"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--restarts"));
  }

  void emptyWorkFolder() {
    ensureDirectory(dir_ / "empty");
    persona::test::CliResult r =
        runCli({"train", "--work", q(dir_ / "empty"), "--out", q(dir_ / "x.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("not a preprocessing work folder"), qPrintable(r.err));
    ensureDirectory(dir_ / "empty" / "scans");
    r = runCli({"train", "--work", q(dir_ / "empty"), "--out", q(dir_ / "x.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("no preprocessing results") && r.err.contains("empty"),
             qPrintable(r.err));
    QVERIFY(!fs::exists(dir_ / "x.json"));
  }

  // Two subjects and no held-out subject: there is no held-out figure, and train says so
  // instead of printing "0.0 % NOT met" for every component.
  void noHeldOutSubjectsSaysSo() {
    SyntheticLandmarkOptions so;
    so.subjects = 2;
    so.magnitude = 1.5;
    const WorkFolder work(dir_ / "two");
    for (const auto& s : syntheticLandmarkResults(so)) writeScanResult(work.scanFile(s.id), s);
    const QStringList args{
        "train",      "--work",   q(dir_ / "two"),       "--out", q(dir_ / "two.json"),
        "--restarts", "1",        "--max-epochs",        "50",    "--test-fraction",
        "0",          "--report", q(dir_ / "two-report")};
    persona::test::CliResult r = runCli(args);
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(!r.out.contains("NOT met") && !r.out.contains("  0.0 %"), qPrintable(r.out));
    QVERIFY2(r.out.contains("no held-out subjects") && r.out.contains("no held-out scans"),
             qPrintable(r.out));
    r = runCli(QStringList(args) << "--json");
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["test_subjects"].get<int>(), 0);
    QVERIFY(j["acceptance_met"].is_null());
    QVERIFY(!j["components"].empty());
    for (const auto& c : j["components"]) {
      QVERIFY(c["accuracy"].is_null());
      QVERIFY(c["met"].is_null());
      QCOMPARE(c["test_samples"].get<int>(), 0);
    }
    const auto rep = nlohmann::json::parse(readTextFile(dir_ / "two-report" / "report.json"));
    QVERIFY(rep["components"][0]["accuracy"].is_null());
    QVERIFY(readTextFile(dir_ / "two-report" / "report.html").find("no held-out figure") !=
            std::string::npos);
  }

  void benchTrainPrintsTimings() {
    const persona::test::CliResult r = runCli(
        {"bench", "train", "--subjects", "6", "--restarts", "1", "--frames", "200", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(j["training_seconds"].get<double>() > 0);
    QVERIFY(j["classify_us_per_frame"].get<double>() > 0);
    QCOMPARE(j["component_seconds"].size(), std::size_t(5));
  }
};

QTEST_GUILESS_MAIN(TestCliLearn)
#include "test_cli_learn.moc"
