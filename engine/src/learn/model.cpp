#include "persona/learn/model.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "augment_json.h"
#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/core/version.h"
#include "persona/mask/mask_topology.h"

namespace persona {

using nlohmann::json;

namespace {
constexpr const char* kFormat = "persona-model";

// Field-by-field reading with file and field in every error (shared helpers), plus the
// lists of the model file.
struct Reader : detail::JsonFields {
  std::vector<std::string> texts(const json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "not a list");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(string(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
  std::vector<int> integers(const json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "not a list");
    std::vector<int> out;
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(integer(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
};
}  // namespace

const ComponentModel* Model::find(std::string_view component) const {
  for (const auto& c : components)
    if (c.component == component) return &c;
  return nullptr;
}

std::string serializeModel(const Model& m) {
  json j;
  j["format"] = kFormat;
  j["version"] = Model::kFormatVersion;
  const Provenance& p = m.provenance;
  j["provenance"] = {{"database", p.database},
                     {"scan_count", p.scanCount},
                     {"subject_count", p.subjectCount},
                     {"seed", p.seed},
                     {"software_version", p.softwareVersion},
                     {"classifier", p.classifier},
                     {"restarts", p.restarts},
                     {"pca_variance", p.pcaVariance},
                     {"class_mapping", p.classMapping},
                     {"test_subjects", p.testSubjects}};
  if (p.augment.copies > 0) j["provenance"]["augment"] = detail::augmentJson(p.augment);
  j["thresholds"] = {{"l1", m.thresholds.l1}, {"l2", m.thresholds.l2}};
  // Left out at 0, so a model written before the rule keeps its identity.
  if (m.thresholds.emotionAgreement != 0.0)
    j["thresholds"]["emotion_agreement"] = m.thresholds.emotionAgreement;
  json ref = json::array();
  for (const auto& q : m.reference) ref.push_back({q.x(), q.y()});
  j["reference"] = ref;
  json comps = json::array();
  for (const auto& c : m.components) {
    const Component* table = findComponent(c.component);
    const TrainedClassifier& t = c.classifier;
    comps.push_back({
        {"name", c.component},
        {"anchor", table ? table->anchor : -1},
        {"points", table ? table->points : std::vector<int>{}},
        {"context_points", c.contextPoints},
        {"classes", c.classes},
        {"training_samples", c.trainingSamples},
        {"standardizer",
         {{"mean", detail::vectorJson(c.standardizer.mean)},
          {"sd", detail::vectorJson(c.standardizer.sd)}}},
        {"pca",
         {{"mean", detail::vectorJson(c.pca.mean)},
          {"basis", detail::matrixJson(c.pca.basis)},
          {"explained_variance", detail::vectorJson(c.pca.explainedVariance)},
          {"explained_ratio", detail::vectorJson(c.pca.explainedRatio)}}},
        {"classifier",
         {{"kind", toString(t.kind)},
          {"inputs", t.inputs},
          {"classes", t.classes},
          {"validation_accuracy", t.validationAccuracy},
          {"training_accuracy", t.trainingAccuracy},
          {"chosen_restart", t.chosenRestart},
          {"epochs", t.epochs},
          {"restart_accuracies", t.restartAccuracies},
          {"signs", t.signs},
          {"opencv", t.models}}},
    });
  }
  j["components"] = comps;
  json samples = json::array();
  for (const auto& d : m.depthSamples)
    samples.push_back({{"scan", d.scan},
                       {"subject", d.subject},
                       {"class", d.className},
                       {"mouth_pca", detail::vectorJson(d.mouthPca)},
                       {"dz", d.dz}});
  j["depth_samples"] = samples;
  return detail::dumpJson(j, 1) + "\n";
}

namespace {
Model parseModelBody(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e400
    throw FormatError(std::string("not a model file (corrupt JSON: ") + e.what() + ")", file);
  }
  const Reader r{{file}};
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    r.fail("format", std::string("not a model file (expected format \"") + kFormat + "\")");
  const int version = r.integer(r.at(j, "version", ""), "version", 1);
  if (version > Model::kFormatVersion)
    throw VersionError("model written by a newer version of Persona (format version " +
                           std::to_string(version) + "; this software reads up to " +
                           std::to_string(Model::kFormatVersion) + ")",
                       file, -1, "version");
  Model m;
  const json& p = r.at(j, "provenance", "");
  m.provenance.database = r.string(r.at(p, "database", "provenance."), "provenance.database");
  m.provenance.scanCount =
      r.integer(r.at(p, "scan_count", "provenance."), "provenance.scan_count", 0);
  m.provenance.subjectCount =
      r.integer(r.at(p, "subject_count", "provenance."), "provenance.subject_count", 0);
  const json& seed = r.at(p, "seed", "provenance.");
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0))
    r.fail("provenance.seed", "not a whole number >= 0");
  m.provenance.seed = seed.get<std::uint64_t>();
  m.provenance.softwareVersion =
      r.string(r.at(p, "software_version", "provenance."), "provenance.software_version");
  m.provenance.classifier = r.string(r.at(p, "classifier", "provenance."), "provenance.classifier");
  m.provenance.restarts = r.integer(r.at(p, "restarts", "provenance."), "provenance.restarts", 1);
  m.provenance.pcaVariance =
      r.number(r.at(p, "pca_variance", "provenance."), "provenance.pca_variance");
  m.provenance.classMapping =
      r.string(r.at(p, "class_mapping", "provenance."), "provenance.class_mapping");
  m.provenance.testSubjects =
      r.texts(r.at(p, "test_subjects", "provenance."), "provenance.test_subjects");
  if (p.contains("augment")) {
    const json& a = p["augment"];
    const std::string f = "provenance.augment.";
    AugmentOptions& o = m.provenance.augment;
    o.copies = r.integer(r.at(a, "copies", f), f + "copies", 1);  // present: at least one
    o.rotation = r.number(r.at(a, "rotation", f), f + "rotation");
    o.scale = r.number(r.at(a, "scale", f), f + "scale");
    o.shift = r.number(r.at(a, "shift", f), f + "shift");
    o.noise = r.number(r.at(a, "noise", f), f + "noise");
    o.lipClosure = r.number(r.at(a, "lip_closure", f), f + "lip_closure");
    try {
      o.check();
    } catch (const InvalidArgument& e) {
      r.fail(f + text::separateWords(e.field(), '_'), e.message());  // lipClosure: lip_closure
    }
  }
  const json& th = r.at(j, "thresholds", "");
  m.thresholds.l1 = r.number(r.at(th, "l1", "thresholds."), "thresholds.l1");
  m.thresholds.l2 = r.number(r.at(th, "l2", "thresholds."), "thresholds.l2");
  m.thresholds.emotionAgreement = 0.0;  // a model written before the rule: components alone
  if (th.contains("emotion_agreement")) {
    const double a = r.number(th.at("emotion_agreement"), "thresholds.emotion_agreement");
    if (const std::string bad = InterpretationThresholds::emotionAgreementProblem(a); !bad.empty())
      r.fail("thresholds.emotion_agreement", bad);
    m.thresholds.emotionAgreement = a;
  }
  const Eigen::MatrixXd ref = r.matrix(r.at(j, "reference", ""), "reference", 2);
  if (ref.rows() != ibug::kCount) r.fail("reference", "expected 68 points");
  for (Eigen::Index i = 0; i < ref.rows(); ++i) m.reference.emplace_back(ref(i, 0), ref(i, 1));
  const json& comps = r.at(j, "components", "");
  if (!comps.is_array()) r.fail("components", "not a list");
  for (std::size_t k = 0; k < comps.size(); ++k) {
    const std::string f = "components[" + std::to_string(k) + "].";
    const json& c = comps[k];
    ComponentModel cm;
    cm.component = r.string(r.at(c, "name", f), f + "name");
    const Component* table = findComponent(cm.component);
    if (!table) r.fail(f + "name", "unknown component '" + cm.component + "'");
    // The features a model was trained on: the component table's points of the software that
    // trained it, which another version may have changed (the numbers alone would not show
    // it), and the model's own context points (absent before train --mouth-nose existed).
    const int anchor = r.integer(r.at(c, "anchor", f), f + "anchor");
    const std::vector<int> points = r.integers(r.at(c, "points", f), f + "points");
    if (anchor != table->anchor || points != table->points)
      r.fail(f + (anchor != table->anchor ? "anchor" : "points"),
             "the model's " + cm.component + " features are on other landmarks (anchor " +
                 std::to_string(anchor) + ", points " + text::joinIntegers(points, " ") +
                 ") than this version computes (anchor " + std::to_string(table->anchor) +
                 ", points " + text::joinIntegers(table->points, " ") +
                 "): train the model again with this version");
    if (c.contains("context_points")) {
      const json& cp = c["context_points"];
      if (!cp.is_array()) r.fail(f + "context_points", "not a list");
      for (std::size_t i = 0; i < cp.size(); ++i) {
        const std::string field = f + "context_points[" + std::to_string(i) + "]";
        const int p = r.integer(cp[i], field, 0, ibug::kCount - 1);
        if (p == anchor || std::find(points.begin(), points.end(), p) != points.end() ||
            std::find(cm.contextPoints.begin(), cm.contextPoints.end(), p) !=
                cm.contextPoints.end())
          r.fail(field, "landmark " + std::to_string(p) +
                            " is not a point outside the component (its anchor or points, or "
                            "listed twice)");
        cm.contextPoints.push_back(p);
      }
    }
    cm.classes = r.texts(r.at(c, "classes", f), f + "classes");
    if (cm.classes.size() < 2) r.fail(f + "classes", "fewer than two classes");
    cm.trainingSamples = r.integer(r.at(c, "training_samples", f), f + "training_samples", 0);
    const Eigen::Index d = cm.featureTable().featureCount();
    const json& s = r.at(c, "standardizer", f);
    cm.standardizer.mean =
        r.vector(r.at(s, "mean", f + "standardizer."), f + "standardizer.mean", d);
    cm.standardizer.sd = r.vector(r.at(s, "sd", f + "standardizer."), f + "standardizer.sd", d);
    if ((cm.standardizer.sd.array() <= 0).any()) r.fail(f + "standardizer.sd", "not positive");
    const json& pc = r.at(c, "pca", f);
    cm.pca.mean = r.vector(r.at(pc, "mean", f + "pca."), f + "pca.mean", d);
    cm.pca.basis = r.matrix(r.at(pc, "basis", f + "pca."), f + "pca.basis", d);
    if (cm.pca.basis.rows() < 1) r.fail(f + "pca.basis", "empty");
    cm.pca.explainedVariance =
        r.vector(r.at(pc, "explained_variance", f + "pca."), f + "pca.explained_variance");
    cm.pca.explainedRatio =
        r.vector(r.at(pc, "explained_ratio", f + "pca."), f + "pca.explained_ratio");
    const json& cl = r.at(c, "classifier", f);
    const std::string g = f + "classifier.";
    TrainedClassifier& t = cm.classifier;
    try {
      t.kind = classifierKindFromString(r.string(r.at(cl, "kind", g), g + "kind"));
    } catch (const InvalidArgument& e) {
      r.fail(g + "kind", e.message());
    }
    t.inputs = r.integer(r.at(cl, "inputs", g), g + "inputs", 1);
    t.classes = r.integer(r.at(cl, "classes", g), g + "classes", 0);
    if (t.inputs != cm.pca.basis.rows()) r.fail(g + "inputs", "does not match the PCA dimension");
    if (t.classes != static_cast<int>(cm.classes.size()))
      r.fail(g + "classes", "does not match the class list");
    t.validationAccuracy = r.number(r.at(cl, "validation_accuracy", g), g + "validation_accuracy");
    t.trainingAccuracy = r.number(r.at(cl, "training_accuracy", g), g + "training_accuracy");
    t.chosenRestart = r.integer(r.at(cl, "chosen_restart", g), g + "chosen_restart", 0);
    t.epochs = r.integer(r.at(cl, "epochs", g), g + "epochs", 0);
    t.restartAccuracies = r.numbers(r.at(cl, "restart_accuracies", g), g + "restart_accuracies");
    t.signs = r.numbers(r.at(cl, "signs", g), g + "signs");
    t.models = r.texts(r.at(cl, "opencv", g), g + "opencv");
    m.components.push_back(std::move(cm));
  }
  if (j.contains("depth_samples")) {
    const json& ds = j["depth_samples"];
    if (!ds.is_array()) r.fail("depth_samples", "not a list");
    const ComponentModel* mouth = m.find("mouth");
    for (std::size_t k = 0; k < ds.size(); ++k) {
      const std::string f = "depth_samples[" + std::to_string(k) + "].";
      DepthSample d;
      d.scan = r.string(r.at(ds[k], "scan", f), f + "scan");
      d.subject = r.integer(r.at(ds[k], "subject", f), f + "subject");
      d.className = r.string(r.at(ds[k], "class", f), f + "class");
      if (!mouth) r.fail(f + "mouth_pca", "the model has no mouth component");
      d.mouthPca = r.vector(r.at(ds[k], "mouth_pca", f), f + "mouth_pca", mouth->pca.dimensions());
      d.dz = r.numbers(r.at(ds[k], "dz", f), f + "dz");
      if (!m.depthSamples.empty() && d.dz.size() != m.depthSamples.front().dz.size())
        r.fail(f + "dz", "expected " + std::to_string(m.depthSamples.front().dz.size()) +
                             " numbers, found " + std::to_string(d.dz.size()));
      m.depthSamples.push_back(std::move(d));
    }
  }
  return m;
}
}  // namespace

Model parseModel(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] { return parseModelBody(text, file); });
}

