// GUI test of the studio's Persona mode under Xvfb (issue 11's first check, curation part):
// a workspace with a model, a Persona and a user track; select a class, delete a mask, undo
// (Ctrl+Z), move a mask to another class, save; reopen the workspace in a new window and find
// the result in the Persona file and in the view. Screenshot for people:
// build/tests/studio-screenshots/curation.png.
//
// Fixture (a few seconds): the actor is a `persona synth-performance` subject rendered as a
// small video with its track; the user another subject's track; the model `persona train` on
// parametric landmark data; the Persona a small hand-made one (tests/support/
// curation_persona.h) on the actor's video frames, so every class the test edits exists.
#include <QAction>
#include <QComboBox>
#include <QDir>
#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>
#include <filesystem>

#include "actor_frames.h"
#include "curation_mode.h"
#include "curation_session.h"
#include "main_window.h"
#include "mask_view.h"
#include "mode_tabs.h"
#include "persona/core/files.h"
#include "persona/learn/model.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "persona/workspace/workspace.h"
#include "review_session.h"
#include "support/curation_persona.h"
#include "support/studio_test.h"
#include "support/studio_window.h"
#include "support/test_support.h"
#include "tiny_database.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

namespace {
const QString kScreenshots = persona::test::kStudioScreenshots;

std::vector<int> framesOf(const persona::Persona& p, const char* component, const char* label) {
  std::vector<int> out;
  if (const auto* k = p.find(component)->find(label))
    for (const auto& m : k->masks) out.push_back(m.source.frame);
  return out;
}

// Pixels that differ from the 3D view's background (0.13, 0.14, 0.17).
int drawnPixels(const QImage& img) {
  int n = 0;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2)
      if (std::abs(qRed(img.pixel(x, y)) - 33) + std::abs(qGreen(img.pixel(x, y)) - 36) +
              std::abs(qBlue(img.pixel(x, y)) - 43) >
          40)
        ++n;
  return n;
}
}  // namespace

