#pragma once
// A trained action-unit model: everything `persona classify` and the Persona stages need
// to turn a landmark frame into per-component classes. Stored as one versioned JSON file
// (format "persona-model"), documented in README.md ("Model file").
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/geometry/procrustes.h"
#include "persona/learn/augment.h"
#include "persona/learn/classifier.h"
#include "persona/learn/features.h"

namespace persona {

struct ComponentModel {
  std::string component;             // Component::name
  std::vector<std::string> classes;  // the classes learnt, "N" first (dropped ones absent)
  Standardizer standardizer;         // of the raw anchored displacements
  Pca pca;                           // of the standardised features
  TrainedClassifier classifier;      // on the PCA coordinates
  int trainingSamples = 0;
  std::vector<int> contextPoints;  // Component::contextPoints it was trained with

  // The component table's entry with this model's context points: what its features are
  // computed from (componentFeatures). InvalidArgument for a name not in the table.
  Component featureTable() const;

  // Standardise, then project on the PCA: the classifier's inputs for raw component
  // features (one vector, or one sample per row). Training and classification both call it.
  Eigen::VectorXd classifierInputs(const Eigen::VectorXd& features) const;
  Eigen::MatrixXd classifierInputs(const Eigen::MatrixXd& rows) const;
};

// φ per class of one raw feature vector of component 'c': classifierInputs(), then the
// classifier's scores ('runtime' must be built from c.classifier).
void scoreComponent(const ComponentModel& c, const ClassifierRuntime& runtime,
                    const Eigen::VectorXd& features, std::vector<double>& out);

struct Provenance {
  std::string database;  // the work folder (or data set) trained on
  int scanCount = 0;     // scans used (train + validation + test)
  int subjectCount = 0;
  std::uint64_t seed = 0;
  std::string softwareVersion;  // PERSONA_VERSION_STRING of the writer
  std::string classifier;       // "mlp" or "svm"
  int restarts = 0;
  double pcaVariance = 0.0;               // explained-variance target used to choose PCA dimensions
  std::string classMapping;               // "region" or "action" (ClassMapping)
  std::vector<std::string> testSubjects;  // held out from training ("bs007", ...)
  // The training's augmentation (train --augment; copies 0: none, and the file has no
  // "augment", as models written before it was recorded).
  AugmentOptions augment;
};

// One training scan's depth, so that 3D control masks built from 2D video frames get a
// plausible z (thesis §4.2.3, Table 4.2): the z offsets of the scan's registered mask from
// its subject's neutral, found by the scan's mouth PCA coordinates.
struct DepthSample {
  std::string scan;          // stem, e.g. "bs003_LFAU_12_0"
  int subject = 0;           // Bosphorus subject number
  std::string className;     // the scan's class ("LFAU_12", "N", "E_HAPPY")
  Eigen::VectorXd mouthPca;  // its mouth features on the model's mouth PCA (model.find("mouth"))
  // Per control-mask vertex (the standard mask's order, 95): z of the scan's registered mask
  // minus the mean z of its subject's neutral masks, mm in the mask frame, rounded to 1e-4.
  std::vector<double> dz;
};

struct Model {
  // Version 1 throughout: depth_samples was added as an optional field (older readers
  // ignore it, files without it read as a model without depth samples).
  static constexpr int kFormatVersion = 1;
  std::vector<ComponentModel> components;  // trained components only
  // Mean neutral shape of the training subjects, 68 iBUG points, x, y in the mask frame:
  // the reference that frames are registered to.
  Points2 reference;
  InterpretationThresholds thresholds;
  Provenance provenance;
  // The training and validation subjects' scans (not the held-out test subjects'), in
  // dataset order; empty when the masks had no derived vertices or the mouth was not trained.
  std::vector<DepthSample> depthSamples;

  const ComponentModel* find(std::string_view component) const;
};

std::string serializeModel(const Model& m);
// The model's identity: "fnv1a64:" and 16 hex digits of the FNV-1a hash of serializeModel(m)
// (the same content gives the same identity whatever the file's name or formatting).
std::string modelIdentity(const Model& m);
// FormatError naming the file (and field) for malformed content; VersionError when the
// file was written by a newer format version.
Model parseModel(const std::string& text, const std::string& fileNameForErrors);
Model readModel(const std::filesystem::path& path);
void writeModel(const std::filesystem::path& path, const Model& m);  // atomic

// mask_from_image: image pixels, y flipped (flipImageY), mapped onto the reference by a 2D
// similarity fitted on the six stable points MaskTopology::kStablePoints, the points that
// preprocessing registers scans to K0 on (docs/architecture.md, "One registration
// convention"). DataError for fewer than 68 points or stable points that coincide.
Similarity2 registerToReference(const Points2& imagePoints, const Points2& reference);
// All points of a frame in the mask frame: registerToReference() applied to each.
Points2 toReferenceFrame(const Points2& imagePoints, const Points2& reference);
// The same fit for points already y up (flipImageY applied, or frontalize()d by a head pose:
// persona/learn/pose.h), and all of them mapped by it.
Similarity2 registerUprightToReference(const Points2& uprightPoints, const Points2& reference);
Points2 uprightToReferenceFrame(const Points2& uprightPoints, const Points2& reference);

// One frame's components interpreted together (interpretFace() with the model's classes
// and thresholds): 'results[k]' holds component k's 'scores' and receives its
// 'interpretation'. The one rule build, drive, classify and classify-track read frames by.
template <class Result>
void interpretFrame(const Model& model, std::vector<Result>& results) {
  std::vector<const std::vector<double>*> scores;
  std::vector<const std::vector<std::string>*> classes;
  for (std::size_t k = 0; k < results.size(); ++k) {
    scores.push_back(&results[k].scores);
    classes.push_back(&model.components.at(k).classes);
  }
  const std::vector<Interpretation> in = interpretFace(scores, classes, model.thresholds);
  for (std::size_t k = 0; k < results.size(); ++k) results[k].interpretation = in[k];
}

struct ComponentResult {
  std::string component;
  std::vector<std::string> classes;
  std::vector<double> scores;  // φ per class
  Interpretation interpretation;
};

// Classifies frames with a model. Construction loads the stored classifiers (FormatError
// naming 'sourceForErrors' when one is corrupt). Thread-safe.
class FrameClassifier {
 public:
  explicit FrameClassifier(const Model& model, const std::string& sourceForErrors = {});
  const Model& model() const { return model_; }

  // Both point sets are 68 iBUG points already in the mask frame (x, y).
  std::vector<ComponentResult> classifyRegistered(const Points2& points,
                                                  const Points2& neutral) const;
  // Image pixels (y down), each set registered to the reference first.
  std::vector<ComponentResult> classifyImage(const Points2& pixels,
                                             const Points2& neutralPixels) const;
  // A component's PCA coordinates (index into model().components): its features,
  // standardised and projected, as the classifier sees them.
  Eigen::VectorXd componentCoordinates(std::size_t component, const Points2& points,
                                       const Points2& neutral) const;
  // Scores of one component (index into model().components) into 'out'.
  void componentScores(std::size_t component, const Points2& points, const Points2& neutral,
                       std::vector<double>& out) const;

 private:
  Model model_;
  std::vector<ClassifierRuntime> runtimes_;
  std::vector<Component> table_;  // ComponentModel::featureTable() of each component
};

}  // namespace persona
