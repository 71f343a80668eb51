#pragma once
// Training as `persona train` runs it, for every front end (the CLI, the studio's Pipeline):
// a preprocessing work folder checked, read and trained on; the model and the report
// written; a written report read back; and the database's samples projected into a
// component's principal components (the studio's Training view, thesis fig. 4.19).
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/training.h"
#include "persona/prep/work_folder.h"

namespace persona {

struct WorkFolderTraining {
  TrainResult result;
  WorkState state = WorkState::Missing;  // of the work folder's summary.json
  std::vector<std::string> readErrors;   // results that could not be read (training went on)
  std::vector<std::string> warnings;     // lines for the user (a missing summary.json)
};

// Refuses (DataError naming summary.json) a work folder whose prep run did not finish or was
// cancelled, reads every result (progress 0–10 %) and trains (10–100 %); DataError when the
// folder holds no result. 'options.database' is set to the folder when empty.
WorkFolderTraining trainWorkFolder(const std::filesystem::path& work, TrainOptions options,
                                   const Progress& progress = {});

// The model file (atomic), and when 'reportDir' is not empty DIR/report.json and
// DIR/report.html (atomic; the folder is created).
void writeTrainOutputs(const TrainResult& result, const std::filesystem::path& modelFile,
                       const std::filesystem::path& reportDir);

// A report.json written by writeTrainOutputs (`persona train --report`) read back: the
// components' figures as training computed them (accuracy fields stay 0 and testSamples 0
// where the report has null), subjects, scans, notes; FormatError naming the file and field.
TrainReport readTrainReport(const std::filesystem::path& reportJsonFile);

// One database scan in the first two principal components of a model's component.
struct ProjectedSample {
  std::string scan;  // stem
  int subject = 0;
  std::string label;            // the scan's class as the component counts it (componentLabel)
  double pc1 = 0.0, pc2 = 0.0;  // pc2 is 0 when the component kept one axis
};

// The scans of 'data' (buildDataset) whose class the model's component 'component' (an index
// into model.components) learnt, each by its features against its subject's neutral,
// standardised and projected as the classifier sees them (ComponentModel::classifierInputs),
// first two coordinates. Scans of classes the component did not learn are left out.
std::vector<ProjectedSample> projectDataset(const Model& model, std::size_t component,
                                            const Dataset& data);

}  // namespace persona
