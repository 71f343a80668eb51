// persona calibrate-tracker: a tracker calibration fitted on a database whose photos were
// tracked (persona landmarks) and whose true points are known (the generator's .truth.json, or
// 68 points placed by hand as .pts in a folder of their own);
// persona calibrate-track: a track's points through a calibration (persona/track/calibration.h).
#include <cstdio>
#include <map>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/pts.h"
#include "persona/synth/generator.h"
#include "persona/track/calibration.h"
#include "persona/track/scan_landmarks.h"

namespace persona::cli {

namespace {
struct FitOptions {
  std::string db, truth, out;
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

int runFit(Command& c, const FitOptions& o) {
  Session session(c.common);
  const ScanLandmarkRun record = readLandmarkRecord(o.db);
  std::map<std::string, ScanFiles> byStem;
  for (const ScanFiles& f : listScans(o.db).scans) byStem[f.id.stem()] = f;
  std::vector<CalibrationSample> samples;
  int problems = 0;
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
      samples.push_back(std::move(sample));
    } catch (const Error& e) {
      ++problems;
      session.warn("error: " + std::string(e.what()));
    }
  }
  TrackerCalibration cal = fitTrackerCalibration(samples, o.calibration);
  cal.tracker = record.tracker;
  cal.trackerVersion = record.trackerVersion;
  cal.source = o.db;
  writeCalibration(o.out, cal);
  char ridge[32];
  std::snprintf(ridge, sizeof ridge, "%g", cal.ridge);
  session.say("calibrate-tracker: " + cal.tracker + " (" + cal.trackerVersion + ") on " +
              std::to_string(cal.samples) + " photos of " + std::to_string(cal.subjects) +
              " subjects; point error " + percent(cal.before) + " -> held-out subjects " +
              percent(cal.heldOut) + " (ridge " + ridge + "); wrote " + o.out);
  session.emitJson({{"database", o.db},
                    {"out", o.out},
                    {"tracker", cal.tracker},
                    {"tracker_version", cal.trackerVersion},
                    {"photos", cal.samples},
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
        "Fit a tracker calibration on a database tracked by `persona landmarks` whose true "
        "points are known (the generator's .truth.json, or --truth): a linear map of the 68 "
        "points, in a face frame, that removes the tracker's bias");
    c->app->add_option("--db", o->db, "Database folder (with landmarks.json)")
        ->required()
        ->check(CLI::ExistingDirectory);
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
