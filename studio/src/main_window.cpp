#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QToolButton>
#include <QUndoGroup>

#include "curation_mode.h"
#include "edit_command.h"
#include "help_dialog.h"
#include "history_panel.h"
#include "log_panel.h"
#include "mode_tabs.h"
#include "persona/core/version.h"
#include "photo_view.h"
#include "pipeline_panel.h"
#include "preview_mode.h"
#include "progress_panel.h"
#include "review_panel.h"
#include "review_session.h"
#include "scan_browser.h"
#include "scene_view.h"
#include "task_runner.h"
#include "track_mode.h"
#include "training_mode.h"
#include "view_actions.h"
#include "workspace_dialog.h"
#include "workspace_history.h"

namespace studio {

namespace {
QDockWidget* dock(QMainWindow* w, const QString& title, const QString& name, QWidget* content,
                  Qt::DockWidgetArea area) {
  auto* d = new QDockWidget(title, w);
  d->setObjectName(name);
  d->setWidget(content);
  w->addDockWidget(area, d);
  return d;
}
}  // namespace

QUndoStack* MainWindow::undoStack() const { return undo_->stack(); }

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      session_(new ReviewSession(this)),
      undo_(new UndoHistory(session_, this)),
      browser_(new ScanBrowser(session_)),
      scene_(new SceneView(session_)),
      photo_(new PhotoView(session_)),
      review_(new ReviewPanel(session_)),
      log_(new LogPanel(session_)),
      progress_(new ProgressPanel(session_->tasks())) {
  setObjectName(QStringLiteral("mainWindow"));
  setWindowIcon(QIcon(QStringLiteral(":/icons/persona-studio.png")));
  // The photo, where landmarks are corrected, is the large pane.
  auto* views = new QSplitter(Qt::Horizontal, this);
  views->setObjectName(QStringLiteral("viewSplitter"));
  views->addWidget(photo_);
  views->addWidget(scene_);
  views->setStretchFactor(0, 3);
  views->setStretchFactor(1, 2);
  views->setHandleWidth(7);
  views->setStyleSheet(
      QStringLiteral("QSplitter::handle { background: #5a6070; margin: 0 2px; }"
                     "QSplitter::handle:hover { background: #2f6fc0; }"));
  modes_ = new ModeTabs(this);
  setCentralWidget(modes_);
  QDockWidget* scansDock =
      dock(this, tr("Scans"), QStringLiteral("scansDock"), browser_, Qt::LeftDockWidgetArea);
  // The review panel scrolls when its dock is short (under the scan list on a 720-px screen)
  // rather than clipping its wrapped lines.
  auto* reviewScroll = new QScrollArea;
  reviewScroll->setWidget(review_);
  reviewScroll->setWidgetResizable(true);
  reviewScroll->setFrameShape(QFrame::NoFrame);
  reviewScroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  QDockWidget* reviewDock =
      dock(this, tr("Review"), QStringLiteral("reviewDock"), reviewScroll, Qt::RightDockWidgetArea);
  modes_->addMode(views, tr("Review scans"), QStringLiteral("reviewMode"), {scansDock, reviewDock});
  new TrainingMode(this);
  new CurationMode(this);  // the "Persona" mode: curation
  // The workspace-wide history (undo is per scan), tabbed with the log.
  QDockWidget* historyDock = dock(this, tr("History"), QStringLiteral("historyDock"),
                                  history_ = new HistoryPanel(session_), Qt::BottomDockWidgetArea);
  QDockWidget* logDock =
      dock(this, tr("Log"), QStringLiteral("logDock"), log_, Qt::BottomDockWidgetArea);
  tabifyDockWidget(historyDock, logDock);
  statusBar()->addPermanentWidget(progress_);
  // The log collapses to a button in the status bar that counts warnings and errors.
  auto* logButton = new QToolButton(this);
  logButton->setObjectName(QStringLiteral("logButton"));
  logButton->setDefaultAction(logDock->toggleViewAction());
  logButton->setToolTip(tr("Show or hide the log"));
  logButton->setAutoRaise(true);
  statusBar()->addPermanentWidget(logButton);
  connect(log_, &LogPanel::countsChanged, this, [logDock, logButton](int warnings, int errors) {
    logDock->toggleViewAction()->setText(errors     ? tr("Log (%1 errors)").arg(errors)
                                         : warnings ? tr("Log (%1 warnings)").arg(warnings)
                                                    : tr("Log"));
    logButton->setStyleSheet(errors ? QStringLiteral("color: #c0392b; font-weight: bold;")
                                    : QString());
  });

  connect(session_, &ReviewSession::message, this, [this](int level, const QString& text) {
    // Errors and warnings look like what they are.
    statusBar()->setStyleSheet(level == ReviewSession::Error     ? QStringLiteral("color: #c0392b;")
                               : level == ReviewSession::Warning ? QStringLiteral("color: #b9770e;")
                                                                 : QString());
    statusBar()->showMessage(level == ReviewSession::Error ? tr("Error: %1").arg(text) : text,
                             level == ReviewSession::Info ? 5000 : 15000);
  });
  auto* tasks = session_->tasks();
  connect(tasks, &TaskRunner::failed, this, [this](const QString& title, const QString& msg) {
    emit session_->message(ReviewSession::Error, tr("%1 failed: %2").arg(title, msg));
  });
  connect(tasks, &TaskRunner::cancelled, this, [this](const QString& title) {
    emit session_->message(ReviewSession::Warning, tr("%1: cancelled").arg(title));
  });
  connect(session_, &ReviewSession::workspaceChanged, this, &MainWindow::updateTitle);
  connect(review_, &ReviewPanel::advanceRequested, browser_, &ScanBrowser::nextUnreviewed);
  viewActions_ = new ViewActions(session_, photo_, scene_, this);
  new PreviewMode(this);  // after Persona: Preview
  new TrackMode(this);    // landmark correction on a track's frames
  createActions();
  new PipelinePanel(this);
  updateTitle();

  QSettings settings;
  if (!restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray()))
    fitToScreen();
  // Without a remembered layout, the default one is made for the size the window is shown at.
  layoutPending_ = !restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
  views->restoreState(settings.value(QStringLiteral("window/views")).toByteArray());
  modes_->restoreMode();
}

