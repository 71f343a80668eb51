#include "persona/learn/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "persona/core/error.h"
#include "persona/core/random.h"
#include "persona/core/text.h"
#include "persona/core/version.h"
#include "persona/mask/mask_topology.h"

namespace persona {

void TrainOptions::check() const {
  PERSONA_CHECK_OPTION(restarts, restarts >= 1, "must be at least 1");
  PERSONA_CHECK_OPTION(pcaVariance, pcaVariance > 0.0 && pcaVariance <= 1.0, "must be in (0, 1]");
  PERSONA_CHECK_OPTION(testFraction, testFraction >= 0.0 && testFraction < 1.0,
                       "must be in [0, 1)");
  PERSONA_CHECK_OPTION(validationFraction, validationFraction >= 0.0 && validationFraction < 1.0,
                       "must be in [0, 1)");
  PERSONA_CHECK_OPTION(minClassSamples, minClassSamples >= 1, "must be at least 1");
  PERSONA_CHECK_OPTION(thresholds.l1, thresholds.l1 >= -1.0 && thresholds.l1 <= 1.0,
                       "must be in [-1, 1]");
  PERSONA_CHECK_OPTION(thresholds.l2, thresholds.l2 >= 0.0 && thresholds.l2 <= 1.0,
                       "must be in [0, 1]");
  const std::string agreement =
      InterpretationThresholds::emotionAgreementProblem(thresholds.emotionAgreement);
  PERSONA_CHECK_OPTION(thresholds.emotionAgreement, agreement.empty(), agreement);
  PERSONA_CHECK_OPTION(unknownTarget, unknownTarget >= 0.0 && unknownTarget < 1.0,
                       "must be in [0, 1)");
  PERSONA_CHECK_OPTION(maxEpochs, maxEpochs >= 1, "must be at least 1");
  try {
    augment.check();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(e.message(), {}, -1, "augment." + e.field());
  }
}

Dataset buildDataset(const std::vector<ScanResult>& results) {
  Dataset d;
  int rejected = 0;
  std::map<std::string, int> unknown;
  std::map<int, std::vector<const ScanResult*>> bySubject;
  for (const auto& r : results) {
    if (r.status != ScanStatus::Accepted) {
      ++rejected;
      continue;
    }
    if (!findClass(r.className)) {
      ++unknown[r.className];
      continue;
    }
    if (r.maskRegistered.size() < static_cast<std::size_t>(ibug::kCount)) {
      d.notes.push_back(r.id.stem() + ": registered mask has " +
                        std::to_string(r.maskRegistered.size()) + " vertices (68 needed); dropped");
      continue;
    }
    bySubject[r.id.subject].push_back(&r);
  }
  if (rejected) d.notes.push_back(std::to_string(rejected) + " rejected scans not used");
  if (!unknown.empty()) {
    std::string line;
    int n = 0;
    for (const auto& [name, count] : unknown) {
      line += (line.empty() ? "" : ", ") + name;
      n += count;
    }
    d.notes.push_back(std::to_string(n) + " scans of classes outside the class table not used (" +
                      line + ")");
  }
  for (const auto& [subject, scans] : bySubject) {
    Points2 mean(ibug::kCount, Point2::Zero());
    std::vector<double> depth;
    bool sameCount = true;
    int neutrals = 0;
    for (const ScanResult* s : scans)
      if (s->className == "N") {
        for (int i = 0; i < ibug::kCount; ++i)
          mean[i] += Point2(s->maskRegistered[i].x(), s->maskRegistered[i].y());
        if (neutrals == 0) depth.assign(s->maskRegistered.size(), 0.0);
        if (depth.size() != s->maskRegistered.size()) sameCount = false;
        for (std::size_t v = 0; sameCount && v < depth.size(); ++v)
          depth[v] += s->maskRegistered[v].z();
        ++neutrals;
      }
    if (neutrals == 0) {
      d.notes.push_back(scans.front()->id.subjectName() + ": no accepted neutral scan; its " +
                        std::to_string(scans.size()) + " scans dropped");
      continue;
    }
    for (auto& p : mean) p /= neutrals;
    d.neutrals[subject] = mean;
    for (auto& z : depth) z /= neutrals;
    if (sameCount) d.neutralDepth[subject] = std::move(depth);
    for (const ScanResult* s : scans) {
      LabelledScan l;
      l.id = s->id;
      l.className = s->className;
      l.points = xyOf(s->maskRegistered);
      l.points.resize(ibug::kCount);
      l.mask = s->maskRegistered;
      d.scans.push_back(std::move(l));
    }
  }
  return d;
}

TrainResult train(const std::vector<ScanResult>& results, const TrainOptions& options,
                  const Progress& progress) {
  return train(buildDataset(results), options, progress);
}

namespace {
std::string subjectName(int s) {
  ScanId id;
  id.subject = s;
  return id.subjectName();
}

// Deterministic shuffle (Fisher–Yates with the project's platform-independent draws).
template <typename T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(i));
    std::swap(v[i - 1], v[std::min(j, i - 1)]);
  }
}
// The depth samples of the training and validation subjects (thesis §4.2.3): z offsets of
// each scan's registered mask from its subject's neutral, found by mouth PCA coordinates.
void storeDepthSamples(const Dataset& data, const std::set<int>& testSet, Model& m,
                       std::vector<std::string>& notes) {
  const auto mouthIt = std::find_if(m.components.begin(), m.components.end(),
                                    [](const ComponentModel& c) { return c.component == "mouth"; });
  if (mouthIt == m.components.end()) return;
  const ComponentModel& mouth = *mouthIt;
  const Component table = mouth.featureTable();
  const std::size_t vertices = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
  int skipped = 0;
  for (const auto& s : data.scans) {
    if (testSet.count(s.id.subject)) continue;
    const auto n = data.neutralDepth.find(s.id.subject);
    if (n == data.neutralDepth.end() || n->second.size() != vertices || s.mask.size() != vertices) {
      ++skipped;
      continue;
    }
    DepthSample d;
    d.scan = s.id.stem();
    d.subject = s.id.subject;
    d.className = s.className;
    d.mouthPca = mouth.pca.project(mouth.standardizer.apply(
        componentFeatures(table, s.points, data.neutrals.at(s.id.subject))));
    d.dz.resize(vertices);
    for (std::size_t v = 0; v < vertices; ++v)
      d.dz[v] = std::round((s.mask[v].z() - n->second[v]) * 1e4) / 1e4;
    m.depthSamples.push_back(std::move(d));
  }
  if (skipped)
    notes.push_back(std::to_string(skipped) + " scans without a full control mask (" +
                    std::to_string(vertices) +
                    " vertices, and their subject's neutral's) give no depth sample");
}
}  // namespace

