#include "mode_tabs.h"

#include <QAction>
#include <QDockWidget>
#include <QSettings>

namespace studio {

namespace {
const QString kSettingsKey = QStringLiteral("window/mode");
}

ModeTabs::ModeTabs(QWidget* parent) : QTabWidget(parent) {
  setObjectName(QStringLiteral("modeTabs"));
  setDocumentMode(true);
  connect(this, &QTabWidget::currentChanged, this, &ModeTabs::switched);
}

int ModeTabs::addMode(QWidget* page, const QString& title, const QString& name,
                      const QList<QDockWidget*>& docks) {
  names_[page] = name;
  docks_[page] = docks;
  const int index = addTab(page, title);
  // Ctrl+1, Ctrl+2, ... switch modes.
  auto* a = new QAction(title, this);
  a->setObjectName(name + QStringLiteral("Action"));
  a->setShortcut(QKeySequence(Qt::CTRL | static_cast<Qt::Key>(Qt::Key_1 + index)));
  a->setShortcutContext(Qt::WindowShortcut);
  connect(a, &QAction::triggered, this, [this, page] { setCurrentWidget(page); });
  addAction(a);
  if (index == 0) shown_ = page;
  // A mode added after the first: its docks wait hidden until it is shown.
  if (page != currentWidget())
    for (QDockWidget* d : docks) {
      wasVisible_[d] = true;
      d->toggleViewAction()->setVisible(false);
      d->hide();
    }
  return index;
}

QWidget* ModeTabs::page(const QString& name) const {
  for (int i = 0; i < count(); ++i)
    if (names_.value(widget(i)) == name) return widget(i);
  return nullptr;
}

bool ModeTabs::addModeActions(const QString& name, const QList<QAction*>& actions) {
  QWidget* p = page(name);
  if (!p) return false;
  actions_[p] << actions;
  for (QAction* a : actions) a->setVisible(p == shown_);
  return true;
}

QList<QAction*> ModeTabs::modeActions(const QString& name) const {
  return actions_.value(page(name));
}

bool ModeTabs::showMode(const QString& name) {
  QWidget* p = page(name);
  if (!p) return false;
  setCurrentWidget(p);
  return true;
}

QString ModeTabs::currentMode() const { return names_.value(currentWidget()); }

void ModeTabs::restoreMode() {
  showMode(QSettings().value(kSettingsKey).toString());
  // QMainWindow::restoreState() may have shown docks of modes that are not current.
  for (auto it = docks_.cbegin(); it != docks_.cend(); ++it)
    if (it.key() != shown_)
      for (QDockWidget* d : it.value()) {
        d->toggleViewAction()->setVisible(false);
        d->hide();
      }
}

void ModeTabs::switched(int index) {
  QWidget* page = widget(index);
  if (!page || page == shown_) return;
  if (shown_) {
    for (QDockWidget* d : docks_.value(shown_)) {
      wasVisible_[d] = d->isVisible();
      d->toggleViewAction()->setVisible(false);  // not offered in the View menu either
      d->hide();
    }
    // Off before the new mode's are on: two visible actions sharing a key would make Qt find
    // the shortcut ambiguous and run neither.
    for (QAction* a : actions_.value(shown_)) a->setVisible(false);
  }
  for (QAction* a : actions_.value(page)) a->setVisible(true);
  for (QDockWidget* d : docks_.value(page)) {
    d->toggleViewAction()->setVisible(true);
    d->setVisible(wasVisible_.value(d, true));
  }
  shown_ = page;
  QSettings().setValue(kSettingsKey, names_.value(page));
}

}  // namespace studio
