#include "log_panel.h"

#include <QScrollBar>
#include <QTextCharFormat>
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
  level = std::clamp(level, 0, 2);
  if (level == ReviewSession::Error) ++errors_;
  if (level == ReviewSession::Warning) ++warnings_;
  QTextCharFormat f;
  if (level == ReviewSession::Error) {
    f.setForeground(QColor(192, 57, 43));
    f.setFontWeight(QFont::Bold);
  } else if (level == ReviewSession::Warning) {
    f.setForeground(QColor(185, 119, 14));
  }
  QTextCursor c(document());
  c.movePosition(QTextCursor::End);
  if (!document()->isEmpty()) c.insertBlock();
  c.insertText(QStringLiteral("%1 %2: %3")
                   .arg(QTime::currentTime().toString(QStringLiteral("HH:mm:ss")),
                        QString::fromLatin1(names[level]), text),
               f);
  verticalScrollBar()->setValue(verticalScrollBar()->maximum());
  if (level != ReviewSession::Info) emit countsChanged(warnings_, errors_);
}

}  // namespace studio
