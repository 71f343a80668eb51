// GUI test of the studio's Preview mode under Xvfb: a workspace with a Persona and keyframes
// made from synthetic performances (preview_fixture.h) opens in the main window; scrubbing
// the timeline to a frame shows that frame in the three panes (the user pane's labels are the
// keyframes file's classes, the actor pane the chosen mask's source frame, the avatar a
// non-blank render compared with tests/data/studio/preview_avatar_baseline.png); the driver
// toggle changes the avatar; keys step; export writes the preview; a new user neutral drives
// again. Screenshot: build/tests/studio-screenshots/preview.png.
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>
#include <nlohmann/json.hpp>

#include "main_window.h"
#include "mode_tabs.h"
#include "persona/track/follow.h"
#include "persona/track/overlay.h"
#include "preview_mode.h"
#include "preview_panes.h"
#include "preview_session.h"
#include "review_session.h"
#include "support/preview_fixture.h"
#include "support/studio_test.h"
#include "task_runner.h"

using namespace studio;
namespace fs = std::filesystem;

namespace {
const QString kBaseline = QStringLiteral(PERSONA_TEST_DATA "/studio/preview_avatar_baseline.png");
const QString kArtifacts = QStringLiteral(PERSONA_BINARY_DIR "/tests/studio-artifacts");
const QString kScreenshots = persona::test::kStudioScreenshots;
QString qs(const fs::path& p) { return QString::fromStdString(p.string()); }

// Mean absolute difference per channel (0..255) at a common size.
double difference(const QImage& a, const QImage& b) {
  const QSize size(200, 200);
  const QImage x = a.scaled(size, Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
                       .convertToFormat(QImage::Format_RGB888);
  const QImage y = b.scaled(size, Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
                       .convertToFormat(QImage::Format_RGB888);
  double sum = 0;
  for (int r = 0; r < size.height(); ++r)
    for (int c = 0; c < size.width() * 3; ++c)
      sum += std::abs(int(x.constScanLine(r)[c]) - int(y.constScanLine(r)[c]));
  return sum / (3.0 * size.width() * size.height());
}

// Spread of the grey values: a blank render has none.
double spread(const QImage& img) {
  double s = 0, s2 = 0;
  int n = 0;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2) {
      const double g = qGray(img.pixel(x, y));
      s += g;
      s2 += g * g;
      ++n;
    }
  const double m = s / n;
  return std::sqrt(std::max(0.0, s2 / n - m * m));
}

QImage toQImage(const persona::RgbImage& f) {
  return QImage(f.rgb.data(), f.width, f.height, f.width * 3, QImage::Format_RGB888).copy();
}

}  // namespace

class TestStudioPreview : public QObject {
  Q_OBJECT
  persona::test::TempDir tmp_;
  persona::test::PreviewFixture fx_;
  std::unique_ptr<MainWindow> w_;
  PreviewMode* mode_ = nullptr;

  PreviewSession* s() const { return mode_->session(); }

  // Opens the keyframes through the inputs dock, as a user does.
  void openPreview() {
    QVERIFY(w_->modes()->showMode(QStringLiteral("previewMode")));
    QComboBox* box = mode_->keyframesBox();
    const int i = box->findData(qs(fx_.keyframes));
    QVERIFY(i >= 0);
    box->setCurrentIndex(i);
    QSignalSpy loaded(s(), &PreviewSession::loaded);
    auto* open = w_->findChild<QPushButton*>(QStringLiteral("previewOpenButton"));
    QVERIFY(open);
    QTest::mouseClick(open, Qt::LeftButton);
    QVERIFY(loaded.wait(30000));
  }

  // The first position that is a keyframe of the mouth (the actor pane's component) with an
  // expression (not the neutral class N).
  int mouthKeyframe() const {
    const auto& kf = s()->inputs()->keyframes;
    for (std::size_t i = 0; i < kf.frames.size(); ++i) {
      const auto& f = kf.frames[i];
      if (f.tracked && f.components[s()->inputs()->plan.lead].matched() &&
          f.components[s()->inputs()->plan.lead].matchedClass != "N")
        return int(i);
    }
    return -1;
  }

  void scrubTo(int position) {
    Timeline* t = mode_->timeline();
    QTest::mouseClick(t, Qt::LeftButton, {}, QPoint(t->xOf(position), t->height() / 2));
    QCOMPARE(s()->position(), position);
    QVERIFY(mode_->refresh(10000));
  }

 private slots:
  void initTestCase() {
    QString error;
    QVERIFY2(persona::test::makePreviewFixture(tmp_.path, fx_, error), qPrintable(error));
  }

  void init() {
    QSettings().clear();
    w_ = std::make_unique<MainWindow>();
    w_->resize(1700, 1000);
    w_->show();
    QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
    w_->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(w_.get()));
    mode_ = w_->findChild<PreviewMode*>();
    QVERIFY(mode_);
    QVERIFY(w_->openWorkspace(qs(fx_.workspace)));
    // A stable avatar pane for the baseline.
    mode_->avatarView()->renderWidget()->setFixedSize(360, 360);
  }