double acceptanceLevel(std::string_view component) { return component == "mouth" ? 0.6 : 0.9; }

SubjectSplit splitSubjects(const Dataset& data, const TrainOptions& o) {
  std::vector<int> subjects;
  for (const auto& [s, n] : data.neutrals) subjects.push_back(s);
  Rng splitRng(deriveSeed(o.seed, {0x73706c6974}));
  shuffle(subjects, splitRng);
  auto take = [](double fraction, std::size_t n) {
    if (fraction <= 0.0) return std::size_t{0};
    return std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(fraction * n)), 1,
                                   n > 1 ? n - 1 : 0);
  };
  const std::size_t nTest = take(o.testFraction, subjects.size());
  const std::size_t nVal = take(o.validationFraction, subjects.size() - nTest);
  SubjectSplit split;
  split.test.insert(subjects.begin(), subjects.begin() + nTest);
  split.validation.insert(subjects.begin() + nTest, subjects.begin() + nTest + nVal);
  for (int s : subjects) {
    if (split.test.count(s)) continue;
    (split.validation.count(s) ? split.validationNames : split.trainNames)
        .push_back(subjectName(s));
  }
  for (int s : split.test) split.testNames.push_back(subjectName(s));
  std::sort(split.trainNames.begin(), split.trainNames.end());
  std::sort(split.validationNames.begin(), split.validationNames.end());
  return split;
}

