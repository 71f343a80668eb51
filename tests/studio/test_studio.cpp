// GUI tests of persona-studio under Xvfb: open a workspace on a small synthetic database,
// show a scan in 3D (compared with a stored baseline) and in the photo, correct a landmark
// by dragging it with the mouse and by picking in 3D, undo/redo, accept, restart and find
// every edit again. Screenshots for people: build/tests/studio-screenshots/.
//
// Every slot stands alone (any one can run by itself: `test_studio dragLandmarkInPhoto`):
// init() gives it a new window, no remembered settings, a fresh copy of the work folder and
// its own workspace file; a slot that needs earlier edits makes them with the same helpers
// the slots that test those edits use.
#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QGraphicsItem>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QProcess>
#include <QPushButton>
#include <QScreen>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QSortFilterProxyModel>
#include <QSpinBox>
#include <QSplitter>
#include <QTableView>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTextBlock>
#include <QThread>
#include <QToolBar>
#include <QToolButton>
#include <QUndoStack>
#include <QWidgetAction>
#include <QtTest>
#include <memory>

#include "depth_bar.h"
#include "help_dialog.h"
#include "history_panel.h"
#include "log_panel.h"
#include "main_window.h"
#include "mode_tabs.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/bosphorus.h"
#include "persona/scan/contour.h"
#include "persona/synth/generator.h"
#include "persona/workspace/workspace.h"
#include "photo_view.h"
#include "review_panel.h"
#include "review_session.h"
#include "scan_browser.h"
#include "scene_view.h"
#include "support/studio_test.h"
#include "task_runner.h"
#include "tiny_database.h"
#include "user_name.h"

using namespace studio;

namespace {
const QString kBaseline = QStringLiteral(PERSONA_TEST_DATA "/studio/scene_baseline.png");
const QString kArtifacts = QStringLiteral(PERSONA_BINARY_DIR "/tests/studio-artifacts");
const QString kScreenshots = persona::test::kStudioScreenshots;
constexpr QRgb kBackground = qRgb(33, 35, 43);  // the 3D view's background (0.13, 0.14, 0.17)

// Mean absolute difference per channel (0..255) after bringing both to the same size, and
// the fraction of pixels differing by more than 48 in some channel.
std::pair<double, double> difference(const QImage& a, const QImage& b) {
  const QSize size(240, 200);
  const QImage x = a.scaled(size, Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
                       .convertToFormat(QImage::Format_RGB888);
  const QImage y = b.scaled(size, Qt::IgnoreAspectRatio, Qt::SmoothTransformation)
                       .convertToFormat(QImage::Format_RGB888);
  double sum = 0;
  int bad = 0;
  for (int r = 0; r < size.height(); ++r) {
    const uchar* p = x.constScanLine(r);
    const uchar* q = y.constScanLine(r);
    for (int c = 0; c < size.width(); ++c) {
      int worst = 0;
      for (int k = 0; k < 3; ++k) {
        const int d = std::abs(int(p[3 * c + k]) - int(q[3 * c + k]));
        sum += d;
        worst = std::max(worst, d);
      }
      bad += worst > 48 ? 1 : 0;
    }
  }
  const double n = double(size.width()) * size.height();
  return {sum / (3 * n), bad / n};
}

// Fraction of pixels that are not the background, and the number of distinct colours.
std::pair<double, int> content(const QImage& img) {
  int fg = 0;
  QSet<QRgb> colours;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2) {
      const QRgb c = img.pixel(x, y);
      if (std::abs(qRed(c) - qRed(kBackground)) + std::abs(qGreen(c) - qGreen(kBackground)) +
              std::abs(qBlue(c) - qBlue(kBackground)) >
          24)
        ++fg;
      colours.insert(c & 0xF0F0F0);
    }
  return {fg / (double(img.width() / 2) * (img.height() / 2)), int(colours.size())};
}

void saveArtifact(const QImage& img, const QString& name) {
  QDir().mkpath(kArtifacts);
  img.save(kArtifacts + "/" + name);
}
}  // namespace

class TestStudio : public QObject {
  Q_OBJECT

  QTemporaryDir tmp_;
  std::filesystem::path root_;
  QString db_, pristineWork_;
  std::vector<std::string> stems_;
  // Per slot (init()): its own folder, work folder copy, workspace and window.
  std::unique_ptr<QTemporaryDir> case_;
  QString ws_, work_;
  std::unique_ptr<MainWindow> w_;
  persona::Point3 movedNose_ = persona::Point3::Zero();

