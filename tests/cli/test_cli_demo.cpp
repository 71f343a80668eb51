// persona demo: every stage runs once, a re-run reuses what is still valid, a changed
// option or a deleted output runs again exactly the stages it affects, and a missing video
// is a clear error that keeps the finished stages.
#include <QtTest>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "persona/core/text.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

namespace {
std::map<std::string, std::string> statuses(const nlohmann::json& summary) {
  std::map<std::string, std::string> s;
  for (const auto& st : summary.at("stages"))
    s[st.at("stage").get<std::string>()] = st.at("status").get<std::string>();
  return s;
}

std::uint64_t hashOf(const fs::path& p) { return text::fnv1a64(readBinaryFile(p)); }
}  // namespace

class TestCliDemo : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path out_;
  QStringList base_;

  nlohmann::json demo(const QStringList& extra, int expectExit = 0) {
    const auto r = runCli(base_ + extra);
    if (r.exitCode != expectExit) {
      qWarning("%s", qPrintable(r.err));
      return nullptr;
    }
    if (expectExit != 0) return nlohmann::json{{"err", r.err.toStdString()}};
    return nlohmann::json::parse(r.out.toStdString());
  }

 private slots:
  void initTestCase() {
    // Two tracks of synthetic performers stand in for the video's two faces (tracking a
    // video is tested elsewhere; here it would only add minutes).
    for (const auto& [who, subject] : {std::pair{"actor", "30"}, std::pair{"user", "31"}}) {
      const auto r =
          runCli({"synth-performance", "--subject", subject, "--seed", "3", "--out-track",
                  q(tmp_.path / (std::string(who) + ".track.json")), "--truth",
                  q(tmp_.path / (std::string(who) + ".truth.json")), "--quiet"});
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    }
    out_ = tmp_.path / "demo";
    base_ = {"demo",
             "--out",
             q(out_),
             "--subjects",
             "8",
             "--actor-track",
             q(tmp_.path / "actor.track.json"),
             "--actor-face",
             "0",
             "--user-track",
             q(tmp_.path / "user.track.json"),
             "--user-face",
             "0",
             "--json",
             "--quiet"};
  }

  void firstRunRunsEveryStage() {
    const auto j = demo({});
    QVERIFY(!j.is_null());
    const auto s = statuses(j);
    for (const char* stage : {"synth", "prep", "train", "build", "persona-info", "drive",
                              "perform-actor", "perform-user", "pair-build", "evaluate"})
      QVERIFY2(s.count(stage) && s.at(stage).rfind("ran", 0) == 0, stage);
    QVERIFY2(!s.count("track"), "given tracks, the video is not tracked");
    for (const char* f :
         {"model.json", "report/report.html", "actor.persona.json", "user.keyframes.json",
          "user.keyframes.csv", "pair/evaluation/evaluation.html", "logs/train.log"})
      QVERIFY2(fs::is_regular_file(out_ / f), f);
    // The headline figures are the stages' own: read them back from their files.
    const auto ev = nlohmann::json::parse(readTextFile(out_ / "pair/evaluation/evaluation.json"));
    QCOMPARE(j["headline"]["style_ratio"].get<double>(),
             ev["headline"]["mean_ratio"].get<double>());
    const auto kf = nlohmann::json::parse(readTextFile(out_ / "user.keyframes.json"));
    QCOMPARE(j["headline"]["keyframes"].get<double>(), kf["keyframe_count"].get<double>());
    QVERIFY(j["headline"]["keyframe_coverage"].get<double>() > 0.5);
    QVERIFY(j["headline"].contains("held_out_accuracy"));
  }

  void rerunReusesEverything() {
    const auto model = hashOf(out_ / "model.json");
    const auto keyframes = hashOf(out_ / "user.keyframes.json");
    const auto j = demo({});
    QVERIFY(!j.is_null());
    for (const auto& [stage, status] : statuses(j))
      if (stage != "persona-info") QVERIFY2(status == "reused", stage.c_str());
    QCOMPARE(hashOf(out_ / "model.json"), model);
    QCOMPARE(hashOf(out_ / "user.keyframes.json"), keyframes);
  }

  void changedOptionRunsOnlyWhatItAffects() {
    const auto j = demo({"--blend", "3"});
    QVERIFY(!j.is_null());
    const auto s = statuses(j);
    for (const char* stage : {"synth", "prep", "train", "build", "pair-build", "evaluate"})
      QVERIFY2(s.at(stage) == "reused", stage);
    QCOMPARE(s.at("drive"), std::string("ran"));
  }

  void deletedOutputRunsItsStageAndWhatFollows() {
    fs::remove(out_ / "pair" / "actor.persona.json");
    const auto j = demo({"--blend", "3"});
    QVERIFY(!j.is_null());
    const auto s = statuses(j);
    QCOMPARE(s.at("pair-build"), std::string("ran"));
    QCOMPARE(s.at("evaluate"), std::string("ran"));
    QCOMPARE(s.at("train"), std::string("reused"));
    QCOMPARE(s.at("drive"), std::string("reused"));
  }

  void missingVideoIsAClearErrorAndKeepsFinishedStages() {
    const fs::path video = tmp_.path / "no-such-video.avi";
    const auto r =
        runCli({"demo", "--out", q(out_), "--subjects", "8", "--video", q(video), "--quiet"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains(q(video)), qPrintable(r.err));
    QVERIFY2(r.out.contains("train: action-unit classifiers (reused)"), qPrintable(r.out));
    QVERIFY(fs::is_regular_file(out_ / "stages" / "train.json"));
    QVERIFY(fs::is_regular_file(out_ / "model.json"));
  }
};

QTEST_GUILESS_MAIN(TestCliDemo)
#include "test_cli_demo.moc"
