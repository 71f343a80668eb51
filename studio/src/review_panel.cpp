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

#include "edit_text.h"
#include "review_session.h"

namespace studio {

ReviewPanel::ReviewPanel(ReviewSession* session, QWidget* parent)
    : QWidget(parent),
      session_(session),
      title_(new QLabel(this)),
      status_(new QLabel(this)),
      prep_(new QLabel(this)),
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
  status_->setObjectName(QStringLiteral("reviewStatus"));
  prep_->setObjectName(QStringLiteral("prepVerdict"));
  selection_->setObjectName(QStringLiteral("selectedPoint"));
  for (QLabel* l : {status_, prep_, selection_}) {
    l->setWordWrap(true);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  }
  title_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  QFont f = title_->font();
  f.setBold(true);
  title_->setFont(f);
  reason_->setEditable(true);
  reason_->setInsertPolicy(QComboBox::NoInsert);
  reason_->lineEdit()->setPlaceholderText(tr("reason for rejecting"));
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
  form->addRow(tr("Review:"), status_);
  form->addRow(tr("Preprocessing:"), prep_);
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
  connect(session_, &ReviewSession::scanChanged, this, &ReviewPanel::resetReason);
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

void ReviewPanel::resetReason() {
  // Each scan starts with its own reason (when it was rejected) or none.
  const auto review = session_->currentReview();
  reason_->setCurrentIndex(-1);
  reason_->setEditText(review.accepted && !*review.accepted ? QString::fromStdString(review.reason)
                                                            : QString());
}

namespace {
// The preprocessing verdict in its own words (never "accepted"/"rejected", which are the
// reviewer's) and its reasons: the scan's quality flags from the work folder.
QString prepVerdict(const persona::ScanView& s) {
  if (!s.result) return ReviewPanel::tr("not run (no result in the work folder)");
  const auto& r = *s.result;
  QString t =
      r.status == persona::ScanStatus::Accepted
          ? ReviewPanel::tr("<b>passed</b>")
          : ReviewPanel::tr(
                "<b style='color:#c0392b'>flagged</b> (left out of training unless you accept it)");
  t += ReviewPanel::tr(" · registration residual ε² %1 (0–1), RMS %2 mm")
           .arg(r.registrationResidual, 0, 'g', 3)
           .arg(r.registrationRms, 0, 'f', 2);
  for (const auto& f : r.flags)
    t += QStringLiteral("<br>%1 %2")
             .arg(f.severe ? QStringLiteral("✖") : QStringLiteral("•"),
                  QString::fromStdString(f.message).toHtmlEscaped());
  return t;
}
}  // namespace

void ReviewPanel::refresh() {
  const bool has = session_->scan() != nullptr;
  for (QWidget* w : std::initializer_list<QWidget*>{accept_, reject_, reset_, reason_, note_})
    w->setEnabled(has);
  history_->clear();
  if (!has) {
    title_->setText(tr("No scan open"));
    status_->clear();
    prep_->clear();
    refreshSelection();
    return;
  }
  const ScanRow& row = session_->rows()[static_cast<std::size_t>(session_->currentRow())];
  title_->setText(row.stem);
  const auto review = session_->currentReview();
  const ReviewStatus rs = session_->status(session_->currentRow());
  QString st = rs == ReviewStatus::Automatic   ? tr("no decision yet, automatic points")
               : rs == ReviewStatus::Corrected ? tr("no decision yet, corrected points")
                                               : toDisplay(rs);
  if (review.accepted && !*review.accepted) st += " — " + QString::fromStdString(review.reason);
  const auto* s = session_->scan();
  st += tr(" · %1 points, %2 holes").arg(s->valid.size()).arg(s->holes.size());
  st += s->landmarkSource == persona::LandmarkSource::Preprocessing
            ? tr(" · landmarks from preprocessing")
        : s->landmarkSource == persona::LandmarkSource::Tracker
            ? tr(" · landmarks from the tracker (.pts)")
            : tr(" · no automatic landmarks");
  status_->setText(st);
  prep_->setText(prepVerdict(*s));
  // Numbered per scan; a move shows what it replaced and by how much.
  int n = 0;
  for (const auto& e : session_->currentEdits()) {
    const QString line = describeEdit(e, ++n);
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
  const auto* s = session_->scan();
  const auto pos = session_->pointPosition(p);
  if (pos) t += tr(" at %1 mm").arg(formatMm(*pos));
  // How far it is from where preprocessing (or the tracker) put it, in the photo and in mm.
  const auto& autos = p.kind == PointKind::Landmark ? s->automaticLandmarks : s->automaticContour;
  if (pos && p.index < static_cast<int>(autos.size()) &&
      autos[static_cast<std::size_t>(p.index)].allFinite()) {
    const auto& a = autos[static_cast<std::size_t>(p.index)];
    const double mm = (*pos - a).norm();
    const double px = (s->pixelOf(*pos) - s->pixelOf(a)).norm();
    t += mm > 0 ? tr("<br>moved %1 px / %2 mm from the automatic position (the ring)")
                      .arg(px, 0, 'f', 1)
                      .arg(mm, 0, 'f', 1)
                : tr("<br>at its automatic position");
  }
  selection_->setText(t);
}

}  // namespace studio
