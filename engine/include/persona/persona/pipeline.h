#pragma once
// The Persona stages as `persona neutral`, `persona build` and `persona drive` run them on
// files, for every front end (the CLI commands and the studio's Pipeline call these, so both
// give the same result), and a track's frames projected into a component's first two
// principal components (the studio's Training view).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/model.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"
#include "persona/persona/neutral.h"
#include "persona/persona/persona.h"
#include "persona/track/corrections.h"
#include "persona/track/track.h"

namespace persona {

// The registration reference without a model: x, y of K0's 68 iBUG vertices (the mask frame).
Points2 standardReference();

// `persona neutral`: per face of the track (or only face 'face' when >= 0; InvalidArgument
// naming the track when it has no such face) its neutral by 'choice', its frames registered
// by 'mode' to 'reference'. A face without a tracked frame has no estimate.
struct FaceNeutral {
  int id = 0;
  std::string label;
  int tracked = 0;
  std::optional<NeutralEstimate> estimate;
};
std::vector<FaceNeutral> estimateTrackNeutrals(const Track& track, const std::string& trackFile,
                                               const Points2& reference, int face,
                                               const NeutralChoice& choice, Registration mode);

// The track file with the landmark corrections applied (correctTrack()), or as it is without
// corrections: what build and drive work on.
Track readCorrectedTrack(const std::filesystem::path& trackFile,
                         const TrackCorrections* corrections);
// The user's track as the keyframes were driven from it: with the corrections they record.
Track readKeyframesTrack(const std::filesystem::path& trackFile, const DriveResult& keyframes);

// `persona build`: reads the model and the track (corrected first when `corrections` is given,
// `persona build --corrections`), builds (options.modelPath and trackPath are set to the files
// when empty); nothing is written (writePersona()).
BuildResult buildPersonaFromFiles(const std::filesystem::path& modelFile,
                                  const std::filesystem::path& trackFile, BuildOptions options,
                                  const Progress& progress = {},
                                  const TrackCorrections* corrections = nullptr);

// `persona drive` and `persona evaluate`: reads the model, the Persona (checked to be built
// with that model) and the user's track, and drives (options.personaPath and trackPath, which
// the keyframes record, are set to the files when empty); nothing is written (writeKeyframes()).
// `corrections` as for build; the result records them (DriveResult::corrections).
struct DrivenFiles {
  Model model;
  Persona persona;
  DriveResult result;
};
DrivenFiles driveFromFiles(const std::filesystem::path& modelFile,
                           const std::filesystem::path& personaFile,
                           const std::filesystem::path& trackFile, DriveOptions options,
                           const Progress& progress = {},
                           const TrackCorrections* corrections = nullptr);

// Every frame of face 'face' (-1: the only face) in the first two principal components of the
// classifier's component 'component' (index into the model's components): the frame and its
// neutral ('choice', as build and drive take it: estimateNeutral on 2D registration)
// registered to the model's reference, then FrameClassifier::componentCoordinates; nothing
// for untracked frames. One entry per frame of the face, in its order.
struct ProjectedFrame {
  int index = 0;  // the frame's index in the video
  std::optional<Eigen::Vector2d> pcs;
};
std::vector<ProjectedFrame> projectTrack(const FrameClassifier& classifier, std::size_t component,
                                         const Track& track, const std::string& trackFile, int face,
                                         const NeutralChoice& choice);

}  // namespace persona
