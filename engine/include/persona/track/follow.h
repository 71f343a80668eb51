#pragma once
// The tracking loop: decode frames, detect faces now and then, follow the chosen faces
// from frame to frame with landmarks on a crop derived from the previous points, and pick
// faces (largest, nearest to a box, or by identity) independently of the tracker used.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "persona/core/image.h"
#include "persona/core/progress.h"
#include "persona/track/plugin.h"
#include "persona/track/track.h"

namespace persona {

// Frames in order. openVideo() decodes with OpenCV videoio.
class FrameReader {
 public:
  virtual ~FrameReader() = default;
  virtual VideoInfo info() const = 0;
  // The next frame as RGB; false at the end.
  virtual bool read(RgbImage& frame) = 0;
};
// IoError naming the file when it cannot be opened or decoded.
std::unique_ptr<FrameReader> openVideo(const std::filesystem::path& path);

enum class FaceChoice {
  Largest,  // at each detection, the largest face
  // The face nearest to TrackOptions::box in frame TrackOptions::at (or the first frame after
  // it with a face), then the one that continues it; a face lost is picked up again only
  // where it was last seen (never another face elsewhere).
  NearestBox,
  Identity,  // every person, told apart by face descriptors: one track per person
};

struct TrackOptions {
  FaceChoice choice = FaceChoice::Largest;
  Box box;  // for NearestBox, in video pixels
  // NearestBox: the frame 'box' was chosen in. Following starts there and goes forward to
  // the end and backward to frame 0 (the frames before it are read again in blocks).
  // At 0, the faces of the first detection are followed back into the frames before it.
  int at = 0;
  // Memory for the frames held while following backward: the frames before 'at' (or before
  // the first detection) are decoded in blocks of this many bytes, the last block while
  // reading up to there.
  std::size_t backwardBytes = std::size_t(256) << 20;
  // Re-detect at least every N frames (1: detection on every frame). A re-detection finds
  // new faces and re-anchors the followed ones; a followed face it misses is followed on
  // from its crop while its points there stay plausible, for at most maxUndetected.
  int every = 10;
  // Seconds a face is followed away from the last detection that found it (forward, and back
  // from the first detection); beyond that, a re-detection that misses it drops it. The
  // landmark net draws a face on whatever crop it gets (a hand over the face, a head turned
  // away), so a face no detection confirms is not followed for ever. 0: no limit.
  double maxUndetected = 3.0;
  double minScore = 0.5;  // detections below this are ignored
  // When a detection finds fewer faces than are being followed (or none), detect once more
  // in the frame inside a border of this fraction of its width (left, right) and height (top,
  // bottom), edge pixels repeated (persona/track/border.h), and keep that answer when it
  // finds more; boxes and points are mapped back to the frame. Detectors miss faces that
  // fill the frame (close-ups: face-api's tiny detector on the generator's renders); 0: never.
  double detectPad = 0.25;
  // Detections whose landmarks span less than this fraction of the box's width or height
  // are ignored.
  double minFill = 0.45;
  // Followed points are rejected (and the face re-detected) when their box changes size
  // by more than this factor between frames or their centre moves more than this
  // fraction of the face size.
  double maxScaleChange = 1.5;
  double maxShift = 0.5;
  double cropScale = 1.25;  // crop side = this x the larger side of the previous points' box
  // Every landmark call on crops also runs on the mirrored frame, and each point is the mean
  // of its own position and its mirror point's (ibug::mirror) mirrored back: the part of a
  // tracker's error that is not mirror-symmetric (a lean to one side, a shear) cancels and
  // its noise averages, for twice the landmark calls; a mirror-symmetric habit (both brow
  // ends too far out) stays. A mesh (human's 478 points) and a pose keep the unmirrored call's.
  bool mirror = false;
  // After a detection, run the landmarks once more on the follow crop around the detected
  // points, so that detected and followed frames agree (less jump at re-detections).
  bool refine = true;
  // A scene cut (mean absolute grey difference of 64x48 thumbnails, 0-255) forces detection.
  double sceneCut = 30.0;
  // Identity: a face whose descriptor is nearer than this (mean Euclidean distance to the
  // person's descriptors) is that person; 0: the tracker's own
  // (LandmarkTracker::identityThreshold(), its manifest's "identity_threshold").
  double identityThreshold = 0.0;
  // Identity: persons are kept when they have at least this many successful frames and
  // this fraction of the most-present person's frames.
  int minPersonFrames = 10;
  double minPresence = 0.2;
  int maxFrames = 0;   // 0: the whole video
  void check() const;  // InvalidArgument naming the option
};

struct TrackRunStats {
  int frames = 0;  // frames processed
  int detectCalls = 0;
  int landmarkCalls = 0;
  int sceneCuts = 0;
  int lost = 0;  // follow attempts rejected
  // Faces a detection did not find again that were followed on from their crops (per face
  // and detection).
  int keptUndetected = 0;
  // Frames before the first detection that its faces were followed back into.
  int followedBack = 0;
  // Detections whose faces were found only inside the border (TrackOptions::detectPad).
  int borderDetections = 0;
  // Followed faces dropped for being followed longer than TrackOptions::maxUndetected away
  // from a detection that found them (per face; forward at a re-detection, or following back).
  int unconfirmed = 0;
  double seconds = 0.0;  // wall time of the loop
  double decodeSeconds = 0.0;
  double pluginSeconds = 0.0;
  std::string error;  // why tracking stopped early, empty when it finished
  bool cancelled = false;
};

// Opens the frames anew, from the first; following backward from TrackOptions::at calls it
// again for each earlier block of frames.
using FrameOpener = std::function<std::unique_ptr<FrameReader>()>;

// Runs the loop. A PluginError or a cancel stops it: the frames done are kept in the
// returned track (Track::incomplete and stats->error/cancelled say why). DataError naming the
// video when it has no frame options.at.
Track trackFrames(const FrameOpener& open, LandmarkTracker& tracker, const TrackOptions& options,
                  const Progress& progress = {}, TrackRunStats* stats = nullptr);
// The same on frames read once: options.at must be 0 (InvalidArgument naming it otherwise).
Track trackFrames(FrameReader& frames, LandmarkTracker& tracker, const TrackOptions& options,
                  const Progress& progress = {}, TrackRunStats* stats = nullptr);

}  // namespace persona
