#pragma once
// Lists every keyboard shortcut of the given actions, plus the mouse bindings of the views.
#include <QDialog>
#include <QList>

class QAction;
class QTableWidget;

namespace studio {

class HelpDialog : public QDialog {
  Q_OBJECT
 public:
  HelpDialog(const QList<QAction*>& actions, QWidget* parent = nullptr);
  QTableWidget* table() const { return table_; }

 private:
  QTableWidget* table_;
};

}  // namespace studio
