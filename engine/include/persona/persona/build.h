#pragma once
// Building an actor's Persona from a landmark track (method.md stage 2; thesis §4.2):
// per frame and component, register to the model's reference, classify, interpret (unknown
// frames are skipped), construct the frame's 3D control mask (Table 4.2), collect the masks
// per class with their source frame, and prune near-duplicates (modified Hausdorff distance
// below l3).
#include <optional>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/model.h"
#include "persona/persona/persona.h"
#include "persona/track/track.h"

namespace persona {

// Which frames give a person's neutral.
struct NeutralChoice {
  // Auto: the robust rule of persona/persona/neutral.h (estimateAutoNeutral).
  enum class Kind { Frame, FirstSecond, Auto };
  Kind kind = Kind::FirstSecond;
  int frame = 0;  // Kind::Frame: the frame index
  // "first-second", "auto" or a frame index ("12"); InvalidArgument naming the value otherwise.
  static NeutralChoice parse(const std::string& text);
};

// How a frame's points are brought to the mask frame (neutral.h registerFace()).
enum class Registration {
  Image2D,  // toReferenceFrame: the y flip and a 2D similarity on the stable points
  Pose3D,   // toReferenceFrame3D: frontalised by the head pose first
};
std::string_view toString(Registration r);  // "2d", "3d"
Registration registrationFromString(std::string_view s);

// Where a face's masks take their neutral depth from (docs/method.md departure 24).
enum class ShapeSource {
  Standard,  // K0's depth (the thesis)
  // The face's own shape recovered from its head turning (shapeFromMotion() on the frames
  // classified neutral in every component) when the head turns enough; K0's otherwise.
  Auto,
  Motion,  // the same, and DataError naming the reason when it cannot be recovered
};
std::string_view toString(ShapeSource s);  // "standard", "auto", "head-motion"
ShapeSource shapeSourceFromString(std::string_view s);

// The neutral of a face, in the mask frame, and how steady its frames were.
struct NeutralEstimate {
  NeutralInfo info;
  // First second only: the frames with a point farther from its per-point median than
  // maxSpreadPercent of the outer-eye-corner distance (36–45) of the median, and the largest
  // such distance over the window. A warning line when not empty.
  std::vector<int> unsteadyFrames;
  double spread = 0.0;  // largest point departure over the window, % of the eye-corner distance
  std::string warning;  // "" or one line naming the frames and the spread
  // Auto only (NeutralChoice::Kind::Auto): how sure the rule is, in [0, 1], and whether the
  // chosen frames look like a neutral at all (neutral.h); a warning line when not.
  double confidence = 1.0;
  bool plausible = true;
  // The chosen frames' mean point motion per frame, inner-lip gap and RMS distance to the
  // face's median shape, % of the eye-corner distance (auto; the gap for every rule).
  double motion = 0.0, lipGap = 0.0, distance = 0.0;
};

// The per-point median of the successful frames of the face's first tracked second (time
// below the first successful frame's time + 1 s), the given frame, or the auto rule
// (neutral.h), on frames registered in 2D (toReferenceFrame); neutral.h has the same with
// frames registered by head pose. 'maxSpreadPercent' is the point departure beyond which a frame of
// the first second is reported as not neutral (tracker jitter stays near 1 %, a smile's mouth
// corners move 5–10 %). InvalidArgument (one line) when the frame is absent or
// failed, or the face has no successful frame.
NeutralEstimate estimateNeutral(const FaceTrack& face, const Points2& reference,
                                const NeutralChoice& choice, double maxSpreadPercent = 5.0);

// How lower-face masks get their depth offsets Δz from the model's depth samples.
enum class DepthPolicy {
  // One database subject per mouth class across all frames (method.md, limitation 1): the
  // subject whose scans of the class are nearest, summed over the class's frames, to the
  // frames' mouth PCA vectors; each frame then takes that subject's nearest scan of the class.
  // With several depth subjects (BuildOptions::depthSubjects = n), the n subjects of least
  // summed distance, and each frame's Δz is the mean of their nearest scans' (method.md,
  // departure 23): the class's depth of an average of people instead of one stranger's.
  PerClassSubject,
  // The thesis as written: each frame takes the nearest scan of the class of any subject.
  NearestScan,
};
std::string_view toString(DepthPolicy p);  // "per-class-subject", "nearest-scan"
DepthPolicy depthPolicyFromString(std::string_view s);

// Builds 3D control masks from registered frames (thesis §4.2.3, Table 4.2): x, y of
// vertices 0..67 from the points and of the derived vertices by the standard mask's rules
// (MaskTopology::derive2D); z from K0, plus, for a lower-face component's class, the depth
// offsets Δz of a depth sample on the lower-face vertices (jaw, lips, and derived vertices
// whose rules use only jaw, lip and lower-nose points).
class MaskBuilder {
 public:
  // 'shape' recovered: the neutral depth of the face's own shape (maskFromFace3D of its 68
  // points, the rule K0 is made by from the mean face) in place of K0's; otherwise K0's.
  explicit MaskBuilder(const Model& model, const FaceShape* shape = nullptr);
  // Δz is applied on these vertices (standard mask order).
  const std::vector<bool>& lowerFaceVertices() const { return lower_; }
  // The neutral depth only (K0's, or the face's own shape's).
  Points3 upperFaceMask(const Points2& registered68) const;
  // The neutral depth plus the sample's Δz on the lower-face vertices.
  Points3 lowerFaceMask(const Points2& registered68, const DepthSample& sample) const;
  // The same from the 95 vertices' x, y already derived (MaskTopology::derive2D); 'sample'
  // nullptr: the neutral depth only.
  Points3 fromDerived(const Points2& derived, const DepthSample* sample) const;

