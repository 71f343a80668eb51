#pragma once
// Hand corrections of a track's landmarks (the studio's drag-to-correct on video frames,
// `persona correct-track`): on a few keyframes a person puts some of a face's 68 points where
// they belong; correctTrack() carries each correction to the neighbouring frames as an offset
// (corrected − tracked), interpolated linearly between two corrected keyframes of the same
// face and point and fading linearly to zero over `falloff` frames before the first and after
// the last one. The file format ("persona-track-corrections", JSON) is documented in README.md
// and docs/formats.md.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/track/track.h"

namespace persona {

// One corrected point on one keyframe.
struct TrackCorrection {
  int face = 0;   // the face's id in the track
  int frame = 0;  // the frame's index in the video (a frame where the face is tracked)
  int point = 0;  // iBUG landmark index, 0..67
  Point2 position = Point2::Zero();  // where it belongs, video pixels
  std::string author;                // who corrected it (optional, "" when not recorded)
  std::string at;                    // when (ISO 8601 UTC, optional)
};

struct TrackCorrections {
  static constexpr int kFormatVersion = 1;
  // Frames over which a correction fades out beyond the first / last corrected keyframe:
  // at distance d < falloff the offset is weighted (1 − d / falloff), from falloff on 0.
  static constexpr int kDefaultFalloff = 10;
  int falloff = kDefaultFalloff;
  std::string track;  // the track file they were made on (informative, may be empty)
  // At most one per (face, frame, point); any order.
  std::vector<TrackCorrection> points;
  // Where they were read from, for errors (readCorrections sets it; not written).
  std::string file;
};

// Checks the corrections on their own (finite positions, landmark index < 68, no negative
// face, frame or falloff, one correction per face, frame and point): FormatError naming
// `file` and the field ("points[3].point").
void validateCorrections(const TrackCorrections& c, const std::string& file);

std::string serializeCorrections(const TrackCorrections& c);
TrackCorrections parseCorrections(const std::string& text, const std::string& file);
TrackCorrections readCorrections(const std::filesystem::path& path);
// Atomic (core/files.h).
void writeCorrections(const std::filesystem::path& path, const TrackCorrections& c);

// What correctTrack() changed.
struct CorrectionSummary {
  int keyframes = 0;  // distinct (face, frame) corrected
  int points = 0;     // corrections applied
  int frames = 0;     // distinct (face, frame) whose points moved, keyframes included
};

// The track with the corrections applied. At a corrected keyframe the point is exactly the
// corrected position; elsewhere offsets as above. Frames where the face is not tracked are
// left alone (they keep no points), and so is every point that was never corrected.
// FormatError naming corrections.file ("corrections" when empty) and the field when a
// correction names a face the track does not have, a frame outside the video or one where
// that face is not tracked.
Track correctTrack(const Track& track, const TrackCorrections& corrections,
                   CorrectionSummary* summary = nullptr);

}  // namespace persona