namespace {
// The model's reference face (mean neutral of the subjects it learns from) and provenance.
void startModel(Model& m, const Dataset& data, const TrainOptions& o, const SubjectSplit& split) {
  m.thresholds = o.thresholds;
  m.reference.assign(ibug::kCount, Point2::Zero());
  int refCount = 0;
  for (const auto& [s, n] : data.neutrals)
    if (!split.test.count(s)) {
      for (int i = 0; i < ibug::kCount; ++i) m.reference[i] += n[i];
      ++refCount;
    }
  for (auto& p : m.reference) p /= std::max(refCount, 1);
  m.provenance.database = o.database;
  m.provenance.scanCount = static_cast<int>(data.scans.size());
  m.provenance.subjectCount = data.subjectCount();
  m.provenance.seed = o.seed;
  m.provenance.softwareVersion = PERSONA_VERSION_STRING;
  m.provenance.classifier = std::string(toString(o.kind));
  m.provenance.restarts = o.restarts;
  m.provenance.pcaVariance = o.pcaVariance;
  m.provenance.classMapping = std::string(toString(o.classMapping));
  m.provenance.testSubjects = split.testNames;
  m.provenance.augment = o.augment;
}

Eigen::MatrixXd stackRows(const std::vector<Eigen::VectorXd>& rows, int columns) {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), columns);
  for (std::size_t i = 0; i < rows.size(); ++i)
    x.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return x;
}
}  // namespace

std::vector<std::string> trainableClasses(const Component& comp, const Dataset& data,
                                          const TrainOptions& o, const SubjectSplit& split,
                                          std::vector<std::string>& notes) {
  const std::vector<std::string> all = componentClasses(comp, o.classMapping);
  // Count the training samples (train + validation subjects) of each class.
  std::map<std::string, int> counts;
  for (const auto& s : data.scans)
    if (!split.test.count(s.id.subject))
      ++counts[componentLabel(comp, s.className, o.classMapping)];
  std::vector<std::string> classes;
  for (const auto& c : all) {
    const int n = counts.count(c) ? counts[c] : 0;
    if (n >= o.minClassSamples) {
      classes.push_back(c);
    } else if (n > 0) {
      notes.push_back(comp.name + ": class " + c + " has " + std::to_string(n) +
                      " training sample" + (n == 1 ? "" : "s") + " (" +
                      std::to_string(o.minClassSamples) + " needed); dropped");
    }
  }
  if (classes.size() < 2) {
    notes.push_back(
        comp.name + ": " +
        (classes.empty() ? std::string("no class has") : "only class " + classes.front() + " has") +
        " enough samples; component not trained");
    return {};
  }
  return classes;
}

ComponentSamples componentSamples(const Component& comp, const std::vector<std::string>& classes,
                                  const Dataset& data, const TrainOptions& o,
                                  const SubjectSplit& split, std::vector<std::string>& notes) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < classes.size(); ++i) index[classes[i]] = static_cast<int>(i);
  ComponentSamples out;
  int droppedTest = 0;
  for (const auto& s : data.scans) {
    const auto it = index.find(componentLabel(comp, s.className, o.classMapping));
    const bool test = split.test.count(s.id.subject) > 0;
    if (it == index.end()) {
      droppedTest += test;
      continue;
    }
    const Points2& neutral = data.neutrals.at(s.id.subject);
    Eigen::VectorXd f = componentFeatures(comp, s.points, neutral);
    if (test) {
      out.testFeatures.push_back(std::move(f));
      out.testLabels.push_back(it->second);
    } else {
      const bool val = split.validation.count(s.id.subject) > 0;
      out.trainFeatures.push_back(std::move(f));
      out.trainLabels.push_back(it->second);
      out.isValidation.push_back(val);
      if (!val && o.augment.copies > 0) {
        // The same copies for every component: the stream is the scan's.
        Rng rng(deriveSeed(o.seed, {0x6175676d, text::fnv1a64(s.id.stem())}));
        for (int a = 0; a < o.augment.copies; ++a) {
          out.trainFeatures.push_back(
              componentFeatures(comp, augmentPoints(s.mask, s.points, o.augment, rng), neutral));
          out.trainLabels.push_back(it->second);
          out.isValidation.push_back(false);
        }
      }
    }
  }
  if (droppedTest)
    notes.push_back(comp.name + ": " + std::to_string(droppedTest) +
                    " held-out scans of dropped classes not evaluated");
  return out;
}