std::string modelIdentity(const Model& m) { return text::contentIdentity(serializeModel(m)); }

Model readModel(const std::filesystem::path& path) {
  const std::string text = readTextFile(path, kMaxModelFileBytes);
  Model m = parseModel(text, path.string());
  // Parse the stored OpenCV classifiers now, so a corrupt one is reported on load.
  for (const auto& c : m.components)
    ClassifierRuntime(c.classifier, path.string() + ": " + c.component);
  return m;
}

void writeModel(const std::filesystem::path& path, const Model& m) {
  writeFileAtomic(path, serializeModel(m));
}

Component ComponentModel::featureTable() const {
  const Component* table = findComponent(component);
  if (!table) throw InvalidArgument("unknown component '" + component + "'");
  for (int p : contextPoints)
    if (p < 0 || p >= ibug::kCount)
      throw InvalidArgument(component + ": context point " + std::to_string(p) +
                            " is not an iBUG landmark");
  Component c = *table;
  c.contextPoints = contextPoints;
  return c;
}

Eigen::VectorXd ComponentModel::classifierInputs(const Eigen::VectorXd& features) const {
  return pca.project(standardizer.apply(features));
}

Eigen::MatrixXd ComponentModel::classifierInputs(const Eigen::MatrixXd& rows) const {
  return pca.project(standardizer.apply(rows));
}

