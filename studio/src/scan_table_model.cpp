#include "scan_table_model.h"

#include "review_session.h"

namespace studio {

ScanTableModel::ScanTableModel(ReviewSession* session, QObject* parent)
    : QAbstractTableModel(parent), session_(session) {
  connect(session, &ReviewSession::rowsChanged, this, [this] {
    beginResetModel();
    endResetModel();
  });
  connect(session, &ReviewSession::rowStatusChanged, this,
          [this](int row) { emit dataChanged(index(row, Status), index(row, Status)); });
}

int ScanTableModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(session_->rows().size());
}
int ScanTableModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : ColumnCount;
}

QVariant ScanTableModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= rowCount()) return {};
  const ScanRow& r = session_->rows()[static_cast<std::size_t>(index.row())];
  const ReviewStatus status = session_->status(index.row());
  if (role == Qt::DisplayRole || role == SortRole) {
    switch (index.column()) {
      case Scan:
        return r.stem;
      case Subject:
        return r.subject;
      case Category:
        return r.category;
      case Class:
        return r.className;
      case Status:
        return toDisplay(status);
      case Residual:
        if (!r.residual) return role == SortRole ? QVariant(-1.0) : QVariant(QStringLiteral("–"));
        return role == SortRole ? QVariant(*r.residual)
                                : QVariant(QString::number(*r.residual, 'g', 3));
      case Preprocessing:
        // Preprocessing's verdict, worded apart from the reviewer's accepted / rejected.
        if (!r.prep) return QStringLiteral("not run");
        return *r.prep == persona::ScanStatus::Accepted ? QStringLiteral("passed")
                                                        : QStringLiteral("flagged");
      default:
        return {};
    }
  }
  if (role == StatusRole) return static_cast<int>(status);
  if (role == Qt::TextAlignmentRole && index.column() == Residual)
    return int(Qt::AlignRight | Qt::AlignVCenter);
  return {};
}

QVariant ScanTableModel::headerData(int section, Qt::Orientation o, int role) const {
  if (o == Qt::Horizontal && role == Qt::ToolTipRole) {
    if (section == Status)
      return tr("The reviewer's status: automatic, corrected, accepted, rejected");
    if (section == Residual)
      return tr(
          "Registration residual ε² of the 22 database landmarks, normalised to 0–1 "
          "(no unit; preprocessing flags the scan above its limit)");
    if (section == Preprocessing)
      return tr("Preprocessing's verdict: passed, flagged (a severe quality flag) or not run");
    return {};
  }
  if (o != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case Scan:
      return tr("Scan");
    case Subject:
      return tr("Subject");
    case Category:
      return tr("Category");
    case Class:
      return tr("Class");
    case Status:
      return tr("Status");
    case Residual:
      return tr("Residual (0–1)");
    case Preprocessing:
      return tr("Prep");
    default:
      return {};
  }
}

}  // namespace studio