  // Chooses depth samples for each frame of a sequence: 'mouthClass[f]' the principal mouth
  // class c1 of frame f ("" when the mouth was unknown: none), 'mouthPca[f]' its mouth PCA
  // coordinates. Returns per frame indices into model.depthSamples whose Δz the frame's mask
  // averages (empty: none): one with NearestScan, min(subjects, the class's subjects) with
  // PerClassSubject, the chosen subjects' order (nearest first). InvalidArgument naming the
  // class when the model has no depth sample of a class that occurs.
  std::vector<std::vector<int>> chooseDepthSamples(const std::vector<std::string>& mouthClass,
                                                   const std::vector<Eigen::VectorXd>& mouthPca,
                                                   DepthPolicy policy, int subjects = 1) const;
  // 'samples' averaged into one: Δz the mean, scan the stems joined by '+', subject and mouth
  // PCA vector those of the first; none when 'samples' is empty.
  std::optional<DepthSample> meanDepthSample(const std::vector<int>& samples) const;

 private:
  const Model& model_;
  ClassMapping mapping_;
  std::vector<bool> lower_;
  std::vector<double> neutralZ_;  // per vertex
};

// What a component's vertices are when masks are compared (pruning, selection): the
// component's points and its anchor, in the standard mask's order.
std::vector<int> componentVertices(const Component& c);

// Absolute l3 (mm) per component: fraction × the component's reference distance.
double referenceDistance(const Component& c, const Points2& neutral68);

// One mask removed by pruning, and why.
struct PruneRemoval {
  std::string component, label;
  int index = 0;  // in the class's mask list before pruning
  SourceFrame source;
  SourceFrame keptSource;  // the kept mask it is too near to
  double distance = 0.0;   // symmetric MHD (3D, the component's vertices), mm
  double l3 = 0.0;         // mm
};

// Greedy in frame order: a mask is removed when its symmetric modified Hausdorff distance
// (max of both directions; 3D, over componentVertices) to a mask kept before it in the same
// class is strictly below l3 (a distance equal to l3 keeps it). 'l3Fraction' > 0 of each
// component's referenceDistance; InvalidArgument otherwise. dryRun: report, change nothing.
// merge: each kept mask then becomes the vertex-wise mean of itself and the masks removed
// against it (its source, score and depth scan stay those of the kept frame), so a kept mask
// stands for its near-duplicates instead of being one noisy member of them.
std::vector<PruneRemoval> prunePersona(Persona& p, double l3Fraction, bool dryRun = false,
                                       bool merge = false);
// The same for one component's classes with an absolute l3 (mm).
std::vector<PruneRemoval> pruneComponent(PersonaComponent& c, double l3, bool dryRun = false,
                                         bool merge = false);

struct BuildOptions {
  int face = -1;  // face id; -1: the track's only face (InvalidArgument when it has several)
  NeutralChoice neutral;
  double neutralMaxSpread = 5.0;  // % of the eye-corner distance (estimateNeutral)
  DepthPolicy depth = DepthPolicy::PerClassSubject;
  int depthSubjects = 1;  // PerClassSubject: subjects whose Δz are averaged (departure 23)
  bool prune = true;
  double l3Fraction = 0.05;
  bool mergePruned = true;  // prunePersona's merge (method.md departure 15)
  // Temporal smoothing of the actor's registered points before classification and mask
  // construction: a centred moving average over this many frames (odd; clipped at the ends
  // of each run of tracked frames); 1: none (the thesis). Method.md departure 16.
  int smoothWindow = 5;
  Registration registration = Registration::Image2D;
  ShapeSource shape = ShapeSource::Auto;
  std::string trackPath, modelPath;  // recorded in the Persona
  void check() const;
};

struct BuildResult {
  Persona persona;
  std::vector<PruneRemoval> removed;
  std::vector<std::string> warnings;  // neutral spread, skipped components
  int unknownFrames = 0;              // component-frames skipped as unknown
};

// InvalidArgument (one line) for a face that is not in the track, a model without depth
// samples (trained before they were stored), an unusable neutral.
BuildResult buildPersona(const FrameClassifier& classifier, const Track& track,
                         const BuildOptions& options, const Progress& progress = {});

}  // namespace persona