  void cleanup() {
    if (w_) {
      w_->session()->tasks()->wait();
      w_->close();
    }
    w_.reset();
  }

  void modeIsATab() {
    const int i = w_->modes()->indexOf(mode_->page());
    QVERIFY(i > 0);
    QCOMPARE(w_->modes()->tabText(i), QStringLiteral("Preview"));
    QVERIFY(w_->modes()->showMode(QStringLiteral("previewMode")));
    QVERIFY(w_->findChild<QDockWidget*>(QStringLiteral("previewInputsDock"))->isVisible());
    QVERIFY(w_->findChild<QDockWidget*>(QStringLiteral("previewNeutralDock"))->isVisible());
    QVERIFY(w_->modes()->showMode(QStringLiteral("reviewMode")));
    QVERIFY(!w_->findChild<QDockWidget*>(QStringLiteral("previewInputsDock"))->isVisible());
  }

  void scrubShowsThatFrameInTheThreePanes() {
    openPreview();
    const int pos = mouthKeyframe();
    QVERIFY(pos > 0);
    scrubTo(pos);
    const int frame = s()->videoFrame();
    // The keyframes file itself (not the engine's reader) says what the panes must show.
    const auto j = nlohmann::json::parse(persona::readTextFile(fx_.keyframes));
    const nlohmann::json* key = nullptr;
    for (const auto& k : j["keyframes"])
      if (k["frame"].get<int>() == frame) key = &k;
    QVERIFY(key);
    const QStringList lines = mode_->userPane()->lines();
    QCOMPARE(lines.size(), int(j["components"].size()));
    int mouthSource = -1;
    for (const auto& c : (*key)["components"]) {
      const std::string comp = c["component"], cls = c["class"];
      if (comp == "mouth") mouthSource = c["source"]["frame"].get<int>();
      bool found = false;
      for (const QString& l : lines)
        found = found || l.startsWith(QString::fromStdString(comp + ": " + cls + " "));
      QVERIFY2(found, qPrintable(QString::fromStdString(comp + " " + cls) + " not in " +
                                 lines.join(" | ")));
    }
    QCOMPARE(mode_->userPane()->title(), QStringLiteral("user  frame %1").arg(frame));
    // The user pane: that video frame with the track's landmarks (the engine's overlay).
    persona::RgbImage user = persona::test::decodeVideoFrame(fx_.userVideo, frame);
    persona::drawTrackFrame(user, persona::readTrack(fx_.userTrack), frame);
    QVERIFY(mode_->userPane()->image() == toQImage(user));
    // The actor pane: the chosen mask's source frame.
    QVERIFY(mouthSource >= 0);
    QCOMPARE(mode_->actorPane()->title(), QStringLiteral("actor  frame %1").arg(mouthSource));
    QVERIFY(mode_->actorPane()->image() ==
            toQImage(persona::test::decodeVideoFrame(fx_.actorVideo, mouthSource)));
    QVERIFY(mode_->actorPane()->lines().join(' ').contains("MHD"));
    // The avatar: not blank, and like the baseline.
    const QImage avatar = mode_->avatarView()->renderImage();
    QVERIFY(!avatar.isNull());
    QVERIFY2(spread(avatar) > 15, qPrintable(QString::number(spread(avatar))));
    QDir().mkpath(kArtifacts);
    avatar.save(kArtifacts + "/preview_avatar.png");
    QVERIFY2(QFile::exists(kBaseline),
             "baseline missing: copy build/tests/studio-artifacts/preview_avatar.png");
    const double d = difference(avatar, QImage(kBaseline));
    QVERIFY2(d < 6.0, qPrintable(QString("avatar differs from the baseline by %1").arg(d)));
    // Rotatable: turning the camera changes the picture.
    mode_->avatarView()->rotate(35, 10);
    QVERIFY(difference(mode_->avatarView()->renderImage(), avatar) > 2.0);
    mode_->avatarView()->resetView();
    QVERIFY(difference(mode_->avatarView()->renderImage(), avatar) < 0.5);
    // So does a drag in the pane: the mouse reaches VTK (VtkNativeWindow).
    QWidget* pane = mode_->avatarView()->renderWidget();
    const QPoint from = pane->rect().center();
    QTest::mousePress(pane, Qt::LeftButton, {}, from);
    QTest::mouseMove(pane, from + QPoint(70, 20));
    QTest::mouseRelease(pane, Qt::LeftButton, {}, from + QPoint(70, 20));
    QVERIFY(difference(mode_->avatarView()->renderImage(), avatar) > 2.0);
    mode_->avatarView()->resetView();
  }

  void driverToggleChangesTheAvatar() {
    openPreview();
    scrubTo(mouthKeyframe());
    const QImage byPersona = mode_->avatarView()->renderImage();
    mode_->driverBox()->setCurrentIndex(1);
    QCOMPARE(s()->driver(), PreviewSession::Driver::UserMask);
    QVERIFY(mode_->refresh(1000));
    const QImage byUser = mode_->avatarView()->renderImage();
    const double d = difference(byPersona, byUser);
    QVERIFY2(d > 0.3, qPrintable(QString("toggle changed the avatar by %1 only").arg(d)));
    // U toggles back.
    mode_->page()->setFocus();
    QTest::keyClick(mode_->page(), Qt::Key_U);
    QCOMPARE(s()->driver(), PreviewSession::Driver::Persona);
    QVERIFY(difference(mode_->avatarView()->renderImage(), byPersona) < 0.5);
  }

