#pragma once
// Log panel: every message of the session, newest last, with its time and level.
#include <QPlainTextEdit>

namespace studio {

class ReviewSession;

class LogPanel : public QPlainTextEdit {
  Q_OBJECT
 public:
  explicit LogPanel(ReviewSession* session, QWidget* parent = nullptr);
  void append(int level, const QString& text);
  int errorCount() const { return errors_; }

 private:
  int errors_ = 0;
};

}  // namespace studio
