// The Persona mode's logic without a display (CurationSession): edits, per-Persona undo and
// redo across sessions, the prune preview, refused edits as messages, the mask mapped onto its
// source frame, and the saved file compared with `persona curate` doing the same edits.
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>

#include "curation_session.h"
#include "persona/core/files.h"
#include "persona/track/track.h"
#include "persona/workspace/workspace.h"
#include "support/curation_persona.h"
#include "support/test_support.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

class TestCurationLogic : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  fs::path dir_, ws_, persona_;

 private slots:
  void init() {
    dir_ = fs::path(tmp_.path().toStdString()) / QTest::currentTestFunction();
    fs::create_directories(dir_);
    ws_ = dir_ / "c.persona-ws";
    persona_ = dir_ / "actor.persona.json";
    persona::writePersona(persona_, persona::test::curationPersona());
    persona::Workspace::create(ws_, "tester");
  }

  void editUndoSaveAsTheCli() {
    {
      CurationSession s;
      QVERIFY(s.setWorkspace(q(ws_)));
      QVERIFY(s.openPersona(q(persona_)));
      QVERIFY(s.personaFiles().contains(q(persona_)));  // added to the workspace's sources
      QCOMPARE(s.classRows().size(), std::size_t(4));
      QCOMPARE(s.classRows()[0].label, QString("LFAU_12"));
      QCOMPARE(s.classRows()[0].masks, 4);
      QVERIFY(!s.unsaved() && !s.canUndo());
      QVERIFY(s.deleteMask("mouth", "LFAU_12", 0));
      QCOMPARE(s.findClass("mouth", "LFAU_12")->masks.size(), std::size_t(3));
      QVERIFY(s.unsaved() && s.canUndo());
      QVERIFY(s.undo());
      QCOMPARE(s.findClass("mouth", "LFAU_12")->masks.size(), std::size_t(4));
      QVERIFY(s.canRedo());
      QVERIFY(s.moveMask("mouth", "LFAU_12", 1, "LFAU_25"));
      QVERIFY(!s.canRedo());  // the new edit ended the redo branch
      // A refused edit is a message naming what is wrong; nothing changes.
      QSignalSpy messages(&s, &CurationSession::message);
      QVERIFY(!s.deleteMask("mouth", "LFAU_99", 0));
      QVERIFY(messages.last().at(1).toString().contains("no class 'LFAU_99'"));
      QCOMPARE(s.history().size(), std::size_t(2));
      // The prune preview changes nothing.
      const auto would = s.prunePreview(0.02);
      QVERIFY(!would.empty());
      QCOMPARE(s.persona()->maskCount(), persona::test::curationPersona().maskCount());
      QVERIFY(s.save());
      QVERIFY(!s.unsaved());
    }
    // The CLI doing the same edit on the original gives the same file.
    const fs::path cli = dir_ / "cli.persona.json";
    persona::writePersona(cli, persona::test::curationPersona());
    const auto r = runCli({"curate", "move-mask", "--persona", q(cli), "--component", "mouth",
                           "--class", "LFAU_12", "--mask", "1", "--to", "LFAU_25"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    QVERIFY(persona::readTextFile(cli) == persona::readTextFile(persona_));

    // Another session on the workspace: the undo history is still there.
    CurationSession s;
    QVERIFY(s.setWorkspace(q(ws_)));
    QVERIFY(s.openPersona(q(persona_)));
    QVERIFY(s.canUndo());
    QVERIFY(s.undo());   // the move
    QVERIFY(!s.undo());  // the delete was undone in the first session
    QCOMPARE(s.findClass("mouth", "LFAU_25")->masks.size(), std::size_t(2));
    QVERIFY(s.unsaved());
  }

  void maskOnItsSourceFrame() {
    // A track whose frame 4 holds that mask's points scaled ×2, y down, shifted (the track file
    // rounds points, hence the tolerance).
    const persona::Persona p = persona::test::curationPersona();
    persona::Track t;
    t.tracker = "test";
    t.video = {"actor.avi", 25.0, 640, 480, 8};
    persona::FaceTrack f;
    const auto& mask = p.find("mouth")->find("LFAU_12")->masks[2];  // frame 4
    persona::TrackFrame fr;
    fr.index = 4;
    fr.success = true;
    fr.confidence = 1;
    for (int i = 0; i < 68; ++i)
      fr.points.push_back(
          persona::Point2(100 + 2 * mask.vertices[i].x(), 200 - 2 * mask.vertices[i].y()));
    f.frames.push_back(fr);
    t.faces.push_back(f);
    persona::Persona withTrack = p;
    withTrack.trackPath = "actor.track.json";
    persona::writeTrack(dir_ / "actor.track.json", t);
    persona::writePersona(persona_, withTrack);
    CurationSession s;
    QVERIFY(s.setWorkspace(q(ws_)));
    QVERIFY(s.openPersona(q(persona_)));
    QCOMPARE(s.actorTrack(), dir_ / "actor.track.json");
    const auto image = s.maskInImage(mask);
    QVERIFY(image);
    QCOMPARE(image->size(), std::size_t(95));
    for (int v : {30, 48, 80, 94}) {
      QVERIFY(std::abs((*image)[v].x() - (100 + 2 * mask.vertices[v].x())) < 0.05);
      QVERIFY(std::abs((*image)[v].y() - (200 - 2 * mask.vertices[v].y())) < 0.05);
    }
    // A frame the track does not have: no drawing.
    QVERIFY(!s.maskInImage(p.find("mouth")->find("N")->masks[0]));
  }
};

QTEST_GUILESS_MAIN(TestCurationLogic)
#include "test_curation_logic.moc"
