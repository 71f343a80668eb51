#pragma once
// Tracker landmarks for a scan database (`persona landmarks`; thesis §4.1.1: the 68 points of
// every scan come from a tracker run on the scan's photo). Each scan's photo goes through a
// tracker plugin; its 68 points are written as the scan's .pts sidecar, atomically. When the
// detector finds no face, the plugin's landmark operation runs on a crop around the scan's
// own .lm2 hand landmarks instead. What each scan took, and which tracker, is recorded in the
// database folder (DIR/landmarks.json, format "persona-landmarks", docs/formats.md).
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/scan/bosphorus.h"
#include "persona/track/border.h"
#include "persona/track/plugin.h"

namespace persona {

struct ScanLandmarkOptions {
  bool overwrite = false;  // false: a scan that has a .pts keeps it
  // Border added on each side before the photo is tracked, as a fraction of the photo's width
  // (left, right) and height (top, bottom); the points are mapped back to the photo. Detectors
  // trained on faces with context around them miss faces that fill a tight photo (docs/method.md
  // departure 20); 0: the photo as it is.
  double pad = 0.4;
  PadFill padFill = PadFill::Edge;
  unsigned workers = 1;   // tracker processes run side by side, one scan at a time each
  double minScore = 0.3;  // detections scored below this count as misses
  // The fallback crop: a square of this many times the longer side of the box around the
  // .lm2 points, about its centre (the 22 hand points span brows to chin and the outer eye
  // corners; the 68 points reach the jaw, about 1.3 times as wide).
  double lm2CropScale = 1.6;
  int minLm2Points = 6;  // fewer labelled .lm2 points: no fallback crop
  void check() const;    // InvalidArgument naming the option
};

// How a scan's points were obtained.
enum class LandmarkSource {
  Detected,  // the detector found the face in the whole photo
  Lm2Crop,   // no detection: landmarks on a crop around the .lm2 hand landmarks
  Kept,      // a .pts existed and --overwrite was not given
  Failed,    // see error: photo unreadable, no face found and no usable .lm2, ...
  NotRun,    // the run stopped (plugin died, cancelled) before this scan
};
std::string_view toString(LandmarkSource s);  // "detect", "lm2_crop", "kept", "failed", "not_run"
// Whether the run's tracker made the scan's points (Detected, Lm2Crop): a Kept .pts may come
// from anywhere.
inline bool madeByTheTracker(LandmarkSource s) {
  return s == LandmarkSource::Detected || s == LandmarkSource::Lm2Crop;
}

struct ScanLandmarkItem {
  std::string scan;           // stem
  std::filesystem::path pts;  // the sidecar written (or kept)
  LandmarkSource source = LandmarkSource::NotRun;
  double score = 0.0;  // detector score (Detected)
  std::string error;   // Failed: one line naming the file and the fault
};

struct ScanLandmarkRun {
  std::string tracker;                  // plugin name
  std::string trackerVersion;           // the "version" of its ready message, "" when it gave none
  std::string readyInfo;                // the ready message, JSON
  std::vector<ScanLandmarkItem> items;  // in listing order
  std::string error;      // why the run stopped early (a plugin failure), empty otherwise
  std::string stoppedAt;  // the scan it stopped at
  bool cancelled = false;
  double seconds = 0.0;
  int trackedScans = 0;  // scans sent to the tracker (detected, crop or failed there)
  int count(LandmarkSource s) const;
};

// Starts one tracker (a worker's own process).
using TrackerFactory = std::function<std::unique_ptr<LandmarkTracker>()>;

// Tracks every scan of the listing. A photo that cannot be read, or a scan without a photo,
// is a failed item and the others go on. A plugin failure (PluginError) stops the run: the
// .pts written so far are kept, the scans left are NotRun, and error/stoppedAt say where.
// A cancel stops likewise (cancelled). Never throws for one scan's fault; throws the
// factory's error when no tracker can be started at all.
ScanLandmarkRun landmarkScans(const ScanListing& listing, const TrackerFactory& makeTracker,
                              const ScanLandmarkOptions& options = {},
                              const Progress& progress = {});

// DIR/landmarks.json: the run's record (written atomically by writeLandmarkRecord).
std::filesystem::path landmarkRecordFile(const std::filesystem::path& databaseDir);
std::string serializeLandmarkRecord(const ScanLandmarkRun& run, const ScanLandmarkOptions& options);
void writeLandmarkRecord(const std::filesystem::path& databaseDir, const ScanLandmarkRun& run,
                         const ScanLandmarkOptions& options);
// The record's tracker, version, stop reason and per-scan items (scan, the .pts file name as
// the record gives it, source, error). IoError when the database has no record, FormatError
// naming the file and the field when it is corrupt.
ScanLandmarkRun readLandmarkRecord(const std::filesystem::path& databaseDir);

}  // namespace persona
