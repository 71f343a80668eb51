// persona pose / neutral / classify-track / judge / bench classify-track through the CLI, on a
// model trained on parametric scans (fast) and a held-out subject's scans imported as a track,
// labelled from their classes the way a person labels real frames.
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/subject_frames.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/core/text.h"
#include "persona/learn/synthetic.h"
#include "persona/persona/classify_track.h"
#include "persona/prep/work_folder.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

class TestCliRealVideo : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  std::vector<ScanResult> scans_;
  fs::path model_, track_, labels_;
  int frames_ = 0;

 private slots:
  void initTestCase() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    so.magnitude = 1.5;
    scans_ = syntheticLandmarkResults(so);
    const WorkFolder work(tmp_.path / "work");
    for (const auto& s : scans_) {
      ensureDirectory(work.scanFile(s.id).parent_path());
      writeScanResult(work.scanFile(s.id), s);
    }
    model_ = tmp_.path / "model.json";
    auto r = runCli({"train", "--work", q(tmp_.path / "work"), "--out", q(model_), "--restarts",
                     "1", "--max-epochs", "200", "--seed", "3", "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto m = nlohmann::json::parse(readTextFile(model_));
    const int subject = std::stoi(m["provenance"]["test_subjects"][0].get<std::string>().substr(2));
    // The held-out subject: its neutral held for 20 frames, then each scan held for 3 frames
    // (a steady neutral, then expressions), as .pts frames imported at 30 fps.
    const std::vector<const ScanResult*> own = subjectScansNeutralFirst(scans_, subject);
    const fs::path dir = tmp_.path / "frames";
    fs::create_directories(dir);
    std::string csv = "frame,face,mouth,brows,eyes,split\n";
    int i = 0;
    for (std::size_t k = 0; k < own.size(); ++k) {
      const int hold = k == 0 ? 20 : 3;
      const std::string cls = own[k]->id.className();
      for (int h = 0; h < hold; ++h, ++i) {
        writePts(dir / ("f" + std::to_string(i) + ".pts"), persona::test::scanPixels(*own[k]));
        if (h != hold - 1) continue;
        csv += std::to_string(i) + ",0," + (classOpensMouth(cls) ? "open" : "closed") + "," +
               (classRaisesBrows(cls) ? "raised" : "not_raised") + "," +
               (classClosesEyes(cls) ? "closed" : "open") + "," + (k % 2 ? "tune" : "test") + "\n";
      }
    }
    frames_ = i;
    labels_ = tmp_.path / "labels.csv";
    writeFileAtomic(labels_, csv);
    track_ = tmp_.path / "subject.track.json";
    r = runCli({"import", "--from", "pts", q(dir), "--out", q(track_), "--fps", "30"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  }

  void classifyTrackWritesEveryFrame() {
    const fs::path out = tmp_.path / "c.json", csv = tmp_.path / "c.csv";
    auto r = runCli({"classify-track", q(track_), "--model", q(model_), "--out", q(out), "--csv",
                     q(csv), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["registration"].get<std::string>(), std::string("3d"));
    QCOMPARE(j["faces"][0]["tracked"].get<int>(), frames_);
    const auto f = nlohmann::json::parse(readTextFile(out));
    QCOMPARE(f["format"].get<std::string>(), std::string("persona-classification"));
    const auto& face = f["faces"][0];
    QCOMPARE(face["neutral"]["rule"].get<std::string>(), std::string("auto"));
    // The held neutral (frames 0-19) is the calmest window nearest the median shape.
    for (const auto& n : face["neutral"]["frames"]) QVERIFY(n.get<int>() < 20);
    QCOMPARE(face["frames"].size(), std::size_t(frames_));
    const auto& fr = face["frames"][0];
    QCOMPARE(fr["pose"]["source"].get<std::string>(), std::string("estimated"));
    QCOMPARE(fr["components"].size(), std::size_t(5));
    QCOMPARE(fr["components"][0]["scores"].size(), f["components"][0]["classes"].size());
    const std::string csvText = readTextFile(csv);
    const auto rows = text::split(csvText, '\n');
    QCOMPARE(int(rows.size()), frames_ + 2);  // header, one row per frame, the final newline
    QVERIFY(std::string(rows[0]).rfind("face,frame,time,tracked,yaw,pitch,roll", 0) == 0);

    r = runCli(
        {"classify-track", q(track_), "--model", q(model_), "--out", q(out), "--neutral", "nope"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--neutral"));
  }

  void neutralAndPose() {
    auto r = runCli({"neutral", q(track_), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto j = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(j["faces"][0]["plausible"].get<bool>());
    QVERIFY(j["faces"][0]["confidence"].get<double>() > 0.5);
    r = runCli({"neutral", q(track_), "--neutral", "first-second"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("first-second neutral from frames 0-"));

    const fs::path posed = tmp_.path / "posed.track.json";
    r = runCli({"pose", q(track_), "--out", q(posed), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["estimated"].get<int>(), frames_);
    const auto t = nlohmann::json::parse(readTextFile(posed));
    QVERIFY(t["faces"][0]["frames"][0].contains("pose"));
    // A track that has poses keeps them.
    r = runCli({"pose", q(posed), "--json"});
    QCOMPARE(nlohmann::json::parse(r.out.toStdString())["kept"].get<int>(), frames_);
  }

  void judgeAgainstLabels() {
    auto r = runCli(
        {"judge", "--labels", q(labels_), "--model", q(model_), "--track", q(track_), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["rows"].size(), std::size_t(6));
    for (const auto& row : j["rows"]) {
      qInfo("%s %s: %d frames, classify-track %.1f %%, baseline %.1f %%, constant %.1f %%",
            row["attribute"].get<std::string>().c_str(), row["split"].get<std::string>().c_str(),
            row["frames"].get<int>(), row["classifier"].get<double>(),
            row["baseline"].get<double>(), row["constant"].get<double>());
      QVERIFY(row["frames"].get<int>() > 5);
      if (row["attribute"] == "mouth")
        QVERIFY2(row["classifier"].get<double>() >= 75.0, "mouth calls disagree with the labels");
    }
    // --work with scans that have no photo landmarks (parametric ones): nothing to measure
    // closed lips on, exit 3 naming the folder.
    r = runCli({"judge", "--labels", q(labels_), "--model", q(model_), "--track", q(track_),
                "--work", q(tmp_.path / "work")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("work") && r.err.contains("neutral (N) scan"), qPrintable(r.err));
    // A malformed label file: exit 3, the file and the line named.
    const fs::path bad = tmp_.path / "bad.csv";
    writeFileAtomic(bad, "frame,face,mouth,brows,eyes,split\n3,0,ajar,,,tune\n");
    r = runCli({"judge", "--labels", q(bad), "--model", q(model_), "--track", q(track_)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("bad.csv:2") && r.err.contains("ajar"), qPrintable(r.err));
  }

  void benchPrintsFramesPerSecond() {
    const auto r = runCli({"bench", "classify-track", "--frames", "500", "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["frames"].get<int>(), 500);
    QVERIFY(j["frames_per_cpu_second"].get<double>() > 0);
    QVERIFY(j.contains("goal_met"));
  }
};

QTEST_APPLESS_MAIN(TestCliRealVideo)
#include "test_cli_real_video.moc"
