#pragma once
// The main window only creates the panels, the actions and the docks, and wires them to
// the review session. Layout and the last workspace are remembered with QSettings.
#include <QMainWindow>

class QUndoStack;

namespace studio {

class ReviewSession;
class ScanBrowser;
class SceneView;
class PhotoView;
class ReviewPanel;
class LogPanel;
class ProgressPanel;
class UndoHistory;
class ViewActions;
class WorkspaceHistory;
class HistoryPanel;
class ModeTabs;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  ReviewSession* session() const { return session_; }
  QUndoStack* undoStack() const;
  ScanBrowser* browser() const { return browser_; }
  SceneView* sceneView() const { return scene_; }
  PhotoView* photoView() const { return photo_; }
  ReviewPanel* reviewPanel() const { return review_; }
  LogPanel* logPanel() const { return log_; }
  HistoryPanel* historyPanel() const { return history_; }
  // The modes (tabs of the central area); a mode adds itself with ModeTabs::addMode().
  ModeTabs* modes() const { return modes_; }

  bool openWorkspace(const QString& file);
  bool createWorkspace(const QString& file, const QString& database, const QString& workFolder);

 public slots:
  void newWorkspaceDialog();
  void openWorkspaceDialog();
  void showShortcuts();

 protected:
  void closeEvent(QCloseEvent* e) override;
  void showEvent(QShowEvent* e) override;

 private:
  void createActions();
  void updateTitle();
  void fitToScreen();
  void defaultLayout();

  ReviewSession* session_;
  UndoHistory* undo_;
  ScanBrowser* browser_;
  SceneView* scene_;
  PhotoView* photo_;
  ReviewPanel* review_;
  LogPanel* log_;
  ProgressPanel* progress_;
  ViewActions* viewActions_ = nullptr;
  bool layoutPending_ = false;
  WorkspaceHistory* recent_ = nullptr;
  HistoryPanel* history_ = nullptr;
  ModeTabs* modes_ = nullptr;
};

}  // namespace studio
