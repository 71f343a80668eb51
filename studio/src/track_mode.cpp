#include "track_mode.h"

#include <QComboBox>
#include <QDockWidget>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <tuple>

#include "main_window.h"
#include "mode_tabs.h"
#include "persona/workspace/workspace.h"
#include "photo_view.h"
#include "review_session.h"
#include "show_watcher.h"
#include "track_correction_session.h"
#include "track_photo_points.h"

namespace studio {

namespace {
const QColor kKeyframeColour(230, 40, 220);
}  // namespace

TrackTimeline::TrackTimeline(TrackCorrectionSession* session, QWidget* parent)
    : QWidget(parent), session_(session) {
  setObjectName(QStringLiteral("trackTimeline"));
  setToolTip(
      tr("The face's frames: black where it is not tracked, magenta ticks at corrected "
         "keyframes; click or drag to go to a frame"));
  connect(session_, &TrackCorrectionSession::trackChanged, this, qOverload<>(&QWidget::update));
  connect(session_, &TrackCorrectionSession::frameChanged, this, qOverload<>(&QWidget::update));
  connect(session_, &TrackCorrectionSession::correctionsChanged, this,
          qOverload<>(&QWidget::update));
}

int TrackTimeline::xOf(int frame) const {
  const int n = std::max(1, session_->frameCount());
  return static_cast<int>((frame + 0.5) * width() / n);
}

int TrackTimeline::frameAt(int x) const {
  const int n = std::max(1, session_->frameCount());
  return std::clamp(x * n / std::max(1, width()), 0, n - 1);
}

void TrackTimeline::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(34, 36, 43));
  const persona::Track* t = session_->tracked();
  const int n = session_->frameCount();
  if (!t || n <= 0) return;
  const persona::FaceTrack* face = t->findFace(session_->face());
  for (int i = 0; i < n; ++i) {
    const persona::TrackFrame* fr = face ? face->find(i) : nullptr;
    const int x0 = i * width() / n, x1 = (i + 1) * width() / n;
    p.fillRect(QRect(x0, 6, std::max(1, x1 - x0), height() - 12),
               fr && fr->success ? QColor(90, 94, 104) : QColor(0, 0, 0));
  }
  p.setPen(QPen(kKeyframeColour, 2));
  for (int k : session_->keyframes()) p.drawLine(xOf(k), 0, xOf(k), height());
  p.setPen(QPen(Qt::white, 1));
  p.drawLine(xOf(session_->frame()), 0, xOf(session_->frame()), height());
}

void TrackTimeline::mousePressEvent(QMouseEvent* e) {
  session_->setFrame(frameAt(e->position().toPoint().x()));
}
void TrackTimeline::mouseMoveEvent(QMouseEvent* e) {
  if (e->buttons() & Qt::LeftButton) session_->setFrame(frameAt(e->position().toPoint().x()));
}

