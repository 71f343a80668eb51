#pragma once
// Training and evaluating the per-component classifiers from preprocessing results
// (`persona train`). Subjects are split into test (held out, evaluation only), validation
// (early stopping) and training subjects: no subject is in two of them.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/augment.h"
#include "persona/learn/components.h"
#include "persona/learn/model.h"
#include "persona/prep/scan_result.h"

namespace persona {

struct TrainOptions {
  ClassifierKind kind = ClassifierKind::Mlp;
  std::uint64_t seed = 1;
  int restarts = 5;
  double pcaVariance = 0.95;         // smallest PCA dimension reaching this explained variance
  double testFraction = 0.2;         // of the subjects, held out for evaluation (0: none)
  double validationFraction = 0.15;  // of the remaining subjects, for early stopping
  int minClassSamples = 2;           // classes with fewer training samples are dropped
  // Action by default: "a scan whose class does not act on a component counts as neutral for
  // it", read at the level of action units (a brow raise does not act on the eyes).
  ClassMapping classMapping = ClassMapping::Action;  // which classes each component learns
  InterpretationThresholds thresholds;
  // Calibration of the unknown rule (docs/method.md §4, "Interpretation"): the model's l1 is
  // lowered from thresholds.l1 to the largest value at which at most this fraction of every
  // component's validation samples (training samples when there are none) is unknown.
  // 0: thresholds.l1 as given (the thesis's rule).
  double unknownTarget = 0.05;
  int maxEpochs = 600;
  // Augmented copies of the training subjects' scans (not of validation or held-out ones).
  AugmentOptions augment;
  // The mouth also takes the nose base as features (noseBasePoints(), Component::contextPoints;
  // docs/method.md departure 26).
  bool mouthNose = false;
  unsigned threads = 0;
  std::string database;  // recorded in the model's provenance
  void check() const;    // InvalidArgument naming the bad option
};

// A scan usable for training: accepted, of a class in the class table, with 68 points.
struct LabelledScan {
  ScanId id;
  std::string className;
  Points2 points;  // maskRegistered x, y (mask frame), 68 points
  Points3 mask;    // maskRegistered, every vertex (mask frame): depth samples come from it
};

struct Dataset {
  std::vector<LabelledScan> scans;  // usable scans, neutral replicas included (class "N")
  std::map<int, Points2> neutrals;  // per subject: mean of its neutral replicas
  // Per subject: mean z of its neutral replicas' registered mask vertices (empty when
  // the replicas' masks differ in vertex count).
  std::map<int, std::vector<double>> neutralDepth;
  std::vector<std::string> notes;  // one line per thing dropped, and why
  int subjectCount() const { return static_cast<int>(neutrals.size()); }
};

// Keeps accepted scans of known classes whose subject has a neutral scan; says in 'notes'
// what it dropped (rejected scans, unknown classes, subjects without a neutral, scans
// with too few mask vertices).
Dataset buildDataset(const std::vector<ScanResult>& results);

struct ComponentEvaluation {
  std::string component;
  std::vector<std::string> classes;  // as in the model (row/column order of 'confusion')
  int pcaDimensions = 0;
  int thesisPcaDimensions = 0;
  std::vector<double> cumulativeVariance;  // over all PCA axes
  int trainingSamples = 0, validationSamples = 0, testSamples = 0;
  double trainingAccuracy = 0.0, validationAccuracy = 0.0;
  std::vector<double> restartAccuracies;
  int chosenRestart = 0, epochs = 0;
  // On the held-out subjects (arg-max class):
  double accuracy = 0.0;
  double acceptedAccuracy = 0.0;  // counting the accepted confusions (26/27, 23/34) as right
  std::vector<std::vector<int>> confusion;  // [truth][predicted]
  // Interpretation with the model's thresholds, on the held-out subjects:
  double unknownRate = 0.0, compositeRate = 0.0;
  // The same with the requested thresholds, before calibration (TrainOptions::unknownTarget).
  double uncalibratedUnknownRate = 0.0, uncalibratedCompositeRate = 0.0;
  double seconds = 0.0;  // training time of this component
  // Whether there is a held-out figure at all: without held-out scans of its classes (no test
  // subjects, e.g. --test-fraction 0) accuracy and the rates above mean nothing.
  bool evaluated() const { return testSamples > 0; }
};

// The thesis's acceptance level of a component's held-out accuracy: 60 % for the mouth, 90 %
// for the others.
double acceptanceLevel(std::string_view component);

// Another training run's held-out figures, shown beside this one's (train --compare), e.g.
// the same database trained on generator truth, on tracker points, and augmented.
struct ComparedRun {
  std::string label;     // "truth", "tracker", "tracker + augmentation"
  std::string database;  // its work folder, as its report records it
  std::string settings;  // trainingSettings() of its report: augmentation, mouth features, ...
  std::map<std::string, double> accuracy, unknownRate;  // by component
};
// Reads a persona-train-report JSON (report.json); FormatError naming the file and field.
ComparedRun readComparedReport(const std::string& label, const std::string& reportJsonFile);

struct TrainReport {
  std::string label;                  // this run's name in comparisons ("" : "this run")
  std::vector<ComparedRun> compared;  // shown beside this run in the report
  std::vector<ComponentEvaluation> components;
  std::vector<std::string> notes;  // dropped data and skipped components
  std::vector<std::string> trainSubjects, validationSubjects, testSubjects;
  int scans = 0;
  double seconds = 0.0;
};

struct TrainResult {
  Model model;
  TrainReport report;
};

// Trains every component that has at least two classes with enough samples; the others
// are skipped with a note. DataError when nothing can be trained at all.
TrainResult train(const std::vector<ScanResult>& results, const TrainOptions& options,
                  const Progress& progress = {});
TrainResult train(const Dataset& data, const TrainOptions& options, const Progress& progress = {});

// ---- The steps of train(), in order, each usable on its own.

// Subjects into held-out test, validation (early stopping) and training subjects, by a
// shuffle seeded from options.seed; names sorted.
struct SubjectSplit {
  std::set<int> test, validation;
  std::vector<std::string> trainNames, validationNames, testNames;
};
SubjectSplit splitSubjects(const Dataset& data, const TrainOptions& options);

// The component's classes with at least options.minClassSamples training samples, in the
// component's class order; empty (with a note) when fewer than two remain: not trained.
std::vector<std::string> trainableClasses(const Component& component, const Dataset& data,
                                          const TrainOptions& options, const SubjectSplit& split,
                                          std::vector<std::string>& notes);

// Feature vectors and class indices of one component: training and validation subjects'
// scans (with options.augment.copies augmented copies of each training subject's scan), and
// held-out ones; scans of classes not learnt are left out (a note counts the
// held-out ones).
struct ComponentSamples {
  std::vector<Eigen::VectorXd> trainFeatures, testFeatures;
  std::vector<int> trainLabels, testLabels;
  std::vector<bool> isValidation;  // per training sample
};
ComponentSamples componentSamples(const Component& component,
                                  const std::vector<std::string>& classes, const Dataset& data,
                                  const TrainOptions& options, const SubjectSplit& split,
                                  std::vector<std::string>& notes);

// Standardise, PCA and the classifier of one component (componentIndex seeds it).
ComponentModel fitComponent(const Component& component, std::size_t componentIndex,
                            const std::vector<std::string>& classes,
                            const ComponentSamples& samples, const TrainOptions& options,
                            const Progress& progress = {});

// The model's scores of each held-out sample (samples.testFeatures), scored once for
// evaluateComponent() and rateInterpretation().
std::vector<std::vector<double>> heldOutScores(const ComponentModel& model,
                                               const ComponentSamples& samples);

// The model's figures and its held-out arg-max evaluation from those scores (all zero without
// held-out samples; evaluated() is then false). 'seconds' and the interpretation rates are
// left to the caller.
ComponentEvaluation evaluateComponent(const Component& component, const ComponentModel& model,
                                      const ComponentSamples& samples,
                                      const std::vector<std::vector<double>>& heldOutScores);

// The best score φ(c1) of each calibration sample (the validation subjects' samples; the
// training ones when there are none), the input of calibrateUnknownThreshold().
std::vector<double> calibrationScores(const ComponentModel& model, const ComponentSamples& samples);

// The held-out unknown and composite rates from heldOutScores() with the model's (calibrated)
// thresholds and with the requested ones (the uncalibrated rates); nothing without held-out
// samples.
void rateInterpretation(ComponentEvaluation& evaluation,
                        const std::vector<std::vector<double>>& heldOutScores,
                        const InterpretationThresholds& modelThresholds,
                        const InterpretationThresholds& requested);

// The report as JSON (keys: README.md, "persona train") and as a self-contained HTML page
// with inline SVG plots.
std::string reportJson(const TrainReport& report, const Model& model);
std::string reportHtml(const TrainReport& report, const Model& model);

}  // namespace persona
