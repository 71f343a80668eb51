// Persona curation in the workspace (schema 3): edits stored with who, when and what they
// replaced, per-Persona undo/redo across reopenings, the saved file being the original with
// the active edits replayed, migration of a schema-2 workspace, and a save loop killed with
// SIGKILL losing no committed edit and never leaving half a Persona file.
#include <sqlite3.h>

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/workspace/workspace.h"
#include "support/curation_persona.h"
#include "support/sql_exec.h"
#include "support/test_support.h"

using namespace persona;
using persona::test::curationPersona;
using persona::test::expectError;
namespace fs = std::filesystem;

namespace {
fs::path in(const QTemporaryDir& d, const char* name) {
  return fs::path(d.path().toStdString()) / name;
}

using persona::test::curationEdit;
using Op = CurationEdit::Op;

using persona::test::sqlExec;

// The child of saveKilledLosesNothing: curation edits and saves forever, printing each edit's
// id after addCuration returned (committed) and each saved identity after savePersona
// returned, until it is killed.
int saveLoopChild(const char* workspace, const char* persona) {
  Workspace ws = Workspace::open(workspace, "child");
  for (int k = 0;; ++k) {
    if (k % 5 == 4) {
      const auto u = ws.undoCuration(persona);
      std::printf("undo %lld\n", u ? static_cast<long long>(u->id) : -1LL);
    } else {
      const auto id = ws.addCuration(
          persona, k % 2 ? curationEdit(Op::MarkPreferred, "mouth", "LFAU_12", {k % 4})
                         : curationEdit(Op::MarkPreferred, "mouth", "LFAU_25", {k % 2}));
      std::printf("edit %lld\n", static_cast<long long>(id));
    }
    std::fflush(stdout);
    const std::string identity = ws.savePersona(persona);
    std::printf("saved %s\n", identity.c_str());
    std::fflush(stdout);
  }
}
}  // namespace

