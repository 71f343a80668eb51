#pragma once
// The scan table with the review status coloured (QtGui), for the scan browser.
#include "scan_table_model.h"

namespace studio {

class ColouredScanTableModel : public ScanTableModel {
  Q_OBJECT
 public:
  using ScanTableModel::ScanTableModel;
  QVariant data(const QModelIndex& index, int role) const override;
};

}  // namespace studio
