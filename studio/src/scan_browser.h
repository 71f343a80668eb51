#pragma once
// Scan browser panel: the database as a filterable, sortable table with keyboard
// navigation (next / previous / next unreviewed). Selecting a row opens the scan; filtering
// only changes which rows are shown (the open scan stays open, selected when shown).
#include <QWidget>
#include <functional>

class QLineEdit;
class QComboBox;
class QTableView;
class QLabel;
class QSortFilterProxyModel;

namespace studio {

class ReviewSession;
class ScanTableModel;
class ScanFilter;

class ScanBrowser : public QWidget {
  Q_OBJECT
 public:
  explicit ScanBrowser(ReviewSession* session, QWidget* parent = nullptr);
  QTableView* table() const { return table_; }
  QSortFilterProxyModel* proxy() const;
  QLineEdit* filterEdit() const { return filter_; }
  QComboBox* statusFilter() const { return status_; }

 public slots:
  void next();
  void previous();
  void nextUnreviewed();

 private:
  void step(int delta, bool unreviewedOnly);
  void syncSelection();
  void refilter(const std::function<void()>& change);
  void updateCount();

  ReviewSession* session_;
  ScanTableModel* model_;
  ScanFilter* filterModel_;
  QLineEdit* filter_;
  QComboBox* status_;
  QTableView* table_;
  QLabel* count_;
  bool syncing_ = false;
};

}  // namespace studio
