// persona prep: preprocesses a scan database into a work folder (landmarks, contours,
// control masks, quality flags, summary).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/prep/preprocessor.h"
#include "persona/synth/generator.h"
#include "persona/track/calibration.h"
#include "persona/track/scan_landmarks.h"
#include "persona/workspace/workspace.h"

namespace persona::cli {

namespace {
struct Options {
  std::string db, out, landmarks, workspace, calibration;
  std::string landmarksFrom = "pts";
  double edgeMargin = PreprocessOptions{}.edgeMargin;
};

// --landmarks-from truth: the generator's noise-free points of each scan (its .truth.json)
// written as .pts into WORK/truth_landmarks/, which then serves as the landmark folder (so the
// work folder shows what prep used). A scan without a readable truth file is reported and
// then fails in prep for its missing .pts.
std::filesystem::path truthLandmarks(Session& session, const std::filesystem::path& db,
                                     const std::filesystem::path& work) {
  const std::filesystem::path dir = work / "truth_landmarks";
  std::filesystem::remove_all(dir);
  ensureDirectory(dir);
  int written = 0;
  for (const auto& f : listScans(db).scans) {
    const std::filesystem::path truth = truthFileOf(f);
    if (truth.empty()) continue;
    try {
      writePts(dir / (f.id.stem() + ".pts"), readTruthImageLandmarks(truth));
      ++written;
    } catch (const Error& e) {
      session.warn("error: " + std::string(e.what()));
    }
  }
  session.say("prep: generator truth landmarks of " + std::to_string(written) + " scans in " +
              dir.string());
  return dir;
}

// --calibration CAL: the tracker's .pts (those landmarks.json records as this tracker's)
// through the calibration, written into WORK/calibrated_landmarks/, which then serves as the
// landmark folder. A scan the record does not list as tracked is reported and then fails in
// prep for its missing .pts; so does one whose .pts cannot be read.
std::filesystem::path calibratedLandmarks(Session& session, const Options& o,
                                          const std::filesystem::path& db) {
  const TrackerCalibration cal = readCalibration(o.calibration);
  const ScanLandmarkRun record = readLandmarkRecord(db);
  requireCalibrationFor(cal, record.tracker);  // the tracker landmarks.json names
  std::set<std::string> tracked;
  for (const ScanLandmarkItem& i : record.items)
    if (madeByTheTracker(i.source)) tracked.insert(i.scan);
  const std::filesystem::path dir = std::filesystem::path(o.out) / "calibrated_landmarks";
  std::filesystem::remove_all(dir);
  ensureDirectory(dir);
  int written = 0;
  for (const auto& f : listScans(db, o.landmarks).scans) {
    if (!tracked.count(f.id.stem()) || f.pts.empty()) {
      session.warn("error: " + f.id.stem() + ": no points of " + cal.tracker +
                   " to calibrate (landmarks.json does not list it as tracked)");
      continue;
    }
    try {
      writePts(dir / (f.id.stem() + ".pts"), calibratePoints(cal, readPts(f.pts)));
      ++written;
    } catch (const Error& e) {
      session.warn("error: " + f.pts.string() + ": " + e.what());
    }
  }
  session.say("prep: " + std::to_string(written) + " scans' " + cal.tracker + " points through " +
              o.calibration + " in " + dir.string());
  return dir;
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  // A studio workspace supplies the manual corrections (and, when --db is left out, the
  // database it refers to).
  Corrections corrections;
  std::filesystem::path db = o.db;
  if (!o.workspace.empty()) {
    const Workspace ws = Workspace::open(o.workspace, workspaceAuthor());
    corrections = ws.corrections();
    if (db.empty()) db = ws.database();
    session.say("prep: " + std::to_string(corrections.size()) + " corrected scans from " +
                o.workspace);
  }
  if (db.empty()) throw InvalidArgument("give --db, or a --workspace that refers to a database");
  std::filesystem::path landmarks = o.landmarks;
  if (o.landmarksFrom == "truth") {
    if (!o.landmarks.empty())
      throw InvalidArgument("give either --landmarks or --landmarks-from truth", {}, -1,
                            "--landmarks-from");
    if (!o.calibration.empty())
      throw InvalidArgument("--calibration takes a tracker's points, not the generator truth", {},
                            -1, "--calibration");
    landmarks = truthLandmarks(session, db, o.out);
  } else if (!o.calibration.empty()) {
    landmarks = calibratedLandmarks(session, o, db);
  }
  const ScanListing listing = listScans(db, landmarks);
  if (listing.scans.empty())
    throw DataError("holds no scans to preprocess (" + std::to_string(listing.skipped.size()) +
                        " files skipped: excluded categories or names not bsNNN_CATEGORY_CODE_k)",
                    db);
  PreprocessOptions options;
  options.edgeMargin = o.edgeMargin;
  const Preprocessor preprocessor(options);
  const WorkFolder work(o.out);
  const auto start = std::chrono::steady_clock::now();
  PrepSummary summary;
  bool cancelled = false;
  try {
    summary = preprocessDatabase(listing, work, preprocessor, corrections, c.common.threads,
                                 session.progress("prep"));
  } catch (const Cancelled&) {
    cancelled = true;
  }
  session.finishProgress();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cancelled) {
    session.warn("prep: cancelled; results so far are in " + work.root().string() +
                 " (summary.json lists the scans not run)");
    return kCancelled;
  }
  for (const auto& i : summary.items)
    if (i.outcome == PrepItem::Outcome::Failed) session.warn("error: " + i.error);
  const int accepted = summary.count(PrepItem::Outcome::Accepted);
  const int rejected = summary.count(PrepItem::Outcome::Rejected);
  const int failed = summary.count(PrepItem::Outcome::Failed);
  session.say(std::to_string(summary.items.size()) + " scans: " + std::to_string(accepted) +
              " accepted, " + std::to_string(rejected) + " rejected, " + std::to_string(failed) +
              " failed, " + std::to_string(summary.skipped.size()) + " skipped -> " +
              work.summaryFile().string());
  int fallback = 0;
  for (const auto& i : summary.items) fallback += i.contourFallback.empty() ? 0 : 1;
  if (fallback)
    session.say(std::to_string(fallback) +
                " scans with unused points (jaw line) outside the photo or the scanned area: "
                "flagged, moved onto the face contour (summary.json, \"contour_fallback\")");
  int nearEdge = 0;  // accepted scans with a component point within the edge margin
  for (const auto& i : summary.items)
    nearEdge +=
        i.outcome == PrepItem::Outcome::Accepted &&
        std::any_of(i.flags.begin(), i.flags.end(), [](const QualityFlag& f) {
          return f.code == "landmarks_just_outside_image" || f.code == "landmarks_just_off_grid";
        });
  if (nearEdge)
    session.say(std::to_string(nearEdge) +
                " accepted scans with points a component uses just beyond the photo or the "
                "scanned area (within the edge margin): flagged, kept (summary.json, "
                "\"warnings\")");
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& i : summary.items)
    if (i.outcome == PrepItem::Outcome::Failed)
      failures.push_back({{"scan", i.scan}, {"error", i.error}});
  session.emitJson({{"scans", summary.items.size()},
                    {"accepted", accepted},
                    {"rejected", rejected},
                    {"failed", failed},
                    {"skipped", summary.skipped.size()},
                    {"failures", failures},
                    {"contour_fallback_scans", fallback},
                    {"edge_margin_scans", nearEdge},
                    {"landmarks_from", o.landmarksFrom},
                    {"calibration", o.calibration},
                    {"edge_margin", o.edgeMargin},
                    {"seconds", seconds},
                    {"summary", work.summaryFile().string()}});
  return failed ? kSomeFailed : kOk;
}
}  // namespace

