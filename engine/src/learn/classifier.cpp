#include "persona/learn/classifier.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "persona/core/error.h"
#include "persona/core/parallel.h"
#include "persona/core/random.h"
#include "persona/core/text.h"

namespace persona {

std::string_view toString(ClassifierKind k) { return k == ClassifierKind::Mlp ? "mlp" : "svm"; }

ClassifierKind classifierKindFromString(std::string_view s) {
  if (s == "mlp") return ClassifierKind::Mlp;
  if (s == "svm") return ClassifierKind::Svm;
  throw InvalidArgument("unknown classifier kind '" + std::string(s) + "' (expected mlp or svm)");
}

std::string_view toString(Interpretation::Kind k) {
  switch (k) {
    case Interpretation::Kind::Unknown:
      return "unknown";
    case Interpretation::Kind::Simple:
      return "simple";
    case Interpretation::Kind::Composite:
      return "composite";
  }
  return "unknown";
}

Interpretation interpret(const std::vector<double>& scores, const std::vector<std::string>& classes,
                         const InterpretationThresholds& t) {
  if (scores.size() != classes.size())
    throw InvalidArgument("interpretation: " + std::to_string(scores.size()) + " scores for " +
                          std::to_string(classes.size()) + " classes");
  Interpretation r;
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (r.first < 0 || scores[i] > scores[r.first]) r.first = static_cast<int>(i);
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (static_cast<int>(i) != r.first && (r.second < 0 || scores[i] > scores[r.second]))
      r.second = static_cast<int>(i);
  if (r.first < 0 || scores[r.first] < t.l1) {
    r.kind = Interpretation::Kind::Unknown;
    return r;
  }
  if (r.second >= 0 && scores[r.second] > t.l2 * scores[r.first]) {
    r.kind = Interpretation::Kind::Composite;
    r.label = classes[r.first] + "/" + classes[r.second];
  } else {
    r.kind = Interpretation::Kind::Simple;
    r.label = classes[r.first];
  }
  return r;
}

std::string InterpretationThresholds::emotionAgreementProblem(double a) {
  if (a >= 0.0 && a <= kMaxEmotionAgreement) return {};
  return "must be in [0, " + text::formatDouble(kMaxEmotionAgreement) + "]";
}

std::vector<Interpretation> interpretFace(
    const std::vector<const std::vector<double>*>& scores,
    const std::vector<const std::vector<std::string>*>& classes,
    const InterpretationThresholds& t) {
  if (scores.size() != classes.size())
    throw InvalidArgument("interpretation: " + std::to_string(scores.size()) + " score sets for " +
                          std::to_string(classes.size()) + " components");
  std::vector<Interpretation> out(scores.size());
  std::vector<std::string> read(scores.size());  // each component's c1 alone, "" when unknown
  std::map<std::string, int> votes;
  for (std::size_t k = 0; k < scores.size(); ++k) {
    out[k] = interpret(*scores[k], *classes[k], t);
    if (out[k].kind == Interpretation::Kind::Unknown) continue;
    read[k] = (*classes[k])[static_cast<std::size_t>(out[k].first)];
    if (read[k].rfind("E_", 0) == 0) ++votes[read[k]];
  }
  if (!(t.emotionAgreement > 0.0)) return out;
  for (std::size_t k = 0; k < scores.size(); ++k) {
    std::vector<double> raised;
    for (const auto& [emotion, n] : votes) {
      if (emotion == read[k] || n < t.kEmotionVotes) continue;  // n counts other components
      const auto& names = *classes[k];
      const auto it = std::find(names.begin(), names.end(), emotion);
      if (it == names.end()) continue;
      if (raised.empty()) raised = *scores[k];
      raised[static_cast<std::size_t>(it - names.begin())] += t.emotionAgreement;
    }
    if (raised.empty()) continue;
    Interpretation again = interpret(raised, *classes[k], t);
    again.agreed = again.label != out[k].label;
    out[k] = std::move(again);
  }
  return out;
}

double calibrateUnknownThreshold(const std::vector<std::vector<double>>& bestScores,
                                 double requested, double target) {
  double l1 = requested;
  if (!(target > 0.0)) return l1;
  for (std::vector<double> v : bestScores) {
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    // Unknown is φ(c1) < l1: with l1 = v[j], at most j of the n samples lie below it.
    const auto j = static_cast<std::size_t>(std::floor(target * static_cast<double>(v.size())));
    l1 = std::min(l1, v[std::min(j, v.size() - 1)]);
  }
  return std::max(l1, -1.0);
}

namespace {

cv::Mat toFloatMat(const Eigen::MatrixXd& x) {
  cv::Mat m(static_cast<int>(x.rows()), static_cast<int>(x.cols()), CV_32F);
  for (int i = 0; i < m.rows; ++i)
    for (int j = 0; j < m.cols; ++j) m.at<float>(i, j) = static_cast<float>(x(i, j));
  return m;
}

std::string writeModel(const cv::Ptr<cv::ml::StatModel>& model) {
  cv::FileStorage fs(
      ".json", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_JSON);
  model->write(fs);
  return fs.releaseAndGetString();
}

template <typename T>
cv::Ptr<T> readModel(const std::string& text, const std::string& source) {
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_JSON);
    cv::Ptr<T> m = T::create();
    m->read(fs.root());
    if (!m->isTrained()) throw FormatError("stored classifier is not trained", source);
    return m;
  } catch (const cv::Exception& e) {
    throw FormatError("stored classifier cannot be read (" + std::string(e.err) + ")", source);
  }
}

