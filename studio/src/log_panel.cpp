#include "log_panel.h"

#include <QTime>

#include "review_session.h"

namespace studio {

LogPanel::LogPanel(ReviewSession* session, QWidget* parent) : QPlainTextEdit(parent) {
  setObjectName(QStringLiteral("logPanel"));
  setReadOnly(true);
  setMaximumBlockCount(5000);
  connect(session, &ReviewSession::message, this, &LogPanel::append);
}

void LogPanel::append(int level, const QString& text) {
  static const char* names[] = {"info", "warning", "error"};
  if (level == ReviewSession::Error) ++errors_;
  appendPlainText(QStringLiteral("%1 %2: %3")
                      .arg(QTime::currentTime().toString(QStringLiteral("HH:mm:ss")),
                           QString::fromLatin1(names[std::clamp(level, 0, 2)]), text));
}

}  // namespace studio