void MainWindow::showEvent(QShowEvent* e) {
  QMainWindow::showEvent(e);
  if (layoutPending_) {
    layoutPending_ = false;
    defaultLayout();
    photo_->setFocus();  // letter keys act on the views, not on the scan filter
  }
}

void MainWindow::fitToScreen() {
  // 1600×950, or 94 % of a smaller screen's free area.
  const QRect free = screen() ? screen()->availableGeometry() : QRect(0, 0, 1600, 950);
  resize(std::min(1600, free.width() * 94 / 100), std::min(950, free.height() * 94 / 100));
}

void MainWindow::defaultLayout() {
  auto* scans = findChild<QDockWidget*>(QStringLiteral("scansDock"));
  auto* review = findChild<QDockWidget*>(QStringLiteral("reviewDock"));
  auto* log = findChild<QDockWidget*>(QStringLiteral("logDock"));
  // Narrow screens: the review panel under the scan list, leaving the width to the views.
  if (width() < 1500) splitDockWidget(scans, review, Qt::Vertical);
  resizeDocks({scans}, {std::clamp(width() * 38 / 100, 380, 560)}, Qt::Horizontal);
  // The photo three fifths of the views' width (the splitter scales these to its width).
  if (auto* views = findChild<QSplitter*>(QStringLiteral("viewSplitter")))
    views->setSizes({600, 400});
  // The log is a few lines high (it grows on demand; the status bar's Log button hides it).
  resizeDocks({log}, {std::max(60, height() / 10)}, Qt::Vertical);
}

MainWindow::~MainWindow() = default;

