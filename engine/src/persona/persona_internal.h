#pragma once
// What building and driving share: choosing a face, and per frame registration,
// classification, mouth PCA coordinates and depth samples. Private to the persona layer.
#include <memory>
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

// The optional "registration" key of Persona and keyframes files: "2d" when absent.
inline std::string readRegistrationName(const JsonFields& r, const nlohmann::json& j) {
  if (!j.contains("registration")) return std::string(toString(Registration::Image2D));
  const std::string name = r.string(j["registration"], "registration");
  try {
    registrationFromString(name);
  } catch (const InvalidArgument& e) {
    r.fail("registration", e.what());
  }
  return name;
}

// A recovered FaceShape as Persona and keyframes files hold it (key "shape"; written only when
// recovered, so its reader sets recovered).
inline nlohmann::json faceShapeJson(const FaceShape& s) {
  return {{"source", toString(ShapeSource::Motion)},
          {"frames", s.frames},
          {"spread_deg", s.spreadDegrees},
          {"rms_px", s.rms},
          {"depth_change_mm", s.depthChange},
          {"held_out_rms_px", s.heldOutRms},
          {"held_out_k0_depth_rms_px", s.heldOutK0DepthRms},
          {"points", pointsJson(s.points)}};
}
inline FaceShape readFaceShape(const JsonFields& r, const nlohmann::json& j,
                               const std::string& field) {
  const std::string f = field + ".";
  FaceShape s;
  const std::string source = r.string(r.at(j, "source", f), f + "source");
  if (source != toString(ShapeSource::Motion))
    r.fail(f + "source", "unknown source '" + source + "'");
  s.recovered = true;
  s.frames = r.wholeNumber(r.at(j, "frames", f), f + "frames", 0);
  s.spreadDegrees = r.number(r.at(j, "spread_deg", f), f + "spread_deg");
  s.rms = r.number(r.at(j, "rms_px", f), f + "rms_px");
  s.depthChange = r.number(r.at(j, "depth_change_mm", f), f + "depth_change_mm");
  s.heldOutRms = r.number(r.at(j, "held_out_rms_px", f), f + "held_out_rms_px");
  s.heldOutK0DepthRms =
      r.number(r.at(j, "held_out_k0_depth_rms_px", f), f + "held_out_k0_depth_rms_px");
  s.points = r.pointList<3, Points3>(r.at(j, "points", f), f + "points", ibug::kCount);
  return s;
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
// 'registered': per frame of the face its points in the mask frame (registerFace()).
Analysis analyse(const FrameClassifier& classifier, const FaceTrack& face,
                 std::vector<Points2> registered, const Points2& neutral, const MaskBuilder& masks,
                 DepthPolicy policy, const std::string& modelFile, const Progress& progress,
                 int smoothWindow = 1, int depthSubjects = 1);

// The face's own neutral shape (docs/method.md departure 24): shapeFromMotion() on the image
// points of the frames classified N in every component, K0's iBUG vertices the prior.
// Standard: not tried. Not recovered: 'note' says why ("K0's depth, no shape from head motion:
// <reason>"), and with Motion that is a DataError naming 'who' instead.
FaceShape recoverShape(const FaceTrack& face, const Analysis& a, ShapeSource source,
                       const std::string& who);

// What build and drive do first with a face: register its frames ('registration'), find its
// neutral, classify every frame (analyse()), and recover its own shape ('shape'). When the
// shape is recovered and the registration is 3D, the frames are registered again with that
// shape instead of K0 (the pose and the frontalisation), and the neutral and the
// classification redone on them. The masks (analysis.masks) take the recovered depth.
struct FaceOptions {
  Registration registration = Registration::Image2D;
  ShapeSource shape = ShapeSource::Auto;
  NeutralChoice neutral;
  double neutralMaxSpread = 5.0;
  DepthPolicy depth = DepthPolicy::PerClassSubject;
  int smoothWindow = 1, depthSubjects = 1;
  std::string modelFile, who;  // for messages: "the model" / "the actor", "the user"
};
struct FaceAnalysis {
  NeutralEstimate neutral;
  FaceShape shape;
  std::unique_ptr<MaskBuilder> masks;  // analysis.masks points here
  Analysis analysis;
};
FaceAnalysis analyseFace(const FrameClassifier& classifier, const FaceTrack& face,
                         const VideoInfo& video, const FaceOptions& options,
                         const Progress& progress);

}  // namespace persona::detail
