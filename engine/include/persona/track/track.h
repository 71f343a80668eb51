#pragma once
// Landmark tracks: per video frame, the 68 iBUG points of one or more faces, with
// confidence, a success flag and an optional head pose, plus the source video they came
// from. Coordinates are video pixels (x right, y down, origin at the top-left corner of the
// top-left pixel). The file format ("persona-track", JSON) is documented in README.md.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona {

// An axis-aligned box in video pixels.
struct Box {
  double x = 0, y = 0, width = 0, height = 0;
  double area() const { return width * height; }
  Point2 center() const { return {x + width / 2, y + height / 2}; }
  bool contains(const Point2& p) const {
    return p.x() >= x && p.y() >= y && p.x() <= x + width && p.y() <= y + height;
  }
  // Grown by `factor` about its centre.
  Box scaled(double factor) const;
  // Intersection over union, 0 for disjoint boxes.
  double iou(const Box& other) const;
  // Bounding box of points.
  static Box around(const Points2& points);
};

// Head pose in the tracker's camera frame: rotation as Euler angles (radians, x-y-z as
// OpenFace writes them: x pitch, y yaw, z roll), translation in millimetres when the
// tracker gives one.
struct HeadPose {
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> translation;
  std::string source;  // who estimated it: "openface", "human", ...; empty: not recorded
};

// The dense point scheme a tracker may add to the 68 iBUG points: MediaPipe's face mesh
// (468 points, or 478 with the iris points 468-477), the numbering mediapipeToIbug() maps.
inline constexpr const char* kMediaPipeMeshScheme = "mediapipe478";

// How a frame's points were obtained.
enum class FrameSource {
  Detected,  // face detector + landmarks on the full frame
  Followed,  // landmarks on a crop derived from the previous frame's points
  Imported,  // read from another tracker's file
};
std::string_view toString(FrameSource s);

struct TrackFrame {
  int index = 0;                        // 0-based frame number in the source video
  double time = 0.0;                    // seconds from the start of the video
  bool success = false;                 // false: no face found; points are then empty
  double confidence = 0.0;              // per-frame confidence in [0, 1]
  Points2 points;                       // 68 iBUG points when success, else empty
  std::vector<double> pointConfidence;  // empty, or one value in [0, 1] per point
  std::optional<HeadPose> pose;
  std::optional<Box> box;  // detector box (Detected) or crop region (Followed)
  // The tracker's own dense points (Track::meshScheme), video pixels; empty when it has none.
  Points2 mesh;
  FrameSource source = FrameSource::Imported;
};

// One person through the video. Frames are sorted by index, at most one per index.
struct FaceTrack {
  int id = 0;         // 0-based, unique within the track
  std::string label;  // e.g. "person 1"
  std::vector<TrackFrame> frames;

  int successCount() const;
  // The frame with this index, or nullptr.
  const TrackFrame* find(int index) const;
};

struct VideoInfo {
  std::string path;  // as given when tracking (may be empty for imported tracks)
  double fps = 0.0;
  int width = 0;
  int height = 0;
  int frameCount = 0;
};

struct Track {
  static constexpr int kFormatVersion = 1;
  VideoInfo video;
  std::string tracker;  // "faceapi", "openface", "mediapipe", "pts", ...
  // Scheme of the frames' `mesh` points (kMediaPipeMeshScheme); empty when no frame has one.
  std::string meshScheme;
  std::vector<FaceTrack> faces;
  // Set when tracking stopped early (plugin failure, cancel); the frames done are kept.
  std::string incomplete;
  // The identity of the tracker calibration its points went through (track/calibration.h);
  // empty: the tracker's own points.
  std::string calibration;

  // The face with this id, or nullptr.
  const FaceTrack* findFace(int id) const;
};

// Checks the invariants (68 points on success frames, sorted unique indices, confidences
// in [0,1], finite numbers, mesh points only with a known scheme and on success frames).
// FormatError naming `file` and the face/frame at fault.
void validateTrack(const Track& track, const std::string& file);

std::string serializeTrack(const Track& track);
// FormatError/VersionError naming `file` (and the field) for corrupt or newer files.
Track parseTrack(const std::string& text, const std::string& file);
Track readTrack(const std::filesystem::path& path);
// Atomic: a crash never leaves a half-written track under the real name.
void writeTrack(const std::filesystem::path& path, const Track& track);

}  // namespace persona
