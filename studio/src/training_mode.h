#pragma once
// The Training mode (ModeTabs "trainingMode"): for a model of the workspace, per component the
// held-out accuracy against its acceptance level, the confusion matrix and the PCA's
// cumulative explained variance (Qt Charts; the figures are the training report's, read by the
// engine), and the database's samples in the component's first two principal components
// coloured by class, with the selected frame of a track of the workspace among them (thesis
// fig. 4.19). Projections come from the engine (persona::projectDataset, projectTrack).
#include <QWidget>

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

  // Shows a model (its report found by findReport(), the workspace's work folder for the
  // samples); false, with a message, when it cannot be read.
  bool showModel(const QString& modelFile);
  // Shows frame 'frame' (index into the face's frames) of a track in the scatter.
  bool showTrack(const QString& trackFile);
  void selectComponent(int k);
  void selectFrame(int position);

  const TrainingData& data() const { return data_; }
  QChart* accuracyChart() const;
  QChart* varianceChart() const;
  QChart* scatterChart() const;
  QTableWidget* confusionTable() const { return confusion_; }

 private:
  void refreshSources();
  void refreshComponent();
  void refreshFrame();

  ReviewSession* session_;
  TrainingData data_;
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