  std::unique_ptr<MainWindow> makeWindow() {
    auto w = std::make_unique<MainWindow>();
    w->resize(1700, 1000);
    w->sceneView()->renderWidget()->setFixedSize(520, 460);  // a stable size for the baseline
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get())) return nullptr;
    w->activateWindow();
    if (!QTest::qWaitForWindowActive(w.get())) return nullptr;
    return w;
  }
  int rowOf(const std::string& stem) const {
    return w_->session()->rowOf(QString::fromStdString(stem));
  }
  QPoint viewportPos(PointRef p) const {
    const auto px = w_->photoView()->pointPixel(p);
    return px ? w_->photoView()->mapFromScene(*px) : QPoint(-1, -1);
  }
  void grabMainWindow(const QString& name) {
    QDir().mkpath(kScreenshots);
    QTest::qWait(200);
    QApplication::processEvents();
    w_->sceneView()->renderImage();
    const QImage shot = w_->screen()->grabWindow(w_->winId()).toImage();
    QVERIFY(!shot.isNull());
    QVERIFY(shot.save(kScreenshots + "/" + name));
  }

  // ---- steps that slots share (each fails the slot on its own checks)

  // Creates this slot's workspace on the database and work folder and waits for the scans;
  // 'select': then opens bs001_N_N_0 (preprocessed, no edits yet).
  void openReview(bool select = true) {
    QVERIFY(w_->createWorkspace(ws_, db_, work_));
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), stems_.size(), 20000);
    w_->photoView()->setFocus();  // letter keys go to the views, not into a text field
    if (!select) return;
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    QVERIFY(w_->session()->scan());
    QCOMPARE(w_->undoStack()->count(), 0);
  }

  // Drags the nose tip (landmark 30) in the photo; it snaps to the surface and is stored.
  void dragNose() {
    const PointRef nose{PointKind::Landmark, 30};
    auto* photo = w_->photoView();
    const QPoint from = viewportPos(nose);
    QVERIFY(photo->viewport()->rect().contains(from));
    const QPoint to = from + QPoint(18, 14);
    QSignalSpy points(w_->session(), &ReviewSession::pointsChanged);
    QTest::mousePress(photo->viewport(), Qt::LeftButton, {}, from);
    QCOMPARE(w_->session()->selectedPoint(), nose);
    for (int k = 1; k <= 6; ++k) QTest::mouseMove(photo->viewport(), from + (to - from) * k / 6);
    QTest::mouseRelease(photo->viewport(), Qt::LeftButton, {}, to);
    QCOMPARE(points.count(), 1);

    // Stored in the workspace, snapped to the surface cell under the pointer.
    const auto expected =
        w_->session()->scan()->snapPixel({photo->mapToScene(to).x(), photo->mapToScene(to).y()});
    QVERIFY(expected);
    const auto review = w_->session()->currentReview();
    QVERIFY(review.landmarks.count(30));
    QCOMPARE(review.landmarks.at(30), *expected);
    const auto* scan = w_->session()->scan();
    QVERIFY(scan->landmarkCorrected[30]);
    QCOMPARE(scan->landmarks[30], *expected);
    QCOMPARE(scan->mask[30], *expected);  // the mask follows its landmark
    QVERIFY(scan->landmarks[30] != scan->automaticLandmarks[30]);
    // The marker sits on the snapped cell, near where it was dropped.
    const QPoint now = viewportPos(nose);
    QVERIFY2((now - to).manhattanLength() < 12,
             qPrintable(QString("marker at %1,%2").arg(now.x()).arg(now.y())));
    QVERIFY(w_->session()->status(w_->session()->currentRow()) == ReviewStatus::Corrected);
    movedNose_ = *expected;
  }

  // Drags contour point 4, checks it is stored as a correction, then undoes it.
  void dragContourThenUndo() {
    const PointRef p{PointKind::Contour, 4};
    auto* photo = w_->photoView();
    const QPoint from = viewportPos(p);
    const QPoint to = from + QPoint(-10, 6);
    QTest::mousePress(photo->viewport(), Qt::LeftButton, {}, from);
    QTest::mouseMove(photo->viewport(), to);
    QTest::mouseRelease(photo->viewport(), Qt::LeftButton, {}, to);
    const auto review = w_->session()->currentReview();
    QVERIFY(review.contour.count(4));
    QVERIFY(w_->session()->scan()->contourCorrected[4]);
    QVERIFY(!w_->session()->scan()->contourCorrected[3]);
    const auto c = w_->session()->workspace()->corrections().at("bs001_N_N_0");
    QCOMPARE(c.contour.at(4), persona::Point2(review.contour.at(4).head<2>()));
    w_->undoStack()->undo();
    QVERIFY(!w_->session()->currentReview().contour.count(4));
  }

  // Selects the chin in the photo and Ctrl+clicks the middle of the 3D view.
  void pickChin() {
    QTest::mouseClick(w_->photoView()->viewport(), Qt::LeftButton, {},
                      viewportPos({PointKind::Landmark, 8}));
    QCOMPARE(w_->session()->selectedPoint(), (PointRef{PointKind::Landmark, 8}));
    QWidget* vtk = w_->sceneView()->renderWidget();
    QTest::mouseClick(vtk, Qt::LeftButton, Qt::ControlModifier, vtk->rect().center());
    const auto review = w_->session()->currentReview();
    QVERIFY(review.landmarks.count(8));
    const auto p = review.landmarks.at(8);
    // The view is frontal on the face: the centre is near the middle of the face.
    QVERIFY2(std::abs(p.x()) < 25 && std::abs(p.y()) < 30,
             qPrintable(QString("%1 %2").arg(p.x()).arg(p.y())));
    const auto cell = w_->session()->scan()->nearestToXY(p.head<2>());
    QCOMPARE(w_->session()->scan()->cellPoint(*cell), p);  // a surface point
  }

  // Accepts bs001_N_N_0 by button, rejects bs001_LFAU_12_0 with a reason, accepts
  // bs002_E_HAPPY_0 by keyboard (moving on by itself) and undoes that acceptance.
  void decideScans() {
    QTest::mouseClick(w_->reviewPanel()->acceptButton(), Qt::LeftButton);
    const int row = rowOf("bs001_N_N_0");
    QVERIFY(w_->session()->status(row) == ReviewStatus::Accepted);
    const QModelIndex src = w_->browser()->proxy()->sourceModel()->index(row, 4);
    QCOMPARE(src.data().toString(), QString("accepted"));
    // Reject another with a reason, then "next unreviewed" skips both decided scans.
    QVERIFY(w_->session()->selectScan(rowOf("bs001_LFAU_12_0")));
    w_->reviewPanel()->reasonBox()->setCurrentText("motion blur");
    QTest::mouseClick(w_->reviewPanel()->rejectButton(), Qt::LeftButton);
    QVERIFY(w_->session()->status(rowOf("bs001_LFAU_12_0")) == ReviewStatus::Rejected);
    QVERIFY(w_->session()->selectScan(rowOf("bs001_E_HAPPY_0")));
    w_->browser()->nextUnreviewed();
    QCOMPARE(w_->session()->currentRow(), rowOf("bs002_E_HAPPY_0"));
    // With "then next unreviewed" ticked, a decision moves on by itself.
    w_->reviewPanel()->advanceBox()->setChecked(true);
    QTest::keyClick(w_.get(), Qt::Key_Return, Qt::ControlModifier);  // accept
    QVERIFY(w_->session()->status(rowOf("bs002_E_HAPPY_0")) == ReviewStatus::Accepted);
    QCOMPARE(w_->session()->currentRow(), rowOf("bs002_LFAU_12_0"));
    // Undo is per scan: back on bs002_E_HAPPY_0 to undo its acceptance (two decisions left).
    QVERIFY(w_->session()->selectScan(rowOf("bs002_E_HAPPY_0")));
    w_->undoStack()->undo();
    w_->reviewPanel()->advanceBox()->setChecked(false);
  }

  using Step = void (TestStudio::*)();
  // openReview() on bs001_N_N_0, then each step in turn; false as soon as one has failed
  // (the slot then returns: its own checks would only repeat the failure).
  bool prepare(std::initializer_list<Step> steps) {
    openReview();
    for (Step step : steps) {
      if (QTest::currentTestFailed()) return false;
      (this->*step)();
    }
    return !QTest::currentTestFailed();
  }

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    root_ = tmp_.path().toStdString();
    db_ = QString::fromStdString((root_ / "db").string());
    pristineWork_ = QString::fromStdString((root_ / "work").string());
    stems_ = tiny::write(root_ / "db", root_ / "work");
    QCOMPARE(stems_.size(), std::size_t(6));
    // A scan the browser must leave out (a head rotation) and a stray file.
    std::filesystem::copy_file(root_ / "db/bs001/bs001_N_N_0.bnt",
                               root_ / "db/bs001/bs001_YR_R10_0.bnt");
  }

  void init() {
    QSettings().clear();  // no window layout or last workspace remembered from another slot
    case_ = std::make_unique<QTemporaryDir>();
    QVERIFY(case_->isValid());
    const std::filesystem::path dir = case_->path().toStdString();
    std::filesystem::copy(pristineWork_.toStdString(), dir / "work",
                          std::filesystem::copy_options::recursive);
    work_ = QString::fromStdString((dir / "work").string());
    ws_ = QString::fromStdString((dir / "review.persona-ws").string());
    w_ = makeWindow();
    QVERIFY(w_);
  }

  void cleanup() {
    if (w_) w_->close();
    w_.reset();
    case_.reset();
  }

  void rejectsBadWorkspaceWithoutCrashing() {
    const QString junk = QString::fromStdString(
        (std::filesystem::path(case_->path().toStdString()) / "junk.persona-ws").string());
    QFile f(junk);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(QByteArray(4096, 'x'));
    f.close();
    const int before = w_->logPanel()->errorCount();
    QVERIFY(!w_->openWorkspace(junk));
    QVERIFY(w_->logPanel()->errorCount() > before);
    QVERIFY(w_->logPanel()->toPlainText().contains("junk.persona-ws"));
    QVERIFY(!w_->session()->hasWorkspace());
    // A workspace whose database folder has gone since: the load fails in the log, no crash.
    const QString gone = QString::fromStdString(
        (std::filesystem::path(case_->path().toStdString()) / "gone.persona-ws").string());
    const auto moved = std::filesystem::path(case_->path().toStdString()) / "db-moved";
    std::filesystem::create_directory(moved);
    QVERIFY(w_->createWorkspace(gone, QString::fromStdString(moved.string()), {}));
    QTRY_VERIFY(w_->session()->rows().empty() && !w_->session()->tasks()->busy());
    w_->session()->closeWorkspace();
    std::filesystem::remove(moved);
    QVERIFY(w_->openWorkspace(gone));
    QTRY_VERIFY(w_->logPanel()->errorCount() > before + 1);
    QVERIFY(w_->logPanel()->toPlainText().contains("no such scan database folder"));
    QCOMPARE(w_->session()->rows().size(), std::size_t(0));
  }

  void opensWorkspaceAndListsScans() {
    openReview(false);
    if (QTest::currentTestFailed()) return;
    auto* table = w_->browser()->table();
    QCOMPARE(table->model()->rowCount(), int(stems_.size()));
    // Preprocessed subject 1 has residuals; subject 2 shows "not run".
    const int r1 = rowOf("bs001_N_N_0"), r2 = rowOf("bs002_N_N_0");
    QVERIFY(w_->session()->rows()[r1].residual.has_value());
    QVERIFY(!w_->session()->rows()[r2].residual.has_value());
    // Filtering by class, then clearing.
    w_->browser()->filterEdit()->setText("LFAU");
    QCOMPARE(table->model()->rowCount(), 2);
    w_->browser()->filterEdit()->clear();
    QCOMPARE(table->model()->rowCount(), int(stems_.size()));
    // Sorting by residual puts the unprocessed scans (no residual) first.
    table->sortByColumn(5, Qt::AscendingOrder);
    QCOMPARE(table->model()->index(0, 5).data().toString(), QString("–"));
    table->sortByColumn(0, Qt::AscendingOrder);
    QCOMPARE(table->model()->index(0, 0).data().toString(), QString::fromStdString(stems_.front()));
  }

  void showsScanIn3DAndPhoto() {
    openReview(false);
    if (QTest::currentTestFailed()) return;
    // Keyboard: Ctrl+Down from nothing selects the first row (sorted by scan).
    w_->browser()->table()->sortByColumn(0, Qt::AscendingOrder);
    QCOMPARE(w_->session()->currentRow(), -1);
    QTest::keyClick(w_.get(), Qt::Key_Down, Qt::ControlModifier);
    QTRY_COMPARE(w_->session()->currentRow(), rowOf(stems_.front()));
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    const auto* scan = w_->session()->scan();
    QVERIFY(scan);
    QCOMPARE(scan->landmarkSource, persona::LandmarkSource::Preprocessing);
    QCOMPARE(w_->sceneView()->cloudPointCount(), int(scan->valid.size()));
    QVERIFY(scan->valid.size() > 3000);
    QVERIFY(w_->sceneView()->holeCount() > 0);
    // Holes beside the nose and in the mouth are inside the mask's hull; the forehead one is not.
    const auto inHull = std::count(scan->holeInHull.begin(), scan->holeInHull.end(), true);
    QVERIFY(inHull > 0);
    QVERIFY(inHull < long(scan->holes.size()));
    QCOMPARE(scan->landmarks.size(), std::size_t(68));
    QCOMPARE(scan->contour.size(), std::size_t(persona::kContourPoints));
    QVERIFY(w_->photoView()->pointPixel({PointKind::Landmark, 30}).has_value());
    QVERIFY(w_->photoView()->pointPixel({PointKind::Contour, 15}).has_value());

    QTest::qWait(100);
    const QImage img = w_->sceneView()->renderImage();
    QVERIFY(!img.isNull());
    saveArtifact(img, "scene_actual.png");
    const auto [fg, colours] = content(img);
    QVERIFY2(fg > 0.15, qPrintable(QString("3D view nearly blank: %1 of pixels drawn").arg(fg)));
    QVERIFY2(colours > 40, qPrintable(QString("3D view has only %1 colours").arg(colours)));
    const QImage baseline(kBaseline);
    QVERIFY2(!baseline.isNull(),
             qPrintable("no baseline " + kBaseline + "; the actual image is in " + kArtifacts));
    const auto [mean, bad] = difference(img, baseline);
    QVERIFY2(mean < 8.0 && bad < 0.04,
             qPrintable(QString("3D view differs from %1: mean %2, %3 of pixels; actual image in "
                                "%4/scene_actual.png")
                            .arg(kBaseline)
                            .arg(mean)
                            .arg(bad)
                            .arg(kArtifacts)));
    // Screenshots for people use the normal layout.
    w_->sceneView()->renderWidget()->setMinimumSize(200, 200);
    w_->sceneView()->renderWidget()->setMaximumSize(QWIDGETSIZE_MAX, QWIDGETSIZE_MAX);
    if (auto* views = w_->findChild<QSplitter*>("viewSplitter")) views->setSizes({600, 500});
    // Colouring by depth changes the picture but still draws the cloud.
    w_->sceneView()->depthColourAction()->trigger();
    const QImage depth = w_->sceneView()->renderImage();
    saveArtifact(depth, "scene_depth_actual.png");
    QVERIFY(difference(depth, img).first > 3.0);
    QVERIFY(content(depth).first > 0.15);
    grabMainWindow("main_window_depth.png");
    w_->sceneView()->depthColourAction()->trigger();
    grabMainWindow("main_window_scan.png");
  }

  void dragLandmarkInPhoto() {
    if (!prepare({&TestStudio::dragNose})) return;
    const auto edits = w_->session()->workspace()->edits("bs001_N_N_0");
    QCOMPARE(edits.size(), std::size_t(1));
    QCOMPARE(*edits[0].automatic, w_->session()->scan()->automaticLandmarks[30]);
    // A click without a drag only selects.
    QTest::mouseClick(w_->photoView()->viewport(), Qt::LeftButton, {},
                      viewportPos({PointKind::Contour, 4}));
    QCOMPARE(w_->session()->selectedPoint(), (PointRef{PointKind::Contour, 4}));
    QCOMPARE(w_->session()->workspace()->edits().size(), std::size_t(1));
  }

  void undoAndRedo() {
    if (!prepare({&TestStudio::dragNose})) return;
    auto* stack = w_->undoStack();
    QCOMPARE(stack->count(), 1);
    const auto moved = w_->session()->scan()->landmarks[30];
    QCOMPARE(moved, movedNose_);
    QAction* undo = w_->findChild<QAction*>("actionUndo");
    QAction* redo = w_->findChild<QAction*>("actionRedo");
    QVERIFY(undo && redo);
    undo->trigger();
    QVERIFY(!w_->session()->currentReview().landmarks.count(30));
    QCOMPARE(w_->session()->scan()->landmarks[30], w_->session()->scan()->automaticLandmarks[30]);
    QVERIFY(w_->session()->status(w_->session()->currentRow()) == ReviewStatus::Automatic);
    QVERIFY(w_->session()->workspace()->canRedo());
    QTest::keyClick(w_.get(), Qt::Key_Z,
                    Qt::ControlModifier | Qt::ShiftModifier);  // redo by keyboard
    QCOMPARE(w_->session()->scan()->landmarks[30], moved);
    QVERIFY(w_->session()->status(w_->session()->currentRow()) == ReviewStatus::Corrected);
    QVERIFY(!w_->session()->workspace()->canRedo());
  }

  void dragContourPoint() {
    if (!prepare({&TestStudio::dragContourThenUndo})) return;
    QVERIFY(w_->session()->status(w_->session()->currentRow()) == ReviewStatus::Automatic);
    QVERIFY(w_->session()->workspace()->canRedo());
  }

  void pickOnSurfaceIn3D() {
    if (!prepare({&TestStudio::dragNose, &TestStudio::pickChin})) return;
    QCOMPARE(w_->undoStack()->count(), 2);
    QCOMPARE(w_->session()->currentReview().landmarks.at(30), movedNose_);  // the first edit stays
  }

  void rerunPreprocessingAppliesCorrections() {
    if (!prepare({&TestStudio::dragNose, &TestStudio::pickChin})) return;
    auto* session = w_->session();
    const auto corrected = session->currentReview().landmarks;
    QVERIFY(corrected.count(30) && corrected.count(8));
    QSignalSpy done(session->tasks(), &TaskRunner::finished);
    QSignalSpy failed(session->tasks(), &TaskRunner::failed);
    QSignalSpy rows(session, &ReviewSession::rowsChanged);
    w_->findChild<QAction*>("actionRerunScan")->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(done.count() + failed.count() > 0, 60000);
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.front().at(1).toString()));
    QTRY_VERIFY_WITH_TIMEOUT(rows.count() > 0, 20000);
    // This slot's work folder's result now has the corrected points as its landmarks...
    const auto id = persona::ScanId::parse("bs001_N_N_0");
    const auto r = persona::readScanResult(persona::WorkFolder(work_.toStdString()).scanFile(id));
    for (int k : {8, 30}) {
      QVERIFY((r.landmarks[k].head<2>() - corrected.at(k).head<2>()).norm() < 1e-6);
      QVERIFY(std::find(r.corrections.begin(), r.corrections.end(),
                        "landmark " + std::to_string(k)) != r.corrections.end());
    }
    // ...and the studio, still on the scan, shows them with the standard mask's triangles.
    QCOMPARE(session->currentRow(), rowOf("bs001_N_N_0"));
    const auto* scan = session->scan();
    QVERIFY((scan->automaticLandmarks[30].head<2>() - corrected.at(30).head<2>()).norm() < 1e-6);
    QVERIFY(!scan->maskTriangles.empty());
    QCOMPARE(int(scan->mask.size()), persona::MaskTopology::standard().vertexCount());
    QVERIFY(content(w_->sceneView()->renderImage()).first > 0.15);
    grabMainWindow("main_window_after_prep.png");
  }

  void acceptAndNavigate() {
    if (!prepare({&TestStudio::dragNose, &TestStudio::dragContourThenUndo, &TestStudio::pickChin,
                  &TestStudio::decideScans}))
      return;
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    // nose, contour (discarded by the pick that followed its undo), chin, acceptance
    QCOMPARE(w_->reviewPanel()->history()->count(), 4);
    QVERIFY(w_->session()->selectScan(rowOf("bs002_E_HAPPY_0")));
    QVERIFY(w_->session()->status(rowOf("bs002_E_HAPPY_0")) == ReviewStatus::Automatic);
    // An unpreprocessed scan gets its automatic landmarks from the tracker's .pts file.
    QCOMPARE(w_->session()->scan()->landmarkSource, persona::LandmarkSource::Tracker);
    QCOMPARE(w_->session()->scan()->landmarks.size(), std::size_t(68));
    QVERIFY(w_->session()->scan()->contour.empty());
    w_->browser()->statusFilter()->setCurrentIndex(1);  // unreviewed
    QCOMPARE(w_->browser()->table()->model()->rowCount(), int(stems_.size()) - 2);
    w_->browser()->statusFilter()->setCurrentIndex(0);
    // Corrections as `persona prep --workspace` reads them.
    const auto c = w_->session()->workspace()->corrections();
    QCOMPARE(c.size(), std::size_t(2));
    QCOMPARE(c.at("bs001_N_N_0").landmarks.size(), std::size_t(2));
    QCOMPARE(c.at("bs001_N_N_0").accepted, std::optional<bool>(true));
    QCOMPARE(c.at("bs001_LFAU_12_0").reason, std::string("motion blur"));
  }

  void shortcutsAreListed() {
    HelpDialog d(w_->actions());
    QSet<QString> keys;
    for (int r = 0; r < d.table()->rowCount(); ++r)
      for (const QString& k : d.table()->item(r, 0)->text().split(", ")) keys.insert(k);
    for (const char* k :
         {"Ctrl+Z", "Ctrl+Return", "Ctrl+U", "Ctrl+Down", "F1",     "?", "Esc", "Q", "J", "K", "Z",
          "R",      "F",           "1",      "C",         "Ctrl+0", "8", "5",   "0", "4", "6", "2"})
      QVERIFY2(keys.contains(k), k);
  }

  void restartFindsEdits() {
    if (!prepare({&TestStudio::dragNose, &TestStudio::dragContourThenUndo, &TestStudio::pickChin,
                  &TestStudio::decideScans}))
      return;
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    const auto chin = w_->session()->currentReview().landmarks.at(8);
    const auto nose = w_->session()->currentReview().landmarks.at(30);
    w_->close();
    w_.reset();

    w_ = makeWindow();
    QVERIFY(w_);
    QVERIFY(w_->openWorkspace(ws_));
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), stems_.size(), 20000);
    QVERIFY(w_->session()->status(rowOf("bs001_N_N_0")) == ReviewStatus::Accepted);
    QVERIFY(w_->session()->status(rowOf("bs001_LFAU_12_0")) == ReviewStatus::Rejected);
    QVERIFY(w_->session()->status(rowOf("bs002_E_HAPPY_0")) == ReviewStatus::Automatic);
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    QCOMPARE(w_->session()->scan()->landmarks[30], nose);
    QCOMPARE(w_->session()->scan()->landmarks[8], chin);
    QVERIFY(w_->session()->scan()->landmarkCorrected[8]);
    // The undo history came back too, per scan: this scan's nose, chin and acceptance...
    auto* stack = w_->undoStack();
    QCOMPARE(stack->count(), 3);
    QCOMPARE(stack->index(), 3);
    // ...and bs002_E_HAPPY_0's acceptance, undone before the restart and still redoable.
    QVERIFY(w_->session()->selectScan(rowOf("bs002_E_HAPPY_0")));
    QCOMPARE(w_->undoStack()->count(), 1);
    QCOMPARE(w_->undoStack()->index(), 0);
    QVERIFY(w_->undoStack()->canRedo());
    // Undo the acceptance and the pick of bs001_N_N_0; the other scans keep their decisions.
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    stack = w_->undoStack();
    stack->undo();
    stack->undo();
    QCOMPARE(w_->session()->currentRow(), rowOf("bs001_N_N_0"));
    QVERIFY(w_->session()->status(rowOf("bs001_LFAU_12_0")) == ReviewStatus::Rejected);
    QVERIFY(w_->session()->status(rowOf("bs001_N_N_0")) == ReviewStatus::Corrected);
    QVERIFY(!w_->session()->scan()->landmarkCorrected[8]);
    QCOMPARE(w_->session()->workspace()->checkIntegrity(), std::string("ok"));
    grabMainWindow("main_window_reopened.png");
  }

  void resetToAutomatic() {
    if (!prepare({&TestStudio::dragNose})) return;
    QVERIFY(w_->session()->scan()->landmarkCorrected[30]);
    w_->findChild<QAction*>("actionResetAutomatic")->trigger();
    QVERIFY(!w_->session()->scan()->landmarkCorrected[30]);
    QVERIFY(w_->session()->status(rowOf("bs001_N_N_0")) == ReviewStatus::Automatic);
    w_->undoStack()->undo();
    QVERIFY(w_->session()->scan()->landmarkCorrected[30]);
    QCOMPARE(w_->session()->scan()->landmarks[30], movedNose_);
  }

  void longOperationCanBeCancelled() {
    // The progress panel's Cancel stops work running on the worker thread.
    auto* tasks = w_->session()->tasks();
    QSignalSpy cancelled(tasks, &TaskRunner::cancelled);
    QSignalSpy progress(tasks, &TaskRunner::progress);
    std::atomic<bool> ran{false};
    QVERIFY(tasks->start(
        "Counting",
        [&ran](const persona::Progress& p) -> std::any {
          for (int k = 0;; ++k) {
            p.report((k % 100) / 100.0, "working");
            ran = true;
            p.throwIfCancelled();
            QThread::msleep(5);
          }
        },
        nullptr));
    QVERIFY(!tasks->start(
        "Second", [](const persona::Progress&) { return std::any(); }, nullptr));
    auto* cancel = w_->findChild<QPushButton*>("cancelButton");
    QVERIFY(cancel);
    QTRY_VERIFY(cancel->isVisible());
    QTRY_VERIFY(progress.count() > 0);
    QTest::mouseClick(cancel, Qt::LeftButton);
    QTRY_COMPARE(cancelled.count(), 1);
    QVERIFY(ran);
    QVERIFY(!tasks->busy());
    QTRY_VERIFY(!cancel->isVisible());
    QVERIFY(w_->logPanel()->toPlainText().contains("Counting: cancelled"));
  }

  void rememberedLayout() {
    auto* log = w_->findChild<QDockWidget*>("logDock");
    QVERIFY(log && log->isVisible());
    log->hide();
    w_->close();
    w_ = makeWindow();
    QVERIFY(w_);
    QVERIFY(!w_->findChild<QDockWidget*>("logDock")->isVisible());
    w_->findChild<QDockWidget*>("logDock")->show();
  }

  void noQt5InTheStudio() {
    QProcess ldd;
    ldd.start("ldd", {PERSONA_BINARY_DIR "/bin/persona-studio"});
    QVERIFY(ldd.waitForFinished());
    QCOMPARE(ldd.exitCode(), 0);
    const QString out = QString::fromUtf8(ldd.readAllStandardOutput());
    QVERIFY(out.contains("libQt6Widgets"));
    QVERIFY2(!out.contains("Qt5"), qPrintable(out));
  }

  void addingAWorkFolderLaterShowsItsResults() {
    // A workspace made before preprocessing ran: the work folder is added afterwards.
    QVERIFY(w_->createWorkspace(ws_, db_, {}));
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), stems_.size(), 20000);
    QVERIFY(!w_->session()->rows()[rowOf("bs001_N_N_0")].residual);
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    QCOMPARE(w_->session()->scan()->landmarkSource, persona::LandmarkSource::Tracker);
    QSignalSpy rows(w_->session(), &ReviewSession::rowsChanged);
    QVERIFY(w_->session()->addSource(persona::SourceKind::WorkFolder, work_));
    QVERIFY(rows.wait(20000));
    QVERIFY(w_->session()->rows()[rowOf("bs001_N_N_0")].residual.has_value());
    // Still on the same scan, now with preprocessing's landmarks, contour and mask.
    QCOMPARE(w_->session()->currentRow(), rowOf("bs001_N_N_0"));
    QCOMPARE(w_->session()->scan()->landmarkSource, persona::LandmarkSource::Preprocessing);
    QCOMPARE(w_->session()->scan()->contour.size(), std::size_t(persona::kContourPoints));
    QCOMPARE(w_->session()->workspace()->workFolder().string(), work_.toStdString());
    QVERIFY(w_->session()->addSource(persona::SourceKind::Persona, "/data/actor.persona"));
    QCOMPARE(w_->session()->workspace()->sources(persona::SourceKind::Persona).size(),
             std::size_t(1));
  }

  void opensSyntheticDatabase() {
    // A database from the project's generator (persona synth): its scans load and render,
    // with the tracker's .pts as the automatic landmarks until preprocessing has run.
    persona::SynthOptions o;
    o.subjects = 1;
    o.seed = 7;
    const auto dir = std::filesystem::path(case_->path().toStdString()) / "synth";
    persona::generateDatabase(dir, o);
    QVERIFY(w_->createWorkspace(ws_, QString::fromStdString(dir.string()), {}));
    const std::size_t expected = persona::listScans(dir).scans.size();
    QVERIFY(expected > 20);
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), expected, 30000);
    const auto stem = persona::scanPlan(0, o).front().stem();  // the first neutral scan
    const int row = w_->session()->rowOf(QString::fromStdString(stem));
    QVERIFY2(row >= 0, stem.c_str());
    QVERIFY(w_->session()->selectScan(row));
    const auto* scan = w_->session()->scan();
    QCOMPARE(scan->landmarkSource, persona::LandmarkSource::Tracker);
    QCOMPARE(scan->landmarks.size(), std::size_t(68));
    QVERIFY(scan->valid.size() > 20000);
    QVERIFY(!scan->holes.empty());
    QVERIFY(content(w_->sceneView()->renderImage()).first > 0.15);
    grabMainWindow("main_window_synth.png");
  }

  // ---- part 1 as a new user found it (issue 11)

  // A window as the user gets it: default layout, no fixed size for the 3D view.
  void showDefaultWindow(QSize size) {
    w_->close();
    QSettings().clear();
    w_ = std::make_unique<MainWindow>();
    w_->resize(size);
    w_->show();
    QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
    w_->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(w_.get()));
  }

  void photoIsTheLargePaneWithScaleAwareMarkers() {
    showDefaultWindow({1700, 1000});
    if (QTest::currentTestFailed()) return;
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* photo = w_->photoView();
    auto* views = w_->findChild<QSplitter*>("viewSplitter");
    QCOMPARE(views->widget(0), static_cast<QWidget*>(photo));
    QVERIFY(views->handleWidth() >= 5);
    QVERIFY2(
        photo->width() > w_->sceneView()->width(),
        qPrintable(
            QString("photo %1 px, 3D %2 px").arg(photo->width()).arg(w_->sceneView()->width())));
    // Fitted: small markers; zoomed in: larger ones, still on their points.
    QCOMPARE(photo->zoom(), photo->fitZoom());
    const double small = photo->markerRadius();
    QVERIFY(small <= 3.0);
    const PointRef nose{PointKind::Landmark, 30};
    const QPointF noseScene = *photo->pointPixel(nose);
    // Shift+drag around the nose zooms to that region.
    const QPoint c = viewportPos(nose);
    QTest::mousePress(photo->viewport(), Qt::LeftButton, Qt::ShiftModifier, c - QPoint(30, 30));
    QTest::mouseMove(photo->viewport(), c + QPoint(30, 30));
    QTest::mouseRelease(photo->viewport(), Qt::LeftButton, Qt::ShiftModifier, c + QPoint(30, 30));
    QVERIFY2(photo->zoom() > 3 * photo->fitZoom(),
             qPrintable(QString("zoom %1, fitted %2").arg(photo->zoom()).arg(photo->fitZoom())));
    QVERIFY(photo->markerRadius() > small + 1.5);
    const QPoint centre = photo->viewport()->rect().center();
    QVERIFY((photo->mapFromScene(noseScene) - centre).manhattanLength() < 20);
    QVERIFY(w_->session()->workspace()->edits().empty());  // navigating is not editing
  }

  void ghostAndDisplacementOfACorrection() {
    if (!prepare({&TestStudio::dragNose})) return;
    const PointRef nose{PointKind::Landmark, 30};
    auto* photo = w_->photoView();
    const auto* scan = w_->session()->scan();
    const auto ghost = photo->ghostPixel(nose);
    QVERIFY(ghost);
    const auto autoPx = scan->pixelOf(scan->automaticLandmarks[30]);
    QVERIFY((persona::Point2(ghost->x(), ghost->y()) - autoPx).norm() < 1e-6);
    QVERIFY(!photo->ghostPixel({PointKind::Landmark, 8}));  // not corrected: no ghost
    const double mm = (scan->landmarks[30] - scan->automaticLandmarks[30]).norm();
    const double px = (scan->pixelOf(scan->landmarks[30]) - autoPx).norm();
    const QString sel = w_->reviewPanel()->selectionLabel()->text();
    QVERIFY2(sel.contains(QString("moved %1 px / %2 mm").arg(px, 0, 'f', 1).arg(mm, 0, 'f', 1)),
             qPrintable(sel));
    // The history entry says what the move replaced and by how much, numbered in this scan.
    auto* history = w_->reviewPanel()->history();
    QCOMPARE(history->count(), 1);
    const QString line = history->item(0)->text();
    QVERIFY2(line.startsWith("1. ") && line.contains("→") &&
                 line.contains(QString::fromStdString(persona::ibug::pointName(30))) &&
                 line.contains(QString("moved %1 mm").arg(mm, 0, 'f', 1)),
             qPrintable(line));
    // Undo removes the ghost with the correction.
    w_->undoStack()->undo();
    QVERIFY(!photo->ghostPixel(nose));
  }

  void databaseLandmarksAreNamedAndCompared() {
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* photo = w_->photoView();
    const QString tip = photo->handToolTip(persona::bosphorus::NoseTip);
    QVERIFY2(tip.contains("Nose tip") && tip.contains("iBUG 30") && tip.contains(" px away") &&
                 tip.contains(" mm"),
             qPrintable(tip));
    QVERIFY(photo->handToolTip(persona::bosphorus::NoseSaddleLeft).contains("no iBUG counterpart"));
    auto lines = [photo] {
      int n = 0;
      for (auto* it : photo->scene()->items()) n += it->data(0).toString() == "counterpart" ? 1 : 0;
      return n;
    };
    QCOMPARE(lines(), 0);
    QTest::keyClick(w_.get(), Qt::Key_C);  // compare the 22 with the 68
    QCOMPARE(lines(), 20);                 // all but the two nose saddle points
    QTest::keyClick(w_.get(), Qt::Key_C);
    QCOMPARE(lines(), 0);
  }

  void preprocessingVerdictAndReasonsAreShown() {
    // This slot's work folder: one scan flagged by preprocessing with a severe reason.
    const auto id = persona::ScanId::parse("bs001_LFAU_12_0");
    const auto file = persona::WorkFolder(work_.toStdString()).scanFile(id);
    auto r = persona::readScanResult(file);
    r.status = persona::ScanStatus::Rejected;
    r.flags.push_back({"registration_residual", "registration residual 0.41 above 0.30", true});
    persona::writeScanResult(file, r);
    openReview(false);
    if (QTest::currentTestFailed()) return;
    QVERIFY(w_->session()->selectScan(rowOf("bs001_LFAU_12_0")));
    auto* model = w_->browser()->proxy()->sourceModel();
    const int row = rowOf("bs001_LFAU_12_0");
    QCOMPARE(model->index(row, 6).data().toString(), QString("flagged"));
    QCOMPARE(model->index(row, 4).data().toString(), QString("automatic"));
    const QString prep = w_->reviewPanel()->prepLabel()->text();
    QVERIFY2(prep.contains("flagged") && prep.contains("registration residual 0.41 above 0.30"),
             qPrintable(prep));
    QVERIFY(!w_->reviewPanel()->statusLabel()->text().contains("accepted"));
    // A scan that passed says so, in the panel as in the column.
    QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
    QCOMPARE(model->index(rowOf("bs001_N_N_0"), 6).data().toString(), QString("passed"));
    QVERIFY(w_->reviewPanel()->prepLabel()->text().contains("passed"));
    QVERIFY(w_->session()->selectScan(rowOf("bs002_N_N_0")));
    QVERIFY(w_->reviewPanel()->prepLabel()->text().startsWith("not run"));
    QCOMPARE(model->index(rowOf("bs002_N_N_0"), 6).data().toString(), QString("not run"));
  }

  void photoPansFitsAndKeepsItsScale() {
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* photo = w_->photoView();
    QTest::keyClick(w_.get(), Qt::Key_1);  // 100 %
    QCOMPARE(photo->zoom(), 1.0);
    // Dragging the photo (not a marker) pans it.
    photo->setFocus();
    QTest::keyClick(w_.get(), Qt::Key_Escape);
    const QPointF before = photo->mapToScene(photo->viewport()->rect().center());
    const QPoint from(15, 15);  // a corner, away from the face's markers
    QTest::mousePress(photo->viewport(), Qt::LeftButton, {}, from);
    for (int k = 1; k <= 5; ++k) QTest::mouseMove(photo->viewport(), from + QPoint(8 * k, 6 * k));
    QTest::mouseRelease(photo->viewport(), Qt::LeftButton, {}, from + QPoint(40, 30));
    const QPointF after = photo->mapToScene(photo->viewport()->rect().center());
    QVERIFY2((before - after).manhattanLength() > 30, qPrintable(QString("%1,%2 -> %3,%4")
                                                                     .arg(before.x())
                                                                     .arg(before.y())
                                                                     .arg(after.x())
                                                                     .arg(after.y())));
    QVERIFY(w_->session()->workspace()->edits().empty());
    // The zoom stays when the next scan opens.
    const double z = photo->zoom();
    QVERIFY(w_->session()->selectScan(rowOf("bs001_E_HAPPY_0")));
    QCOMPARE(photo->zoom(), z);
    // Ctrl+0 resets both views: the photo fitted, the 3D view frontal.
    w_->sceneView()->setStandardView(SceneView::StandardView::Top);
    QTest::keyClick(w_.get(), Qt::Key_0, Qt::ControlModifier);
    QCOMPARE(photo->zoom(), photo->fitZoom());
    QVERIFY(std::abs(w_->sceneView()->viewDirection()[2] - 1.0) < 1e-6);
    QTest::keyClick(w_.get(), Qt::Key_1);
    QTest::keyClick(w_.get(), Qt::Key_F);  // fit
    QCOMPARE(photo->zoom(), photo->fitZoom());
  }

  void keyboardEditing() {
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* session = w_->session();
    QVERIFY(!session->selectedPoint().valid());
    QTest::keyClick(w_.get(), Qt::Key_J);
    QCOMPARE(session->selectedPoint(), (PointRef{PointKind::Landmark, 0}));
    QTest::keyClick(w_.get(), Qt::Key_K);  // wraps to the last contour point
    QCOMPARE(session->selectedPoint(), (PointRef{PointKind::Contour, persona::kContourPoints - 1}));
    QTest::keyClick(w_.get(), Qt::Key_Escape);
    QVERIFY(!session->selectedPoint().valid());
    for (int k = 0; k < 31; ++k) QTest::keyClick(w_.get(), Qt::Key_J);
    QCOMPARE(session->selectedPoint(), (PointRef{PointKind::Landmark, 30}));
    // Right arrow in the photo: the nose tip moves to the next surface cell to the right.
    const auto before = session->scan()->landmarks[30];
    w_->photoView()->setFocus();
    QTest::keyClick(w_->photoView(), Qt::Key_Right);
    const auto after = session->scan()->landmarks[30];
    QVERIFY2(after.x() > before.x() && std::abs(after.y() - before.y()) < 3.0,
             qPrintable(QString("%1 -> %2").arg(before.x()).arg(after.x())));
    QCOMPARE(session->workspace()->edits().size(), std::size_t(1));
    QCOMPARE(session->currentReview().landmarks.at(30), after);
    QTest::keyClick(w_.get(), Qt::Key_Q);  // q deselects too
    QVERIFY(!session->selectedPoint().valid());
    QTest::keyClick(w_->photoView(), Qt::Key_Right);  // nothing selected: nothing moves
    QCOMPARE(session->workspace()->edits().size(), std::size_t(1));
  }

  void pickAndHoverIn3D() {
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* scene = w_->sceneView();
    QWidget* vtk = scene->renderWidget();
    scene->renderImage();
    const PointRef chin{PointKind::Landmark, 8};
    const auto at = scene->pointPosition(chin);
    QVERIFY(at && vtk->rect().contains(*at));
    QCOMPARE(scene->hoverAt(*at),
             QString("landmark 8 · %1").arg(QString::fromStdString(persona::ibug::pointName(8))));
    QTest::mouseMove(vtk, *at);
    QTRY_VERIFY(scene->hoverText().startsWith("landmark 8"));
    // A click without a drag selects; a drag orbits and selects nothing.
    QTest::mouseClick(vtk, Qt::LeftButton, {}, *at);
    QCOMPARE(w_->session()->selectedPoint(), chin);
    QVERIFY(w_->session()->workspace()->edits().empty());
    QTest::keyClick(w_.get(), Qt::Key_Escape);
    QTest::mousePress(vtk, Qt::LeftButton, {}, *at);
    QTest::mouseMove(vtk, *at + QPoint(40, 0));
    QTest::mouseRelease(vtk, Qt::LeftButton, {}, *at + QPoint(40, 0));
    QVERIFY(!w_->session()->selectedPoint().valid());
    // Z zooms both views on the selection.
    QTest::mouseClick(vtk, Qt::LeftButton, {}, *scene->pointPosition(chin));
    if (!w_->session()->selectedPoint().valid()) w_->session()->selectPoint(chin);
    const double dist = scene->cameraDistance();
    QTest::keyClick(w_.get(), Qt::Key_Z);
    QVERIFY(scene->cameraDistance() < dist / 2);
    QVERIFY(w_->photoView()->zoom() >= 4 * w_->photoView()->fitZoom() - 1e-9);
  }

  void controlsOfThe3DView() {
    openReview();
    if (QTest::currentTestFailed()) return;
    auto* scene = w_->sceneView();
    scene->renderImage();
    // Point size: automatic, then what the box says.
    QCOMPARE(scene->pointSizeBox()->value(), 0);
    scene->pointSizeBox()->setValue(9);
    QCOMPARE(scene->surfacePointSize(), 9.0);
    scene->pointSizeBox()->setValue(0);
    QVERIFY(scene->surfacePointSize() <= 6.0);
    // The depth scale appears with depth colouring, labelled with the scan's range.
    QVERIFY(!scene->depthBar()->isVisible());
    scene->depthColourAction()->trigger();
    QVERIFY(scene->depthBar()->isVisible());
    QCOMPARE(scene->depthBar()->low(), w_->session()->scan()->zLow);
    QCOMPARE(scene->depthBar()->high(), w_->session()->scan()->zHigh);
    scene->depthColourAction()->trigger();
    QVERIFY(!scene->depthBar()->isVisible());
    // Standard views by keypad digits, r resets.
    const std::pair<Qt::Key, std::array<double, 3>> views[] = {
        {Qt::Key_8, {0, 1, 0}}, {Qt::Key_2, {0, -1, 0}}, {Qt::Key_4, {-1, 0, 0}},
        {Qt::Key_6, {1, 0, 0}}, {Qt::Key_0, {0, 0, -1}}, {Qt::Key_5, {0, 0, 1}}};
    for (const auto& [key, dir] : views) {
      QTest::keyClick(w_.get(), key);
      const auto d = scene->viewDirection();
      for (int k = 0; k < 3; ++k)
        QVERIFY2(std::abs(d[k] - dir[k]) < 1e-6, qPrintable(QString::number(key)));
    }
    QTest::keyClick(w_.get(), Qt::Key_8);
    QTest::keyClick(w_.get(), Qt::Key_R);
    QVERIFY(std::abs(scene->viewDirection()[2] - 1.0) < 1e-6);
    // The axes draw in the lower left corner and go with their toggle.
    auto corner = [scene] {
      const QImage img = scene->renderImage();
      return img.copy(0, img.height() * 84 / 100, img.width() * 16 / 100, img.height() * 16 / 100);
    };
    const QImage with = corner();
    scene->axesAction()->trigger();
    const QImage without = corner();
    scene->axesAction()->trigger();
    QVERIFY(difference(with, without).second > 0.005);
  }

  void layoutFitsA1280x720Screen() {
    // A new window (no remembered layout) opens within the screen.
    const QRect free = w_->screen()->availableGeometry();
    QVERIFY(w_->width() <= free.width() && w_->height() <= free.height());
    showDefaultWindow({1280, 720});
    if (QTest::currentTestFailed()) return;
    openReview();
    if (QTest::currentTestFailed()) return;
    QTest::qWait(100);
    QCOMPARE(w_->size(), QSize(1280, 720));
    QVERIFY2(w_->minimumSizeHint().width() <= 1280 && w_->minimumSizeHint().height() <= 720,
             qPrintable(QString("%1x%2")
                            .arg(w_->minimumSizeHint().width())
                            .arg(w_->minimumSizeHint().height())));
    // The photo is the large pane here too.
    QVERIFY(w_->photoView()->width() > w_->sceneView()->width());
    auto* log = w_->findChild<QDockWidget*>("logDock");
    QVERIFY2(log->height() <= 720 * 15 / 100, qPrintable(QString::number(log->height())));
    // Every shown column of the scan list is fully visible: scan, class, status, residual,
    // prep (subject and category, which repeat the scan's and class's names, are in the
    // header's menu).
    auto* table = w_->browser()->table();
    QCOMPARE(table->horizontalHeader()->count() - table->horizontalHeader()->hiddenSectionCount(),
             5);
    for (int c = 0; c < table->model()->columnCount(); ++c) {
      if (table->isColumnHidden(c)) continue;
      const int right = table->horizontalHeader()->sectionViewportPosition(c) +
                        table->horizontalHeader()->sectionSize(c);
      QVERIFY2(right <= table->viewport()->width() + 1,
               qPrintable(QString("column %1 ends at %2 of %3")
                              .arg(c)
                              .arg(right)
                              .arg(table->viewport()->width())));
    }
    auto* showSubject = table->horizontalHeader()->findChild<QAction*>("showColumn1");
    QVERIFY(showSubject);
    showSubject->trigger();
    QVERIFY(!table->isColumnHidden(1));
    // The 3D toolbar keeps every button (none in an overflow menu), with a tooltip each.
    auto* bar = w_->sceneView()->findChild<QToolBar*>("sceneToolBar");
    for (QAction* a : bar->actions()) {
      if (a->isSeparator()) continue;
      QWidget* b = bar->widgetForAction(a);
      QVERIFY2(b && b->isVisible(), qPrintable(a->text()));
      const QString tip = qobject_cast<QWidgetAction*>(a) ? b->toolTip() : a->toolTip();
      QVERIFY2(!tip.isEmpty() && tip != a->text(), qPrintable(a->text()));
    }
    // The log collapses into the status bar's button.
    auto* logButton = w_->findChild<QToolButton*>("logButton");
    QVERIFY(logButton && logButton->isVisible());
    QTest::mouseClick(logButton, Qt::LeftButton);
    QVERIFY(!log->isVisible());
  }

  void labelsSayWhatTheyMean() {
    // The author without $USER is the login name, never "unknown".
    const QByteArray user = qgetenv("USER"), logname = qgetenv("LOGNAME");
    qunsetenv("USER");
    qunsetenv("LOGNAME");
    const QString name = userName();
    qputenv("USER", user);
    qputenv("LOGNAME", logname);
    QVERIFY(!name.isEmpty() && name != "unknown");
    auto* model = w_->browser()->proxy()->sourceModel();
    QVERIFY(model->headerData(5, Qt::Horizontal).toString().contains("0–1"));
    QVERIFY(!model->headerData(5, Qt::Horizontal, Qt::ToolTipRole).toString().isEmpty());
    // Edits are numbered per scan.
    if (!prepare({&TestStudio::dragNose})) return;
    QVERIFY(w_->session()->selectScan(rowOf("bs001_E_HAPPY_0")));
    QVERIFY(w_->session()->addNote("second scan"));
    QCOMPARE(w_->reviewPanel()->history()->count(), 1);
    QVERIFY(w_->reviewPanel()->history()->item(0)->text().startsWith("1. "));
    // One scan is "1 scan".
    const auto dir = std::filesystem::path(case_->path().toStdString());
    tiny::Options one;
    one.subjects = 1;
    one.preprocessedSubjects = 0;
    one.codes = {"N_N_0"};
    tiny::write(dir / "one", {}, one);
    QVERIFY(w_->createWorkspace(QString::fromStdString((dir / "one.persona-ws").string()),
                                QString::fromStdString((dir / "one").string()), {}));
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), std::size_t(1), 20000);
    auto* count = w_->browser()->findChild<QLabel*>("scanCount");
    QVERIFY(count);
    QVERIFY2(count->text().startsWith("1 of 1 scan shown"), qPrintable(count->text()));
  }

  void filteringKeepsTheOpenScan() {
    openReview();
    if (QTest::currentTestFailed()) return;
    const int open = w_->session()->currentRow();
    auto* filter = w_->browser()->filterEdit();
    filter->setFocus();
    QTest::keyClicks(filter, "LFAU");  // bs001_N_N_0 is filtered out
    QCOMPARE(w_->session()->currentRow(), open);
    QCOMPARE(w_->browser()->table()->model()->rowCount(), 2);
    filter->clear();
    QCOMPARE(w_->session()->currentRow(), open);
    QVERIFY(w_->browser()->table()->selectionModel()->isRowSelected(
        w_->browser()
            ->proxy()
            ->mapFromSource(w_->browser()->proxy()->sourceModel()->index(open, 0))
            .row(),
        {}));
    // The reject reason belongs to the scan it was given for.
    w_->reviewPanel()->reasonBox()->setCurrentText("motion blur");
    QVERIFY(w_->session()->selectScan(rowOf("bs001_E_HAPPY_0")));
    QCOMPARE(w_->reviewPanel()->reasonBox()->currentText(), QString());
    QTest::mouseClick(w_->reviewPanel()->rejectButton(), Qt::LeftButton);  // no reason: refused
    QVERIFY(w_->session()->status(rowOf("bs001_E_HAPPY_0")) == ReviewStatus::Automatic);
  }

  void restartReopensTheLastScanAndRemembersWorkspaces() {
    openReview();
    if (QTest::currentTestFailed()) return;
    QVERIFY(w_->session()->selectScan(rowOf("bs002_LFAU_12_0")));
    w_->close();
    w_ = makeWindow();
    QVERIFY(w_);
    auto* recent = w_->findChild<QMenu*>("recentMenu");
    QVERIFY(recent);
    QCOMPARE(recent->actions().size(), 1);
    QCOMPARE(recent->actions().front()->data().toString(), ws_);
    recent->actions().front()->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(w_->session()->currentRow(), rowOf("bs002_LFAU_12_0"), 20000);
  }

  void missingDatabaseIsRefused() {
    const QString gone = QString::fromStdString(
        (std::filesystem::path(case_->path().toStdString()) / "gone.persona-ws").string());
    const int before = w_->logPanel()->errorCount();
    QVERIFY(
        !w_->createWorkspace(gone, QString::fromStdString((root_ / "no-such-db").string()), {}));
    QVERIFY(!QFileInfo::exists(gone));
    QVERIFY(!w_->session()->hasWorkspace());
    QVERIFY(QSettings().value("workspace/last").toString().isEmpty());
    QCOMPARE(w_->logPanel()->errorCount(), before + 1);
    QVERIFY(w_->logPanel()->toPlainText().contains("no-such-db"));
    // Styled as an error: red.
    QTextBlock last = w_->logPanel()->document()->lastBlock();
    const QColor c = last.begin().fragment().charFormat().foreground().color();
    QVERIFY2(c.red() > 150 && c.green() < 100, qPrintable(c.name()));
  }

  void undoIsPerScan() {
    if (!prepare({&TestStudio::dragNose})) return;
    auto* session = w_->session();
    QVERIFY(session->selectScan(rowOf("bs001_E_HAPPY_0")));
    QVERIFY(session->addNote("other scan"));
    // Ctrl+Z undoes this scan's note and stays here; again does nothing to the other scan.
    QTest::keyClick(w_.get(), Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(session->currentReview().notes.empty());
    QCOMPARE(session->currentRow(), rowOf("bs001_E_HAPPY_0"));
    QTest::keyClick(w_.get(), Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(session->currentRow(), rowOf("bs001_E_HAPPY_0"));
    QVERIFY(session->status(rowOf("bs001_N_N_0")) == ReviewStatus::Corrected);
    QCOMPARE(session->workspace()->review("bs001_N_N_0").landmarks.at(30), movedNose_);
    // The workspace-wide history has both, newest first; activating an entry opens its scan.
    auto* list = w_->historyPanel()->list();
    QCOMPARE(list->count(), 2);
    QVERIFY2(list->item(0)->text().startsWith("bs001_E_HAPPY_0 · 1. ") &&
                 list->item(0)->text().endsWith("(undone)"),
             qPrintable(list->item(0)->text()));
    QVERIFY(list->item(1)->text().startsWith("bs001_N_N_0 · 1. "));
    emit list->itemActivated(list->item(1));
    QCOMPARE(session->currentRow(), rowOf("bs001_N_N_0"));
    // Redo on the first scan is still its own: nothing to redo there.
    QVERIFY(!w_->undoStack()->canRedo());
    QCOMPARE(session->workspace()->checkIntegrity(), std::string("ok"));
  }

  void screenshotsOfTheReviewView() {
    // The default layouts at both sizes, a corrected point selected (ring and line drawn).
    for (const QSize size : {QSize(1700, 1000), QSize(1280, 720)}) {
      showDefaultWindow(size);
      if (QTest::currentTestFailed()) return;
      if (!QFileInfo::exists(ws_)) {
        if (!prepare({&TestStudio::dragNose})) return;
      } else {
        QVERIFY(w_->openWorkspace(ws_));
        QTRY_COMPARE_WITH_TIMEOUT(w_->session()->rows().size(), stems_.size(), 20000);
        QVERIFY(w_->session()->selectScan(rowOf("bs001_N_N_0")));
      }
      w_->session()->selectPoint({PointKind::Landmark, 30});
      QVERIFY(w_->photoView()->ghostPixel({PointKind::Landmark, 30}));
      const QString name = QString("review_%1x%2.png").arg(size.width()).arg(size.height());
      grabMainWindow(name);
      QCOMPARE(QImage(kScreenshots + "/" + name).size(), size * w_->devicePixelRatio());
    }
  }

  void modesSwapTheirDocks() {
    // A second mode: switching to it hides the review docks and their View entries; coming
    // back shows them as the user left them (the Review dock closed stays closed).
    ModeTabs* modes = w_->modes();
    auto* scans = w_->findChild<QDockWidget*>("scansDock");
    auto* review = w_->findChild<QDockWidget*>("reviewDock");
    auto* log = w_->findChild<QDockWidget*>("logDock");
    QVERIFY(scans && review && log);
    auto* page = new QLabel("other");
    auto* otherDock = new QDockWidget("Other", w_.get());
    otherDock->setObjectName("otherDock");
    w_->addDockWidget(Qt::RightDockWidgetArea, otherDock);
    const int index = modes->addMode(page, "Other", "otherMode", {otherDock});
    QCOMPARE(modes->currentMode(), QString("reviewMode"));
    QVERIFY(otherDock->isHidden());
    QVERIFY(!otherDock->toggleViewAction()->isVisible());
    review->hide();
    auto* action = modes->findChild<QAction*>("otherModeAction");
    QVERIFY(action);
    // Ctrl+ its position (the studio's own modes come before it).
    QCOMPARE(action->shortcut(), QKeySequence(Qt::CTRL | Qt::Key(Qt::Key_1 + index)));
    action->trigger();
    QCOMPARE(modes->currentMode(), QString("otherMode"));
    QVERIFY(scans->isHidden());
    QVERIFY(!scans->toggleViewAction()->isVisible());
    QVERIFY(otherDock->isVisible());
    QVERIFY(log->toggleViewAction()->isVisible());  // in no mode: every mode's
    QCOMPARE(QSettings().value("window/mode").toString(), QString("otherMode"));
    QVERIFY(modes->showMode("reviewMode"));
    QVERIFY(!modes->showMode("noSuchMode"));
    QVERIFY(scans->isVisible());
    QVERIFY(review->isHidden());
    QVERIFY(otherDock->isHidden());
    QCOMPARE(w_->findChild<QSplitter*>("viewSplitter")->parentWidget()->parentWidget(),
             static_cast<QWidget*>(modes));
    modes->removeTab(modes->indexOf(page));
    delete page;
    delete otherDock;
    review->show();
  }

  void cleanupTestCase() { w_.reset(); }
};

PERSONA_STUDIO_TEST_MAIN(TestStudio, "Persona Studio Test")
#include "test_studio.moc"
