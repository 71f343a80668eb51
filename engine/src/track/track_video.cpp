// Tracking a video through a plugin, shared by `persona track` and the studio.
#include "persona/track/track_video.h"

#include <algorithm>
#include <limits>
#include <optional>

#include "persona/core/error.h"
#include "persona/track/calibration.h"

namespace persona {

std::unique_ptr<TrackerProcess> startTracker(const TrackerChoice& choice,
                                             std::shared_ptr<std::atomic<bool>> cancel) {
  const PluginManifest manifest = findPlugin(choice.name, pluginSearchPath(choice.dirs));
  PluginProcessOptions po;
  po.frameTimeout = choice.timeout;
  po.cancel = std::move(cancel);
  if (choice.photos) po.settings = manifest.photoSettings;
  for (const auto& [k, v] : choice.settings) po.settings[k] = v;
  return std::make_unique<TrackerProcess>(manifest, po);
}

FrameFaces detectFaces(const std::filesystem::path& video, int frame, const TrackerChoice& choice,
                       const Progress& progress) {
  if (frame < 0) throw InvalidArgument("frame must be 0 or more", video);
  auto reader = openVideo(video);
  FrameFaces out;
  out.frame = frame;
  out.video = reader->info();
  for (int i = 0; i <= frame; ++i) {
    progress.throwIfCancelled();
    if (!reader->read(out.image))
      throw DataError(
          "the video has no frame " + std::to_string(frame) + " (it has " + std::to_string(i) + ")",
          video);
  }
  auto plugin = startTracker(choice, progress.cancelFlag());
  out.faces = plugin->detect(frame, out.image, false);
  std::stable_sort(
      out.faces.begin(), out.faces.end(),
      [](const DetectedFace& a, const DetectedFace& b) { return a.box.area() > b.box.area(); });
  return out;
}

bool followFaceAt(const std::vector<DetectedFace>& faces, double x, double y, TrackOptions& options,
                  int frame) {
  if (faces.empty()) return false;
  const Point2 p(x, y);
  const DetectedFace* best = nullptr;
  for (const auto& f : faces)
    if (f.box.contains(p) && (!best || f.box.area() < best->box.area())) best = &f;
  if (!best) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& f : faces) {
      const double d = (f.box.center() - p).squaredNorm();
      if (d < nearest) {
        nearest = d;
        best = &f;
      }
    }
  }
  options.choice = FaceChoice::NearestBox;
  options.box = best->box;
  options.at = frame;
  return true;
}

VideoTracking trackVideo(const std::filesystem::path& video, const TrackerChoice& choice,
                         const TrackOptions& options, const Progress& progress) {
  options.check();
  std::optional<TrackerCalibration> calibration;
  if (!choice.calibration.empty()) {
    calibration = readCalibration(choice.calibration);
    requireCalibrationFor(*calibration, choice.name);
  }
  auto plugin = startTracker(choice, progress.cancelFlag());
  VideoTracking out;
  out.pluginDir = plugin->manifest().dir.string();
  out.track =
      trackFrames([&video] { return openVideo(video); }, *plugin, options, progress, &out.stats);
  if (calibration) out.track = calibrateTrack(out.track, *calibration);
  return out;
}

}  // namespace persona
