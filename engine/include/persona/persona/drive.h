#pragma once
// Driving an actor's Persona from a user's landmark track (method.md stage 3; thesis §4.3):
// the user's neutral (per-point median of the first second, or a given frame), per frame and
// component registration and classification, the mask of the Persona's class with the
// smallest modified Hausdorff distance to the user's points, the composite → simple
// fallback, no keyframe where nothing matches. Keyframes trace back to the actor's frames.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/model.h"
#include "persona/persona/build.h"
#include "persona/persona/persona.h"
#include "persona/track/corrections.h"
#include "persona/track/track.h"

namespace persona {

struct DriveOptions {
  int face = -1;  // the user's face id; -1: the track's only face
  NeutralChoice neutral;
  double neutralMaxSpread = 5.0;
  // For the user's own masks (K_U); with PerClassSubject, as many depth subjects averaged as
  // the Persona's masks had (Persona::depthSubjects).
  DepthPolicy depth = DepthPolicy::PerClassSubject;
  // How the user's points are compared with a Persona mask (both anchored on the
  // component's anchor, x, y only):
  //   Retargeted (default): the user's displacement from their neutral added to the actor's
  //     neutral, so that the choice follows the expression and not the two faces' shapes;
  //   Direct: the user's registered points as they are (the thesis).
  enum class Match { Retargeted, Direct };
  Match match = Match::Retargeted;
  // Temporal smoothing of the user's registered points before classification, matching and
  // the user's own masks K_U, as build smooths the actor's (odd; default 5 as build's, 1: none,
  // the thesis). A centred window: it reads the frames after each frame, as a whole track
  // allows (a live source would need a causal one).
  int smoothWindow = 5;
  // The user's registration, and where the user's own masks K_U take their neutral depth
  // from (build.h; the user's shape from head motion as the actor's).
  Registration registration = Registration::Image2D;
  ShapeSource shape = ShapeSource::Auto;
  std::string personaPath, trackPath;  // recorded in the keyframes
  void check() const;
};
std::string_view toString(DriveOptions::Match m);  // "retargeted", "direct"
DriveOptions::Match matchFromString(std::string_view s);

// One component of one user frame.
struct DrivenComponent {
  std::string component;
  Interpretation::Kind kind = Interpretation::Kind::Unknown;
  std::string label;         // the user's class ("" when unknown)
  double score = 0.0;        // φ of c1
  std::string matchedClass;  // the Persona class used ("" when nothing matched)
  bool fallback = false;     // composite absent, its simple class c1 used
  int maskIndex = -1;        // into the Persona class's masks; -1: no match
  double distance = 0.0;     // MHD of the chosen mask to the user's points (mm)
  Points3 mask;              // the chosen mask (95, K0 frame); empty when no match
  SourceFrame source;        // the actor's frame of the chosen mask
  Points3 userMask;          // K_U: the user's own mask by the same construction (thesis
                             // §4.2.3); empty when the component is unknown
  bool matched() const { return maskIndex >= 0; }
};

struct DrivenFrame {
  int index = 0;
  double time = 0.0;
  bool tracked = false;                     // the user's face was found
  std::vector<DrivenComponent> components;  // the model's components, in order (empty if untracked)
  bool keyframe() const;                    // at least one component matched
};

struct DriveResult {
  std::string modelIdentity, personaPath, trackPath, video;
  std::string personaIdentity;  // personaIdentity() of the Persona driven
  double fps = 0.0;             // the user's video (0 when the track does not say)
  int face = 0;
  DriveOptions::Match match = DriveOptions::Match::Retargeted;
  int smoothWindow = 1;  // DriveOptions::smoothWindow (files written before it record 1)
  // DriveOptions::registration ("registration", written only for 3d) and the user's shape
  // ("user.shape", written only when recovered).
  Registration registration = Registration::Image2D;
  FaceShape userShape;
  // The hand corrections applied to the user's track before driving (drive --corrections, the
  // studio's Track mode), recorded in the keyframes so that whoever reads them (preview,
  // drive again) works on the same points; none when the track was used as it is.
  std::optional<TrackCorrections> corrections;
  std::vector<std::string> components;  // the model's components, in order
  NeutralInfo neutral;                  // the user's
  std::vector<std::string> warnings;
  std::vector<DrivenFrame> frames;  // every frame of the user's face, in order
  int keyframeCount() const;
};

// InvalidArgument (one line) when the Persona was built with another model, or the face /
// neutral is unusable.
DriveResult drive(const FrameClassifier& classifier, const Persona& persona, const Track& userTrack,
                  const DriveOptions& options, const Progress& progress = {});

// Dense per-frame masks from the keyframes: per component, frames between two keyframes of
// that component are linearly interpolated by frame index, frames before the first and after
// the last hold the nearest keyframe, a component without any keyframe holds the actor's
// neutral mask. blendWindow > 1 then averages each component's masks over a centred window of
// that many frames (clipped at the ends), so class switches do not pop.
//
// denseWeights() says how: per frame and component, the keyframes (indices into
// DriveResult::frames, each a keyframe of that component) whose chosen masks the dense mask
// mixes, with weights summing to 1, in frame order; none when the component has no keyframe.
// densify() computes its masks from them, and glTF exports animate morph weights with them.
struct KeyframeWeight {
  std::size_t frame = 0;
  double weight = 0.0;
};
using DenseWeights = std::vector<std::vector<std::vector<KeyframeWeight>>>;  // [frame][component]
DenseWeights denseWeights(const DriveResult& r, int blendWindow = 0);

struct DenseComponent {
  Points3 mask;
  bool keyframe = false;  // this frame is a keyframe of the component
};
struct DenseFrame {
  int index = 0;
  double time = 0.0;
  std::vector<DenseComponent> components;  // DriveResult's component order
  // The whole face (composeFace() of the components' masks).
  Points3 face;
};
std::vector<DenseFrame> densify(const DriveResult& r, const Persona& persona, int blendWindow = 0);

// The whole face from one 95-vertex mask per component (in `components`' order): x, y of
// vertices 0..67 from the component owning the point (mouth for all points outside the eyes
// and brows), derived vertices re-derived by the standard mask's rules, z from the mouth's
// mask (K0's z plus Δz on the lower face); `neutral` stands in for a missing mouth. Linear in
// the masks: a face made of one component's mask and the neutral elsewhere is that
// component's share of the displacement.
Points3 composeFace(const std::vector<std::string>& components,
                    const std::vector<const Points3*>& masks, const Points3& neutral);

// Keyframes file (format "persona-keyframes", version 1; README.md): the Persona's identity,
// every frame of the user's face with its per-component classes and scores, and the
// keyframes, each with its matched components and their masks. Atomic.
std::string serializeKeyframes(const DriveResult& r);
void writeKeyframes(const std::filesystem::path& path, const DriveResult& r);
// The counts a reader needs back (for tests and summaries): FormatError / VersionError.
struct KeyframesSummary {
  int version = 0;
  int frames = 0, keyframes = 0;
  std::string modelIdentity;
  std::string trackPath;  // the user's track it was driven from
};
KeyframesSummary readKeyframesSummary(const std::filesystem::path& path);
// The keyframes file read back as the DriveResult it was written from (the users' own masks
// K_U are not stored, so they stay empty): FormatError naming the file and field for
// malformed or truncated content, VersionError for a newer version, FormatError saying to
// drive again for a file written before keyframes recorded their frames and Persona.
DriveResult parseKeyframes(const std::string& text, const std::string& fileNameForErrors);
DriveResult readKeyframes(const std::filesystem::path& path);
// persona::Error (one line) naming both identities when the keyframes were driven from
// another Persona (or another pruning of it).
void checkSamePersona(const DriveResult& keyframes, const Persona& p,
                      const std::string& keyframesFile, const std::string& personaFile);
// FormatError naming the keyframes file unless `userTrack` is the track they were driven from:
// it has the keyframes' face with as many frames, and every keyframe is a tracked frame of it.
void checkKeyframesTrack(const DriveResult& keyframes, const Track& userTrack,
                         const std::string& keyframesFile);

// CSV, one row per frame of the dense output: frame, time, then per component its class,
// score and whether the frame is a keyframe of it, then x, y, z of the face's 95 vertices.
std::string denseCsv(const DriveResult& r, const std::vector<DenseFrame>& dense);

}  // namespace persona
