// persona landmarks: a tracker plugin's 68 points for every scan photo of a database, as .pts
// sidecars (thesis §4.1.1), and persona bench landmarks: its speed in scans per second.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/parallel.h"
#include "persona/track/scan_landmarks.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string db;
  bool overwrite = false;
  double minScore = 0.3;
  double pad = ScanLandmarkOptions{}.pad;
  std::string padFill{toString(ScanLandmarkOptions{}.padFill)};
  PluginChoice plugin;
};

ScanLandmarkRun runTracker(Session& session, const Options& o, const CommonOptions& common,
                           const ScanListing& listing, ScanLandmarkOptions& so,
                           const std::string& label) {
  so.minScore = o.minScore;
  so.pad = o.pad;
  so.padFill = padFillFromString(o.padFill);
  so.workers = common.threads ? common.threads : defaultThreadCount();
  so.check();
  const Progress progress = session.progress(label);
  ScanLandmarkRun run = landmarkScans(
      listing, [&] { return startPlugin(o.plugin, progress.cancelFlag(), true); }, so, progress);
  session.finishProgress();
  return run;
}

ScanListing listingOf(const Options& o) {
  ScanListing listing = listScans(o.db);
  if (listing.scans.empty())
    throw DataError("holds no scans (" + std::to_string(listing.skipped.size()) +
                        " files skipped: excluded categories or names not bsNNN_CATEGORY_CODE_k)",
                    o.db);
  return listing;
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  const ScanListing listing = listingOf(o);
  ScanLandmarkOptions so;
  so.overwrite = o.overwrite;
  const ScanLandmarkRun r = runTracker(session, o, c.common, listing, so, "landmarks");
  writeLandmarkRecord(o.db, r, so);

  nlohmann::json failures = nlohmann::json::array();
  for (const auto& i : r.items)
    if (i.source == LandmarkSource::Failed) {
      session.warn("error: " + i.error);
      failures.push_back({{"scan", i.scan}, {"error", i.error}});
    }
  const double rate = r.seconds > 0 ? r.trackedScans / r.seconds : 0.0;
  char line[320];
  std::snprintf(line, sizeof line,
                "%zu scans: %d detected, %d on the .lm2 crop, %d kept, %d failed, %d not run "
                "(%s %s, %.2f scans/s) -> %s",
                r.items.size(), r.count(LandmarkSource::Detected), r.count(LandmarkSource::Lm2Crop),
                r.count(LandmarkSource::Kept), r.count(LandmarkSource::Failed),
                r.count(LandmarkSource::NotRun), r.tracker.c_str(), r.trackerVersion.c_str(), rate,
                landmarkRecordFile(o.db).string().c_str());
  session.say(line);
  nlohmann::json summary = {{"db", o.db},
                            {"tracker", r.tracker},
                            {"tracker_version", r.trackerVersion},
                            {"scans", r.items.size()},
                            {"detect", r.count(LandmarkSource::Detected)},
                            {"lm2_crop", r.count(LandmarkSource::Lm2Crop)},
                            {"kept", r.count(LandmarkSource::Kept)},
                            {"failed", r.count(LandmarkSource::Failed)},
                            {"not_run", r.count(LandmarkSource::NotRun)},
                            {"failures", failures},
                            {"seconds", r.seconds},
                            {"scans_per_second", rate},
                            {"record", landmarkRecordFile(o.db).string()},
                            {"complete", r.error.empty() && !r.cancelled}};
  if (!r.error.empty()) {
    summary["error"] = r.error;
    summary["stopped_at"] = r.stoppedAt;
  }
  session.emitJson(summary);
  if (r.cancelled) {
    session.warn("landmarks: cancelled; the .pts written so far are kept (" +
                 landmarkRecordFile(o.db).string() + " lists the scans not run)");
    return kCancelled;
  }
  if (!r.error.empty()) {
    session.warn("landmarks: " + r.error + "; stopped at " +
                 (r.stoppedAt.empty() ? std::string("start-up of a worker") : r.stoppedAt) +
                 ", the .pts written so far are kept");
    return kFailed;
  }
  return failures.empty() ? kOk : kSomeFailed;
}

int runBench(Command& c, const Options& o) {
  Session session(c.common);
  const ScanListing listing = listingOf(o);
  // Every scan is tracked, into a copy of nothing: the .pts go to a temporary folder so the
  // database is not changed.
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("persona-bench-landmarks-" + std::to_string(::getpid()));
  ScanListing copy = listing;
  for (auto& f : copy.scans) f.pts = tmp / (f.id.stem() + ".pts");
  ensureDirectory(tmp);
  ScanLandmarkOptions so;
  so.overwrite = true;
  ScanLandmarkRun r;
  try {
    r = runTracker(session, o, c.common, copy, so, "bench landmarks");
  } catch (...) {
    std::filesystem::remove_all(tmp);
    throw;
  }
  std::filesystem::remove_all(tmp);
  if (r.cancelled) throw Cancelled();
  if (!r.error.empty()) throw Error(r.error);
  const double rate = r.seconds > 0 ? r.trackedScans / r.seconds : 0.0;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s %s, %u process(es): %d scans in %.2f s = %.2f scans/s (%d detected, %d on the "
                ".lm2 crop, %d failed; plugin start-up included)",
                r.tracker.c_str(), r.trackerVersion.c_str(), so.workers, r.trackedScans, r.seconds,
                rate, r.count(LandmarkSource::Detected), r.count(LandmarkSource::Lm2Crop),
                r.count(LandmarkSource::Failed));
  session.say(line);
  session.emitJson({{"db", o.db},
                    {"tracker", r.tracker},
                    {"tracker_version", r.trackerVersion},
                    {"processes", so.workers},
                    {"scans", r.trackedScans},
                    {"seconds", r.seconds},
                    {"scans_per_second", rate},
                    {"detect", r.count(LandmarkSource::Detected)},
                    {"lm2_crop", r.count(LandmarkSource::Lm2Crop)},
                    {"failed", r.count(LandmarkSource::Failed)}});
  return kOk;
}

void addOptions(CLI::App* app, Options& o) {
  app->add_option("--db", o.db, "Database folder (Bosphorus layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--min-score", o.minScore,
                  "Detections scored below this count as misses (then the .lm2 crop is used)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--pad", o.pad,
                  "Border added on each side before tracking, as a fraction of the photo's width "
                  "and height (detectors miss faces that fill the photo; 0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 2.0));
  app->add_option("--pad-fill", o.padFill,
                  "What fills the border: edge (repeated edge pixels) or grey")
      ->capture_default_str()
      ->check(CLI::IsMember({"edge", "grey"}));
  addPluginOptions(app, o.plugin);
}
}  // namespace

void registerLandmarks(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<Options>();
    c->app = app.add_subcommand(
        "landmarks",
        "Run a tracker plugin on every scan photo of a database and write the .pts sidecars");
    addOptions(c->app, *o);
    c->app->add_flag("--overwrite", o->overwrite,
                     "Track scans that already have a .pts too (default: keep them)");
    addCommonOptions(c->app, c->common);
    c->app->get_option("--threads")
        ->description("Tracker processes side by side (0: one per core)");
    c->run = [o](Command& self) { return run(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<Options>();
    c->app = benchGroup(app)->add_subcommand(
        "landmarks", "Tracker speed on a database's photos in scans/second (nothing written)");
    addOptions(c->app, *o);
    addCommonOptions(c->app, c->common);
    c->app->get_option("--threads")
        ->description("Tracker processes side by side (0: one per core)");
    c->run = [o](Command& self) { return runBench(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
