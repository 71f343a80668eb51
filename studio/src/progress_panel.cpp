#include "progress_panel.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>

#include "task_runner.h"

namespace studio {

ProgressPanel::ProgressPanel(TaskRunner* runner, QWidget* parent)
    : QWidget(parent),
      label_(new QLabel(this)),
      bar_(new QProgressBar(this)),
      cancel_(new QPushButton(tr("Cancel"), this)) {
  setObjectName(QStringLiteral("progressPanel"));
  cancel_->setObjectName(QStringLiteral("cancelButton"));
  bar_->setRange(0, 1000);
  bar_->setMaximumWidth(220);
  auto* l = new QHBoxLayout(this);
  l->setContentsMargins(0, 0, 0, 0);
  l->addWidget(label_);
  l->addWidget(bar_);
  l->addWidget(cancel_);
  hide();
  connect(cancel_, &QPushButton::clicked, runner, &TaskRunner::cancel);
  connect(runner, &TaskRunner::started, this, [this](const QString& title) {
    label_->setText(title);
    bar_->setValue(0);
    show();
  });
  connect(runner, &TaskRunner::progress, this, [this](double f, const QString& m) {
    bar_->setValue(static_cast<int>(f * 1000));
    if (!m.isEmpty()) bar_->setToolTip(m);
  });
  for (auto sig : {&TaskRunner::finished, &TaskRunner::cancelled})
    connect(runner, sig, this, [this] { hide(); });
  connect(runner, &TaskRunner::failed, this, [this] { hide(); });
}

}  // namespace studio
