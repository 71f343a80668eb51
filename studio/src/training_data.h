#pragma once
// What the Training view shows, without widgets (persona_studio_logic): a model, its training
// report (report.json of `persona train --report`, read by the engine's readTrainReport: the
// figures are training's own, never recomputed here), the database's samples in a component's
// first two principal components (persona::projectDataset on the work folder's results) and a
// track's frames in the same plane (persona::projectTrack).
#include <QString>
#include <memory>
#include <optional>
#include <vector>

#include "persona/learn/model.h"
#include "persona/learn/train_work.h"
#include "persona/learn/training.h"
#include "persona/persona/pipeline.h"

namespace studio {

// Where the studio's Pipeline writes a model's report: MODEL_STEM.report/ beside the model.
QString reportFolderFor(const QString& modelFile);
// The report.json of a model: MODEL_STEM.report/report.json, else report/report.json beside
// it (the layout of `persona demo`); "" when neither exists.
QString findReport(const QString& modelFile);

class TrainingData {
 public:
  // Reads the model and its report (FormatError etc. as the engine throws them); the work
  // folder, when not empty, gives the samples for the scatter (its results are read once).
  void load(const QString& modelFile, const QString& reportFile, const QString& workFolder);
  bool loaded() const { return model_ != nullptr; }

  const persona::Model& model() const { return *model_; }
  const persona::TrainReport& report() const { return report_; }
  QString modelFile() const { return modelFile_; }
  QString reportFile() const { return reportFile_; }
  // The report's evaluation of the model's component k (nullptr when the report lacks it).
  const persona::ComponentEvaluation* evaluation(std::size_t k) const;
  // The database's samples of component k (empty without a work folder).
  std::vector<persona::ProjectedSample> samples(std::size_t k) const;
  bool hasSamples() const { return !dataset_.scans.empty(); }
  // Every frame of a track's face in component k's plane (neutral: first second, as build
  // and drive take it by default).
  std::vector<persona::ProjectedFrame> trackFrames(std::size_t k, const QString& trackFile,
                                                   int face = -1) const;

 private:
  std::unique_ptr<persona::Model> model_;
  std::unique_ptr<persona::FrameClassifier> classifier_;
  persona::TrainReport report_;
  persona::Dataset dataset_;
  QString modelFile_, reportFile_;
};

}  // namespace studio
