// persona track: landmarks from a video through a tracker plugin, written as a track.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/track/filter.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string video;
  std::string out;
  std::string face = "largest";
  TrackOptions loop;  // the loop's flags bind to its fields: its defaults are theirs
  std::string calibration;
  PluginChoice plugin;
};

int run(Command& c, const Options& o) {
  TrackOptions to = o.loop;
  parseFaceChoice(o.face, to);
  to.check();
  TrackerChoice tracker = trackerChoice(o.plugin);
  tracker.calibration = o.calibration;
  Session session(c.common);
  VideoTracking run = trackVideo(o.video, tracker, to, session.progress("track"));
  session.finishProgress();
  const Track& track = run.track;
  const TrackRunStats& stats = run.stats;
  const std::string& pluginDir = run.pluginDir;
  writeTrack(o.out, track);

  nlohmann::json faces = nlohmann::json::array();
  for (const auto& s : trackStats(track)) {
    faces.push_back({{"id", s.id},
                     {"label", s.label},
                     {"success", s.success},
                     {"success_rate", s.successRate},
                     {"detected", s.detected},
                     {"followed", s.followed}});
    session.say(s.label + ": " + std::to_string(s.success) + "/" + std::to_string(s.frames) +
                " frames with landmarks (" + std::to_string(s.detected) + " detected, " +
                std::to_string(s.followed) + " followed)");
  }
  const double fps = stats.seconds > 0 ? stats.frames / stats.seconds : 0.0;
  session.say("wrote " + o.out + ": " + std::to_string(stats.frames) + " frames, " +
              std::to_string(track.faces.size()) + " face(s), " + std::to_string(fps).substr(0, 5) +
              " frames/s");
  nlohmann::json summary = {{"video", o.video},
                            {"out", o.out},
                            {"plugin", o.plugin.name},
                            {"plugin_dir", pluginDir},
                            {"calibration", track.calibration},
                            {"frames", stats.frames},
                            {"face_at", to.at},
                            {"faces", faces},
                            {"detect_calls", stats.detectCalls},
                            {"landmark_calls", stats.landmarkCalls},
                            {"scene_cuts", stats.sceneCuts},
                            {"lost", stats.lost},
                            {"kept_undetected", stats.keptUndetected},
                            {"followed_back", stats.followedBack},
                            {"detect_pad", to.detectPad},
                            {"border_detections", stats.borderDetections},
                            {"max_undetected", to.maxUndetected},
                            {"mirror", to.mirror},
                            {"unconfirmed", stats.unconfirmed},
                            {"seconds", stats.seconds},
                            {"fps", fps},
                            {"complete", stats.error.empty()}};
  if (!stats.error.empty()) summary["error"] = stats.error;
  session.emitJson(summary);
  if (stats.cancelled) throw Cancelled();
  if (!stats.error.empty()) {
    session.warn("persona track: " + stats.error + "; the " + std::to_string(stats.frames) +
                 " frames done are in " + o.out);
    return kFailed;
  }
  return kOk;
}
}  // namespace

void registerTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("track", "Track facial landmarks in a video with a tracker plugin");
  c->app->add_option("video", o->video, "Video file (decoded with OpenCV)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Track file to write (.json)")->required();
  c->app
      ->add_option("--calibration", o->calibration,
                   "Tracker calibration (persona calibrate-tracker) of this plugin: the track's "
                   "points go through it, as persona calibrate-track would put them")
      ->check(CLI::ExistingFile);
  c->app
      ->add_option("--face", o->face,
                   "Which face: largest, box=x,y,w,h (nearest to it) or "
                   "identity (one track per person)")
      ->capture_default_str();
  c->app
      ->add_option("--face-at,--at", o->loop.at,
                   "The frame --face box= was chosen in: the face is followed from there "
                   "forward to the end and backward to frame 0")
      ->check(CLI::NonNegativeNumber);
  c->app
      ->add_option("--every", o->loop.every,
                   "Re-detect at least every N frames (1: detect on every frame)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->app
      ->add_option("--max-undetected", o->loop.maxUndetected,
                   "Seconds a face is followed away from the last detection that found it; a "
                   "re-detection that misses it after that drops it (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->app->add_flag("--mirror", o->loop.mirror,
                   "Also run the landmarks on the mirrored frame and average each point with its "
                   "mirror point (twice the landmark calls; the tracker's lopsided errors cancel)");
  c->app->add_option("--max-frames", o->loop.maxFrames, "Stop after N frames (0: all)")
      ->check(CLI::NonNegativeNumber);
  c->app->add_option("--min-score", o->loop.minScore, "Ignore detections scored below this")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  c->app
      ->add_option("--detect-pad", o->loop.detectPad,
                   "Detect in the frame inside a border of this fraction of its width and "
                   "height, edge pixels repeated (detectors miss faces that fill the frame; 0: "
                   "the frame as it is)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 2.0));
  c->app
      ->add_option("--identity-threshold", o->loop.identityThreshold,
                   "--face identity: faces whose descriptors are nearer than this are one "
                   "person (0: the plugin's own, its manifest's identity_threshold)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  addPluginOptions(c->app, o->plugin);
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
