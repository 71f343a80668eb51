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

  bool openWorkspace(const QString& file);
  bool createWorkspace(const QString& file, const QString& database, const QString& workFolder);

 public slots:
  void newWorkspaceDialog();
  void openWorkspaceDialog();
  void showShortcuts();

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void createActions();
  void updateTitle();

  ReviewSession* session_;
  UndoHistory* undo_;
  ScanBrowser* browser_;
  SceneView* scene_;
  PhotoView* photo_;
  ReviewPanel* review_;
  LogPanel* log_;
  ProgressPanel* progress_;
};

}  // namespace studio
