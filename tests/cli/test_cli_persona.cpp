// persona build / persona-info / prune / drive / bench build / bench drive through the CLI,
// on a work folder of parametric scans (fast) with tracks imported from .pts files.
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/subject_frames.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "support/subject_track.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::runCli;

using persona::test::q;

class TestCliPersona : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  std::vector<ScanResult> scans_;
  fs::path model_, actor_, user_;

  fs::path importSubject(int subject, const std::string& name, int hold) {
    return persona::test::importSubjectTrack(scans_, subject, tmp_.path, name, hold);
  }

 private slots:
  void initTestCase() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    so.magnitude = 1.5;
    so.fullMask = true;
    scans_ = syntheticLandmarkResults(so);
    const WorkFolder work(tmp_.path / "work");
    for (const auto& s : scans_) {
      ensureDirectory(work.scanFile(s.id).parent_path());
      writeScanResult(work.scanFile(s.id), s);
    }
    model_ = tmp_.path / "model.json";
    const auto r =
        runCli({"train", "--work", q(tmp_.path / "work"), "--out", q(model_), "--restarts", "1",
                "--max-epochs", "200", "--seed", "3", "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto m = nlohmann::json::parse(readTextFile(model_));
    QVERIFY(!m["depth_samples"].empty());
    const auto test = m["provenance"]["test_subjects"];
    QVERIFY(test.size() >= 2);
    actor_ = importSubject(std::stoi(test[0].get<std::string>().substr(2)), "actor", 1);
    user_ = importSubject(std::stoi(test[1].get<std::string>().substr(2)), "user", 30);
    QVERIFY(fs::exists(actor_) && fs::exists(user_));
  }

  void buildInfoPruneDrive() {
    const fs::path persona = tmp_.path / "actor.persona.json";
    auto r = runCli({"build", "--model", q(model_), "--track", q(actor_), "--out", q(persona),
                     "--neutral", "0", "--no-prune", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto j = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(j["masks"].get<int>() > 50);
    QCOMPARE(j["pruning"]["applied"].get<bool>(), false);
    QCOMPARE(j["components"].size(), std::size_t(5));

    r = runCli({"persona-info", q(persona)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("mouth: ") && r.out.contains("masks from"), qPrintable(r.out));
    r = runCli({"persona-info", q(persona), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const int masks = nlohmann::json::parse(r.out.toStdString())["masks"].get<int>();

    // Prune: a dry run prints and writes nothing; a large l3 removes masks, saying why.
    const std::string before = readBinaryFile(persona);
    r = runCli({"prune", q(persona), "--l3", "0.5", "--dry-run"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("would remove") && r.out.contains("below l3"), qPrintable(r.out));
    QVERIFY(readBinaryFile(persona) == before);
    const fs::path pruned = tmp_.path / "pruned.persona.json";
    r = runCli({"prune", q(persona), "--l3", "0.5", "--out", q(pruned), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["masks_before"].get<int>(), masks);
    QVERIFY(j["masks_after"].get<int>() < masks);
    QCOMPARE(static_cast<int>(j["removed"].size()), masks - j["masks_after"].get<int>());
    r = runCli({"prune", q(persona), "--l3", "0"});
    QCOMPARE(r.exitCode, 2);

    // Drive: keyframes JSON and the dense CSV.
    const fs::path keys = tmp_.path / "user.keyframes.json", csv = tmp_.path / "user.csv";
    r = runCli({"drive", "--model", q(model_), "--persona", q(persona), "--track", q(user_),
                "--out", q(keys), "--csv", q(csv), "--blend", "3", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QVERIFY(j["keyframes"].get<int>() > 0);
    QCOMPARE(j["neutral"]["rule"].get<std::string>(), std::string("first-second"));
    QVERIFY2(j["warnings"].empty(), qPrintable(r.err));
    const auto k = nlohmann::json::parse(readTextFile(keys));
    QCOMPARE(k["format"].get<std::string>(), std::string("persona-keyframes"));
    QCOMPARE(k["keyframes"].size(), std::size_t(j["keyframes"].get<int>()));
    const auto& first = k["keyframes"][0]["components"][0];
    QCOMPARE(first["mask"].size(), std::size_t(95));
    QVERIFY(first["source"].contains("frame"));
    const std::string table = readTextFile(csv);
    QCOMPARE(static_cast<int>(std::count(table.begin(), table.end(), '\n')),
             j["frames"].get<int>() + 1);

    // Determinism: the same inputs give byte-identical Persona and keyframe files.
    const fs::path persona2 = tmp_.path / "again.persona.json",
                   keys2 = tmp_.path / "again.keyframes.json";
    QCOMPARE(runCli({"build", "--model", q(model_), "--track", q(actor_), "--out", q(persona2),
                     "--neutral", "0", "--no-prune"})
                 .exitCode,
             0);
    QVERIFY(readBinaryFile(persona2) == before);
    QCOMPARE(runCli({"drive", "--model", q(model_), "--persona", q(persona), "--track", q(user_),
                     "--out", q(keys2)})
                 .exitCode,
             0);
    QVERIFY(readBinaryFile(keys2) == readBinaryFile(keys));
  }

  void turningHeadGivesTheActorsOwnDepth() {
    // Two performances of the default script, one turning the head (10°) and one frontal.
    const fs::path turning = tmp_.path / "turning.track.json",
                   frontal = tmp_.path / "frontal.track.json";
    const fs::path truth = tmp_.path / "turning.truth.json";
    auto r = runCli({"synth-performance", "--subject", "3", "--seed", "5", "--head-motion", "10",
                     "--out-track", q(turning), "--truth", q(truth), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"synth-performance", "--subject", "3", "--seed", "5", "--out-track", q(frontal),
                "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const fs::path persona = tmp_.path / "turning.persona.json";
    r = runCli({"build", "--model", q(model_), "--track", q(turning), "--out", q(persona),
                "--registration", "3d", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["registration"].get<std::string>(), std::string("3d"));
    QCOMPARE(j["shape"]["source"].get<std::string>(), std::string("head-motion"));
    QVERIFY(j["shape"]["frames"].get<int>() >= 10);
    QVERIFY(j["shape"]["spread_deg"].get<double>() >= 4.0);
    QVERIFY(nlohmann::json::parse(readTextFile(persona))["shape"]["points"].size() == 68);
    r = runCli({"persona-info", q(persona)});
    QVERIFY2(r.out.contains("registration: 3d; neutral depth: own shape from head motion ("),
             qPrintable(r.out));
    // The user's own masks take the user's depth; the keyframes say so.
    const fs::path keys = tmp_.path / "turning.keyframes.json";
    r = runCli({"drive", "--model", q(model_), "--persona", q(persona), "--track", q(turning),
                "--registration", "3d", "--out", q(keys), "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["user_shape"]["source"].get<std::string>(), std::string("head-motion"));
    QVERIFY(nlohmann::json::parse(readTextFile(keys))["user"].contains("shape"));
    // evaluate's summary says where each side's depth came from.
    r = runCli({"evaluate", "--model", q(model_), "--persona", q(persona), "--user-track",
                q(turning), "--user-truth", q(truth), "--actor-truth", q(truth), "--registration",
                "3d", "--out", q(tmp_.path / "turning.evaluation"), "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["registration"].get<std::string>(), std::string("3d"));
    QCOMPARE(j["actor_shape"]["source"].get<std::string>(), std::string("head-motion"));
    QCOMPARE(j["user_shape"]["source"].get<std::string>(), std::string("head-motion"));

    // A frontal track keeps K0's depth and says why; insisting is a clear error.
    const fs::path flat = tmp_.path / "frontal.persona.json";
    r = runCli({"build", "--model", q(model_), "--track", q(frontal), "--out", q(flat)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(
        r.out.contains("neutral depth: K0's depth, no shape from head motion: the head turns by"),
        qPrintable(r.out));
    QVERIFY(!nlohmann::json::parse(readTextFile(flat)).contains("shape"));
    r = runCli({"build", "--model", q(model_), "--track", q(frontal), "--out",
                q(tmp_.path / "insist.persona.json"), "--shape", "head-motion"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("the actor: no shape from head motion (--shape head-motion): the head "
                            "turns by") &&
                 r.err.count('\n') == 1,
             qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "insist.persona.json"));
    r = runCli({"build", "--model", q(model_), "--track", q(frontal), "--out",
                q(tmp_.path / "x.json"), "--shape", "guess"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("'standard', 'auto' or 'head-motion'"), qPrintable(r.err));
    r = runCli({"drive", "--model", q(model_), "--persona", q(flat), "--track", q(frontal), "--out",
                q(tmp_.path / "x.json"), "--registration", "4d"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("registration must be '2d' or '3d'"), qPrintable(r.err));
  }

  void badInput() {
    const fs::path persona = tmp_.path / "bad.persona.json";
    auto r = runCli({"build", "--model", q(model_), "--track", q(actor_), "--out", q(persona),
                     "--neutral", "0"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const std::string text = readTextFile(persona);
    const fs::path keys = tmp_.path / "bad.keyframes.json";

    // A user whose first second is not neutral (frames 10-14 open the mouth wide): a warning
    // naming the frames and the spread.
    auto moving = nlohmann::json::parse(readTextFile(user_));
    for (int f = 10; f <= 14; ++f)
      for (int i = 55; i < 68; ++i) {
        auto& y = moving["faces"][0]["frames"][f]["points"][2 * i + 1];
        y = y.get<double>() + 40.0;
      }
    writeFileAtomic(tmp_.path / "moving.track.json", moving.dump());
    r = runCli({"drive", "--model", q(model_), "--persona", q(persona), "--track",
                q(tmp_.path / "moving.track.json"), "--out", q(keys)});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains(
                 "warning: the first second of face 0 is not a steady neutral: frames 10-14 ") &&
                 r.err.contains("% of the eye-corner distance"),
             qPrintable(r.err));
    fs::remove(keys);

    // A Persona made with another model.
    auto m = nlohmann::json::parse(readTextFile(model_));
    m["thresholds"]["l1"] = 0.2;
    const fs::path other = tmp_.path / "other.model.json";
    writeFileAtomic(other, m.dump(1));
    r = runCli({"drive", "--model", q(other), "--persona", q(persona), "--track", q(user_), "--out",
                q(keys)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("another model") && r.err.count('\n') == 1, qPrintable(r.err));
    QVERIFY(!fs::exists(keys));

    // A Persona of a newer version, a truncated one, one with an empty class.
    auto p = nlohmann::json::parse(text);
    p["version"] = 2;
    writeFileAtomic(tmp_.path / "newer.persona.json", p.dump());
    r = runCli({"persona-info", q(tmp_.path / "newer.persona.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("newer.persona.json") && r.err.contains("newer version"),
             qPrintable(r.err));
    writeFileAtomic(tmp_.path / "cut.persona.json", text.substr(0, text.size() / 3));
    r = runCli({"drive", "--model", q(model_), "--persona", q(tmp_.path / "cut.persona.json"),
                "--track", q(user_), "--out", q(keys)});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(
        r.err.contains("cut.persona.json") && r.err.contains("truncated") && r.err.count('\n') == 1,
        qPrintable(r.err));
    QVERIFY(!fs::exists(keys));
    p = nlohmann::json::parse(text);
    p["components"][1]["classes"][0]["masks"] = nlohmann::json::array();
    writeFileAtomic(tmp_.path / "empty.persona.json", p.dump());
    r = runCli({"prune", q(tmp_.path / "empty.persona.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("empty class"), qPrintable(r.err));

    // A track of another point count.
    auto t = nlohmann::json::parse(readTextFile(user_));
    auto& pts = t["faces"][0]["frames"][3]["points"];
    pts.erase(pts.size() - 1);
    pts.erase(pts.size() - 1);
    writeFileAtomic(tmp_.path / "67.track.json", t.dump());
    r = runCli({"build", "--model", q(model_), "--track", q(tmp_.path / "67.track.json"), "--out",
                q(tmp_.path / "67.persona.json")});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("67.track.json") && r.err.contains("expected 68 points, found 67"),
             qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "67.persona.json"));

    // Bad options ("auto" is a neutral rule now, issues 8 and 9: a word that is none).
    r = runCli({"build", "--model", q(model_), "--track", q(actor_), "--out",
                q(tmp_.path / "x.json"), "--neutral", "sometimes"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("--neutral"));
    r = runCli({"build", "--model", q(model_), "--track", q(actor_), "--out",
                q(tmp_.path / "x.json"), "--face", "4"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY(r.err.contains("no face 4"));
  }

  void benches() {
    auto r = runCli({"bench", "build", "--frames", "300", "--subjects", "8", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["frames"].get<int>(), 300);
    QVERIFY(j["frames_per_second"].get<double>() > 0);
    // All cores: one 300-frame run per hardware thread.
    const int threads = j["all_cores"]["threads"].get<int>();
    QVERIFY(threads >= 1);
    QCOMPARE(j["all_cores"]["frames"].get<int>(), 300 * threads);
    r = runCli({"bench", "drive", "--frames", "300", "--subjects", "8", "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["frames"].get<int>(), 300);
    QVERIFY(j["keyframes"].get<int>() > 0);
    QCOMPARE(j["all_cores"]["frames"].get<int>(), 300 * j["all_cores"]["threads"].get<int>());
  }
};

QTEST_GUILESS_MAIN(TestCliPersona)
#include "test_cli_persona.moc"
