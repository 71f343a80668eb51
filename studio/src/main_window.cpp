#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QUndoStack>

#include "edit_command.h"
#include "help_dialog.h"
#include "log_panel.h"
#include "persona/core/version.h"
#include "photo_view.h"
#include "progress_panel.h"
#include "review_panel.h"
#include "review_session.h"
#include "scan_browser.h"
#include "scene_view.h"
#include "task_runner.h"
#include "workspace_dialog.h"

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
  auto* views = new QSplitter(Qt::Horizontal, this);
  views->setObjectName(QStringLiteral("viewSplitter"));
  views->addWidget(scene_);
  views->addWidget(photo_);
  views->setStretchFactor(0, 3);
  views->setStretchFactor(1, 2);
  setCentralWidget(views);
  dock(this, tr("Scans"), QStringLiteral("scansDock"), browser_, Qt::LeftDockWidgetArea);
  dock(this, tr("Review"), QStringLiteral("reviewDock"), review_, Qt::RightDockWidgetArea);
  dock(this, tr("Log"), QStringLiteral("logDock"), log_, Qt::BottomDockWidgetArea);
  statusBar()->addPermanentWidget(progress_);

  connect(session_, &ReviewSession::message, this, [this](int level, const QString& text) {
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
  createActions();
  updateTitle();

  resize(1600, 950);
  QSettings settings;
  restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
  restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
  views->restoreState(settings.value(QStringLiteral("window/views")).toByteArray());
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
  QAction* undo = undo_->stack()->createUndoAction(this, tr("&Undo"));
  undo->setObjectName(QStringLiteral("actionUndo"));
  undo->setShortcuts(QKeySequence::Undo);
  QAction* redo = undo_->stack()->createRedoAction(this, tr("&Redo"));
  redo->setObjectName(QStringLiteral("actionRedo"));
  redo->setShortcuts(
      {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
  edit->addAction(undo);
  edit->addAction(redo);
  addAction(undo);
  addAction(redo);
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
  view->addAction(scene_->resetViewAction());
  view->addAction(scene_->depthColourAction());
  addAction(scene_->resetViewAction());
  addAction(scene_->depthColourAction());
  view->addSeparator();
  for (auto* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  add(help, tr("&Keyboard shortcuts"), QStringLiteral("actionShortcuts"),
      {QKeySequence::HelpContents}, &MainWindow::showShortcuts);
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
  return true;
}

bool MainWindow::createWorkspace(const QString& file, const QString& database,
                                 const QString& workFolder) {
  if (!session_->createWorkspace(file, database, workFolder)) return false;
  QSettings().setValue(QStringLiteral("workspace/last"), file);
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