class TestStudioCuration : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  fs::path dir_, ws_, persona_, video_;
  QStringList log_;  // the windows' messages, shown when a check fails

  std::unique_ptr<MainWindow> openWindow() {
    return persona::test::openStudioWindow(q(ws_), QStringLiteral("personaMode"), log_);
  }
  static CurationMode* modeOf(MainWindow* w) {
    return w->findChild<CurationMode*>(QStringLiteral("curationMode"));
  }
  static QPushButton* buttonOf(MainWindow* w, const char* name) {
    return w->findChild<QPushButton*>(QLatin1String(name));
  }

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    dir_ = tmp_.path().toStdString();
    // The actor: 16 frames at 8 fps, 200×240, with its track.
    const fs::path script = dir_ / "script.json";
    persona::writeFileAtomic(script,
                             R"({"fps": 8, "duration": 2.0, "events": [{"class": "LFAU_12", )"
                             R"("onset": 1.0, "apex": 1.25, "offset": 1.5, "end": 1.9}]})");
    video_ = dir_ / "actor.avi";
    auto r = runCli({"synth-performance", "--subject", "3", "--script", q(script), "--video",
                     q(video_), "--out-track", q(dir_ / "actor.track.json"), "--image-width", "200",
                     "--image-height", "240", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    r = runCli({"synth-performance", "--subject", "4", "--script", q(script), "--out-track",
                q(dir_ / "user.track.json"), "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    // The model: parametric landmark data, one restart.
    persona::SyntheticLandmarkOptions so;
    so.subjects = 10;
    so.fullMask = true;
    const persona::WorkFolder work(dir_ / "work");
    for (const auto& s : persona::syntheticLandmarkResults(so)) {
      persona::ensureDirectory(work.scanFile(s.id).parent_path());
      persona::writeScanResult(work.scanFile(s.id), s);
    }
    r = runCli({"train", "--work", q(dir_ / "work"), "--out", q(dir_ / "model.json"), "--restarts",
                "1", "--max-epochs", "60", "--seed", "3", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    // The Persona on the actor's frames 0–7.
    persona::Persona p = persona::test::curationPersona(video_.string());
    p.trackPath = (dir_ / "actor.track.json").string();
    p.modelIdentity = persona::modelIdentity(persona::readModel(dir_ / "model.json"));
    p.modelPath = (dir_ / "model.json").string();
    persona_ = dir_ / "actor.persona.json";
    persona::writePersona(persona_, p);
    ws_ = dir_ / "curation.persona-ws";
    persona::Workspace ws = persona::Workspace::create(ws_, "tester");
    ws.addSource(persona::SourceKind::Model, dir_ / "model.json");
    ws.addSource(persona::SourceKind::Persona, persona_);
    ws.addSource(persona::SourceKind::Track, dir_ / "user.track.json");
    QDir().mkpath(kScreenshots);
  }

  void init() { QSettings().clear(); }

  // Each mode's Ctrl+Z is its own (ModeTabs::addModeActions): in the Persona mode it undoes
  // the curation edit and leaves the scan's note; in Review scans it undoes the note and
  // leaves the Persona. A workspace with a scan database and (a copy of) the Persona.
  void ctrlZUndoesTheShownModesEdits() {
    const fs::path db = dir_ / "modes-db", persona = dir_ / "modes.persona.json";
    tiny::write(db, {});
    fs::copy_file(persona_, persona, fs::copy_options::overwrite_existing);
    auto w = std::make_unique<MainWindow>();
    w->resize(1600, 950);
    w->show();
    QVERIFY(QTest::qWaitForWindowExposed(w.get()));
    w->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(w.get()));
    QVERIFY(w->createWorkspace(q(dir_ / "modes.persona-ws"), q(db), {}));
    ReviewSession* review = w->session();
    review->addSource(persona::SourceKind::Model, q(dir_ / "model.json"));
    review->addSource(persona::SourceKind::Persona, q(persona));
    QAction* scanUndo = w->findChild<QAction*>(QStringLiteral("actionUndo"));
    QVERIFY(scanUndo);
    QCOMPARE(w->modes()->currentMode(), QString("reviewMode"));
    QVERIFY(scanUndo->isVisible());
    QTRY_VERIFY_WITH_TIMEOUT(!review->rows().empty(), 20000);  // the scans load in the background
    QVERIFY(review->selectScan(0));
    QVERIFY(review->addNote("a scan note"));
    QCOMPARE(review->currentReview().notes.size(), std::size_t(1));

    QVERIFY(w->modes()->showMode(QStringLiteral("personaMode")));
    QVERIFY(!scanUndo->isVisible());  // out of the Edit menu, its Ctrl+Z off
    CurationMode* mode = modeOf(w.get());
    QTRY_VERIFY(mode->session()->persona());
    for (QAction* a : w->modes()->modeActions(QStringLiteral("personaMode")))
      QVERIFY(a->isVisible());
    QVERIFY(mode->selectClass("mouth", "LFAU_12"));
    QCOMPARE(mode->maskList()->count(), 4);
    QVERIFY(mode->selectMask(1));
    QTest::mouseClick(buttonOf(w.get(), "curationDelete"), Qt::LeftButton);
    QCOMPARE(mode->maskList()->count(), 3);
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(mode->maskList()->count(), 4);
    QCOMPARE(review->currentReview().notes.size(), std::size_t(1));
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier);  // nothing more to undo here
    QCOMPARE(review->currentReview().notes.size(), std::size_t(1));
    // Redo is the mode's too.
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QCOMPARE(mode->maskList()->count(), 3);

    QVERIFY(w->modes()->showMode(QStringLiteral("reviewMode")));
    QVERIFY(scanUndo->isVisible());
    for (QAction* a : w->modes()->modeActions(QStringLiteral("personaMode")))
      QVERIFY(!a->isVisible());
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(review->currentReview().notes.empty());
    QCOMPARE(mode->session()->persona()->maskCount(), 9);  // the redone deletion stays
    QCOMPARE(framesOf(*mode->session()->persona(), "mouth", "LFAU_12").size(), std::size_t(3));
  }

  void curateSaveAndReopen() {
    auto w = openWindow();
    QVERIFY(w);
    CurationMode* mode = modeOf(w.get());
    QVERIFY(mode);
    QTRY_VERIFY(mode->session()->persona());
    QCOMPARE(mode->session()->personaFile(), q(persona_));
    QCOMPARE(mode->session()->actorVideo(), video_);
    // The classes per component: label, kind, masks, pruned.
    QCOMPARE(mode->classTree()->topLevelItemCount(), 2);
    QCOMPARE(mode->classTree()->topLevelItem(0)->text(0), QString("mouth"));
    QCOMPARE(mode->classTree()->topLevelItem(0)->childCount(), 3);
    QCOMPARE(mode->classTree()->topLevelItem(0)->child(0)->text(2), QString("4"));

    QVERIFY(mode->selectClass("mouth", "LFAU_12"));
    QCOMPARE(mode->maskList()->count(), 4);
    // Thumbnails arrive from the background decoder while the event loop runs.
    QTRY_VERIFY2_WITH_TIMEOUT(mode->frames()->cachedCount() == 8, qPrintable(log_.join('\n')),
                              20000);
    QTRY_VERIFY(!mode->maskList()->item(0)->icon().isNull());
    QVERIFY(mode->selectMask(1));
    QTRY_VERIFY(!mode->sourceFrame()->pixmap().isNull());
    QVERIFY(mode->maskView()->hasMask());
    const QImage render = mode->maskView()->renderImage();
    QVERIFY(!render.isNull());
    QVERIFY2(drawnPixels(render) > 200, "the 3D mask view shows nothing");
    // A drag in the 3D pane orbits the camera: the events reach VTK (VtkNativeWindow).
    QWidget* pane = mode->maskView()->renderWidget();
    const QPoint from = pane->rect().center();
    QTest::mousePress(pane, Qt::LeftButton, {}, from);
    QTest::mouseMove(pane, from + QPoint(60, 10));
    QTest::mouseRelease(pane, Qt::LeftButton, {}, from + QPoint(60, 10));
    QVERIFY(mode->maskView()->renderImage() != render);
    mode->maskView()->resetView();

    // Delete mask 1 (frame 2), then Ctrl+Z.
    QTest::mouseClick(buttonOf(w.get(), "curationDelete"), Qt::LeftButton);
    QCOMPARE(mode->maskList()->count(), 3);
    QCOMPARE(framesOf(*mode->session()->persona(), "mouth", "LFAU_12"),
             (std::vector<int>{0, 4, 6}));
    QTest::keyClick(mode->maskList(), Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(mode->maskList()->count(), 4);
    // Move mask 1 (frame 2) to LFAU_25.
    QVERIFY(mode->selectMask(1));
    mode->targetBox()->setCurrentText("LFAU_25");
    QCOMPARE(mode->targetBox()->currentText(), QString("LFAU_25"));
    QTest::mouseClick(buttonOf(w.get(), "curationMove"), Qt::LeftButton);
    QCOMPARE(mode->maskList()->count(), 3);
    // The prune preview lists what it would remove and changes nothing.
    QTest::mouseClick(buttonOf(w.get(), "curationPrunePreview"), Qt::LeftButton);
    QVERIFY(mode->pruneList()->count() > 0);
    QCOMPARE(mode->session()->persona()->maskCount(), 10);
    QVERIFY(buttonOf(w.get(), "curationSave")->isEnabled());
    QTest::mouseClick(buttonOf(w.get(), "curationSave"), Qt::LeftButton);
    QVERIFY(!buttonOf(w.get(), "curationSave")->isEnabled());
    // The file holds the result.
    const persona::Persona saved = persona::readPersona(persona_);
    QCOMPARE(framesOf(saved, "mouth", "LFAU_12"), (std::vector<int>{0, 4, 6}));
    QCOMPARE(framesOf(saved, "mouth", "LFAU_25"), (std::vector<int>{1, 2, 3}));

    // Screenshot of the curation view: LFAU_25 with its moved mask selected.
    QVERIFY(mode->selectClass("mouth", "LFAU_25"));
    QVERIFY(mode->selectMask(1));
    QTRY_VERIFY(!mode->sourceFrame()->pixmap().isNull());
    QTest::qWait(200);
    QImage shot = w->grab().toImage();
    // The VTK pane is a native window that grab() does not see: paint its frame in.
    const QImage vtk = mode->maskView()->renderImage();
    if (!vtk.isNull()) {
      QPainter painter(&shot);
      const QPoint at = mode->maskView()->renderWidget()->mapTo(w.get(), QPoint(0, 0));
      painter.drawImage(QRect(at * w->devicePixelRatio(), vtk.size()), vtk);
    }
    QVERIFY(shot.save(kScreenshots + "/curation.png"));
    w->close();
    w.reset();

    // A new window on the same workspace: the result in the view, and the undo history.
    auto again = openWindow();
    QVERIFY(again);
    CurationMode* m2 = modeOf(again.get());
    QTRY_VERIFY(m2->session()->persona());
    QVERIFY(m2->selectClass("mouth", "LFAU_25"));
    QCOMPARE(m2->maskList()->count(), 3);
    QVERIFY(m2->maskList()->item(1)->text().startsWith("frame 2"));
    QVERIFY(!buttonOf(again.get(), "curationSave")->isEnabled());  // nothing unsaved
    QCOMPARE(m2->historyList()->count(), 2);  // the delete (discarded) and the move
    QVERIFY(m2->historyList()->item(0)->text().contains("discarded"));
    QVERIFY(m2->historyList()->item(1)->text().contains("moved mouth LFAU_12 mask 1 (frame 2)"));
    // Undo across the restart: the move goes back.
    QTest::mouseClick(buttonOf(again.get(), "curationUndo"), Qt::LeftButton);
    QVERIFY(m2->selectClass("mouth", "LFAU_25"));
    QCOMPARE(m2->maskList()->count(), 2);
    QVERIFY(buttonOf(again.get(), "curationSave")->isEnabled());
    QTest::mouseClick(buttonOf(again.get(), "curationRedo"), Qt::LeftButton);
    QVERIFY(m2->selectClass("mouth", "LFAU_25"));
    QCOMPARE(m2->maskList()->count(), 3);
    QCOMPARE(again->session()->workspace()->checkIntegrity(), std::string("ok"));
  }
};

PERSONA_STUDIO_TEST_MAIN(TestStudioCuration, "Persona Studio Curation Test")
#include "test_studio_curation.moc"