ComponentModel fitComponent(const Component& comp, std::size_t componentIndex,
                            const std::vector<std::string>& classes,
                            const ComponentSamples& samples, const TrainOptions& o,
                            const Progress& progress) {
  ComponentModel cm;
  cm.component = comp.name;
  cm.contextPoints = comp.contextPoints;
  cm.classes = classes;
  cm.trainingSamples = static_cast<int>(samples.trainFeatures.size());
  const Eigen::MatrixXd xTrain = stackRows(samples.trainFeatures, comp.featureCount());
  cm.standardizer = Standardizer::fit(xTrain);
  cm.pca = Pca::fit(cm.standardizer.apply(xTrain), o.pcaVariance);
  ClassifierOptions co;
  co.kind = o.kind;
  co.hiddenUnits = comp.hiddenUnits;
  co.restarts = o.restarts;
  co.seed = deriveSeed(o.seed, {static_cast<std::uint64_t>(componentIndex)});
  co.maxEpochs = o.maxEpochs;
  co.threads = o.threads;
  cm.classifier =
      trainClassifier(cm.classifierInputs(xTrain), samples.trainLabels, samples.isValidation,
                      static_cast<int>(classes.size()), co, progress);
  return cm;
}

std::vector<std::vector<double>> heldOutScores(const ComponentModel& cm,
                                               const ComponentSamples& samples) {
  ClassifierRuntime rt(cm.classifier, cm.component);
  std::vector<std::vector<double>> out(samples.testFeatures.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    scoreComponent(cm, rt, samples.testFeatures[i], out[i]);
  return out;
}

ComponentEvaluation evaluateComponent(const Component& comp, const ComponentModel& cm,
                                      const ComponentSamples& samples,
                                      const std::vector<std::vector<double>>& scores) {
  const auto& classes = cm.classes;
  const auto& isVal = samples.isValidation;
  ComponentEvaluation ev;
  ev.component = comp.name;
  ev.classes = classes;
  ev.pcaDimensions = cm.pca.dimensions();
  ev.thesisPcaDimensions = comp.thesisPcaDimensions;
  ev.cumulativeVariance = cm.pca.cumulativeRatio();
  ev.trainingSamples = static_cast<int>(std::count(isVal.begin(), isVal.end(), false));
  ev.validationSamples = static_cast<int>(isVal.size()) - ev.trainingSamples;
  ev.testSamples = static_cast<int>(samples.testFeatures.size());
  ev.trainingAccuracy = cm.classifier.trainingAccuracy;
  ev.validationAccuracy = cm.classifier.validationAccuracy;
  ev.restartAccuracies = cm.classifier.restartAccuracies;
  ev.chosenRestart = cm.classifier.chosenRestart;
  ev.epochs = cm.classifier.epochs;
  ev.confusion.assign(classes.size(), std::vector<int>(classes.size(), 0));
  if (scores.empty()) return ev;
  int ok = 0, lenient = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const int truth = samples.testLabels[i];
    const auto& sc = scores[i];
    const int p = static_cast<int>(std::max_element(sc.begin(), sc.end()) - sc.begin());
    ++ev.confusion[truth][p];
    ok += p == truth;
    lenient += acceptedConfusion(classes[truth], classes[p]);
  }
  const double n = static_cast<double>(scores.size());
  ev.accuracy = ok / n;
  ev.acceptedAccuracy = lenient / n;
  return ev;
}

std::vector<double> calibrationScores(const ComponentModel& cm, const ComponentSamples& samples) {
  const auto& isVal = samples.isValidation;
  const bool anyValidation = std::find(isVal.begin(), isVal.end(), true) != isVal.end();
  ClassifierRuntime rt(cm.classifier, cm.component);
  std::vector<double> best, sc;
  for (std::size_t i = 0; i < samples.trainFeatures.size(); ++i)
    if (isVal[i] || !anyValidation) {
      scoreComponent(cm, rt, samples.trainFeatures[i], sc);
      best.push_back(*std::max_element(sc.begin(), sc.end()));
    }
  return best;
}