constexpr int kMlpFlags = cv::ml::ANN_MLP::UPDATE_WEIGHTS | cv::ml::ANN_MLP::NO_INPUT_SCALE |
                          cv::ml::ANN_MLP::NO_OUTPUT_SCALE;

// An untrained network whose weights come from 'rng' (uniform in ±1/√fan-in) and whose
// input scaling standardises each input with the training rows' mean and deviation.
// OpenCV's own initialisation uses a fixed internal generator, so restarts would all be
// alike; writing the start state ourselves makes them differ, and only by the seed.
cv::Ptr<cv::ml::ANN_MLP> seededMlp(int inputs, int hidden, int outputs, const Eigen::MatrixXd& x,
                                   Rng& rng) {
  // The FileStorage layout of OpenCV's ANN_MLP::write (format 3), written here because an
  // untrained network's own output holds uninitialised weights.
  nlohmann::ordered_json j;
  j["format"] = 3;
  j["layer_sizes"] = {inputs, hidden, outputs};
  j["activation_function"] = "SIGMOID_SYM";
  j["f_param1"] = 2.0 / 3.0;  // 1.7159·tanh(2x/3), LeCun's recommended symmetric sigmoid
  j["f_param2"] = 1.7159;
  j["min_val"] = -0.95;
  j["max_val"] = 0.95;
  j["training_params"] = {{"train_method", "RPROP"},
                          {"dw0", 0.1},
                          {"dw_plus", 1.2},
                          {"dw_minus", 0.5},
                          {"dw_min", FLT_EPSILON},
                          {"dw_max", 50.0},
                          {"term_criteria", {{"iterations", 10}}}};
  nlohmann::ordered_json in = nlohmann::ordered_json::array();
  for (int c = 0; c < inputs; ++c) {
    const double mean = x.col(c).mean();
    const double sd = std::sqrt((x.col(c).array() - mean).square().mean());
    const double s = sd > 1e-12 ? 1.0 / sd : 1.0;
    in.push_back(s);
    in.push_back(-mean * s);
  }
  nlohmann::ordered_json identity = nlohmann::ordered_json::array();
  for (int c = 0; c < outputs; ++c) {
    identity.push_back(1.0);
    identity.push_back(0.0);
  }
  j["input_scale"] = in;
  j["output_scale"] = identity;
  j["inv_output_scale"] = identity;
  // Targets are ±1; OpenCV refuses targets outside [min_val1, max_val1] when updating.
  j["min_val1"] = -1.5;
  j["max_val1"] = 1.5;
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  const int sizes[] = {inputs, hidden, outputs};
  for (int l = 0; l < 2; ++l) {
    nlohmann::ordered_json w = nlohmann::ordered_json::array();
    const double r = 1.0 / std::sqrt(static_cast<double>(sizes[l]));
    for (int k = 0; k < (sizes[l] + 1) * sizes[l + 1]; ++k) w.push_back(uniform(rng, -r, r));
    weights.push_back(w);
  }
  j["weights"] = weights;
  return readModel<cv::ml::ANN_MLP>(j.dump(), "initial network");
}

struct Split {
  cv::Mat trainX, trainY;  // Y: one-hot ±1 (mlp)
  std::vector<int> trainLabels;
  cv::Mat valX;
  std::vector<int> valLabels;
};

