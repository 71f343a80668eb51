#pragma once
// "New workspace" dialog: the workspace file, the scan database folder and (optionally)
// the preprocessing work folder.
#include <QDialog>

class QLineEdit;

namespace studio {

class WorkspaceDialog : public QDialog {
  Q_OBJECT
 public:
  explicit WorkspaceDialog(QWidget* parent = nullptr);
  QString workspaceFile() const;
  QString databaseFolder() const;
  QString workFolder() const;

 private:
  QLineEdit* file_;
  QLineEdit* database_;
  QLineEdit* work_;
};

}  // namespace studio