void MainWindow::createActions() {
  auto add = [this](QMenu* menu, const QString& text, const QString& name,
                    const QList<QKeySequence>& keys, auto slot) {
    QAction* a = menu->addAction(text);
    a->setObjectName(name);
    a->setShortcuts(keys);
    connect(a, &QAction::triggered, this, slot);
    addAction(a);
    return a;
  };
  QMenu* file = menuBar()->addMenu(tr("&File"));
  add(file, tr("&New workspace…"), QStringLiteral("actionNew"), {QKeySequence::New},
      &MainWindow::newWorkspaceDialog);
  add(file, tr("&Open workspace…"), QStringLiteral("actionOpen"), {QKeySequence::Open},
      &MainWindow::openWorkspaceDialog);
  recent_ = new WorkspaceHistory(session_, file->addMenu(tr("Open &recent")), this);
  connect(recent_, &WorkspaceHistory::openRequested, this, &MainWindow::openWorkspace);
  add(file, tr("&Reload scan database"), QStringLiteral("actionReload"), {QKeySequence(Qt::Key_F5)},
      [this] { session_->reloadDatabase(); });
  add(file, tr("&Close workspace"), QStringLiteral("actionClose"), {},
      [this] { session_->closeWorkspace(); });
  QMenu* sources = file->addMenu(tr("&Add to workspace"));
  auto addSource = [this, sources](const QString& text, persona::SourceKind kind, bool folder) {
    QAction* a = sources->addAction(text);
    connect(a, &QAction::triggered, this, [this, kind, folder, text] {
      const QString p = folder ? QFileDialog::getExistingDirectory(this, text)
                               : QFileDialog::getOpenFileName(this, text);
      session_->addSource(kind, p);
    });
  };
  addSource(tr("Preprocessing &work folder…"), persona::SourceKind::WorkFolder, true);
  addSource(tr("&Model…"), persona::SourceKind::Model, false);
  addSource(tr("&Track…"), persona::SourceKind::Track, false);
  addSource(tr("&Persona…"), persona::SourceKind::Persona, false);
  file->addSeparator();
  add(file, tr("&Quit"), QStringLiteral("actionQuit"), {QKeySequence::Quit}, &QWidget::close);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = undo_->group()->createUndoAction(this, tr("&Undo"));
  undo->setObjectName(QStringLiteral("actionUndo"));
  undo->setShortcuts(QKeySequence::Undo);
  QAction* redo = undo_->group()->createRedoAction(this, tr("&Redo"));
  redo->setObjectName(QStringLiteral("actionRedo"));
  redo->setShortcuts(
      {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
  edit->addAction(undo);
  edit->addAction(redo);
  addAction(undo);
  addAction(redo);
  // The scans' undo is the Review mode's: another mode's Ctrl+Z is its own (ModeTabs).
  modes_->addModeActions(QStringLiteral("reviewMode"), {undo, redo});
  edit->addSeparator();
  add(edit, tr("Reset scan to &automatic"), QStringLiteral("actionResetAutomatic"),
      {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_R)}, [this] { review_->resetScan(); });

  QMenu* review = menuBar()->addMenu(tr("&Review"));
  add(review, tr("&Accept scan"), QStringLiteral("actionAccept"),
      {QKeySequence(Qt::CTRL | Qt::Key_Return), QKeySequence(Qt::CTRL | Qt::Key_Enter)},
      [this] { review_->acceptScan(); });
  add(review, tr("&Reject scan (with the chosen reason)"), QStringLiteral("actionReject"),
      {QKeySequence(Qt::CTRL | Qt::Key_Backspace)}, [this] { review_->rejectScan(); });
  review->addSeparator();
  add(review, tr("&Next scan"), QStringLiteral("actionNext"),
      {QKeySequence(Qt::CTRL | Qt::Key_Down)}, [this] { browser_->next(); });
  add(review, tr("&Previous scan"), QStringLiteral("actionPrevious"),
      {QKeySequence(Qt::CTRL | Qt::Key_Up)}, [this] { browser_->previous(); });
  add(review, tr("Next &unreviewed scan"), QStringLiteral("actionNextUnreviewed"),
      {QKeySequence(Qt::CTRL | Qt::Key_U)}, [this] { browser_->nextUnreviewed(); });
  review->addSeparator();
  add(review, tr("Re-run preprocessing on this &scan"), QStringLiteral("actionRerunScan"),
      {QKeySequence(Qt::CTRL | Qt::Key_P)}, [this] { session_->rerunPreprocessing(true); });
  add(review, tr("Re-run preprocessing on &all scans"), QStringLiteral("actionRerunAll"),
      {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_P)},
      [this] { session_->rerunPreprocessing(false); });
  add(review, tr("&Filter scans"), QStringLiteral("actionFilter"), {QKeySequence::Find}, [this] {
    browser_->filterEdit()->setFocus();
    browser_->filterEdit()->selectAll();
  });

  QMenu* view = menuBar()->addMenu(tr("&View"));
  for (QAction* a : viewActions_->actions()) view->addAction(a);
  view->addSeparator();
  for (QAction* a :
       {scene_->resetViewAction(), scene_->depthColourAction(), scene_->axesAction()}) {
    view->addAction(a);
    addAction(a);
  }
  QMenu* standard = view->addMenu(tr("&Standard 3D views"));
  for (QAction* a : scene_->standardViewActions()) {
    standard->addAction(a);
    addAction(a);
  }
  view->addSeparator();
  for (auto* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  add(help, tr("&Keyboard shortcuts"), QStringLiteral("actionShortcuts"),
      {QKeySequence::HelpContents, QKeySequence(Qt::Key_Question)}, &MainWindow::showShortcuts);
  add(help, tr("&About Persona Studio"), QStringLiteral("actionAbout"), {}, [this] {
    QMessageBox::about(this, tr("About Persona Studio"),
                       tr("Persona Studio %1\nReview and correct preprocessed face scans.")
                           .arg(QStringLiteral(PERSONA_VERSION_STRING)));
  });
}

void MainWindow::updateTitle() {
  const auto* ws = session_->workspace();
  setWindowTitle(
      ws ? tr("%1 — Persona Studio").arg(QString::fromStdString(ws->file().filename().string()))
         : tr("Persona Studio"));
}

bool MainWindow::openWorkspace(const QString& file) {
  if (!session_->openWorkspace(file)) return false;
  QSettings().setValue(QStringLiteral("workspace/last"), file);
  recent_->remember(file);
  return true;
}

bool MainWindow::createWorkspace(const QString& file, const QString& database,
                                 const QString& workFolder) {
  if (!session_->createWorkspace(file, database, workFolder)) return false;
  QSettings().setValue(QStringLiteral("workspace/last"), file);
  recent_->remember(file);
  return true;
}

void MainWindow::newWorkspaceDialog() {
  WorkspaceDialog d(this);
  if (d.exec() == QDialog::Accepted)
    createWorkspace(d.workspaceFile(), d.databaseFolder(), d.workFolder());
}

void MainWindow::openWorkspaceDialog() {
  const QString f = QFileDialog::getOpenFileName(
      this, tr("Open workspace"), QSettings().value(QStringLiteral("workspace/last")).toString(),
      tr("Persona workspaces (*.persona-ws);;All files (*)"));
  if (!f.isEmpty()) openWorkspace(f);
}

void MainWindow::showShortcuts() {
  HelpDialog d(actions(), this);
  d.exec();
}

void MainWindow::closeEvent(QCloseEvent* e) {
  QSettings settings;
  settings.setValue(QStringLiteral("window/geometry"), saveGeometry());
  settings.setValue(QStringLiteral("window/state"), saveState());
  if (auto* views = findChild<QSplitter*>(QStringLiteral("viewSplitter")))
    settings.setValue(QStringLiteral("window/views"), views->saveState());
  session_->tasks()->cancel();
  session_->tasks()->wait();
  e->accept();
}

}  // namespace studio