int argmaxRow(const cv::Mat& m, int r) {
  int best = 0;
  for (int c = 1; c < m.cols; ++c)
    if (m.at<float>(r, c) > m.at<float>(r, best)) best = c;
  return best;
}

double accuracyOf(const cv::Ptr<cv::ml::ANN_MLP>& m, const cv::Mat& x, const std::vector<int>& y,
                  double* mse) {
  cv::Mat out;
  m->predict(x, out);
  int ok = 0;
  double e = 0.0;
  for (int r = 0; r < out.rows; ++r) {
    if (argmaxRow(out, r) == y[r]) ++ok;
    for (int c = 0; c < out.cols; ++c) {
      const double d = out.at<float>(r, c) - (c == y[r] ? 1.0 : -1.0);
      e += d * d;
    }
  }
  if (mse) *mse = out.rows ? e / out.rows : 0.0;
  return out.rows ? static_cast<double>(ok) / out.rows : 0.0;
}

struct RestartResult {
  std::string model;
  double validation = -1.0;
  double mse = 0.0;
  int epochs = 0;
};

RestartResult trainMlpRestart(const Split& s, const Eigen::MatrixXd& trainRows, int inputs,
                              int classes, const ClassifierOptions& o, int restart,
                              const Progress& progress) {
  Rng rng(deriveSeed(o.seed, {0x6d6c70, static_cast<std::uint64_t>(restart)}));
  cv::Ptr<cv::ml::ANN_MLP> net = seededMlp(inputs, o.hiddenUnits, classes, trainRows, rng);
  net->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT, std::max(1, o.epochsPerCheck), 0));
  auto data = cv::ml::TrainData::create(s.trainX, cv::ml::ROW_SAMPLE, s.trainY);
  RestartResult best;
  int sinceBest = 0;
  for (int epochs = o.epochsPerCheck; epochs <= std::max(o.maxEpochs, o.epochsPerCheck);
       epochs += o.epochsPerCheck) {
    progress.throwIfCancelled();
    net->train(data, kMlpFlags);
    double mse = 0.0;
    const double acc = accuracyOf(net, s.valX, s.valLabels, &mse);
    if (acc > best.validation || (acc == best.validation && mse < best.mse)) {
      best.validation = acc;
      best.mse = mse;
      best.epochs = epochs;
      best.model = writeModel(net);
      sinceBest = 0;
    } else if (++sinceBest >= o.patience) {
      break;
    }
  }
  return best;
}

struct SvmPoint {
  double c, gammaFactor;
};
constexpr SvmPoint kSvmGrid[] = {{1, 0.5}, {1, 1}, {10, 0.5}, {10, 1}, {100, 0.5}, {100, 1}};

}  // namespace

