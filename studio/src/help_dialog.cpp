#include "help_dialog.h"

#include <QAction>
#include <QDialogButtonBox>
#include <QHeaderView>
#include <QTableWidget>
#include <QVBoxLayout>

namespace studio {

HelpDialog::HelpDialog(const QList<QAction*>& actions, QWidget* parent)
    : QDialog(parent), table_(new QTableWidget(this)) {
  setObjectName(QStringLiteral("helpDialog"));
  setWindowTitle(tr("Keyboard shortcuts"));
  QList<QPair<QString, QString>> rows;
  for (QAction* a : actions) {
    if (a->shortcut().isEmpty()) continue;
    QString name = a->text();
    name.remove('&');
    QStringList keys;
    for (const auto& k : a->shortcuts()) keys << k.toString(QKeySequence::NativeText);
    rows.append({keys.join(QStringLiteral(", ")), name});
  }
  rows.append({tr("Arrows (photo focused)"),
               tr("Nudge the selected point to the next surface cell (Shift: 10 px)")});
  rows.append({tr("Left drag (3D)"), tr("Orbit")});
  rows.append({tr("Shift+left or middle drag (3D)"), tr("Pan")});
  rows.append({tr("Wheel or right drag (3D)"), tr("Zoom")});
  rows.append({tr("Click a point (3D)"), tr("Select it; hovering names it")});
  rows.append({tr("Ctrl+click (3D)"), tr("Move the selected point to the picked surface point")});
  rows.append({tr("Click a point (photo)"), tr("Select a landmark or contour point")});
  rows.append({tr("Drag a point (photo)"), tr("Move it; it snaps to the surface")});
  rows.append({tr("Drag the photo (left or middle)"), tr("Pan")});
  rows.append({tr("Shift+drag (photo)"), tr("Zoom to the dragged region")});
  rows.append({tr("Wheel (photo)"), tr("Zoom at the pointer")});
  rows.append({tr("Hover a yellow point (photo)"),
               tr("Name the database landmark and its distance to its iBUG counterpart")});
  table_->setColumnCount(2);
  table_->setRowCount(static_cast<int>(rows.size()));
  table_->setHorizontalHeaderLabels({tr("Keys"), tr("Does")});
  for (int i = 0; i < rows.size(); ++i) {
    table_->setItem(i, 0, new QTableWidgetItem(rows[i].first));
    table_->setItem(i, 1, new QTableWidgetItem(rows[i].second));
  }
  table_->verticalHeader()->hide();
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->resizeColumnToContents(0);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(table_);
  layout->addWidget(buttons);
  resize(560, 520);
}

}  // namespace studio
