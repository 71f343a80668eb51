#pragma once
// The Pipeline dock and menu: the workspace's models, tracks, Personas and keyframes with
// their state, the pipeline's jobs (each with its log; Cancel stops the running one) and the
// steps as actions (Pipeline ▸ Train model…, Estimate neutral…, Build Persona…, Drive
// Persona…, Track a video… with a click on the face to follow), each a small dialog over the
// workspace's sources that starts a Pipeline job.
#include <QWidget>

#include "pipeline.h"

class QDockWidget;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QTreeWidget;

namespace studio {

class MainWindow;

class PipelinePanel : public QWidget {
  Q_OBJECT
 public:
  // Creates the panel, its dock (right, tabbed with the Review dock) and the Pipeline menu.
  explicit PipelinePanel(MainWindow* window);

  Pipeline* pipeline() const { return pipeline_; }
  QDockWidget* dock() const { return dock_; }
  QTreeWidget* sourcesView() const { return sources_; }
  QListWidget* jobsView() const { return jobs_; }
  QPlainTextEdit* jobLog() const { return log_; }

 public slots:
  void trainDialog();
  void trackDialog();
  void neutralDialog();
  void buildDialog();
  void driveDialog();
  void refreshSources();

 private:
  void refreshJobs();
  void showJob(int id);
  QStringList files(persona::SourceKind kind) const;

  MainWindow* window_;
  Pipeline* pipeline_;
  QDockWidget* dock_ = nullptr;
  QTreeWidget* sources_;
  QListWidget* jobs_;
  QPlainTextEdit* log_;
  QProgressBar* progress_;
  QPushButton* cancel_;
  int shownJob_ = 0;
};

}  // namespace studio
