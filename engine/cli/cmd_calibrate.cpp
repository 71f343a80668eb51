// persona calibrate-tracker: a tracker calibration fitted where the true points are known: a
// database whose photos were tracked (persona landmarks), with the generator's .truth.json or 68
// points placed by hand as .pts in a folder of their own, and tracked renders of synthetic
// performances with their truth files;
// persona calibrate-track: a track's points through a calibration (persona/track/calibration.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/pts.h"
#include "persona/synth/generator.h"
#include "persona/synth/performance.h"
#include "persona/track/calibration.h"
#include "persona/track/scan_landmarks.h"

namespace persona::cli {

namespace {
struct FitOptions {
  std::string db, truth, out;
  // Tracked renders of synthetic performances: (track of the video, its truth file).
  std::vector<std::pair<std::string, std::string>> performances;
  int every = 5;
  CalibrationOptions calibration;
};

nlohmann::json errorJson(const CalibrationError& e) {
  return {{"median", e.median}, {"p90", e.p90}};
}

std::string percent(const CalibrationError& e) {
  char s[64];
  std::snprintf(s, sizeof s, "median %.2f %%, p90 %.2f %%", e.median, e.p90);
  return s;
}

// What the samples were tracked by; every source must agree.
struct TrackerName {
  std::string name, version, from;
  void require(const std::string& other, const std::string& file) {
    if (name.empty()) {
      name = other;
      from = file;
    } else if (other != name) {
      throw FormatError("was made by tracker '" + other + "', " + from + " by '" + name +
                            "': a calibration is fitted for one tracker",
                        file);
    }
  }
};

// The photos `persona landmarks` tracked, with the generator's truth or --truth's points.
void databaseSamples(Session& session, const FitOptions& o, std::vector<CalibrationSample>& out,
                     TrackerName& tracker, int& problems) {
  const ScanLandmarkRun record = readLandmarkRecord(o.db);
  tracker.require(record.tracker, o.db);
  tracker.version = record.trackerVersion;
  std::map<std::string, ScanFiles> byStem;
  for (const ScanFiles& f : listScans(o.db).scans) byStem[f.id.stem()] = f;
  for (const ScanLandmarkItem& item : record.items) {
    if (!madeByTheTracker(item.source)) continue;
    const auto f = byStem.find(item.scan);
    try {
      if (f == byStem.end() || f->second.pts.empty())
        throw DataError("is listed in landmarks.json but its .pts is not in the database",
                        item.scan);
      const ScanFiles& s = f->second;
      if (o.truth.empty() && truthFileOf(s).empty())
        throw DataError("has no .bnt, .png or .lm2 for a truth file to lie beside", item.scan);
      CalibrationSample sample;
      sample.tracked = readPts(s.pts);
      sample.truth = o.truth.empty()
                         ? readTruthImageLandmarks(truthFileOf(s))
                         : readPts(std::filesystem::path(o.truth) / (item.scan + ".pts"));
      sample.subject = s.id.subject;
      out.push_back(std::move(sample));
    } catch (const Error& e) {
      ++problems;
      session.warn("error: " + std::string(e.what()));
    }
  }
}

// Every `every`-th tracked frame of each performance with its true image points. Each
// performance counts as a subject of its own for the cross-validation, numbered after the
// database's, so that a face is never both fitted and judged.
void performanceSamples(Session& session, const FitOptions& o, std::vector<CalibrationSample>& out,
                        TrackerName& tracker, int& problems) {
  int subject = 0;
  for (const CalibrationSample& s : out) subject = std::max(subject, s.subject + 1);
  for (const auto& [trackFile, truthFile] : o.performances) {
    try {
      const Track track = readTrack(trackFile);
      if (!track.calibration.empty())
        throw FormatError("is calibrated already: fit on the tracker's own points", trackFile);
      if (track.faces.size() != 1)
        throw FormatError(
            "holds " + std::to_string(track.faces.size()) + " faces; a performance has one",
            trackFile);
      tracker.require(track.tracker, trackFile);
      const PerformanceTruth truth = readPerformanceTruth(truthFile);
      const bool sameLength = track.video.frameCount == 0 ||
                              track.video.frameCount == static_cast<int>(truth.frames.size());
      if (!sameLength || std::abs(track.video.fps - truth.fps) > 1e-6) {
        char what[128];
        std::snprintf(what, sizeof what,
                      "is of a video of %d frames at %g fps, the truth of %zu frames at %g fps",
                      track.video.frameCount, track.video.fps, truth.frames.size(), truth.fps);
        throw FormatError(std::string(what) + " (" + truthFile + "): not that video's truth",
                          trackFile);
      }
      std::vector<CalibrationSample> frames;  // all of the performance or none of it
      for (const TrackFrame& f : track.faces.front().frames) {
        if (!f.success || f.index % o.every != 0) continue;
        if (f.index < 0 || f.index >= static_cast<int>(truth.frames.size()))
          throw FormatError("frame " + std::to_string(f.index) + " is beyond the truth's " +
                                std::to_string(truth.frames.size()) + " frames (" + truthFile + ")",
                            trackFile);
        frames.push_back(
            {f.points, truth.frames[static_cast<std::size_t>(f.index)].image, subject});
      }
      if (frames.empty()) throw DataError("has no tracked frame to fit on", trackFile);
      out.insert(out.end(), frames.begin(), frames.end());
      ++subject;
    } catch (const Error& e) {
      ++problems;
      session.warn("error: " + std::string(e.what()));
    }
  }
}

int runFit(Command& c, const FitOptions& o) {
  Session session(c.common);
  if (o.db.empty() && o.performances.empty())
    throw InvalidArgument("give --db, --performance, or both");
  std::vector<CalibrationSample> samples;
  TrackerName tracker;
  int problems = 0;
  if (!o.db.empty()) databaseSamples(session, o, samples, tracker, problems);
  const std::size_t photos = samples.size();
  performanceSamples(session, o, samples, tracker, problems);
  TrackerCalibration cal = fitTrackerCalibration(samples, o.calibration);
  cal.tracker = tracker.name;
  cal.trackerVersion = tracker.version;
  cal.source = o.db;
  if (!o.performances.empty())
    cal.source += (cal.source.empty() ? "" : " + ") + std::to_string(o.performances.size()) +
                  " performance(s)";
  writeCalibration(o.out, cal);
  char ridge[32];
  std::snprintf(ridge, sizeof ridge, "%g", cal.ridge);
  const std::size_t frames = samples.size() - photos;
  std::string on = o.db.empty() ? "" : std::to_string(photos) + " photos";
  if (!o.performances.empty())
    on += (on.empty() ? "" : " and ") + std::to_string(frames) + " performance frames";
  session.say("calibrate-tracker: " + cal.tracker +
              (cal.trackerVersion.empty() ? "" : " (" + cal.trackerVersion + ")") + " on " + on +
              " of " + std::to_string(cal.subjects) + " subjects; point error " +
              percent(cal.before) + " -> held-out subjects " + percent(cal.heldOut) + " (ridge " +
              ridge + "); wrote " + o.out);
  session.emitJson({{"database", o.db},
                    {"performances", o.performances.size()},
                    {"out", o.out},
                    {"tracker", cal.tracker},
                    {"tracker_version", cal.trackerVersion},
                    {"photos", photos},
                    {"performance_frames", frames},
                    {"subjects", cal.subjects},
                    {"skipped_with_errors", problems},
                    {"ridge", cal.ridge},
                    {"error_before", errorJson(cal.before)},
                    {"error_held_out", errorJson(cal.heldOut)},
                    {"identity", cal.identity()}});
  return problems ? kSomeFailed : kOk;
}

struct ApplyOptions {
  std::string track, calibration, out;
};

int runApply(Command& c, const ApplyOptions& o) {
  Session session(c.common);
  const TrackerCalibration cal = readCalibration(o.calibration);
  const Track track = readTrack(o.track);
  const Track out = calibrateTrack(track, cal);
  writeTrack(o.out, out);
  int frames = 0;
  for (const FaceTrack& f : out.faces) frames += f.successCount();
  session.say("calibrate-track: " + std::to_string(frames) + " tracked frames through " +
              o.calibration + " (" + out.calibration + "); wrote " + o.out);
  session.emitJson({{"track", o.track},
                    {"calibration", o.calibration},
                    {"identity", out.calibration},
                    {"frames", frames},
                    {"out", o.out}});
  return kOk;
}
}  // namespace

void registerCalibrate(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<FitOptions>();
    c->app = app.add_subcommand(
        "calibrate-tracker",
        "Fit a tracker calibration where the true points are known: a database tracked by "
        "`persona landmarks` (the generator's .truth.json, or --truth), tracked renders of "
        "synthetic performances (--performance), or both: a linear map of the 68 points, in a "
        "face frame, that removes the tracker's bias");
    c->app->add_option("--db", o->db, "Database folder (with landmarks.json)")
        ->check(CLI::ExistingDirectory);
    c->app->add_option(
        "--performance", o->performances,
        "TRACK TRUTH: the track of a rendered performance (persona track on synth-performance "
        "--video) and the performance's truth file (synth-performance --truth); repeatable. "
        "Fits the map on video frames, the way the tracker follows a face");
    c->app
        ->add_option("--every", o->every,
                     "Performances: fit on every N-th frame (neighbours are near copies)")
        ->check(CLI::Range(1, 1000));
    c->app
        ->add_option("--truth", o->truth,
                     "Folder of .pts files with the true 68 points of the photos (same names as "
                     "the scans; points placed by hand, say) instead of the generator's "
                     ".truth.json")
        ->check(CLI::ExistingDirectory);
    c->app->add_option("--out", o->out, "Calibration file to write")->required();
    c->app->add_option("--folds", o->calibration.folds,
                       "Subject folds of the cross-validation that picks the ridge weight");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runFit(self, *o); };
    commands.push_back(std::move(c));
  }
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<ApplyOptions>();
  c->app = app.add_subcommand(
      "calibrate-track",
      "Put a track's points through a tracker calibration (the track records it; a track is "
      "never calibrated twice)");
  c->app->add_option("--track", o->track, "Track file")->required()->check(CLI::ExistingFile);
  c->app
      ->add_option("--calibration", o->calibration,
                   "Calibration file (persona calibrate-tracker) of the track's tracker")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Calibrated track to write")->required();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return runApply(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
