#include "persona/track/scan_landmarks.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/pts.h"
#include "persona/core/version.h"

namespace persona {

void ScanLandmarkOptions::check() const {
  PERSONA_CHECK_OPTION(workers, workers >= 1 && workers <= 64, "must be 1..64");
  PERSONA_CHECK_OPTION(minScore, minScore >= 0 && minScore <= 1, "must be in [0, 1]");
  PERSONA_CHECK_OPTION(lm2CropScale, lm2CropScale >= 1 && lm2CropScale <= 4, "must be 1..4");
  PERSONA_CHECK_OPTION(pad, pad >= 0 && pad <= 2, "must be 0..2");
  PERSONA_CHECK_OPTION(minLm2Points, minLm2Points >= 2 && minLm2Points <= bosphorus::kCount,
                       "must be 2..22");
}

std::string_view toString(LandmarkSource s) {
  switch (s) {
    case LandmarkSource::Detected:
      return "detect";
    case LandmarkSource::Lm2Crop:
      return "lm2_crop";
    case LandmarkSource::Kept:
      return "kept";
    case LandmarkSource::Failed:
      return "failed";
    case LandmarkSource::NotRun:
      break;
  }
  return "not_run";
}

int ScanLandmarkRun::count(LandmarkSource s) const {
  return static_cast<int>(
      std::count_if(items.begin(), items.end(), [s](const auto& i) { return i.source == s; }));
}

namespace {
// The record's format, written and read here.
constexpr const char* kRecordFormat = "persona-landmarks";
constexpr int kRecordVersion = 1;

// Where a scan's .pts goes: the existing sidecar, else beside the scan's photo (or, without
// one, its grid or landmark files).
std::filesystem::path ptsPathOf(const ScanFiles& f) {
  if (!f.pts.empty()) return f.pts;
  for (const auto* p : {&f.png, &f.bnt, &f.lm2, &f.lm3})
    if (!p->empty()) return std::filesystem::path(*p).replace_extension(".pts");
  return f.id.stem() + ".pts";
}

// The largest detection scoring at least minScore, or nullptr.
const DetectedFace* bestFace(const std::vector<DetectedFace>& faces, double minScore) {
  const DetectedFace* best = nullptr;
  for (const auto& f : faces)
    if (f.score >= minScore && f.points.size() == static_cast<std::size_t>(ibug::kCount) &&
        (!best || f.box.area() > best->box.area()))
      best = &f;
  return best;
}

// One scan through the tracker. A PluginError (and Cancelled) escapes; every other fault of
// the scan's files is this item's failure.
void trackOne(const ScanFiles& f, int index, LandmarkTracker& tracker, const ScanLandmarkOptions& o,
              ScanLandmarkItem& item) {
  try {
    if (f.png.empty())
      throw IoError("missing image (.png)", ptsPathOf(f).replace_extension(".png"));
    Point2 offset;
    const RgbImage photo = withBorder(readImage(f.png), o.pad, o.padFill, offset);
    Points2 points;
    const std::vector<DetectedFace> faces = tracker.detect(index, photo, false);
    if (const DetectedFace* face = bestFace(faces, o.minScore)) {
      points = face->points;
      item.source = LandmarkSource::Detected;
      item.score = face->score;
    } else {
      if (f.lm2.empty())
        throw DataError("no face detected and no .lm2 hand landmarks to crop around", f.png);
      const Bosphorus2 lm2 = readLm2(f.lm2);
      Points2 hand;
      for (const auto& p : lm2)
        if (p) hand.push_back(*p + offset);
      if (static_cast<int>(hand.size()) < o.minLm2Points)
        throw DataError("no face detected, and only " + std::to_string(hand.size()) +
                            " labelled .lm2 points to crop around (need " +
                            std::to_string(o.minLm2Points) + ")",
                        f.lm2);
      const Box b = Box::around(hand);
      const double side = std::max(b.width, b.height) * o.lm2CropScale;
      const Point2 c = b.center();
      const Box crop{c.x() - side / 2, c.y() - side / 2, side, side};
      const auto answers = tracker.landmarks(index, photo, {crop});
      if (answers.size() != 1 || answers[0].points.size() != static_cast<std::size_t>(ibug::kCount))
        throw DataError("no face detected, and the tracker gave no 68 points on the .lm2 crop",
                        f.png);
      points = answers[0].points;
      item.source = LandmarkSource::Lm2Crop;
    }
    for (auto& p : points) p -= offset;
    writePts(item.pts, points);
  } catch (const PluginError&) {
    throw;
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    item.source = LandmarkSource::Failed;
    item.error = e.what();
  } catch (const std::exception& e) {
    item.source = LandmarkSource::Failed;
    item.error = item.scan + ": internal error: " + e.what();
  }
}
}  // namespace

ScanLandmarkRun landmarkScans(const ScanListing& listing, const TrackerFactory& makeTracker,
                              const ScanLandmarkOptions& o, const Progress& progress) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  ScanLandmarkRun run;
  run.items.resize(listing.scans.size());
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < listing.scans.size(); ++k) {
    const ScanFiles& f = listing.scans[k];
    ScanLandmarkItem& item = run.items[k];
    item.scan = f.id.stem();
    item.pts = ptsPathOf(f);
    if (!o.overwrite && !f.pts.empty())
      item.source = LandmarkSource::Kept;
    else
      todo.push_back(k);
  }

  // The first tracker is started here, so a plugin that cannot start at all is the caller's
  // error; the other workers start theirs on their own thread.
  const unsigned workers = static_cast<unsigned>(
      std::min<std::size_t>(o.workers, std::max<std::size_t>(1, todo.size())));
  std::vector<std::unique_ptr<LandmarkTracker>> trackers(workers);
  trackers[0] = makeTracker();
  run.tracker = trackers[0]->name();
  run.readyInfo = trackers[0]->readyInfo();
  {
    const auto ready = nlohmann::json::parse(run.readyInfo, nullptr, false);
    if (ready.is_object() && ready.contains("version") && ready["version"].is_string())
      run.trackerVersion = ready["version"].get<std::string>();
  }

  std::atomic<std::size_t> next{0}, done{run.items.size() - todo.size()};
  std::atomic<bool> stop{false};
  std::atomic<int> tracked{0};
  std::mutex mutex;  // run.error, run.stoppedAt, run.cancelled
  const double total = static_cast<double>(std::max<std::size_t>(1, run.items.size()));
  auto work = [&](unsigned w) {
    std::size_t current = todo.size();
    try {
      if (!trackers[w]) trackers[w] = makeTracker();
      for (;;) {
        if (stop || progress.cancelled()) return;
        const std::size_t j = next++;
        if (j >= todo.size()) return;
        current = j;
        const std::size_t k = todo[j];
        trackOne(listing.scans[k], static_cast<int>(j), *trackers[w], o, run.items[k]);
        ++tracked;
        progress.report(static_cast<double>(++done) / total, run.items[k].scan);
        current = todo.size();
      }
    } catch (const Cancelled&) {
      const std::lock_guard lock(mutex);
      run.cancelled = true;
    } catch (const std::exception& e) {
      // The plugin died (or could not start in this worker): stop every worker. (Nothing
      // may escape a worker thread.)
      stop = true;
      const std::lock_guard lock(mutex);
      if (run.error.empty()) {
        run.error = e.what();
        if (current < todo.size()) run.stoppedAt = run.items[todo[current]].scan;
      }
    }
    trackers[w].reset();
  };
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::thread> threads;
    for (unsigned w = 0; w < workers; ++w) threads.emplace_back(work, w);
    for (auto& t : threads) t.join();
  }
  run.cancelled = run.cancelled || progress.cancelled();
  run.trackedScans = tracked;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::filesystem::path landmarkRecordFile(const std::filesystem::path& databaseDir) {
  return databaseDir / "landmarks.json";
}

