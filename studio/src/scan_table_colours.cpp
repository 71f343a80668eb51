#include "scan_table_colours.h"

#include <QBrush>
#include <QColor>

#include "review_session.h"

namespace studio {

QVariant ColouredScanTableModel::data(const QModelIndex& index, int role) const {
  if (role != Qt::ForegroundRole || index.column() != Status)
    return ScanTableModel::data(index, role);
  if (!index.isValid() || index.row() >= rowCount()) return {};
  switch (session_->status(index.row())) {
    case ReviewStatus::Accepted:
      return QBrush(QColor(20, 130, 40));
    case ReviewStatus::Rejected:
      return QBrush(QColor(190, 30, 30));
    case ReviewStatus::Corrected:
      return QBrush(QColor(170, 90, 0));
    case ReviewStatus::Automatic:
      return {};
  }
  return {};
}

}  // namespace studio
