#pragma once
// The scan database as a table (one row per scan of the session), for the scan browser.
// Logic library (Qt6::Core): text, sort values and StatusRole; the widget app colours the
// status column (ColouredScanTableModel, scan_table_colours.h).
#include <QAbstractTableModel>

namespace studio {

class ReviewSession;

class ScanTableModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  enum Column { Scan, Subject, Category, Class, Status, Residual, Preprocessing, ColumnCount };
  // Qt::UserRole: the value to sort by (numbers for the residual, text otherwise).
  static constexpr int SortRole = Qt::UserRole;
  // The row's ReviewStatus as an int.
  static constexpr int StatusRole = Qt::UserRole + 1;

  explicit ScanTableModel(ReviewSession* session, QObject* parent = nullptr);
  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role) const override;
  QVariant headerData(int section, Qt::Orientation o, int role) const override;

 protected:
  ReviewSession* session_;
};

}  // namespace studio