TrackMode::TrackMode(MainWindow* window)
    : QObject(window), window_(window), session_(new TrackCorrectionSession(this)) {
  setObjectName(QStringLiteral("trackMode"));
  points_ = new TrackPhotoPoints(session_, this);
  page_ = new QWidget;
  page_->setObjectName(QStringLiteral("trackPage"));
  auto* v = new QVBoxLayout(page_);
  photo_ = new PhotoView(points_);
  photo_->setObjectName(QStringLiteral("trackPhotoView"));
  v->addWidget(photo_, 1);
  timeline_ = new TrackTimeline(session_);
  v->addWidget(timeline_);
  auto* row = new QHBoxLayout;
  auto* prev = new QPushButton(tr("◀"));
  auto* next = new QPushButton(tr("▶"));
  prev->setToolTip(tr("Previous frame"));
  next->setToolTip(tr("Next frame"));
  frame_ = new QSpinBox;
  frame_->setObjectName(QStringLiteral("trackFrame"));
  frame_->setPrefix(tr("frame "));
  status_ = new QLabel;
  status_->setObjectName(QStringLiteral("trackStatus"));
  row->addWidget(prev);
  row->addWidget(frame_);
  row->addWidget(next);
  row->addWidget(status_, 1);
  v->addLayout(row);

  auto* side = new QWidget;
  auto* d = new QVBoxLayout(side);
  trackBox_ = new QComboBox;
  trackBox_->setObjectName(QStringLiteral("trackBox"));
  faceBox_ = new QComboBox;
  faceBox_->setObjectName(QStringLiteral("trackFaceBox"));
  d->addWidget(new QLabel(tr("Track")));
  d->addWidget(trackBox_);
  d->addWidget(new QLabel(tr("Face")));
  d->addWidget(faceBox_);
  auto* buttons = new QHBoxLayout;
  undo_ = new QPushButton(tr("Undo"));
  undo_->setObjectName(QStringLiteral("trackUndo"));
  redo_ = new QPushButton(tr("Redo"));
  redo_->setObjectName(QStringLiteral("trackRedo"));
  buttons->addWidget(undo_);
  buttons->addWidget(redo_);
  d->addLayout(buttons);
  remove_ = new QPushButton(tr("Back to the tracked point"));
  remove_->setObjectName(QStringLiteral("trackRemoveCorrection"));
  remove_->setToolTip(tr("The selected point's correction on this frame removed"));
  d->addWidget(remove_);
  auto* hint = new QLabel(tr("Drag a point to correct it on this frame; frames around it follow "
                             "(linearly to the next corrected frame, fading out over %1 frames "
                             "beyond the first and last). Build and Drive use the corrections.")
                              .arg(persona::TrackCorrections::kDefaultFalloff));
  hint->setWordWrap(true);
  d->addWidget(hint);
  history_ = new QListWidget;
  history_->setObjectName(QStringLiteral("trackHistory"));
  d->addWidget(history_, 1);
  dock_ = new QDockWidget(tr("Track corrections"), window);
  dock_->setObjectName(QStringLiteral("trackCorrectionsDock"));
  dock_->setWidget(side);
  window->addDockWidget(Qt::RightDockWidgetArea, dock_);
  window->modes()->addMode(page_, tr("Track"), QStringLiteral("trackMode"), {dock_});

  connect(prev, &QPushButton::clicked, this, [this] { session_->setFrame(session_->frame() - 1); });
  connect(next, &QPushButton::clicked, this, [this] { session_->setFrame(session_->frame() + 1); });
  connect(frame_, &QSpinBox::valueChanged, this, [this](int f) {
    if (!rebuilding_) session_->setFrame(f);
  });
  connect(undo_, &QPushButton::clicked, session_, &TrackCorrectionSession::undo);
  connect(redo_, &QPushButton::clicked, session_, &TrackCorrectionSession::redo);
  // Ctrl+Z / Ctrl+Shift+Z here undo and redo this track's corrections; ModeTabs keeps them
  // apart from the other modes' keys.
  QList<QAction*> keys;
  for (const auto& [sequence, name, slot] :
       {std::tuple{QKeySequence(QKeySequence::Undo), "trackUndoAction",
                   &TrackCorrectionSession::undo},
        std::tuple{QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), "trackRedoAction",
                   &TrackCorrectionSession::redo}}) {
    auto* a = new QAction(page_);
    a->setObjectName(QString::fromLatin1(name));
    a->setShortcut(sequence);
    a->setShortcutContext(Qt::WindowShortcut);
    connect(a, &QAction::triggered, session_, slot);
    page_->addAction(a);
    keys << a;
  }
  window->modes()->addModeActions(QStringLiteral("trackMode"), keys);
  connect(remove_, &QPushButton::clicked, this, [this] {
    if (points_->selectedPoint().valid())
      session_->removeCorrection(points_->selectedPoint().index);
  });
  connect(trackBox_, &QComboBox::currentTextChanged, this, [this](const QString& file) {
    if (!rebuilding_ && file != session_->trackFile()) session_->openTrack(file);
  });
  connect(faceBox_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (!rebuilding_ && i >= 0) session_->setFace(faceBox_->itemData(i).toInt());
  });
  connect(session_, &TrackCorrectionSession::trackChanged, this, &TrackMode::trackChanged);
  connect(session_, &TrackCorrectionSession::frameChanged, this, &TrackMode::update);
  connect(session_, &TrackCorrectionSession::correctionsChanged, this, &TrackMode::update);
  connect(points_, &PhotoPoints::selectedPointChanged, this, &TrackMode::update);
  connect(session_, &TrackCorrectionSession::message, window->session(), &ReviewSession::message);
  connect(window->session(), &ReviewSession::workspaceChanged, this, &TrackMode::workspaceChanged);
  // A track added since (a Pipeline Track job, File ▸ Add to workspace): listed when the mode
  // is shown, and opened when none was.
  page_->installEventFilter(new ShowWatcher(this, [this](bool visible) {
    if (visible) shown();
  }));
  workspaceChanged();
}