void registerPrep(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("prep",
                              "Preprocess a scan database: 2D->3D registration, hole filling, "
                              "depth, contour, control masks");
  c->app->add_option("--db", o->db, "Database folder (Bosphorus layout)")
      ->check(CLI::ExistingDirectory);
  c->app
      ->add_option("--workspace", o->workspace,
                   "Studio workspace whose manual corrections (landmarks, contours, accept/"
                   "reject) are applied; its database is used when --db is left out")
      ->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Work folder to write (scans/, summary.json)")->required();
  c->app
      ->add_option("--landmarks", o->landmarks,
                   "Folder with the .pts iBUG landmark files (default: beside the scans)")
      ->check(CLI::ExistingDirectory);
  c->app
      ->add_option("--landmarks-from", o->landmarksFrom,
                   "pts: the .pts files (a tracker's, see 'persona landmarks'); truth: a synthetic "
                   "database's generator truth (<stem>.truth.json), for comparison")
      ->capture_default_str()
      ->check(CLI::IsMember({"pts", "truth"}));
  c->app
      ->add_option("--calibration", o->calibration,
                   "Tracker calibration (persona calibrate-tracker) the .pts go through first; "
                   "landmarks.json must name the same tracker")
      ->check(CLI::ExistingFile);
  c->app
      ->add_option("--edge-margin", o->edgeMargin,
                   "Points a component uses may lie this far beyond the photo or the scanned "
                   "area (fraction of the outer-eye-corner distance) and only be flagged; "
                   "0: they reject the scan")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.25));
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
