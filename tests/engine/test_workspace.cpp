// The studio workspace store: edits, undo/redo, corrections for `persona prep`, and
// durability when the writing process is killed.
#include <sqlite3.h>

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <cstdio>
#include <iostream>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/workspace/workspace.h"
#include "support/sql_exec.h"

using namespace persona;

namespace {
std::filesystem::path wsPath(const QTemporaryDir& d, const char* name = "review.persona-ws") {
  return std::filesystem::path(d.path().toStdString()) / name;
}
Point3 pointFor(int k) { return {0.5 * k, -1.25 * k, 3.0 + k}; }

using persona::test::sqlExec;

// The child of crashKeepsCommittedEdits: applies edits forever, printing each id after its
// call returned (= committed), until it is killed.
int crashChild(const char* file) {
  Workspace ws = Workspace::open(file, "child");
  for (int k = 0;; ++k) {
    const std::string scan = "bs" + std::to_string(100 + k % 7) + "_N_N_0";
    std::int64_t id = 0;
    switch (k % 4) {
      case 0:
        id = ws.moveLandmark(scan, k % 68, pointFor(k), pointFor(k - 1), pointFor(0));
        break;
      case 1:
        id = ws.moveContourPoint(scan, k % 16, pointFor(k), std::nullopt, pointFor(1));
        break;
      case 2:
        id = ws.decide(scan, k % 8 != 2, k % 8 == 2 ? "blurred " + std::to_string(k) : "");
        break;
      default: {
        if (k % 12 == 3) {
          auto u = ws.undo();
          std::printf("undo %lld\n", u ? static_cast<long long>(u->id) : -1LL);
          std::fflush(stdout);
          continue;
        }
        id = ws.addNote(scan, "note " + std::to_string(k));
      }
    }
    std::printf("edit %lld %d\n", static_cast<long long>(id), k);
    std::fflush(stdout);
  }
}
}  // namespace

class TestWorkspace : public QObject {
  Q_OBJECT
 private slots:
  void createOpenAndSources() {
    QTemporaryDir d;
    const auto f = wsPath(d);
    {
      Workspace ws = Workspace::create(f, "ana");
      ws.addSource(SourceKind::Database, "/data/bosphorus");
      ws.addSource(SourceKind::WorkFolder, "/data/work");
      ws.addSource(SourceKind::Database, "/data/bosphorus");  // once only
      ws.addSource(SourceKind::Persona, "/data/actor.persona");
    }
    QVERIFY_THROWS_EXCEPTION(IoError, Workspace::create(f, "ana"));
    Workspace ws = Workspace::open(f, "ben");
    QCOMPARE(ws.sources().size(), std::size_t(3));
    QCOMPARE(ws.database().string(), std::string("/data/bosphorus"));
    QCOMPARE(ws.workFolder().string(), std::string("/data/work"));
    ws.removeSource(SourceKind::Persona, "/data/actor.persona");
    QVERIFY(ws.sources(SourceKind::Persona).empty());
    QCOMPARE(ws.checkIntegrity(), std::string("ok"));
  }

