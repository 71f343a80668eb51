#pragma once
// A person's neutral from a landmark track (method limitation 3; docs/method.md §6,
// "Neutral estimation"), and the per-frame registration every later stage starts from:
// in 2D (the y flip and a similarity on the stable points) or in 3D by the frame's head pose
// (persona/learn/pose.h: the track's pose, or one estimated on the pose points).
#include <optional>
#include <string>
#include <vector>

#include "persona/learn/pose.h"
#include "persona/persona/build.h"
#include "persona/track/track.h"

namespace persona {

struct RegisteredFace {
  Registration mode = Registration::Image2D;
  std::vector<Points2> points;                    // per frame of the face; empty when not tracked
  std::vector<std::optional<HeadRotation>> pose;  // Pose3D: the pose used per tracked frame
  std::vector<bool> poseEstimated;  // true: estimated here (the track had none); false: the track's
};

// Every frame of 'face' registered to 'reference' (a model's reference). Pose3D uses a frame's
// pose from the track when it has one, otherwise estimateHeadPose() with the camera of
// 'video' (seeded by the previous frame's pose); a frame whose pose cannot be found is
// registered in 2D (its pose stays empty). DataError for a frame that cannot be registered.
// 'head' (Pose3D): the face's own 68 points in 3D for the pose and the frontalisation
// (estimateHeadPose(), frontalize()), K0's when null.
RegisteredFace registerFace(const FaceTrack& face, const VideoInfo& video, const Points2& reference,
                            Registration mode, const Points3* head = nullptr);

// The thresholds of the auto rule, in % of the outer-eye-corner distance (36–45) of the
// face's median registered shape.
struct AutoNeutralOptions {
  double window = 0.5;  // seconds: length of a candidate window of consecutive frames
  // The windows whose mean inner-lip gap is at most this quantile of all windows' gaps are the
  // candidates (1: every window, the rule before the closed-mouth preference).
  double closedQuantile = 0.25;
  double calmQuantile = 0.25;  // the calmest candidates kept, as a fraction of the candidates
  double maxMotion = 4.0;      // mean point motion per frame above this: not a held face
  double maxLipGap = 8.0;      // inner-lip gap (61–67, 62–66, 63–65) above this: mouth open
  double maxDistance = 15.0;   // RMS distance to the median shape where confidence reaches 0
};

// Neutral of a face from frames already registered (registerFace). FirstSecond and Frame as
// the 2D estimateNeutral() of build.h. Auto: among windows of consecutive tracked frames
// 'window' seconds long (a single frame when the face is never tracked that long), keep the
// most closed-mouth ones (mean inner-lip gap at most the 'closedQuantile' quantile of all
// windows' gaps), of these the calmest (mean point motion between consecutive frames at most
// the 'calmQuantile' quantile of their motions), and of these take the window whose frames are
// nearest, in RMS point distance, the face's median registered shape (per-point median of all its
// tracked frames); the neutral is the per-point median of that window. Confidence = (1 − gap /
// maxLipGap) · (1 − motion / maxMotion) · (1 − distance / maxDistance), each clamped to
// [0, 1]. When the gap or the motion exceeds its limit there is no plausible neutral: the
// window is still used, plausible is false and the warning names the face and the frames.
NeutralEstimate estimateNeutral(const FaceTrack& face, const RegisteredFace& registered,
                                const NeutralChoice& choice, double maxSpreadPercent = 5.0,
                                const AutoNeutralOptions& autoOptions = {});

}  // namespace persona
