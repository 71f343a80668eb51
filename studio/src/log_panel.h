#pragma once
// Log panel: every message of the session, newest last, with its time and level; warnings
// are drawn orange and errors red and bold.
#include <QPlainTextEdit>

namespace studio {

class ReviewSession;

class LogPanel : public QPlainTextEdit {
  Q_OBJECT
 public:
  explicit LogPanel(ReviewSession* session, QWidget* parent = nullptr);
  void append(int level, const QString& text);
  int errorCount() const { return errors_; }
  int warningCount() const { return warnings_; }

 signals:
  void countsChanged(int warnings, int errors);

 private:
  int errors_ = 0;
  int warnings_ = 0;
};

}  // namespace studio