  void migratesVersion1Workspaces() {
    QTemporaryDir d;
    const auto f = wsPath(d);
    {
      Workspace ws = Workspace::create(f, "ana");
      ws.addSource(SourceKind::Database, "/data/bosphorus");
      ws.decide("bs000_N_N_0", true);
    }
    // What a version-1 program wrote: the sources table without keyframes and videos, and no
    // curation tables (schema 3) nor track correction tables (schema 4).
    sqlExec(f,
            "DELETE FROM schema_version; INSERT INTO schema_version VALUES (1, 'x');"
            "DROP TABLE curation_history; DROP TABLE curation_edits; DROP TABLE personas;"
            "DROP TABLE track_correction_history; DROP TABLE track_corrections;"
            "CREATE TABLE old(id INTEGER PRIMARY KEY, kind TEXT NOT NULL CHECK(kind IN "
            "('database','work','model','track','persona')), path TEXT NOT NULL, added_at TEXT "
            "NOT NULL, UNIQUE(kind, path)); INSERT INTO old SELECT * FROM sources;"
            "DROP TABLE sources; ALTER TABLE old RENAME TO sources;");
    {
      Workspace ws = Workspace::open(f, "ben");
      QCOMPARE(ws.database().string(), std::string("/data/bosphorus"));
      ws.addSource(SourceKind::Keyframes, "/data/user.keyframes.json");
      ws.addSource(SourceKind::Video, "/data/user.avi");
      QCOMPARE(ws.review("bs000_N_N_0").accepted, std::optional<bool>(true));
      QCOMPARE(ws.checkIntegrity(), std::string("ok"));
    }
    Workspace ws = Workspace::open(f, "ana");  // a second open does not migrate again
    QCOMPARE(ws.sources().size(), std::size_t(3));
    QCOMPARE(ws.sources(SourceKind::Keyframes).front().string(),
             std::string("/data/user.keyframes.json"));
  }

  void rejectsForeignAndNewerFiles() {
    QTemporaryDir d;
    const auto junk = wsPath(d, "junk.persona-ws");
    writeFileAtomic(junk, "this is not a database, just text that is long enough to matter....");
    QVERIFY_THROWS_EXCEPTION(FormatError, Workspace::open(junk, "ana"));
    QVERIFY_THROWS_EXCEPTION(IoError, Workspace::open(wsPath(d, "missing.persona-ws"), "ana"));
    const auto f = wsPath(d);
    { Workspace::create(f, "ana"); }
    // A newer program wrote this file: refuse it rather than misread it.
    sqlExec(f, "INSERT INTO schema_version VALUES (99, 'x')");
    QVERIFY_THROWS_EXCEPTION(VersionError, Workspace::open(f, "ana"));
  }