void rateInterpretation(ComponentEvaluation& ev, const std::vector<std::vector<double>>& scores,
                        const InterpretationThresholds& model,
                        const InterpretationThresholds& requested) {
  if (scores.empty()) return;
  int unknown[2] = {0, 0}, composite[2] = {0, 0};
  for (const auto& sc : scores) {
    for (int t = 0; t < 2; ++t) {
      const Interpretation in = interpret(sc, ev.classes, t ? requested : model);
      unknown[t] += in.kind == Interpretation::Kind::Unknown;
      composite[t] += in.kind == Interpretation::Kind::Composite;
    }
  }
  const double n = static_cast<double>(scores.size());
  ev.unknownRate = unknown[0] / n;
  ev.compositeRate = composite[0] / n;
  ev.uncalibratedUnknownRate = unknown[1] / n;
  ev.uncalibratedCompositeRate = composite[1] / n;
}

TrainResult train(const Dataset& data, const TrainOptions& o, const Progress& progress) {
  o.check();
  const auto t0 = std::chrono::steady_clock::now();
  TrainResult out;
  TrainReport& rep = out.report;
  rep.notes = data.notes;
  if (data.neutrals.size() < 2)
    throw DataError("training needs at least two subjects with a neutral scan, found " +
                    std::to_string(data.neutrals.size()));
  const SubjectSplit split = splitSubjects(data, o);
  rep.trainSubjects = split.trainNames;
  rep.validationSubjects = split.validationNames;
  rep.testSubjects = split.testNames;
  rep.scans = static_cast<int>(data.scans.size());
  Model& m = out.model;
  startModel(m, data, o, split);

  const auto& table = components();
  // Per trained component: its held-out samples' scores and the best score of each
  // calibration sample, to rate the held-out interpretation once l1 is calibrated.
  std::vector<std::vector<std::vector<double>>> heldOut;
  std::vector<std::vector<double>> calibrationBest;
  for (std::size_t k = 0; k < table.size(); ++k) {
    Component comp = table[k];
    if (o.mouthNose && comp.id == ComponentId::Mouth) comp.contextPoints = noseBasePoints();
    const Progress sub = progress.sub(static_cast<double>(k) / table.size(),
                                      static_cast<double>(k + 1) / table.size());
    sub.throwIfCancelled();
    const auto c0 = std::chrono::steady_clock::now();
    const std::vector<std::string> classes = trainableClasses(comp, data, o, split, rep.notes);
    if (classes.empty()) continue;
    const ComponentSamples samples = componentSamples(comp, classes, data, o, split, rep.notes);
    ComponentModel cm = fitComponent(comp, k, classes, samples, o, sub);
    heldOut.push_back(heldOutScores(cm, samples));
    ComponentEvaluation ev = evaluateComponent(comp, cm, samples, heldOut.back());
    calibrationBest.push_back(calibrationScores(cm, samples));
    ev.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    rep.components.push_back(std::move(ev));
    m.components.push_back(std::move(cm));
    sub.report(1.0, comp.name);
  }
  if (o.mouthNose)
    rep.notes.push_back("the mouth's features take the nose base too (--mouth-nose)");
  if (o.augment.copies > 0)
    rep.notes.push_back(
        std::to_string(o.augment.copies) + " augmented copies of each training scan (rotation sd " +
        std::to_string(o.augment.rotation).substr(0, 4) + " deg, noise sd " +
        std::to_string(o.augment.noise).substr(0, 6) + " of the eye distance" +
        (o.augment.lipClosure > 0 ? ", inner-lip gaps closed by up to " +
                                        std::to_string(o.augment.lipClosure).substr(0, 4)
                                  : std::string()) +
        ")");
  if (m.components.empty())
    throw DataError("no component could be trained: " +
                    (rep.notes.empty() ? std::string("no usable scans") : rep.notes.back()));
  m.thresholds.l1 = calibrateUnknownThreshold(calibrationBest, o.thresholds.l1, o.unknownTarget);
  for (std::size_t k = 0; k < rep.components.size(); ++k)
    rateInterpretation(rep.components[k], heldOut[k], m.thresholds, o.thresholds);
  storeDepthSamples(data, split.test, m, rep.notes);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace persona
