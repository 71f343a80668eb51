// The whole learning chain through the CLI on a small synthetic database:
// persona synth → persona prep → persona train → persona classify (the tracker's .pts).
#include <QtTest>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::runCli;

class TestCliLearnSynth : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;

 private slots:
  void synthPrepTrainClassify() {
    const auto db = tmp_.path / "db", work = tmp_.path / "work", model = tmp_.path / "model.json";
    auto r = runCli({"synth", "--out", QString::fromStdString(db.string()), "--subjects", "12",
                     "--seed", "4", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"prep", "--db", QString::fromStdString(db.string()), "--out",
                QString::fromStdString(work.string()), "--quiet"});
    QVERIFY2(r.exitCode == 0 || r.exitCode == 1, qPrintable(r.err));
    r = runCli({"train", "--work", QString::fromStdString(work.string()), "--out",
                QString::fromStdString(model.string()), "--restarts", "2", "--json", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto j = nlohmann::json::parse(r.out.toStdString());
    QCOMPARE(j["components"].size(), std::size_t(5));
    // 12 subjects, 3 held out: far above chance (1/27 mouth, 1/12 others) even so.
    for (const auto& c : j["components"]) {
      qInfo("%s: %.3f", c["component"].get<std::string>().c_str(), c["accuracy"].get<double>());
      QVERIFY(c["accuracy"].get<double>() > 0.4);
    }
    const auto m = nlohmann::json::parse(readTextFile(model));
    QCOMPARE(m["provenance"]["database"].get<std::string>(), work.string());
    QVERIFY(m["provenance"]["scan_count"].get<int>() > 12 * 30);
    // The tracker's points of a wide-open mouth and of the neutral face, in image pixels.
    r = runCli({"classify", "--model", QString::fromStdString(model.string()), "--pts",
                QString::fromStdString((db / "bs001" / "bs001_LFAU_27_0.pts").string()),
                "--neutral", QString::fromStdString((db / "bs001" / "bs001_N_N_0.pts").string()),
                "--json"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    const auto c = nlohmann::json::parse(r.out.toStdString());
    const std::string mouth = c["components"][0]["first"].get<std::string>();
    QVERIFY2(mouth == "LFAU_27" || mouth == "LFAU_26" || mouth == "E_SURPRISE", mouth.c_str());
  }
};

QTEST_GUILESS_MAIN(TestCliLearnSynth)
#include "test_cli_learn_synth.moc"
