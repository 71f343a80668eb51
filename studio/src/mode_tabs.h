#pragma once
// The studio's modes (Review, Training, Curation, Preview, ...) as tabs of the central area.
// Each mode has a page and the docks that belong to it: switching modes shows the new mode's
// docks (as the user left them) and hides the others', as 3D Slicer swaps a module's panels.
// Docks given to no mode stay visible in every mode (the log, the history). Each mode also
// declares its actions (addModeActions): only the shown mode's are active, so a key several
// modes use (Ctrl+Z: the review's undo of scan edits, the Persona mode's of curation edits)
// means the shown mode's. The current mode is remembered with QSettings.
#include <QList>
#include <QMap>
#include <QTabWidget>

class QAction;
class QDockWidget;

namespace studio {

class ModeTabs : public QTabWidget {
  Q_OBJECT
 public:
  explicit ModeTabs(QWidget* parent = nullptr);

  // Adds a mode; 'name' names it in showMode(), the settings and its action's object name
  // (NAMEAction, Ctrl+index+1). Returns its index.
  int addMode(QWidget* page, const QString& title, const QString& name,
              const QList<QDockWidget*>& docks = {});
  // Actions of the mode called 'name' (false if there is none): while another mode is shown
  // they are hidden, which takes them out of menus and toolbars and turns their shortcuts off
  // (their enabled state stays theirs: an undo action keeps following its stack).
  bool addModeActions(const QString& name, const QList<QAction*>& actions);
  QList<QAction*> modeActions(const QString& name) const;
  // Switches to the mode called 'name' (false if there is none).
  bool showMode(const QString& name);
  QString currentMode() const;
  // The mode remembered from the last session, if it still exists; call it after
  // QMainWindow::restoreState(), which knows nothing of modes.
  void restoreMode();

 private:
  void switched(int index);
  QWidget* page(const QString& name) const;

  QMap<QWidget*, QString> names_;
  QMap<QWidget*, QList<QDockWidget*>> docks_;
  QMap<QWidget*, QList<QAction*>> actions_;
  QMap<QDockWidget*, bool> wasVisible_;  // of the docks of modes not shown
  QWidget* shown_ = nullptr;
};

}  // namespace studio
