#pragma once
// What the studio remembers between runs about workspaces (QSettings): the recent ones, for
// File > Open recent, and the scan last open in each, reopened when its scan list arrives.
#include <QObject>
#include <QString>

class QMenu;

namespace studio {

class ReviewSession;

class WorkspaceHistory : public QObject {
  Q_OBJECT
 public:
  static constexpr int kRecent = 8;
  // Fills 'recent' (File > Open recent); choosing an entry emits openRequested.
  WorkspaceHistory(ReviewSession* session, QMenu* recent, QObject* parent = nullptr);
  // A workspace was opened or created: first in the recent list, its last scan reopened.
  void remember(const QString& file);
  QStringList recentFiles() const;

 signals:
  void openRequested(const QString& file);

 private:
  void rebuildMenu();
  void reopenLastScan();
  void storeScan();

  ReviewSession* session_;
  QMenu* recent_;
  QString pending_;  // the workspace whose last scan waits for its scan list
};

}  // namespace studio