  void keysStepAndPlay() {
    openPreview();
    QWidget* page = mode_->page();
    page->setFocus();
    scrubTo(10);
    QTest::keyClick(page, Qt::Key_Right);
    QCOMPARE(s()->position(), 11);
    QTest::keyClick(page, Qt::Key_Period);
    QCOMPARE(s()->position(), 12);
    QTest::keyClick(page, Qt::Key_Left);
    QTest::keyClick(page, Qt::Key_Comma);
    QCOMPARE(s()->position(), 10);
    QTest::keyClick(page, Qt::Key_Right, Qt::ShiftModifier);
    QCOMPARE(s()->position(), 20);  // a second at 10 fps
    QTest::keyClick(page, Qt::Key_End);
    QCOMPARE(s()->position(), s()->frameCount() - 1);
    QTest::keyClick(page, Qt::Key_Home);
    QCOMPARE(s()->position(), 0);
    QTest::keyClick(page, Qt::Key_PageDown);
    QVERIFY(s()->inputs()->keyframes.frames[std::size_t(s()->position())].keyframe());
    QTest::keyClick(page, Qt::Key_Space);
    QVERIFY(s()->playing());
    const int from = s()->position();
    QTRY_VERIFY_WITH_TIMEOUT(s()->position() > from + 2, 10000);
    // Playing, the avatar is the engine's software rendering (fast without a GPU) ...
    QVERIFY(mode_->softwareAvatar());
    QTRY_VERIFY_WITH_TIMEOUT(!mode_->avatarImagePane()->image().isNull(), 5000);
    QVERIFY(spread(mode_->avatarImagePane()->image()) > 15);
    QTest::keyClick(page, Qt::Key_Space);
    QVERIFY(!s()->playing());
    // ... paused, the rotatable VTK view.
    QVERIFY(!mode_->softwareAvatar());
    QVERIFY(mode_->panesDrawn() > 3);
  }

  void exportPreviewVideo() {
    openPreview();
    const fs::path out = tmp_.path / "exported";
    QSignalSpy exported(s(), &PreviewSession::exported);
    QVERIFY(mode_->exportTo(qs(out)));
    QVERIFY(exported.wait(120000));
    QCOMPARE(exported.first().at(1).toInt(), s()->frameCount());
    int pngs = 0;
    for (const auto& e : fs::directory_iterator(out)) pngs += e.path().extension() == ".png";
    QCOMPARE(pngs, s()->frameCount());
  }

  void neutralFramesAndANewUserNeutral() {
    openPreview();
    const auto* in = s()->inputs();
    auto* actor = w_->findChild<QLabel*>(QStringLiteral("previewActorNeutral"));
    auto* user = w_->findChild<QLabel*>(QStringLiteral("previewUserNeutral"));
    QVERIFY(actor->text().startsWith(QString::fromStdString(in->persona.neutral.rule)));
    QVERIFY(user->text().startsWith(QStringLiteral("first-second")));
    auto* spin = w_->findChild<QSpinBox*>(QStringLiteral("previewNeutralFrame"));
    spin->setValue(30);
    QSignalSpy added(s(), &PreviewSession::keyframesAdded);
    QTest::mouseClick(w_->findChild<QPushButton*>(QStringLiteral("previewRedriveButton")),
                      Qt::LeftButton);
    QVERIFY(added.wait(60000));
    QTRY_VERIFY_WITH_TIMEOUT(
        mode_->keyframesBox()->findData(PreviewSession::redrivePath(qs(fx_.keyframes), 30)) >= 0,
        5000);
    QTRY_VERIFY_WITH_TIMEOUT(user->text() == QStringLiteral("frame, frame 30"), 5000);
    QCOMPARE(mode_->keyframesBox()->currentData().toString(),
             PreviewSession::redrivePath(qs(fx_.keyframes), 30));
  }

  void screenshotOfThePreview() {
    // Screenshots for people use the normal layout.
    mode_->avatarView()->renderWidget()->setMinimumSize(160, 160);
    mode_->avatarView()->renderWidget()->setMaximumSize(QWIDGETSIZE_MAX, QWIDGETSIZE_MAX);
    openPreview();
    scrubTo(mouthKeyframe());
    QTest::qWait(200);
    mode_->avatarView()->renderImage();
    QDir().mkpath(kScreenshots);
    const QImage shot = w_->screen()->grabWindow(w_->winId()).toImage();
    QVERIFY(!shot.isNull());
    QVERIFY(shot.save(kScreenshots + "/preview.png"));
  }
};

PERSONA_STUDIO_TEST_MAIN(TestStudioPreview, "Persona Studio Preview Test")
#include "test_studio_preview.moc"
