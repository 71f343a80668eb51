#pragma once
// What building and driving share: choosing a face, and per frame registration,
// classification, mouth PCA coordinates and depth samples. Private to the persona layer.
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "persona/core/progress.h"
#include "persona/learn/model.h"
#include "persona/persona/build.h"
#include "persona/track/track.h"

namespace persona::detail {

// The "rule" and "frames" of a "neutral" object, as Persona and keyframes files hold them.
inline void readNeutralRule(const JsonFields& r, const nlohmann::json& n, NeutralInfo& out) {
  out.rule = r.string(r.at(n, "rule", "neutral."), "neutral.rule");
  const nlohmann::json& frames = r.at(n, "frames", "neutral.");
  if (!frames.is_array()) r.fail("neutral.frames", "not a list");
  for (std::size_t i = 0; i < frames.size(); ++i)
    out.frames.push_back(r.wholeNumber(frames[i], "neutral.frames[" + std::to_string(i) + "]", 0));
}

// The face with this id (-1: the only face). InvalidArgument naming the track otherwise.
const FaceTrack& selectFace(const Track& track, int id, const std::string& trackFile);

struct ComponentScores {
  std::vector<double> scores;
  Interpretation interpretation;
};

struct FrameAnalysis {
  int index = 0;
  double time = 0.0;
  bool tracked = false;
  Points2 registered;                    // 68, mask frame
  Points2 derived;                       // the 95 mask vertices' x, y (derivation rules)
  std::vector<ComponentScores> results;  // the model's components, in order (tracked frames)
  Eigen::VectorXd mouthPca;              // when the mouth is known
};

struct Analysis {
  const Model* model = nullptr;
  const MaskBuilder* masks = nullptr;
  std::vector<FrameAnalysis> frames;  // one per frame of the face
  // Per frame: the mean of the depth samples chosen (MaskBuilder::chooseDepthSamples).
  std::vector<std::optional<DepthSample>> depth;
  // The 3D mask of frame f for component k (Table 4.2); 'depthScan' gets the stem of the
  // depth sample used, or of the samples averaged joined by '+' ("" for upper-face components).
  Points3 mask(std::size_t f, std::size_t k, std::string* depthScan = nullptr) const;
};

// InvalidArgument naming 'modelFile' when a lower-face class occurs and the model has no
// depth samples. Reports progress per frame; throws Cancelled when asked to stop.
// smoothWindow > 1 (odd): the registered points are first averaged over a centred window of
// that many frames within each run of consecutive tracked frames (clipped at its ends).
// depthSubjects: MaskBuilder::chooseDepthSamples' subjects.
Analysis analyse(const FrameClassifier& classifier, const FaceTrack& face, const Points2& neutral,
                 const MaskBuilder& masks, DepthPolicy policy, const std::string& modelFile,
                 const Progress& progress, int smoothWindow = 1, int depthSubjects = 1);

}  // namespace persona::detail
