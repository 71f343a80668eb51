#pragma once
// Per-component classifiers (docs/method.md, "Classifiers"; thesis §4.1.6) and the
// interpretation of their outputs (thesis §4.2, fig. 4.20).
//
// Two kinds, both from OpenCV's ml module (kept private to engine/src):
//   mlp – the thesis's network: one hidden layer of tanh units (OpenCV's symmetric sigmoid
//         1.7159·tanh(2x/3)), one output per class with targets +1 / -1, RPROP, early
//         stopping on a validation set, several seeded restarts keeping the best;
//   svm – one-vs-rest RBF support vector machines (the thesis's future work), C and γ
//         chosen on the validation set; the score of a class is tanh of its decision value.
// Scores φ are about [-1, 1] for both kinds, so the same thresholds l1, l2 apply.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/progress.h"

namespace persona {

enum class ClassifierKind { Mlp, Svm };
std::string_view toString(ClassifierKind k);  // "mlp", "svm"
// InvalidArgument naming the value for anything else.
ClassifierKind classifierKindFromString(std::string_view s);

struct InterpretationThresholds {
  double l1 = 0.1;  // below this best score the frame is unknown
  double l2 = 0.6;  // runner-up above l2 · best score makes the class composite
  // Emotion agreement across a face's components (interpretFace(); docs/method.md departure
  // 28): the score an emotion gains in a component when kEmotionVotes other components read
  // it. 0: each component is interpreted alone (the thesis's rule, and models written before
  // the rule existed).
  double emotionAgreement = 1.0;
  static constexpr double kMaxEmotionAgreement = 2.0;  // scores lie in about [-1, 1]
  // What is wrong with 'a' as emotionAgreement ("must be in [0, 2]"), "" when nothing: the
  // options' check and the model reader both ask it.
  static std::string emotionAgreementProblem(double a);
  static constexpr int kEmotionVotes = 2;
};

struct Interpretation {
  enum class Kind { Unknown, Simple, Composite };
  Kind kind = Kind::Unknown;
  int first = -1;       // index of c1 (argmax), -1 when there are no scores
  int second = -1;      // index of c2 (runner-up), -1 when there is none
  std::string label;    // "" (unknown), "c1" or "c1/c2"
  bool agreed = false;  // interpretFace(): the emotion agreement changed this reading
};
std::string_view toString(Interpretation::Kind k);  // "unknown", "simple", "composite"

// c1 = argmax φ; φ(c1) < l1 → unknown; else φ(c2) > l2·φ(c1) → composite "c1/c2"; else
// simple "c1". Ties go to the lower index. 'classes' names the scores (same size).
Interpretation interpret(const std::vector<double>& scores, const std::vector<std::string>& classes,
                         const InterpretationThresholds& t = {});
// The components of one face interpreted together: each by interpret(); then, for every
// emotion class E (a name beginning "E_") that at least t.kEmotionVotes other components
// read as their c1, a component that has E among its classes and reads another class (or
// none) is interpreted again with φ(E) raised by t.emotionAgreement ('agreed' when that
// changes its label). The scores themselves are left as they are. 'scores[k]' and 'classes[k]' are
// component k's; InvalidArgument for sizes that do not match.
std::vector<Interpretation> interpretFace(
    const std::vector<const std::vector<double>*>& scores,
    const std::vector<const std::vector<std::string>*>& classes, const InterpretationThresholds& t);
// The calibrated l1 (docs/method.md §4): 'requested' lowered to the largest value at which at
// most 'target' of the samples of every component are unknown, given each sample's best score
// φ(c1) per component ('bestScores[k]'); never below -1. 'target' 0 (or no samples): requested.
double calibrateUnknownThreshold(const std::vector<std::vector<double>>& bestScores,
                                 double requested, double target);

struct ClassifierOptions {
  ClassifierKind kind = ClassifierKind::Mlp;
  int hiddenUnits = 20;
  int restarts = 5;  // mlp: random initialisations; svm: ignored (fixed C, γ grid)
  std::uint64_t seed = 1;
  int maxEpochs = 600;      // mlp: RPROP epochs per restart at most
  int epochsPerCheck = 10;  // mlp: validation accuracy is checked every this many epochs
  int patience = 8;         // mlp: stop after this many checks without improvement
  unsigned threads = 0;     // 0: one per core
};

// What training produced: the OpenCV models, serialised with cv::FileStorage (JSON text).
struct TrainedClassifier {
  ClassifierKind kind = ClassifierKind::Mlp;
  int inputs = 0;
  int classes = 0;
  std::vector<std::string> models;  // mlp: one network; svm: one machine per class
  std::vector<double> signs;        // svm: +1/-1 per class, orienting the decision value
  double validationAccuracy = 0.0;  // of the kept model, on the validation rows
  double trainingAccuracy = 0.0;
  int chosenRestart = 0;                  // mlp: which restart was kept; svm: which grid point
  int epochs = 0;                         // mlp: epochs of the kept restart at its best check
  std::vector<double> restartAccuracies;  // validation accuracy of every restart/grid point
};

// x: n x d inputs; labels in [0, classCount); validation[i] marks validation rows (when
// none is marked the training rows are used for early stopping). InvalidArgument for
// inconsistent sizes, fewer than two classes or a label out of range.
TrainedClassifier trainClassifier(const Eigen::MatrixXd& x, const std::vector<int>& labels,
                                  const std::vector<bool>& validation, int classCount,
                                  const ClassifierOptions& options, const Progress& progress = {});

// A trained classifier ready to score inputs. Construction parses the stored models
// (FormatError naming 'sourceForErrors' when they are corrupt). Thread-safe for scoring.
class ClassifierRuntime {
 public:
  ClassifierRuntime() = default;
  explicit ClassifierRuntime(const TrainedClassifier& trained,
                             const std::string& sourceForErrors = {});
  bool empty() const { return !impl_; }
  // φ per class for one input of 'inputs' values.
  std::vector<double> scores(const Eigen::VectorXd& x) const;
  void scores(const Eigen::VectorXd& x, std::vector<double>& out) const;
  // Arg-max class of every row.
  std::vector<int> predict(const Eigen::MatrixXd& x) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace persona