void scoreComponent(const ComponentModel& c, const ClassifierRuntime& runtime,
                    const Eigen::VectorXd& features, std::vector<double>& out) {
  runtime.scores(c.classifierInputs(features), out);
}

Similarity2 registerUprightToReference(const Points2& upright, const Points2& reference) {
  if (upright.size() < static_cast<std::size_t>(ibug::kCount) ||
      reference.size() < static_cast<std::size_t>(ibug::kCount))
    throw DataError("registration needs 68 landmarks, got " + std::to_string(upright.size()));
  Points2 from, to;
  for (int i : MaskTopology::kStablePoints) {
    from.push_back(upright[i]);
    to.push_back(reference[i]);
  }
  try {
    return procrustes(from, to).to_from_from;
  } catch (const InvalidArgument& e) {
    // Coinciding or non-finite stable points: a fault of the frame, not of the caller.
    throw DataError("the frame cannot be registered on its stable points: " + e.message());
  }
}

Similarity2 registerToReference(const Points2& image, const Points2& reference) {
  Points2 upright;
  upright.reserve(image.size());
  for (const auto& p : image) upright.push_back(flipImageY(p));
  return registerUprightToReference(upright, reference);
}

Points2 uprightToReferenceFrame(const Points2& upright, const Points2& reference) {
  const Similarity2 t = registerUprightToReference(upright, reference);
  Points2 out;
  out.reserve(upright.size());
  for (const auto& p : upright) out.push_back(t.apply(p));
  return out;
}

