// GUI test of the studio's Track mode under Xvfb (issue 11 item 6): drag one landmark on a
// frame of a track's video in the review's PhotoView; the workspace stores the correction,
// the dragged point is exactly where it was dropped, the neighbouring frames move by the
// engine's interpolated amount (the fade over the falloff) with a ghost at the tracked
// position, the timeline marks the keyframe; reopen the workspace in a new window and find
// it, undo it there. Screenshot for people: build/tests/studio-screenshots/track_corrections.png.
//
// Fixture (seconds): a `persona synth-performance` subject rendered as a small video with its
// track.
#include <QComboBox>
#include <QDir>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <filesystem>

#include "main_window.h"
#include "mode_tabs.h"
#include "persona/core/files.h"
#include "persona/workspace/workspace.h"
#include "photo_view.h"
#include "review_session.h"
#include "support/studio_test.h"
#include "support/studio_window.h"
#include "support/test_support.h"
#include "track_correction_session.h"
#include "track_mode.h"

using namespace studio;
namespace fs = std::filesystem;
using persona::test::q;
using persona::test::runCli;

class TestStudioTrack : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  fs::path dir_, ws_, track_;
  QStringList log_;

  std::unique_ptr<MainWindow> openWindow() {
    return persona::test::openStudioWindow(q(ws_), QStringLiteral("trackMode"), log_,
                                           QSize(1500, 900));
  }
  static TrackMode* modeOf(MainWindow* w) {
    return w->findChild<TrackMode*>(QStringLiteral("trackMode"));
  }
  static const persona::Point2& pointOn(const persona::Track& t, int frame, int i) {
    return t.faces.front().find(frame)->points[static_cast<std::size_t>(i)];
  }

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    dir_ = tmp_.path().toStdString();
    // 24 frames at 8 fps, 200×240, with its track.
    const fs::path script = dir_ / "script.json";
    persona::writeFileAtomic(script,
                             R"({"fps": 8, "duration": 3.0, "events": [{"class": "LFAU_12", )"
                             R"("onset": 1.0, "apex": 1.25, "offset": 1.5, "end": 1.9}]})");
    track_ = dir_ / "actor.track.json";
    const auto r = runCli({"synth-performance", "--subject", "3", "--script", q(script), "--video",
                           q(dir_ / "actor.avi"), "--out-track", q(track_), "--image-width", "200",
                           "--image-height", "240", "--quiet"});
    QVERIFY2(r.exitCode == 0, qPrintable(r.err));
    ws_ = dir_ / "track.persona-ws";
    persona::Workspace ws = persona::Workspace::create(ws_, "tester");
    ws.addSource(persona::SourceKind::Track, track_);
    QDir().mkpath(persona::test::kStudioScreenshots);
  }

  void init() { QSettings().clear(); }

  // A track added while another mode is shown (as a Pipeline Track job adds one) is in the
  // Track mode's list when that mode is shown, without reopening the workspace.
  void aTrackAddedMeanwhileIsListedWhenShown() {
    auto w = persona::test::openStudioWindow(q(ws_), QStringLiteral("reviewMode"), log_);
    QVERIFY(w);
    auto* box = w->findChild<QComboBox*>(QStringLiteral("trackBox"));
    QVERIFY(box);
    QVERIFY(!modeOf(w.get())->session()->tracked());  // nothing read before the mode is shown
    const fs::path other = dir_ / "other.track.json";
    fs::copy_file(track_, other, fs::copy_options::overwrite_existing);
    QVERIFY(w->session()->addSource(persona::SourceKind::Track, q(other)));
    QVERIFY(w->modes()->showMode(QStringLiteral("trackMode")));
    QTRY_COMPARE(box->count(), 2);
    QVERIFY(box->findText(q(fs::absolute(other))) >= 0 || box->findText(q(other)) >= 0);
    QCOMPARE(fs::path(modeOf(w.get())->session()->trackFile().toStdString()), track_);
    w.reset();
    persona::Workspace::open(ws_, "tester").removeSource(persona::SourceKind::Track, other);
  }

  void dragInterpolateReopenUndo() {
    const PointRef mouth{PointKind::Landmark, 48};
    const int key = 10;
    persona::Point2 dropped, offset;
    {
      auto w = openWindow();
      QVERIFY(w);
      TrackMode* mode = modeOf(w.get());
      QVERIFY(mode);
      TrackCorrectionSession* s = mode->session();
      QTRY_VERIFY(s->tracked());
      QCOMPARE(fs::path(s->trackFile().toStdString()), track_);
      QCOMPARE(s->video(), dir_ / "actor.avi");
      s->setFrame(key);
      QVERIFY(s->trackedPoints());
      auto* photo = mode->photoView();
      // The frame comes from the decoder without the GUI waiting: the video's own picture
      // replaces the grey stand-in as soon as it is decoded.
      const auto isGrey = [](const QImage& img) {
        return !img.isNull() &&
               img.pixelColor(img.width() / 2, img.height() / 2) == QColor(70, 72, 80) &&
               img.pixelColor(img.width() / 3, img.height() / 4) == QColor(70, 72, 80);
      };
      QTRY_VERIFY(!isGrey(photo->points()->photo()));
      photo->fitPhoto();
      QApplication::processEvents();
      const auto at = photo->pointPixel(mouth);
      QVERIFY(at);
      const QPoint from = photo->mapFromScene(*at), to = from + QPoint(24, 16);
      QVERIFY(photo->viewport()->rect().contains(to));
      QSignalSpy changed(s, &TrackCorrectionSession::correctionsChanged);
      QTest::mousePress(photo->viewport(), Qt::LeftButton, {}, from);
      for (int k = 1; k <= 6; ++k) QTest::mouseMove(photo->viewport(), from + (to - from) * k / 6);
      QTest::mouseRelease(photo->viewport(), Qt::LeftButton, {}, to);
      QCOMPARE(changed.count(), 1);

      // The dragged point is exactly where it was dropped; the workspace has it.
      const QPointF drop = photo->mapToScene(to);
      dropped = {drop.x(), drop.y()};
      const persona::Track& tracked = *s->tracked();
      offset = dropped - pointOn(tracked, key, 48);
      QVERIFY(offset.norm() > 5);
      QCOMPARE(pointOn(*s->corrected(), key, 48), dropped);
      QCOMPARE(s->keyframes(), std::vector<int>{key});
      QVERIFY(s->isKeyframe(48));
      const persona::Workspace ws = persona::Workspace::open(ws_, "checker");
      const auto c = ws.trackCorrections(track_);
      QCOMPARE(c.points.size(), std::size_t(1));
      QCOMPARE(c.points[0].position, dropped);
      // Neighbours: (1 - d / 10) of the offset on their own tracked point; 10 frames away none.
      for (int d : {1, 3, 9, 10}) {
        for (int f : {key - d, key + d}) {
          const persona::Point2 expected =
              pointOn(tracked, f, 48) + offset * std::max(0.0, 1.0 - d / 10.0);
          QVERIFY2((pointOn(*s->corrected(), f, 48) - expected).norm() < 1e-9,
                   qPrintable(QString("frame %1").arg(f)));
          QCOMPARE(pointOn(*s->corrected(), f, 47), pointOn(tracked, f, 47));
        }
      }
      // A carried point is drawn where the engine puts it, with a ghost at the tracked one.
      s->setFrame(key + 3);
      QApplication::processEvents();
      const auto shown = photo->pointPixel(mouth), ghost = photo->ghostPixel(mouth);
      QVERIFY(shown && ghost);
      const persona::Point2 carried = pointOn(*s->corrected(), key + 3, 48);
      QVERIFY(std::hypot(shown->x() - carried.x(), shown->y() - carried.y()) < 1e-6);
      const persona::Point2 t3 = pointOn(tracked, key + 3, 48);
      QVERIFY(std::hypot(ghost->x() - t3.x(), ghost->y() - t3.y()) < 1e-6);
      QVERIFY(!photo->ghostPixel({PointKind::Landmark, 47}));
      // The timeline: a click goes to the frame under it.
      auto* tl = mode->timeline();
      QTest::mouseClick(tl, Qt::LeftButton, {}, QPoint(tl->xOf(key), tl->height() / 2));
      QCOMPARE(s->frame(), key);

      QTest::qWait(200);
      const QImage shot = w->grab().toImage();
      QVERIFY(!shot.isNull());
      QVERIFY(shot.save(persona::test::kStudioScreenshots + "/track_corrections.png"));
    }
    // A restart: a new window on the workspace finds the correction, and undoes it.
    auto w = openWindow();
    QVERIFY(w);
    TrackCorrectionSession* s = modeOf(w.get())->session();
    QTRY_VERIFY(s->tracked());
    QCOMPARE(s->keyframes(), std::vector<int>{key});
    QCOMPARE(pointOn(*s->corrected(), key, 48), dropped);
    auto* undo = w->findChild<QPushButton*>(QStringLiteral("trackUndo"));
    QVERIFY(undo && undo->isEnabled());
    QTest::mouseClick(undo, Qt::LeftButton);
    QVERIFY(s->keyframes().empty());
    QCOMPARE(s->frame(), key);
    QCOMPARE(pointOn(*s->corrected(), key, 48), pointOn(*s->tracked(), key, 48));
    QCOMPARE(pointOn(*s->corrected(), key + 3, 48), pointOn(*s->tracked(), key + 3, 48));
    QVERIFY(s->canRedo());
    // The Track mode's own keys (ModeTabs::addModeActions): Ctrl+Shift+Z redoes, Ctrl+Z undoes.
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QCOMPARE(pointOn(*s->corrected(), key, 48), dropped);
    QTest::keyClick(w.get(), Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(s->keyframes().empty());
    const persona::Workspace ws = persona::Workspace::open(ws_, "checker");
    QVERIFY(ws.trackCorrections(track_).points.empty());
    QCOMPARE(ws.trackCorrectionRedoStack(track_).size(), std::size_t(1));
    QCOMPARE(ws.checkIntegrity(), std::string("ok"));
  }
};

PERSONA_STUDIO_TEST_MAIN(TestStudioTrack, "test_studio_track")
#include "test_studio_track.moc"
