#include "workspace_history.h"

#include <QAction>
#include <QFileInfo>
#include <QMenu>
#include <QSettings>

#include "review_session.h"

namespace studio {

namespace {
const QString kRecentKey = QStringLiteral("workspace/recent");
const QString kScansKey = QStringLiteral("workspace/lastScans");  // file → stem
QString openFile(const ReviewSession* s) {
  return s->workspace() ? QString::fromStdString(s->workspace()->file().string()) : QString();
}
}  // namespace

WorkspaceHistory::WorkspaceHistory(ReviewSession* session, QMenu* recent, QObject* parent)
    : QObject(parent), session_(session), recent_(recent) {
  recent_->setObjectName(QStringLiteral("recentMenu"));
  connect(session_, &ReviewSession::rowsChanged, this, &WorkspaceHistory::reopenLastScan);
  connect(session_, &ReviewSession::scanChanged, this, &WorkspaceHistory::storeScan);
  rebuildMenu();
}

QStringList WorkspaceHistory::recentFiles() const {
  return QSettings().value(kRecentKey).toStringList();
}

void WorkspaceHistory::remember(const QString& file) {
  const QString abs = QFileInfo(file).absoluteFilePath();
  QStringList list = recentFiles();
  list.removeAll(abs);
  list.prepend(abs);
  while (list.size() > kRecent) list.removeLast();
  QSettings().setValue(kRecentKey, list);
  pending_ = abs;
  rebuildMenu();
}

void WorkspaceHistory::rebuildMenu() {
  recent_->clear();
  const QStringList list = recentFiles();
  for (const QString& f : list) {
    QAction* a = recent_->addAction(QFileInfo(f).fileName());
    a->setData(f);
    a->setToolTip(f);
    connect(a, &QAction::triggered, this, [this, f] { emit openRequested(f); });
  }
  recent_->setEnabled(!list.isEmpty());
}

void WorkspaceHistory::reopenLastScan() {
  const QString file = QFileInfo(openFile(session_)).absoluteFilePath();
  if (pending_.isEmpty() || file != pending_ || session_->currentRow() >= 0) return;
  pending_.clear();
  const QString stem = QSettings().value(kScansKey).toMap().value(file).toString();
  if (const int row = session_->rowOf(stem); row >= 0) session_->selectScan(row);
}

void WorkspaceHistory::storeScan() {
  const QString file = openFile(session_);
  if (file.isEmpty() || !session_->scan()) return;
  QSettings settings;
  QVariantMap scans = settings.value(kScansKey).toMap();
  scans.insert(QFileInfo(file).absoluteFilePath(),
               QString::fromStdString(session_->scan()->files.id.stem()));
  settings.setValue(kScansKey, scans);
}

}  // namespace studio
