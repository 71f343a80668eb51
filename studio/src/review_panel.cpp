#include "review_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>

#include "review_session.h"

namespace studio {

ReviewPanel::ReviewPanel(ReviewSession* session, QWidget* parent)
    : QWidget(parent),
      session_(session),
      title_(new QLabel(this)),
      status_(new QLabel(this)),
      selection_(new QLabel(this)),
      accept_(new QPushButton(tr("Accept"), this)),
      reject_(new QPushButton(tr("Reject"), this)),
      reset_(new QPushButton(tr("Reset to automatic"), this)),
      reason_(new QComboBox(this)),
      note_(new QLineEdit(this)),
      history_(new QListWidget(this)),
      advance_(new QCheckBox(tr("Then go to the next unreviewed scan"), this)) {
  advance_->setObjectName(QStringLiteral("advanceAfterDecision"));
  advance_->setChecked(QSettings().value(QStringLiteral("review/advance"), false).toBool());
  connect(advance_, &QCheckBox::toggled, this,
          [](bool on) { QSettings().setValue(QStringLiteral("review/advance"), on); });
  setObjectName(QStringLiteral("reviewPanel"));
  accept_->setObjectName(QStringLiteral("acceptButton"));
  reject_->setObjectName(QStringLiteral("rejectButton"));
  reset_->setObjectName(QStringLiteral("resetButton"));
  reason_->setObjectName(QStringLiteral("rejectReason"));
  history_->setObjectName(QStringLiteral("editHistory"));
  title_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  QFont f = title_->font();
  f.setBold(true);
  title_->setFont(f);
  reason_->setEditable(true);
  reason_->addItems({tr("landmarks unusable"), tr("occlusion (hair, hand, glasses)"),
                     tr("motion blur"), tr("large holes"), tr("wrong expression"),
                     tr("bad registration")});
  note_->setPlaceholderText(tr("Add a note and press Enter"));
  accept_->setToolTip(tr("Accept the scan for training (Ctrl+Return)"));
  reject_->setToolTip(tr("Reject the scan with the reason on the left (Ctrl+Backspace)"));

  auto* decide = new QHBoxLayout;
  decide->addWidget(accept_);
  decide->addWidget(reason_, 1);
  decide->addWidget(reject_);
  auto* form = new QFormLayout;
  form->addRow(tr("Status:"), status_);
  form->addRow(tr("Selected:"), selection_);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(title_);
  layout->addLayout(form);
  layout->addLayout(decide);
  layout->addWidget(advance_);
  layout->addWidget(reset_);
  layout->addWidget(note_);
  layout->addWidget(new QLabel(tr("Edits of this scan (newest last):"), this));
  layout->addWidget(history_, 1);

  connect(accept_, &QPushButton::clicked, this, &ReviewPanel::acceptScan);
  connect(reject_, &QPushButton::clicked, this, &ReviewPanel::rejectScan);
  connect(reset_, &QPushButton::clicked, this, &ReviewPanel::resetScan);
  connect(note_, &QLineEdit::returnPressed, this, [this] {
    if (session_->addNote(note_->text())) note_->clear();
  });
  connect(session_, &ReviewSession::scanChanged, this, &ReviewPanel::refresh);
  connect(session_, &ReviewSession::pointsChanged, this, &ReviewPanel::refresh);
  connect(session_, &ReviewSession::rowStatusChanged, this, &ReviewPanel::refresh);
  connect(session_, &ReviewSession::selectedPointChanged, this, &ReviewPanel::refreshSelection);
  refresh();
}

void ReviewPanel::acceptScan() {
  if (session_->accept() && advance_->isChecked()) emit advanceRequested();
}
void ReviewPanel::rejectScan() {
  if (session_->reject(reason_->currentText()) && advance_->isChecked()) emit advanceRequested();
}
void ReviewPanel::resetScan() { session_->resetToAutomatic(); }

void ReviewPanel::refresh() {
  const bool has = session_->scan() != nullptr;
  for (QWidget* w : std::initializer_list<QWidget*>{accept_, reject_, reset_, reason_, note_})
    w->setEnabled(has);
  history_->clear();
  if (!has) {
    title_->setText(tr("No scan open"));
    status_->clear();
    refreshSelection();
    return;
  }
  const ScanRow& row = session_->rows()[static_cast<std::size_t>(session_->currentRow())];
  title_->setText(row.stem);
  const auto review = session_->currentReview();
  QString st = toDisplay(session_->status(session_->currentRow()));
  if (review.accepted && !*review.accepted) st += " — " + QString::fromStdString(review.reason);
  const auto* s = session_->scan();
  st += tr(" · %1 points, %2 holes").arg(s->valid.size()).arg(s->holes.size());
  st += s->landmarkSource == persona::LandmarkSource::Preprocessing
            ? tr(" · landmarks from preprocessing")
        : s->landmarkSource == persona::LandmarkSource::Tracker
            ? tr(" · landmarks from the tracker (.pts)")
            : tr(" · no automatic landmarks");
  status_->setText(st);
  status_->setWordWrap(true);
  for (const auto& e : session_->currentEdits()) {
    QString line = QStringLiteral("#%1 %2 %3")
                       .arg(e.id)
                       .arg(QString::fromStdString(e.at.substr(0, 19)),
                            QString::fromStdString(std::string(persona::toString(e.kind))));
    if (e.point >= 0) line += QStringLiteral(" %1").arg(e.point);
    if (e.kind == persona::EditKind::Decision)
      line += e.accepted ? tr(" accept") : tr(" reject: ") + QString::fromStdString(e.text);
    if (e.kind == persona::EditKind::Note) line += ": " + QString::fromStdString(e.text);
    line += QStringLiteral(" · %1").arg(QString::fromStdString(e.author));
    if (e.state != persona::EditState::Active)
      line += QStringLiteral(" (%1)").arg(
          QString::fromStdString(std::string(persona::toString(e.state))));
    auto* item = new QListWidgetItem(line, history_);
    if (e.state != persona::EditState::Active) item->setForeground(Qt::gray);
  }
  history_->scrollToBottom();
  refreshSelection();
}

void ReviewPanel::refreshSelection() {
  const PointRef p = session_->selectedPoint();
  if (!p.valid()) {
    selection_->setText(tr("none (click a point in the photo)"));
    return;
  }
  QString t = p.kind == PointKind::Landmark
                  ? tr("landmark %1 (%2)")
                        .arg(p.index)
                        .arg(QString::fromStdString(persona::ibug::pointName(p.index)))
                  : tr("contour point %1").arg(p.index);
  if (auto pos = session_->pointPosition(p))
    t += QStringLiteral(" at %1, %2, %3 mm")
             .arg(pos->x(), 0, 'f', 1)
             .arg(pos->y(), 0, 'f', 1)
             .arg(pos->z(), 0, 'f', 1);
  selection_->setText(t);
}

}  // namespace studio
