// persona curate: each operation through the CLI gives the engine's applyCuration result,
// --dry-run writes nothing, --json summaries, and exit codes for bad arguments and files.
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "persona/core/files.h"
#include "persona/persona/curate.h"
#include "support/curation_persona.h"
#include "support/test_support.h"

using namespace persona;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

class TestCliCurate : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  fs::path persona_;

 private slots:
  void initTestCase() {
    persona_ = tmp_.path / "actor.persona.json";
    writePersona(persona_, persona::test::curationPersona());
  }

  void eachOperationAsTheEngine() {
    struct Case {
      QStringList args;
      CurationEdit edit;
    };
    using persona::test::curationEdit;
    using Op = CurationEdit::Op;
    const std::vector<Case> cases = {
        {{"delete-mask", "--component", "mouth", "--class", "LFAU_12", "--mask", "1"},
         curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {1}, "")},
        {{"move-mask", "--component", "mouth", "--class", "N", "--mask", "0", "--to", "LFAU_25"},
         curationEdit(Op::MoveMask, "mouth", "N", {0}, "LFAU_25")},
        {{"merge", "--component", "mouth", "--class", "N", "--to", "LFAU_12"},
         curationEdit(Op::MergeClasses, "mouth", "N", {}, "LFAU_12")},
        {{"split", "--component", "mouth", "--class", "LFAU_12", "--mask", "2,3", "--to", "X"},
         curationEdit(Op::SplitClass, "mouth", "LFAU_12", {2, 3}, "X")},
        {{"prefer", "--component", "left_eye", "--class", "N", "--mask", "1"},
         curationEdit(Op::MarkPreferred, "left_eye", "N", {1}, "")},
        {{"prune", "--l3", "0.02"}, curationEdit(Op::Prune, "", "", {}, "", 0.02)},
    };
    int n = 0;
    for (const auto& c : cases) {
      const fs::path out = tmp_.path / ("out" + std::to_string(n++) + ".persona.json");
      QStringList args = {"curate"};
      args << c.args << "--persona" << q(persona_) << "--out" << q(out) << "--json";
      const auto r = runCli(args);
      QVERIFY2(r.exitCode == 0, qPrintable(r.err));
      Persona expected = readPersona(persona_);
      const auto er = applyCuration(expected, c.edit);
      QVERIFY2(readTextFile(out) == serializePersona(expected), qPrintable(c.args.join(' ')));
      const auto j = nlohmann::json::parse(r.out.toStdString());
      QCOMPARE(j["description"].get<std::string>(), er.description);
      QCOMPARE(j["masks_after"].get<int>(), expected.maskCount());
      QCOMPARE(j["removed"].size(), er.removed.size());
    }
  }

  void dryRunAndInPlace() {
    const fs::path p = tmp_.path / "inplace.persona.json";
    writePersona(p, persona::test::curationPersona());
    const std::string before = readTextFile(p);
    auto r = runCli({"curate", "prune", "--persona", q(p), "--l3", "0.02", "--dry-run"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("would remove mouth LFAU_12 mask of frame 2"), qPrintable(r.out));
    QVERIFY(readTextFile(p) == before);
    r = runCli({"curate", "delete-mask", "--persona", q(p), "--component", "mouth", "--class", "N",
                "--mask", "0"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("deleted mouth N mask 0 (frame 5)"), qPrintable(r.out));
    QCOMPARE(readPersona(p).find("mouth")->find("N")->masks.size(), std::size_t(1));
  }

  void badArgumentsAndFiles() {
    auto r = runCli({"curate", "delete-mask", "--persona", q(persona_), "--component", "mouth",
                     "--class", "LFAU_99", "--mask", "0", "--out", q(tmp_.path / "x.json")});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("no class 'LFAU_99' in component 'mouth'") && r.err.contains("--class"),
             qPrintable(r.err));
    QVERIFY(!fs::exists(tmp_.path / "x.json"));
    r = runCli({"curate", "delete-mask", "--persona", q(persona_), "--component", "mouth",
                "--class", "N", "--mask", "5"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("no mask 5 in class 'N'") && r.err.contains("--mask"),
             qPrintable(r.err));
    r = runCli({"curate", "rename", "--persona", q(persona_)});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("unknown curation operation 'rename'"), qPrintable(r.err));
    r = runCli({"curate", "merge", "--persona", q(persona_), "--class", "N", "--to", "X"});
    QCOMPARE(r.exitCode, 2);
    QVERIFY2(r.err.contains("--component"), qPrintable(r.err));
    const fs::path bad = tmp_.path / "bad.persona.json";
    writeFileAtomic(bad, "{\"format\": \"persona-persona\", \"version\": 1");
    r = runCli({"curate", "prune", "--persona", q(bad), "--l3", "0.1"});
    QCOMPARE(r.exitCode, 3);
    QVERIFY2(r.err.contains("bad.persona.json") && r.err.contains("corrupt or truncated"),
             qPrintable(r.err));
    r = runCli({"curate", "--help"});
    QCOMPARE(r.exitCode, 0);
    QVERIFY(r.out.contains("delete-mask") && r.out.contains("--dry-run"));
  }
};

QTEST_GUILESS_MAIN(TestCliCurate)
#include "test_cli_curate.moc"
