#include "training_data.h"

#include <QDir>
#include <QFileInfo>
#include <QStringList>

#include "persona/core/error.h"
#include "persona/prep/work_folder.h"
#include "persona/track/track.h"

namespace studio {

QString reportFolderFor(const QString& modelFile) {
  const QFileInfo f(modelFile);
  return f.dir().filePath(f.completeBaseName() + QStringLiteral(".report"));
}

QString findReport(const QString& modelFile) {
  for (const QString& dir :
       QStringList{reportFolderFor(modelFile),
                   QFileInfo(modelFile).dir().filePath(QStringLiteral("report"))}) {
    const QString f = dir + QStringLiteral("/report.json");
    if (QFileInfo(f).isFile()) return f;
  }
  return {};
}

void TrainingData::load(const QString& modelFile, const QString& reportFile,
                        const QString& workFolder) {
  auto model = std::make_unique<persona::Model>(persona::readModel(modelFile.toStdString()));
  auto classifier = std::make_unique<persona::FrameClassifier>(*model, modelFile.toStdString());
  persona::TrainReport report;
  if (!reportFile.isEmpty()) report = persona::readTrainReport(reportFile.toStdString());
  persona::Dataset dataset;
  if (!workFolder.isEmpty()) {
    const persona::WorkFolder folder(workFolder.toStdString());
    std::vector<std::string> errors;
    dataset = persona::buildDataset(folder.loadAll(&errors));
  }
  model_ = std::move(model);
  classifier_ = std::move(classifier);
  report_ = std::move(report);
  dataset_ = std::move(dataset);
  modelFile_ = modelFile;
  reportFile_ = reportFile;
}

const persona::ComponentEvaluation* TrainingData::evaluation(std::size_t k) const {
  if (!model_ || k >= model_->components.size()) return nullptr;
  for (const auto& e : report_.components)
    if (e.component == model_->components[k].component) return &e;
  return nullptr;
}

std::vector<persona::ProjectedSample> TrainingData::samples(std::size_t k) const {
  if (!model_ || dataset_.scans.empty()) return {};
  return persona::projectDataset(*model_, k, dataset_);
}

std::vector<persona::ProjectedFrame> TrainingData::trackFrames(std::size_t k,
                                                               const QString& trackFile,
                                                               int face) const {
  if (!classifier_) return {};
  const std::string file = trackFile.toStdString();
  return persona::projectTrack(*classifier_, k, persona::readTrack(file), file, face,
                               persona::NeutralChoice{});
}

}  // namespace studio