TrainedClassifier trainClassifier(const Eigen::MatrixXd& x, const std::vector<int>& labels,
                                  const std::vector<bool>& validation, int classCount,
                                  const ClassifierOptions& o, const Progress& progress) {
  const int n = static_cast<int>(x.rows());
  if (static_cast<int>(labels.size()) != n || static_cast<int>(validation.size()) != n)
    throw InvalidArgument("classifier training: inconsistent sample, label and split sizes");
  if (classCount < 2) throw InvalidArgument("classifier training needs at least two classes");
  if (x.cols() < 1 || n < 2)
    throw InvalidArgument("classifier training needs samples and features");
  for (int l : labels)
    if (l < 0 || l >= classCount)
      throw InvalidArgument("classifier training: label " + std::to_string(l) + " out of range");
  if (o.kind == ClassifierKind::Mlp && (o.hiddenUnits < 1 || o.restarts < 1))
    throw InvalidArgument("classifier training: hidden units and restarts must be at least 1");

  const bool anyValidation =
      std::find(validation.begin(), validation.end(), true) != validation.end();
  std::vector<int> trainIdx, valIdx;
  for (int i = 0; i < n; ++i) (validation[i] ? valIdx : trainIdx).push_back(i);
  if (trainIdx.empty())
    throw InvalidArgument("classifier training: every sample is for validation");
  if (!anyValidation) valIdx = trainIdx;

  Eigen::MatrixXd trainRows(trainIdx.size(), x.cols());
  for (std::size_t i = 0; i < trainIdx.size(); ++i) trainRows.row(i) = x.row(trainIdx[i]);
  Split s;
  s.trainX = toFloatMat(trainRows);
  s.trainY = cv::Mat(static_cast<int>(trainIdx.size()), classCount, CV_32F, cv::Scalar(-1.0f));
  for (std::size_t i = 0; i < trainIdx.size(); ++i) {
    s.trainLabels.push_back(labels[trainIdx[i]]);
    s.trainY.at<float>(static_cast<int>(i), labels[trainIdx[i]]) = 1.0f;
  }
  Eigen::MatrixXd valRows(valIdx.size(), x.cols());
  for (std::size_t i = 0; i < valIdx.size(); ++i) {
    valRows.row(i) = x.row(valIdx[i]);
    s.valLabels.push_back(labels[valIdx[i]]);
  }
  s.valX = toFloatMat(valRows);

  TrainedClassifier t;
  t.kind = o.kind;
  t.inputs = static_cast<int>(x.cols());
  t.classes = classCount;
  std::atomic<int> done{0};

  if (o.kind == ClassifierKind::Mlp) {
    std::vector<RestartResult> results(o.restarts);
    parallelFor(
        results.size(),
        [&](std::size_t r) {
          progress.throwIfCancelled();
          results[r] =
              trainMlpRestart(s, trainRows, t.inputs, classCount, o, static_cast<int>(r), progress);
          progress.report(static_cast<double>(++done) / o.restarts,
                          "restart " + std::to_string(done.load()));
        },
        o.threads);
    int best = 0;
    for (int r = 0; r < o.restarts; ++r) {
      t.restartAccuracies.push_back(results[r].validation);
      if (results[r].validation > results[best].validation ||
          (results[r].validation == results[best].validation && results[r].mse < results[best].mse))
        best = r;
    }
    t.chosenRestart = best;
    t.epochs = results[best].epochs;
    t.validationAccuracy = results[best].validation;
    t.models = {results[best].model};
  } else {
    // Mean per-input variance sets the RBF width scale: γ = factor / (d · mean variance).
    const Eigen::RowVectorXd mean = trainRows.colwise().mean();
    const double var = (trainRows.rowwise() - mean).array().square().mean();
    const double gamma0 = 1.0 / (static_cast<double>(x.cols()) * std::max(var, 1e-12));
    constexpr int grid = static_cast<int>(std::size(kSvmGrid));
    std::vector<std::vector<std::string>> models(grid, std::vector<std::string>(classCount));
    std::vector<std::vector<double>> signs(grid, std::vector<double>(classCount, 1.0));
    std::vector<std::vector<cv::Mat>> raw(grid, std::vector<cv::Mat>(classCount));
    parallelFor(
        static_cast<std::size_t>(grid * classCount),
        [&](std::size_t task) {
          progress.throwIfCancelled();
          const int g = static_cast<int>(task) / classCount,
                    c = static_cast<int>(task) % classCount;
          cv::Mat y(s.trainX.rows, 1, CV_32S);
          int positives = 0;
          for (int i = 0; i < y.rows; ++i) {
            y.at<int>(i) = s.trainLabels[i] == c ? 1 : -1;
            positives += s.trainLabels[i] == c;
          }
          auto svm = cv::ml::SVM::create();
          svm->setType(cv::ml::SVM::C_SVC);
          svm->setKernel(cv::ml::SVM::RBF);
          svm->setC(kSvmGrid[g].c);
          svm->setGamma(kSvmGrid[g].gammaFactor * gamma0);
          svm->setTermCriteria(
              cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10000, 1e-4));
          if (positives == 0) throw InvalidArgument("svm: a class has no training sample");
          svm->train(cv::ml::TrainData::create(s.trainX, cv::ml::ROW_SAMPLE, y));
          // OpenCV documents no sign for the raw decision value: read it off the machine
          // itself, from a sample whose value is not zero and the label it predicts.
          cv::Mat out;
          svm->predict(s.trainX, out, cv::ml::StatModel::RAW_OUTPUT);
          for (int i = 0; i < out.rows; ++i) {
            const float v = out.at<float>(i);
            if (std::abs(v) < 1e-6f) continue;
            const float label = svm->predict(s.trainX.row(i));
            signs[g][c] = (label > 0) == (v > 0) ? 1.0 : -1.0;
            break;
          }
          svm->predict(s.valX, raw[g][c], cv::ml::StatModel::RAW_OUTPUT);
          models[g][c] = writeModel(svm);
          progress.report(static_cast<double>(++done) / (grid * classCount), "svm");
        },
        o.threads);
    int best = 0;
    std::vector<double> accs(grid, 0.0);
    for (int g = 0; g < grid; ++g) {
      int ok = 0;
      for (int i = 0; i < s.valX.rows; ++i) {
        int arg = 0;
        double bestScore = -1e300;
        for (int c = 0; c < classCount; ++c) {
          const double v = signs[g][c] * raw[g][c].at<float>(i);
          if (v > bestScore) bestScore = v, arg = c;
        }
        ok += arg == s.valLabels[i];
      }
      accs[g] = s.valX.rows ? static_cast<double>(ok) / s.valX.rows : 0.0;
      t.restartAccuracies.push_back(accs[g]);
      if (accs[g] > accs[best]) best = g;
    }
    t.chosenRestart = best;
    t.validationAccuracy = accs[best];
    t.models = models[best];
    t.signs = signs[best];
  }
  {
    ClassifierRuntime rt(t, "trained classifier");
    const auto p = rt.predict(trainRows);
    int ok = 0;
    for (std::size_t i = 0; i < p.size(); ++i) ok += p[i] == s.trainLabels[i];
    t.trainingAccuracy = p.empty() ? 0.0 : static_cast<double>(ok) / p.size();
  }
  return t;
}

