// Training from a work folder as `persona train` runs it, its outputs, the report read back,
// and the database projected into a component's principal components.
#include "persona/learn/train_work.h"

#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/learn/components.h"
#include "persona/learn/features.h"

namespace persona {

using nlohmann::json;

WorkFolderTraining trainWorkFolder(const std::filesystem::path& work, TrainOptions options,
                                   const Progress& progress) {
  if (options.database.empty()) options.database = work.string();
  options.check();
  WorkFolderTraining out;
  const WorkFolder folder(work);
  // A folder whose prep run did not finish mixes this run's scans with missing ones (or an
  // earlier run's): training on it would silently learn from part of the database.
  out.state = folder.state();
  if (out.state == WorkState::Running)
    throw DataError(
        "the work folder is incomplete: its prep run never finished (killed, or "
        "still running); run persona prep on it again",
        folder.summaryFile());
  if (out.state == WorkState::Cancelled)
    throw DataError(
        "the work folder is incomplete: its prep run was cancelled; run persona "
        "prep on it again",
        folder.summaryFile());
  if (out.state == WorkState::Missing)
    out.warnings.push_back(folder.summaryFile().string() +
                           " is missing: cannot tell whether the work folder is one complete "
                           "prep run");
  const auto results = folder.loadAll(&out.readErrors, progress.sub(0.0, 0.1));
  if (results.empty()) throw DataError("no preprocessing results in the work folder", work);
  out.result = train(results, options, progress.sub(0.1, 1.0));
  return out;
}

void writeTrainOutputs(const TrainResult& r, const std::filesystem::path& modelFile,
                       const std::filesystem::path& reportDir) {
  writeModel(modelFile, r.model);
  if (reportDir.empty()) return;
  ensureDirectory(reportDir);
  writeFileAtomic(reportDir / "report.json", reportJson(r.report, r.model));
  writeFileAtomic(reportDir / "report.html", reportHtml(r.report, r.model));
}

namespace {
std::vector<std::string> strings(const detail::JsonFields& rd, const json& j,
                                 const std::string& field) {
  if (!j.is_array()) rd.fail(field, "not a list");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < j.size(); ++i)
    out.push_back(rd.string(j[i], field + "[" + std::to_string(i) + "]"));
  return out;
}
std::vector<double> numbers(const detail::JsonFields& rd, const json& j, const std::string& field) {
  if (!j.is_array()) rd.fail(field, "not a list");
  std::vector<double> out;
  for (std::size_t i = 0; i < j.size(); ++i)
    out.push_back(rd.number(j[i], field + "[" + std::to_string(i) + "]"));
  return out;
}
}  // namespace