Points2 toReferenceFrame(const Points2& image, const Points2& reference) {
  Points2 upright;
  upright.reserve(image.size());
  for (const auto& p : image) upright.push_back(flipImageY(p));
  return uprightToReferenceFrame(upright, reference);
}

FrameClassifier::FrameClassifier(const Model& model, const std::string& source) : model_(model) {
  for (const auto& c : model_.components) {
    if (!findComponent(c.component))
      throw FormatError("unknown component '" + c.component + "'", source);
    table_.push_back(c.featureTable());
    runtimes_.emplace_back(c.classifier,
                           source.empty() ? c.component : source + ": " + c.component);
  }
}

Eigen::VectorXd FrameClassifier::componentCoordinates(std::size_t k, const Points2& points,
                                                      const Points2& neutral) const {
  const ComponentModel& c = model_.components.at(k);
  return c.classifierInputs(componentFeatures(table_[k], points, neutral));
}

void FrameClassifier::componentScores(std::size_t k, const Points2& points, const Points2& neutral,
                                      std::vector<double>& out) const {
  scoreComponent(model_.components.at(k), runtimes_[k],
                 componentFeatures(table_[k], points, neutral), out);
}

std::vector<ComponentResult> FrameClassifier::classifyRegistered(const Points2& points,
                                                                 const Points2& neutral) const {
  std::vector<ComponentResult> out;
  for (std::size_t k = 0; k < model_.components.size(); ++k) {
    ComponentResult r;
    r.component = model_.components[k].component;
    r.classes = model_.components[k].classes;
    componentScores(k, points, neutral, r.scores);
    out.push_back(std::move(r));
  }
  interpretFrame(model_, out);
  return out;
}

std::vector<ComponentResult> FrameClassifier::classifyImage(const Points2& pixels,
                                                            const Points2& neutralPixels) const {
  return classifyRegistered(toReferenceFrame(pixels, model_.reference),
                            toReferenceFrame(neutralPixels, model_.reference));
}

}  // namespace persona