struct ClassifierRuntime::Impl {
  ClassifierKind kind;
  int inputs = 0, classes = 0;
  cv::Ptr<cv::ml::ANN_MLP> mlp;
  std::vector<cv::Ptr<cv::ml::SVM>> svms;
  std::vector<double> signs;
};

ClassifierRuntime::ClassifierRuntime(const TrainedClassifier& t, const std::string& source) {
  auto impl = std::make_shared<Impl>();
  impl->kind = t.kind;
  impl->inputs = t.inputs;
  impl->classes = t.classes;
  if (t.kind == ClassifierKind::Mlp) {
    if (t.models.size() != 1)
      throw FormatError("an mlp classifier holds exactly one network", source);
    impl->mlp = readModel<cv::ml::ANN_MLP>(t.models[0], source);
    const cv::Mat sizes = impl->mlp->getLayerSizes();
    if (sizes.total() != 3 || sizes.at<int>(0) != t.inputs ||
        sizes.at<int>(static_cast<int>(sizes.total()) - 1) != t.classes)
      throw FormatError("stored network does not match its " + std::to_string(t.inputs) +
                            " inputs and " + std::to_string(t.classes) + " classes",
                        source);
  } else {
    if (static_cast<int>(t.models.size()) != t.classes || t.signs.size() != t.models.size())
      throw FormatError("an svm classifier holds one machine and one sign per class", source);
    for (const auto& m : t.models) impl->svms.push_back(readModel<cv::ml::SVM>(m, source));
    impl->signs = t.signs;
  }
  impl_ = std::move(impl);
}

void ClassifierRuntime::scores(const Eigen::VectorXd& x, std::vector<double>& out) const {
  if (!impl_) throw InvalidArgument("classifier is empty");
  if (x.size() != impl_->inputs)
    throw InvalidArgument("classifier expects " + std::to_string(impl_->inputs) + " inputs, got " +
                          std::to_string(x.size()));
  float buf[64];
  std::vector<float> big;
  float* in = buf;
  if (x.size() > 64) {
    big.resize(x.size());
    in = big.data();
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) in[i] = static_cast<float>(x[i]);
  const cv::Mat sample(1, impl_->inputs, CV_32F, in);
  out.resize(impl_->classes);
  if (impl_->kind == ClassifierKind::Mlp) {
    cv::Mat o;
    impl_->mlp->predict(sample, o);
    for (int c = 0; c < impl_->classes; ++c) out[c] = o.at<float>(0, c);
  } else {
    for (int c = 0; c < impl_->classes; ++c)
      out[c] = std::tanh(impl_->signs[c] * impl_->svms[c]->predict(sample, cv::noArray(),
                                                                   cv::ml::StatModel::RAW_OUTPUT));
  }
}

std::vector<double> ClassifierRuntime::scores(const Eigen::VectorXd& x) const {
  std::vector<double> out;
  scores(x, out);
  return out;
}

std::vector<int> ClassifierRuntime::predict(const Eigen::MatrixXd& x) const {
  std::vector<int> out;
  std::vector<double> s;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    scores(x.row(i).transpose(), s);
    out.push_back(static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin()));
  }
  return out;
}

}  // namespace persona