TrainReport readTrainReport(const std::filesystem::path& file) {
  const std::string name = file.string();
  const json j = detail::parseJson(readTextFile(file, kMaxModelFileBytes), name);
  const detail::JsonFields rd{name};
  if (!j.is_object() || j.value("format", "") != "persona-train-report")
    throw FormatError("not a training report (format is not 'persona-train-report')", file);
  rd.version(rd.at(j, "version", ""), 1, "persona-train-report");
  TrainReport r;
  r.scans = rd.integer(rd.at(j, "scans", ""), "scans", 0);
  r.trainSubjects = strings(rd, rd.at(j, "train_subjects", ""), "train_subjects");
  r.validationSubjects = strings(rd, rd.at(j, "validation_subjects", ""), "validation_subjects");
  r.testSubjects = strings(rd, rd.at(j, "test_subjects", ""), "test_subjects");
  r.notes = strings(rd, rd.at(j, "notes", ""), "notes");
  r.seconds = rd.number(rd.at(j, "seconds", ""), "seconds");
  if (j.contains("label") && j.at("label").is_string()) r.label = j.at("label").get<std::string>();
  const json& comps = rd.at(j, "components", "");
  if (!comps.is_array()) rd.fail("components", "not a list");
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const std::string at = "components[" + std::to_string(i) + "].";
    const json& c = comps[i];
    ComponentEvaluation e;
    e.component = rd.string(rd.at(c, "component", at), at + "component");
    e.classes = strings(rd, rd.at(c, "classes", at), at + "classes");
    e.pcaDimensions = rd.integer(rd.at(c, "pca_dimensions", at), at + "pca_dimensions", 0);
    e.thesisPcaDimensions =
        rd.integer(rd.at(c, "thesis_pca_dimensions", at), at + "thesis_pca_dimensions", 0);
    e.cumulativeVariance =
        numbers(rd, rd.at(c, "cumulative_variance", at), at + "cumulative_variance");
    e.trainingSamples = rd.integer(rd.at(c, "training_samples", at), at + "training_samples", 0);
    e.validationSamples =
        rd.integer(rd.at(c, "validation_samples", at), at + "validation_samples", 0);
    e.testSamples = rd.integer(rd.at(c, "test_samples", at), at + "test_samples", 0);
    e.trainingAccuracy = rd.number(rd.at(c, "training_accuracy", at), at + "training_accuracy");
    e.validationAccuracy =
        rd.number(rd.at(c, "validation_accuracy", at), at + "validation_accuracy");
    e.restartAccuracies =
        numbers(rd, rd.at(c, "restart_accuracies", at), at + "restart_accuracies");
    e.chosenRestart = rd.integer(rd.at(c, "chosen_restart", at), at + "chosen_restart");
    e.epochs = rd.integer(rd.at(c, "epochs", at), at + "epochs");
    auto optional = [&](const char* key, double& v) {
      const json& x = rd.at(c, key, at);
      if (!x.is_null()) v = rd.number(x, at + key);
    };
    optional("accuracy", e.accuracy);
    optional("accepted_accuracy", e.acceptedAccuracy);
    optional("unknown_rate", e.unknownRate);
    optional("composite_rate", e.compositeRate);
    optional("uncalibrated_unknown_rate", e.uncalibratedUnknownRate);
    optional("uncalibrated_composite_rate", e.uncalibratedCompositeRate);
    e.seconds = rd.number(rd.at(c, "seconds", at), at + "seconds");
    const json& conf = rd.at(c, "confusion", at);
    if (!conf.is_array()) rd.fail(at + "confusion", "not a list");
    for (std::size_t t = 0; t < conf.size(); ++t) {
      const std::string row = at + "confusion[" + std::to_string(t) + "]";
      if (!conf[t].is_array() || conf[t].size() != e.classes.size())
        rd.fail(row, "expected a row of " + std::to_string(e.classes.size()) + " counts");
      std::vector<int> counts;
      for (std::size_t p = 0; p < conf[t].size(); ++p)
        counts.push_back(rd.integer(conf[t][p], row + "[" + std::to_string(p) + "]", 0));
      e.confusion.push_back(std::move(counts));
    }
    if (e.confusion.size() != e.classes.size() && !e.confusion.empty())
      rd.fail(at + "confusion", "expected " + std::to_string(e.classes.size()) + " rows");
    r.components.push_back(std::move(e));
  }
  return r;
}

std::vector<ProjectedSample> projectDataset(const Model& model, std::size_t component,
                                            const Dataset& data) {
  const ComponentModel& cm = model.components.at(component);
  if (!findComponent(cm.component))
    throw DataError("the model's component '" + cm.component + "' is not in the table");
  const Component features = cm.featureTable();
  const ClassMapping mapping = model.provenance.classMapping.empty()
                                   ? ClassMapping::Region
                                   : classMappingFromString(model.provenance.classMapping);
  std::vector<ProjectedSample> out;
  for (const auto& s : data.scans) {
    std::string label = componentLabel(features, s.className, mapping);
    if (label.empty() || std::find(cm.classes.begin(), cm.classes.end(), label) == cm.classes.end())
      continue;
    const Eigen::VectorXd v =
        cm.classifierInputs(componentFeatures(features, s.points, data.neutrals.at(s.id.subject)));
    ProjectedSample p;
    p.scan = s.id.stem();
    p.subject = s.id.subject;
    p.label = std::move(label);
    p.pc1 = v.size() > 0 ? v(0) : 0.0;
    p.pc2 = v.size() > 1 ? v(1) : 0.0;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace persona
