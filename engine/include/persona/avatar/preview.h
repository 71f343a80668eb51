#pragma once
// The side-by-side preview of a drive (`persona preview`): per user frame the user's video
// frame with landmarks and per-component classes, the actor's source frame the Persona
// chose (with its class), the avatar deformed by the dense per-frame mask, optionally the
// avatar driven by the user's own mask K_U, and a timeline strip of classes and gaps.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "persona/avatar/default_avatar.h"
#include "persona/core/progress.h"
#include "persona/persona/drive.h"
#include "persona/persona/persona.h"
#include "persona/track/track.h"

namespace persona::avatar {

struct PreviewOptions {
  bool avatarOnly = false;       // only the avatar pane(s) and the timeline
  bool compareUserMask = false;  // also the avatar driven by K_U, beside the Persona's
  int paneHeight = 320;          // every pane is scaled to this height (px)
  int blend = 0;                 // densify()'s blend window
  std::vector<int> frames;       // user frame indices to draw; empty: all
  void check() const;            // InvalidArgument naming the member
};

struct PreviewInputs {
  const Persona* persona = nullptr;
  const DriveResult* keyframes = nullptr;  // readKeyframes(), checked against the Persona
  const Track* userTrack = nullptr;
  std::filesystem::path userVideo;
  std::filesystem::path actorVideo;  // empty: the video named in the Persona
  const BoundAvatar* avatar = nullptr;
};

struct PreviewSummary {
  int frames = 0;  // frames written
  int width = 0, height = 0;
  bool cancelled = false;  // stopped by the progress: the frames so far are kept
  double seconds = 0.0;
};

// What the preview shows per frame of the user's face, apart from the pictures: the studio's
// Preview mode and writePreview() both take it from here.
struct PreviewFrame {
  Points3 face;      // the avatar's mask driven by the Persona (densify(), retargeted onto K0)
  Points3 userFace;  // driven by the user's own masks K_U (empty unless asked for)
  // The actor pane: the chosen mask's source frame of the lead component at the latest
  // keyframe up to this frame (the first keyframe's before any), its class, and whether it
  // is held from an earlier (or later) keyframe; frame -1 when the component has none.
  int actorFrame = -1;
  std::string actorClass;
  bool actorHeld = false;
  int actorKeyframe = -1;  // the keyframe it comes from (index into DriveResult::frames)
};
struct PreviewPlan {
  std::size_t lead = 0;  // the component whose chosen mask picks the actor frame (the mouth)
  std::vector<PreviewFrame> frames;  // parallel to DriveResult::frames
};
// The avatar follows each face's motion from its own rest, not its shape: the Persona's
// masks relative to the actor's neutral, K_U relative to the mean of the user's own dense
// masks (the keyframes do not carry the user's neutral mask), each added to K0.
PreviewPlan planPreview(const DriveResult& keyframes, const Persona& persona, int blend,
                        bool userMasks);
// The colour of a class label in the preview's labels and timeline (RGB, stable per label).
std::array<unsigned char, 3> previewClassColour(const std::string& label);
// The user pane's line for component k of frame i of the keyframes, on every frame: the
// user's class and score ("mouth: AU26 0.83"; the keyframes file holds them for every tracked
// frame), "(no mask)" after it where the frame is no keyframe of that component (the Persona
// had no mask of the class), "unknown" where the classifier said unknown, "not tracked".
std::string userComponentLine(const DriveResult& keyframes, std::size_t i, std::size_t k);

// Writes to a video file (by extension, as `overlay`: .avi, .mp4, .mov, .mkv; atomic) or to
// a folder of frame_NNNNNN.png. IoError naming the file for an unreadable video, before
// anything is written.
PreviewSummary writePreview(const PreviewInputs& in, const std::filesystem::path& out,
                            const PreviewOptions& options = {}, const Progress& progress = {});

}  // namespace persona::avatar
