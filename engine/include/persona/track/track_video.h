#pragma once
// Tracking a video as `persona track` does it, for every front end (the CLI and the studio's
// Pipeline call these): a tracker plugin found and started with its settings, the video's
// faces in one frame (to choose whom to follow: their boxes become the follow start point,
// FaceChoice::NearestBox), and the whole tracking run.
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/progress.h"
#include "persona/track/follow.h"
#include "persona/track/plugin.h"

namespace persona {

struct TrackerChoice {
  std::string name = "faceapi";
  std::vector<std::filesystem::path> dirs;      // searched before the default path
  std::map<std::string, std::string> settings;  // passed to the plugin's init
  double timeout = 0;                           // seconds per frame (0: the manifest's)
  // Still photos (persona landmarks): the manifest's photo_settings apply, under 'settings'.
  bool photos = false;
  // A tracker calibration of this plugin (persona/track/calibration.h) that trackVideo() puts
  // the track's points through; empty: none. Read and matched to 'name' before the plugin
  // starts.
  std::filesystem::path calibration;
};

// Finds (pluginSearchPath(dirs)) and starts the plugin; InvalidArgument when it is not found,
// PluginError when it fails to start. 'cancel' stops waits for it (PluginProcessOptions).
std::unique_ptr<TrackerProcess> startTracker(const TrackerChoice& choice,
                                             std::shared_ptr<std::atomic<bool>> cancel = nullptr);

// Frame 'frame' of the video (0-based) and the faces the plugin detects in it, largest first.
// DataError naming the video when it has fewer frames.
struct FrameFaces {
  int frame = 0;
  RgbImage image;
  VideoInfo video;
  std::vector<DetectedFace> faces;
};
FrameFaces detectFaces(const std::filesystem::path& video, int frame, const TrackerChoice& choice,
                       const Progress& progress = {});

// The follow start point for a face chosen by a click at (x, y) in frame pixels among
// 'faces' of frame 'frame': the box of the face containing the point (the smallest when
// several do), else of the face whose centre is nearest. options.choice becomes NearestBox
// with that box and options.at that frame (the same as `persona track --face box=x,y,w,h
// --face-at FRAME`: followed forward and backward from there). False when there are no faces.
bool followFaceAt(const std::vector<DetectedFace>& faces, double x, double y, TrackOptions& options,
                  int frame = 0);

// The whole run: the video opened (again for each block followed backward), the plugin
// started, trackFrames(), then choice.calibration applied (calibrateTrack). A cancel or a
// plugin failure stops it with the frames done kept (stats say why). An unreadable
// calibration, or one of another tracker, is an error before any frame is tracked.
struct VideoTracking {
  Track track;
  TrackRunStats stats;
  std::string pluginDir;
};
VideoTracking trackVideo(const std::filesystem::path& video, const TrackerChoice& choice,
                         const TrackOptions& options, const Progress& progress = {});

}  // namespace persona