std::string serializeLandmarkRecord(const ScanLandmarkRun& run, const ScanLandmarkOptions& o) {
  using nlohmann::json;
  json scans = json::array();
  for (const auto& i : run.items) {
    json s = {{"scan", i.scan}, {"pts", i.pts.filename().string()}, {"source", toString(i.source)}};
    if (i.source == LandmarkSource::Detected) s["score"] = i.score;
    if (!i.error.empty()) s["error"] = i.error;
    scans.push_back(std::move(s));
  }
  json ready = json::parse(run.readyInfo, nullptr, false);
  if (ready.is_discarded()) ready = json::object();
  json j = {{"format", kRecordFormat},
            {"version", kRecordVersion},
            {"written_by", std::string("persona ") + PERSONA_VERSION_STRING},
            {"tracker", run.tracker},
            {"tracker_version", run.trackerVersion},
            {"tracker_ready", ready},
            {"overwrite", o.overwrite},
            {"min_score", o.minScore},
            {"lm2_crop_scale", o.lm2CropScale},
            {"pad", o.pad},
            {"pad_fill", toString(o.padFill)},
            {"complete", run.error.empty() && !run.cancelled},
            {"counts",
             {{"scans", run.items.size()},
              {"detect", run.count(LandmarkSource::Detected)},
              {"lm2_crop", run.count(LandmarkSource::Lm2Crop)},
              {"kept", run.count(LandmarkSource::Kept)},
              {"failed", run.count(LandmarkSource::Failed)},
              {"not_run", run.count(LandmarkSource::NotRun)}}},
            {"scans", scans}};
  if (!run.error.empty()) {
    j["error"] = run.error;
    j["stopped_at"] = run.stoppedAt;
  }
  if (run.cancelled) j["cancelled"] = true;
  return detail::dumpJson(j, 1) + "\n";
}