void TrackMode::shown() {
  if (!session_->hasWorkspace()) return;
  const QStringList files = session_->trackFiles();
  if (!session_->tracked() && !files.isEmpty())
    session_->openTrack(files.front());
  else
    trackChanged();
}

void TrackMode::workspaceChanged() {
  const persona::Workspace* ws = window_->session()->workspace();
  session_->setWorkspace(ws ? QString::fromStdString(ws->file().string()) : QString());
  // A track (and its video's decoder) is opened when the mode is shown, not at start-up.
  if (page_->isVisible())
    shown();
  else
    trackChanged();
}

void TrackMode::trackChanged() {
  rebuilding_ = true;
  trackBox_->clear();
  trackBox_->addItems(session_->trackFiles());
  trackBox_->setCurrentText(session_->trackFile());
  faceBox_->clear();
  if (const persona::Track* t = session_->tracked())
    for (const auto& f : t->faces) faceBox_->addItem(QString::fromStdString(f.label), f.id);
  faceBox_->setCurrentIndex(std::max(0, faceBox_->findData(session_->face())));
  frame_->setRange(0, std::max(0, session_->frameCount() - 1));
  rebuilding_ = false;
  update();
}

void TrackMode::update() {
  rebuilding_ = true;
  frame_->setValue(session_->frame());
  rebuilding_ = false;
  const int keys = static_cast<int>(session_->keyframes().size());
  status_->setText(!session_->tracked() ? tr("no track")
                   : session_->trackedPoints()
                       ? tr("%1 corrected keyframes of this face").arg(keys)
                       : tr("face not tracked on this frame · %1 corrected keyframes").arg(keys));
  undo_->setEnabled(session_->canUndo());
  redo_->setEnabled(session_->canRedo());
  const PointRef sel = points_->selectedPoint();
  remove_->setEnabled(sel.valid() && session_->isKeyframe(sel.index));
  history_->clear();
  for (const auto& r : session_->history()) {
    const auto& c = r.correction;
    QString text = r.removal ? tr("face %1 frame %2 point %3 back to the tracked point")
                                   .arg(c.face)
                                   .arg(c.frame)
                                   .arg(c.point)
                             : tr("face %1 frame %2 point %3 → (%4, %5)")
                                   .arg(c.face)
                                   .arg(c.frame)
                                   .arg(c.point)
                                   .arg(c.position.x(), 0, 'f', 1)
                                   .arg(c.position.y(), 0, 'f', 1);
    if (r.before)
      text += tr(", was (%1, %2)").arg(r.before->x(), 0, 'f', 1).arg(r.before->y(), 0, 'f', 1);
    text += QStringLiteral(" · %1 · %2")
                .arg(QString::fromStdString(c.author), QString::fromStdString(c.at));
    auto* item = new QListWidgetItem(text, history_);
    if (r.state != persona::EditState::Active) item->setForeground(Qt::gray);
  }
}

}  // namespace studio
