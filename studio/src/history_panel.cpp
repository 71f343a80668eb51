#include "history_panel.h"

#include <QListWidget>
#include <QVBoxLayout>
#include <map>

#include "edit_text.h"
#include "review_session.h"

namespace studio {

HistoryPanel::HistoryPanel(ReviewSession* session, QWidget* parent)
    : QWidget(parent), session_(session), list_(new QListWidget(this)) {
  setObjectName(QStringLiteral("historyPanel"));
  list_->setObjectName(QStringLiteral("workspaceHistory"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  layout->addWidget(list_);
  connect(list_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
    const int row = session_->rowOf(item->data(Qt::UserRole).toString());
    if (row >= 0) session_->selectScan(row);
  });
  connect(session_, &ReviewSession::workspaceChanged, this, &HistoryPanel::refresh);
  connect(session_, &ReviewSession::rowStatusChanged, this, &HistoryPanel::refresh);
  connect(session_, &ReviewSession::pointsChanged, this, &HistoryPanel::refresh);
  refresh();
}

void HistoryPanel::refresh() {
  list_->clear();
  const auto* ws = session_->workspace();
  if (!ws) return;
  std::vector<persona::Edit> edits;
  try {
    edits = ws->edits();
  } catch (const std::exception& e) {
    emit session_->message(ReviewSession::Error,
                           tr("cannot read the workspace history: %1").arg(e.what()));
    return;
  }
  std::map<std::string, int> numbers;
  std::vector<QString> lines;
  for (const auto& e : edits)
    lines.push_back(QString::fromStdString(e.scan) + QStringLiteral(" · ") +
                    describeEdit(e, ++numbers[e.scan]));
  for (std::size_t k = edits.size(); k-- > 0;) {
    auto* item = new QListWidgetItem(lines[k], list_);
    item->setData(Qt::UserRole, QString::fromStdString(edits[k].scan));
    if (edits[k].state != persona::EditState::Active) item->setForeground(Qt::gray);
  }
}

}  // namespace studio