void writeLandmarkRecord(const std::filesystem::path& databaseDir, const ScanLandmarkRun& run,
                         const ScanLandmarkOptions& options) {
  writeFileAtomic(landmarkRecordFile(databaseDir), serializeLandmarkRecord(run, options));
}

ScanLandmarkRun readLandmarkRecord(const std::filesystem::path& databaseDir) {
  const std::filesystem::path path = landmarkRecordFile(databaseDir);
  const std::string file = path.string();
  return detail::guardJson(file, [&] {
    const nlohmann::json j = detail::parseJson(readTextFile(path, kMaxModelFileBytes), file);
    const detail::JsonFields rd{file};
    rd.formatVersion(j, kRecordFormat, kRecordVersion, "scan landmark record");
    ScanLandmarkRun run;
    run.tracker = rd.string(rd.at(j, "tracker", ""), "tracker");
    if (j.contains("tracker_version"))
      run.trackerVersion = rd.string(j["tracker_version"], "tracker_version");
    if (j.contains("error")) run.error = rd.string(j["error"], "error");
    if (j.contains("stopped_at")) run.stoppedAt = rd.string(j["stopped_at"], "stopped_at");
    const nlohmann::json& scans = rd.at(j, "scans", "");
    if (!scans.is_array()) rd.fail("scans", "not a list");
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const std::string f = "scans[" + std::to_string(k) + "].";
      ScanLandmarkItem item;
      item.scan = rd.string(rd.at(scans[k], "scan", f), f + "scan");
      item.pts = rd.string(rd.at(scans[k], "pts", f), f + "pts");
      const std::string source = rd.string(rd.at(scans[k], "source", f), f + "source");
      bool known = false;
      for (LandmarkSource s :
           {LandmarkSource::Detected, LandmarkSource::Lm2Crop, LandmarkSource::Kept,
            LandmarkSource::Failed, LandmarkSource::NotRun})
        if (toString(s) == source) {
          item.source = s;
          known = true;
        }
      if (!known) rd.fail(f + "source", "unknown source '" + source + "'");
      if (scans[k].contains("error")) item.error = rd.string(scans[k]["error"], f + "error");
      run.items.push_back(std::move(item));
    }
    return run;
  });
}

}  // namespace persona
