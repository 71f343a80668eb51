#pragma once
// The workspace-wide history: every edit of every scan, newest first, with its scan and its
// number within that scan (undo is per scan; this is where all of them are seen together).
// Activating an entry (double-click or Enter) opens its scan.
#include <QWidget>

class QListWidget;

namespace studio {

class ReviewSession;

class HistoryPanel : public QWidget {
  Q_OBJECT
 public:
  explicit HistoryPanel(ReviewSession* session, QWidget* parent = nullptr);
  QListWidget* list() const { return list_; }

 public slots:
  void refresh();

 private:
  ReviewSession* session_;
  QListWidget* list_;
};

}  // namespace studio