class TestWorkspaceCuration : public QObject {
  Q_OBJECT
 private slots:
  void editsUndoRedoAndSave() {
    QTemporaryDir d;
    const fs::path ws = in(d, "c.persona-ws"), file = in(d, "actor.persona.json");
    writePersona(file, curationPersona());
    const std::string original = readTextFile(file);
    std::int64_t moved = 0;
    {
      Workspace w = Workspace::create(ws, "ana");
      QVERIFY(w.curationEdits(file).empty());
      QVERIFY(serializePersona(w.curatedPersona(file)) == original);  // the file, no edit yet
      w.addCuration(file, curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {1}));
      moved = w.addCuration(file, curationEdit(Op::MoveMask, "mouth", "N", {0}, "LFAU_25"));
      // An edit the curated Persona cannot take is refused and not stored.
      expectError(
          [&] { w.addCuration(file, curationEdit(Op::DeleteMask, "mouth", "LFAU_12", {3})); },
          "no mask 3 in class 'LFAU_12'");
      QCOMPARE(w.curationEdits(file).size(), std::size_t(2));
      // Saving writes the original with the active edits replayed; the original is kept.
      const std::string id = w.savePersona(file);
      QCOMPARE(w.savedPersonaIdentity(file), id);
      const Persona saved = readPersona(file);
      QCOMPARE(personaIdentity(saved), id);
      QCOMPARE(saved.find("mouth")->find("LFAU_12")->masks.size(), std::size_t(3));
      QCOMPARE(saved.find("mouth")->find("LFAU_25")->masks.size(), std::size_t(3));
      QVERIFY(serializePersona(w.originalPersona(file)) == original);
      QCOMPARE(w.undoCuration(file)->id, moved);
    }
    // Across a reopening: the undone move is still undone and can be redone.
    Workspace w = Workspace::open(ws, "ben");
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
    const auto all = w.curationEdits(file);
    QCOMPARE(all.size(), std::size_t(2));
    QCOMPARE(all[0].author, std::string("ana"));
    QVERIFY(!all[0].at.empty());
    QVERIFY2(all[0].description.find("deleted mouth LFAU_12 mask 1 (frame 2)") == 0,
             all[0].description.c_str());
    const auto replaced = nlohmann::json::parse(all[0].replaced);
    QCOMPARE(replaced[0]["classes"][0]["masks"].size(), std::size_t(4));  // before the delete
    QVERIFY(all[1].state == EditState::Undone);
    QCOMPARE(w.curationRedoStack(file).size(), std::size_t(1));
    QCOMPARE(w.curatedPersona(file).find("mouth")->find("N")->masks.size(), std::size_t(2));
    QCOMPARE(w.redoCuration(file)->id, moved);
    QCOMPARE(w.curatedPersona(file).find("mouth")->find("N")->masks.size(), std::size_t(1));
    // A new edit discards the redo branch of its own Persona only.
    const fs::path other = in(d, "other.persona.json");
    writePersona(other, curationPersona());
    w.addCuration(other, curationEdit(Op::DeleteMask, "left_eye", "N", {0}));
    w.undoCuration(other);
    w.undoCuration(file);
    w.addCuration(file, curationEdit(Op::MarkPreferred, "mouth", "N", {1}));
    QVERIFY(w.curationEdits(file)[1].state == EditState::Discarded);
    QCOMPARE(w.curationRedoStack(other).size(), std::size_t(1));
    QCOMPARE(w.curatedPersonaFiles().size(), std::size_t(2));
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
    // The first edit of a file that is not a Persona names it.
    const fs::path junk = in(d, "junk.json");
    writeFileAtomic(junk, "{\"format\": \"something else\"}");
    expectError([&] { w.addCuration(junk, curationEdit(Op::DeleteMask, "mouth", "N", {0})); },
                "junk.json");
    QVERIFY(w.curatedPersonaFiles().size() == 2);
  }

  void migratesVersion2Workspaces() {
    QTemporaryDir d;
    const fs::path ws = in(d, "v2.persona-ws"), file = in(d, "actor.persona.json");
    writePersona(file, curationPersona());
    {
      Workspace w = Workspace::create(ws, "ana");
      w.decide("bs000_N_N_0", true);
    }
    // What a schema-2 program wrote: no curation (nor track correction) tables.
    sqlExec(ws,
            "DELETE FROM schema_version; INSERT INTO schema_version VALUES (2, 'x');"
            "DROP TABLE curation_history; DROP TABLE curation_edits; DROP TABLE personas;"
            "DROP TABLE track_correction_history; DROP TABLE track_corrections;");
    Workspace w = Workspace::open(ws, "ben");
    QCOMPARE(w.review("bs000_N_N_0").accepted, std::optional<bool>(true));
    w.addCuration(file, curationEdit(Op::DeleteMask, "mouth", "N", {0}));
    QCOMPARE(w.curationUndoStack(file).size(), std::size_t(1));
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
  }

  void saveKilledLosesNothing_data() {
    QTest::addColumn<int>("killAfter");
    QTest::newRow("early") << 3;
    QTest::newRow("later") << 40;
  }
  void saveKilledLosesNothing() {
    QFETCH(int, killAfter);
    QTemporaryDir d;
    const fs::path ws = in(d, "kill.persona-ws"), file = in(d, "actor.persona.json");
    writePersona(file, curationPersona());
    const std::string originalIdentity = personaIdentity(curationPersona());
    { Workspace::create(ws, "parent"); }
    QProcess child;
    child.setProgram(QCoreApplication::applicationFilePath());
    child.setArguments({"--save-loop-child", QString::fromStdString(ws.string()),
                        QString::fromStdString(file.string())});
    child.start();
    QVERIFY(child.waitForStarted());
    std::set<std::int64_t> committed;
    std::set<std::string> saved = {originalIdentity};
    QByteArray pending;
    while (static_cast<int>(committed.size()) < killAfter) {
      QVERIFY2(child.waitForReadyRead(20000), "child stopped reporting");
      pending += child.readAllStandardOutput();
      int nl;
      while ((nl = pending.indexOf('\n')) >= 0) {
        const auto line = QString::fromUtf8(pending.left(nl)).split(' ');
        pending.remove(0, nl + 1);
        if (line[0] == "edit") committed.insert(line[1].toLongLong());
        if (line[0] == "saved") saved.insert(line[1].toStdString());
      }
    }
    child.kill();  // SIGKILL, most likely inside a save (the loop's longest step)
    QVERIFY(child.waitForFinished());
    QCOMPARE(child.exitStatus(), QProcess::CrashExit);

    Workspace w = Workspace::open(ws, "parent");
    QCOMPARE(w.checkIntegrity(), std::string("ok"));
    std::set<std::int64_t> stored;
    for (const auto& r : w.curationEdits(file)) stored.insert(r.id);
    for (auto id : committed)
      QVERIFY2(stored.count(id), qPrintable(QString("committed curation edit %1 lost").arg(id)));
    // The file is whole: a save the child finished, or the one it was finishing (the
    // curated Persona of the committed edits).
    const Persona onDisk = readPersona(file);
    const std::string identity = personaIdentity(onDisk);
    saved.insert(personaIdentity(w.curatedPersona(file)));
    QVERIFY2(saved.count(identity), identity.c_str());
    // And the store goes on.
    w.addCuration(file, curationEdit(Op::DeleteMask, "mouth", "N", {0}));
    w.savePersona(file);
    QCOMPARE(readPersona(file).find("mouth")->find("N")->masks.size(), std::size_t(1));
  }
};

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--save-loop-child") {
    try {
      return saveLoopChild(argv[2], argv[3]);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 3;
    }
  }
  QCoreApplication app(argc, argv);
  TestWorkspaceCuration t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_workspace_curation.moc"