  void editsRecordWhoWhenAndReplacedValue() {
    QTemporaryDir d;
    Workspace ws = Workspace::create(wsPath(d), "ana");
    const Point3 autoP(1, 2, 3), first(4, 5, 6), second(7, 8, 9);
    const auto a = ws.moveLandmark("bs001_N_N_0", 30, first, autoP, autoP);
    const auto b = ws.moveLandmark("bs001_N_N_0", 30, second, first, autoP);
    QVERIFY(b > a);
    const auto e = ws.edit(b);
    QVERIFY(e);
    QCOMPARE(e->author, std::string("ana"));
    QCOMPARE(e->at.size(), std::size_t(24));  // 2026-12-13T01:02:03.456Z
    QCOMPARE(*e->before, first);
    QCOMPARE(*e->automatic, autoP);
    QCOMPARE(e->value, second);
    QCOMPARE(ws.review("bs001_N_N_0").landmarks.at(30), second);
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, ws.moveLandmark("bs001_N_N_0", 68, first, {}, {}));
    QVERIFY_THROWS_EXCEPTION(InvalidArgument,
                             ws.moveContourPoint("bs001_N_N_0", 16, first, {}, {}));
    QVERIFY_THROWS_EXCEPTION(InvalidArgument, ws.decide("bs001_N_N_0", false, ""));
  }

  void undoRedoAndBranching() {
    QTemporaryDir d;
    const auto f = wsPath(d);
    const std::string s = "bs002_E_HAPPY_0";
    {
      Workspace ws = Workspace::create(f, "ana");
      QVERIFY(!ws.canUndo());
      QVERIFY(!ws.undo());
      ws.moveLandmark(s, 48, pointFor(1), {}, {});
      ws.moveLandmark(s, 48, pointFor(2), pointFor(1), {});
      const auto c = ws.moveContourPoint(s, 3, pointFor(3), {}, {});
      QCOMPARE(ws.undo()->id, c);
      QCOMPARE(ws.undo()->point, 48);
      QCOMPARE(ws.review(s).landmarks.at(48), pointFor(1));
      QVERIFY(ws.review(s).contour.empty());
      QCOMPARE(ws.redoStack().size(), std::size_t(2));
    }
    {
      // The undo/redo log survives a restart.
      Workspace ws = Workspace::open(f, "ben");
      QVERIFY(ws.canRedo());
      QCOMPARE(ws.redo()->value, pointFor(2));
      QCOMPARE(ws.review(s).landmarks.at(48), pointFor(2));
      // A new edit discards the remaining redo branch (the contour move).
      ws.decide(s, false, "motion blur");
      QVERIFY(!ws.canRedo());
      QVERIFY(!ws.redo());
      const auto all = ws.edits(s);
      QCOMPARE(all.size(), std::size_t(4));
      QVERIFY(all[2].state == EditState::Discarded);
      QCOMPARE(ws.review(s).contour.size(), std::size_t(0));
      QCOMPARE(ws.undoStack().size(), std::size_t(3));
      QCOMPARE(ws.checkIntegrity(), std::string("ok"));
    }
  }

  void undoPerScan() {
    QTemporaryDir d;
    const std::string a = "bs001_N_N_0", b = "bs002_N_N_0";
    Workspace ws = Workspace::create(wsPath(d), "ana");
    const auto a1 = ws.moveLandmark(a, 30, pointFor(1), {}, {});
    const auto b1 = ws.moveLandmark(b, 30, pointFor(2), {}, {});
    const auto a2 = ws.decide(a, true);
    const auto b2 = ws.addNote(b, "blurred");
    // Undo of a scan takes its own newest edit, not the workspace's.
    QCOMPARE(ws.undo(a)->id, a2);
    QCOMPARE(ws.undo(a)->id, a1);
    QVERIFY(!ws.canUndo(a));
    QVERIFY(!ws.undo(a));
    QVERIFY(ws.canRedo(a));
    QVERIFY(!ws.canRedo(b));
    QCOMPARE(ws.undoStack(b).size(), std::size_t(2));
    QCOMPARE(ws.review(b).notes.size(), std::size_t(1));
    // An edit of another scan keeps this scan's redo branch; one of this scan ends it.
    ws.addNote(b, "second");
    QCOMPARE(ws.redoStack(a).size(), std::size_t(2));
    QCOMPARE(ws.checkIntegrity(), std::string("ok"));
    QCOMPARE(ws.redo(a)->id, a1);
    QCOMPARE(ws.review(a).landmarks.at(30), pointFor(1));
    ws.addNote(a, "third");
    QVERIFY(!ws.canRedo(a));
    QVERIFY(ws.edit(a2)->state == EditState::Discarded);
    QVERIFY(ws.edit(b1)->state == EditState::Active && ws.edit(b2)->state == EditState::Active);
    // Without a scan: the newest active edit of any scan.
    QCOMPARE(ws.undo()->scan, a);
    QCOMPARE(ws.checkIntegrity(), std::string("ok"));
  }

  void resetToAutomaticClearsPointsKeepsDecision() {
    QTemporaryDir d;
    Workspace ws = Workspace::create(wsPath(d), "ana");
    const std::string s = "bs003_LFAU_12_0";
    ws.moveLandmark(s, 8, pointFor(1), {}, {});
    ws.moveContourPoint(s, 0, pointFor(2), {}, {});
    ws.decide(s, true);
    ws.resetToAutomatic(s);
    auto r = ws.review(s);
    QVERIFY(!r.corrected());
    QCOMPARE(r.accepted, std::optional<bool>(true));
    // Undoing the reset brings the corrections back.
    ws.undo();
    r = ws.review(s);
    QCOMPARE(r.landmarks.size(), std::size_t(1));
    QCOMPARE(r.contour.size(), std::size_t(1));
  }

  void correctionsForPrep() {
    QTemporaryDir d;
    Workspace ws = Workspace::create(wsPath(d), "ana");
    ws.moveLandmark("bs001_N_N_0", 30, Point3(1.5, 2.5, 9), {}, {});
    ws.moveContourPoint("bs001_N_N_0", 15, Point3(-60, 10, -70), {}, {});
    ws.decide("bs002_N_N_0", false, "hair over the forehead");
    ws.decide("bs002_N_N_0", true);  // changed her mind
    ws.decide("bs003_N_N_0", false, "eyes closed");
    ws.addNote("bs004_N_N_0", "looks fine");  // a note is not a correction
    ws.moveLandmark("bs005_N_N_0", 1, Point3(0, 0, 0), {}, {});
    ws.resetToAutomatic("bs005_N_N_0");  // nothing left to apply
    const Corrections c = ws.corrections();
    QCOMPARE(c.size(), std::size_t(3));
    const auto& one = c.at("bs001_N_N_0");
    QCOMPARE(one.landmarks.at(30), Point2(1.5, 2.5));
    QCOMPARE(one.contour.at(15), Point2(-60, 10));
    QVERIFY(!one.accepted);
    QCOMPARE(c.at("bs002_N_N_0").accepted, std::optional<bool>(true));
    QVERIFY(c.at("bs002_N_N_0").reason.empty());
    QCOMPARE(c.at("bs003_N_N_0").accepted, std::optional<bool>(false));
    QCOMPARE(c.at("bs003_N_N_0").reason, std::string("eyes closed"));
    QVERIFY(!c.count("bs004_N_N_0"));
    QVERIFY(!c.count("bs005_N_N_0"));
  }

  void crashKeepsCommittedEdits_data() {
    QTest::addColumn<int>("killAfter");
    QTest::newRow("early") << 5;
    QTest::newRow("later") << 120;
  }
  void crashKeepsCommittedEdits() {
    QFETCH(int, killAfter);
    QTemporaryDir d;
    const auto f = wsPath(d);
    { Workspace::create(f, "parent"); }
    QProcess child;
    child.setProgram(QCoreApplication::applicationFilePath());
    child.setArguments({"--crash-child", QString::fromStdString(f.string())});
    child.start();
    QVERIFY(child.waitForStarted());
    std::map<std::int64_t, int> committed;  // id → k
    std::vector<std::int64_t> undone;
    QByteArray pending;
    while (static_cast<int>(committed.size()) < killAfter) {
      QVERIFY2(child.waitForReadyRead(10000), "child stopped reporting edits");
      pending += child.readAllStandardOutput();
      int nl;
      while ((nl = pending.indexOf('\n')) >= 0) {
        const auto line = QString::fromUtf8(pending.left(nl)).split(' ');
        pending.remove(0, nl + 1);
        if (line[0] == "edit")
          committed[line[1].toLongLong()] = line[2].toInt();
        else if (line[1].toLongLong() > 0)
          undone.push_back(line[1].toLongLong());
      }
    }
    child.kill();  // SIGKILL, in the middle of whatever it was doing
    QVERIFY(child.waitForFinished());
    QCOMPARE(child.exitStatus(), QProcess::CrashExit);

    Workspace ws = Workspace::open(f, "parent");
    QCOMPARE(ws.checkIntegrity(), std::string("ok"));
    for (const auto& [id, k] : committed) {
      const auto e = ws.edit(id);
      QVERIFY2(e, qPrintable(QString("committed edit %1 lost").arg(id)));
      if (e->kind == EditKind::Landmark || e->kind == EditKind::Contour)
        QCOMPARE(e->value, pointFor(k));
      QCOMPARE(e->author, std::string("child"));
    }
    for (auto id : undone) QVERIFY(ws.edit(id)->state != EditState::Active);
    // The store is still usable after the crash.
    const auto id = ws.addNote("bs100_N_N_0", "after the crash");
    QVERIFY(id > committed.rbegin()->first);
  }
};

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--crash-child") {
    try {
      return crashChild(argv[2]);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 3;
    }
  }
  QCoreApplication app(argc, argv);
  TestWorkspace t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_workspace.moc"
