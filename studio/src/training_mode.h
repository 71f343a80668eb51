#pragma once
// The Training mode (ModeTabs "trainingMode"): for a model of the workspace, per component the
// held-out accuracy against its acceptance level, the confusion matrix and the PCA's
// cumulative explained variance (Qt Charts; the figures are the training report's, read by the
// engine), and the database's samples in the component's first two principal components
// coloured by class, with the selected frame of a track of the workspace among them (thesis
// fig. 4.19). Projections come from the engine (persona::projectDataset, projectTrack).
#include <QWidget>
#include <memory>

#include "training_data.h"

class QChart;
class QChartView;
class QComboBox;
class QLabel;
class QSlider;
class QTableWidget;
class QScatterSeries;

namespace studio {

class MainWindow;
class ReviewSession;

class TrainingMode : public QWidget {
  Q_OBJECT
 public:
  // Builds the page and adds it to the window's modes.
  explicit TrainingMode(MainWindow* window);

  // Loads a model in the background (its report found by findReport(), the workspace's work
  // folder for the samples: files the GUI thread does not wait for), "Loading …" meanwhile,
  // and shows it when read: modelShown(file, ok; not ok with a message when it cannot be
  // read). Only the latest request is shown: an earlier one that finishes later is dropped
  // (loadDropped). False for an empty name.
  bool showModel(const QString& modelFile);
  bool loading() const { return !loading_.model.isEmpty(); }
  // Shows frame 'frame' (index into the face's frames) of a track in the scatter.
  bool showTrack(const QString& trackFile);
  void selectComponent(int k);
  void selectFrame(int position);

  const TrainingData& data() const { return *data_; }
  QChart* accuracyChart() const;
  QChart* varianceChart() const;
  QChart* scatterChart() const;
  QTableWidget* confusionTable() const { return confusion_; }

 signals:
  void modelShown(const QString& modelFile, bool ok);
  void loadDropped(const QString& modelFile);

 private:
  void refreshSources();
  QString workFolder() const;  // the workspace's first work folder, "" when none
  void shown(const QString& modelFile, const QString& report);  // the charts of data_
  void refreshComponent();
  void refreshFrame();

  ReviewSession* session_;
  std::shared_ptr<TrainingData> data_ = std::make_shared<TrainingData>();
  struct Request {
    QString model, work;
  };
  Request loading_;     // the latest request, while it loads
  int generation_ = 0;  // of the latest request
  QString shownWork_;   // the work folder of the model shown
  QComboBox* models_;
  QComboBox* tracks_;
  QComboBox* components_;
  QSlider* frame_;
  QLabel* frameLabel_;
  QLabel* summary_;
  QChartView* accuracy_;
  QChartView* variance_;
  QChartView* scatter_;
  QTableWidget* confusion_;
  QScatterSeries* frameSeries_ = nullptr;
  std::vector<persona::ProjectedFrame> frames_;
  QString trackFile_;
};

}  // namespace studio
