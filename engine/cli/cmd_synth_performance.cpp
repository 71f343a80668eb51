// persona synth-performance: a synthetic subject acting a script of expression classes and
// action units, as a landmark track, per-frame ground truth and (optionally) a video.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/synth/performance.h"

namespace persona::cli {

namespace {
struct Options {
  PerformanceOptions performance;
  std::string script;
  double fps = 0.0;
  std::string track, truth, video;
  bool printScript = false;
};

int run(Command& c, const Options& o) {
  PerformanceScript script =
      o.script.empty() ? defaultPerformanceScript() : readPerformanceScript(o.script);
  if (o.fps > 0) script.fps = o.fps;
  if (o.printScript) {
    std::cout << serializePerformanceScript(script);
    return kOk;
  }
  if (o.track.empty() && o.truth.empty() && o.video.empty())
    throw InvalidArgument("nothing to write: give --out-track, --truth and/or --video");
  const auto start = std::chrono::steady_clock::now();
  Session session(c.common);
  const SyntheticPerformer performer(script, o.performance);
  const std::string scriptName = o.script.empty() ? "default" : o.script;
  session.say("synth-performance: subject " + std::to_string(o.performance.subject) + " (seed " +
              std::to_string(o.performance.seed) + "), script " + scriptName + ": " +
              std::to_string(performer.frameCount()) + " frames at " +
              std::to_string(script.fps).substr(0, 5) + " fps");

  // Points and truth first (fast), then the video; the files are written last so that the
  // track names a video that exists.
  const bool withVideo = !o.video.empty();
  const Progress progress = session.progress("synth-performance");
  const std::vector<PerformanceFrame> frames =
      performFrames(performer, c.common.threads, withVideo ? progress.sub(0.0, 0.1) : progress);
  PerformanceVideo video;
  if (withVideo)
    video = writePerformanceVideo(o.video, performer, c.common.threads, progress.sub(0.1, 1.0));
  session.finishProgress();
  if (!o.truth.empty()) writePerformanceTruth(o.truth, performer, frames);
  if (!o.track.empty()) {
    if (std::filesystem::path(o.track).has_parent_path())
      ensureDirectory(std::filesystem::path(o.track).parent_path());
    writeTrack(o.track, performanceTrack(performer, frames, o.video));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.track.empty()) session.say("wrote " + o.track);
  if (!o.truth.empty()) session.say("wrote " + o.truth);
  if (withVideo)
    session.say("wrote " + o.video + ": " + std::to_string(video.frames) + " frames of " +
                std::to_string(o.performance.imageWidth) + "x" +
                std::to_string(o.performance.imageHeight));
  session.emitJson({{"subject", o.performance.subject},
                    {"seed", o.performance.seed},
                    {"take", o.performance.take},
                    {"script", scriptName},
                    {"fps", script.fps},
                    {"frames", performer.frameCount()},
                    {"duration", script.length()},
                    {"events", script.events.size()},
                    {"track", o.track},
                    {"truth", o.truth},
                    {"video", o.video},
                    {"video_frames", video.frames},
                    {"complete", !video.cancelled},
                    {"seconds", seconds}});
  if (video.cancelled) {
    session.warn("persona synth-performance: cancelled; " + o.video + " holds the first " +
                 std::to_string(video.frames) + " frames");
    throw Cancelled();
  }
  return kOk;
}
}  // namespace

void registerSynthPerformance(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "synth-performance",
      "A synthetic subject (the same person as in `persona synth`'s database for the same seed) "
      "acting a script of expression classes and action units: a landmark track, per-frame "
      "ground truth (classes, intensities, noise-free points, the subject's own 3D control "
      "mask) and optionally a rendered video");
  sub->add_option("--subject", o->performance.subject,
                  "Subject number (folder bsNNN of the database; a number outside the training "
                  "database is a held-out person)")
      ->required();
  sub->add_option("--seed", o->performance.seed,
                  "The database's seed (with --subject: who performs)")
      ->capture_default_str();
  sub->add_option("--take", o->performance.take,
                  "Another take of the same person: other variation, camera and noise")
      ->capture_default_str();
  sub->add_option("--script", o->script,
                  "Performance script (JSON, see README); default: every class")
      ->check(CLI::ExistingFile);
  sub->add_option("--fps", o->fps, "Frame rate (overrides the script's)")
      ->check(CLI::Range(1.0, 120.0));
  sub->add_option("--out-track", o->track, "Landmark track to write (persona-track JSON)");
  sub->add_option("--truth", o->truth, "Ground truth to write (persona-performance-truth JSON)");
  sub->add_option("--video", o->video, "Rendered video to write (.avi: MJPG, .mp4: mp4v)");
  sub->add_option("--pts-noise", o->performance.ptsNoise,
                  "Tracker noise on the track's points (px, sd)")
      ->capture_default_str();
  sub->add_option("--head-motion", o->performance.headMotion,
                  "Amplitude of slow head rotation (degrees; 0: still)")
      ->capture_default_str();
  sub->add_flag("!--no-leakage", o->performance.leakage,
                "Perform exactly the script's AUs (no leakage of two random AUs per event)");
  sub->add_option("--image-width", o->performance.imageWidth, "Video frame width (px)")
      ->capture_default_str();
  sub->add_option("--image-height", o->performance.imageHeight, "Video frame height (px)")
      ->capture_default_str();
  sub->add_flag("--print-script", o->printScript, "Print the script in use as JSON and stop");
  c->app = sub;
  addCommonOptions(sub, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
