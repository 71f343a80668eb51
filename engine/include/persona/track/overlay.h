#pragma once
// Landmarks drawn over the video frames, so that a person can check a track by eye.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/progress.h"
#include "persona/track/track.h"

namespace persona {

// Draws the faces of `track` at frame `index` onto `image`: landmark contours and points
// in one colour per face, the face's label, and its box (dashed when followed).
void drawTrackFrame(RgbImage& image, const Track& track, int index);

// Extra text lines drawn under a face's box, per (face id, frame index): e.g. the classes
// that `persona classify-track` found (`overlay --classes`).
using OverlayCaptions = std::map<std::pair<int, int>, std::vector<std::string>>;
void drawTrackFrame(RgbImage& image, const Track& track, int index,
                    const OverlayCaptions& captions);

struct OverlayOptions {
  std::vector<int> frames;  // frame indices to write; empty: all
  OverlayCaptions captions;
};

// Reads `video` (the track's source video when empty) and writes the drawn frames: to a
// folder as frame_NNNNNN.png when `out` has no video extension, else to a video file
// (.avi: MJPG, .mp4/.mov/.mkv: mp4v) at the source frame rate. Returns the frames written.
int writeOverlay(const Track& track, const std::filesystem::path& video,
                 const std::filesystem::path& out, const OverlayOptions& options = {},
                 const Progress& progress = {});
// True when `out` names a video file (by extension) rather than a folder.
bool isVideoPath(const std::filesystem::path& out);

}  // namespace persona
