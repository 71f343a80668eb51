#include "workspace_dialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>

namespace studio {

namespace {
QWidget* withBrowse(QLineEdit* edit, QWidget* parent, bool folder, bool save) {
  auto* w = new QWidget(parent);
  auto* l = new QHBoxLayout(w);
  l->setContentsMargins(0, 0, 0, 0);
  auto* b = new QPushButton(QObject::tr("Browse…"), w);
  l->addWidget(edit, 1);
  l->addWidget(b);
  QObject::connect(b, &QPushButton::clicked, w, [edit, w, folder, save] {
    QString p =
        folder ? QFileDialog::getExistingDirectory(w, QObject::tr("Choose a folder"), edit->text())
        : save ? QFileDialog::getSaveFileName(w, QObject::tr("New workspace"), edit->text(),
                                              QObject::tr("Persona workspaces (*.persona-ws)"))
               : QString();
    if (save && !p.isEmpty() && !p.endsWith(QLatin1String(".persona-ws")))
      p += QLatin1String(".persona-ws");
    if (!p.isEmpty()) edit->setText(p);
  });
  return w;
}
}  // namespace

WorkspaceDialog::WorkspaceDialog(QWidget* parent)
    : QDialog(parent),
      file_(new QLineEdit(this)),
      database_(new QLineEdit(this)),
      work_(new QLineEdit(this)) {
  setWindowTitle(tr("New workspace"));
  auto* form = new QFormLayout;
  form->addRow(tr("Workspace file:"), withBrowse(file_, this, false, true));
  form->addRow(tr("Scan database folder:"), withBrowse(database_, this, true, false));
  form->addRow(tr("Preprocessing work folder (optional):"), withBrowse(work_, this, true, false));
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(buttons);
  auto validate = [this, buttons] {
    buttons->button(QDialogButtonBox::Ok)
        ->setEnabled(!file_->text().isEmpty() && !database_->text().isEmpty());
  };
  connect(file_, &QLineEdit::textChanged, this, validate);
  connect(database_, &QLineEdit::textChanged, this, validate);
  validate();
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  resize(640, sizeHint().height());
}

QString WorkspaceDialog::workspaceFile() const { return file_->text(); }
QString WorkspaceDialog::databaseFolder() const { return database_->text(); }
QString WorkspaceDialog::workFolder() const { return work_->text(); }

}  // namespace studio
