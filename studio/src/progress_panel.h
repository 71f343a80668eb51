#pragma once
// Status-bar panel for the running long operation: title, progress bar and Cancel.
#include <QWidget>

class QLabel;
class QProgressBar;
class QPushButton;

namespace studio {

class TaskRunner;

class ProgressPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ProgressPanel(TaskRunner* runner, QWidget* parent = nullptr);

 private:
  QLabel* label_;
  QProgressBar* bar_;
  QPushButton* cancel_;
};

}  // namespace studio
