// persona bench track: frames per second of tracking, end to end (decode, plugin, writing
// the track), when following a face and with detection on every frame. Prints figures;
// asserts nothing.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "commands.h"
#include "persona/core/error.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string video = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";
  int frames = 0;
  int every = 10;
  std::string face = "largest";
  bool skipDetectAll = false;
  PluginChoice plugin;
};

nlohmann::json runOnce(Session& session, const Options& o, int every, const std::string& label) {
  TrackOptions to;
  parseFaceChoice(o.face, to);
  to.every = every;
  to.maxFrames = o.frames;
  auto reader = openVideo(o.video);
  const Progress progress = session.progress(label);
  auto plugin = startPlugin(o.plugin, progress.cancelFlag());  // start-up is not timed
  const auto start = std::chrono::steady_clock::now();
  TrackRunStats stats;
  Track track = trackFrames(*reader, *plugin, to, progress, &stats);
  const auto out = std::filesystem::temp_directory_path() /
                   ("persona-bench-" + std::to_string(::getpid()) + ".json");
  writeTrack(out, track);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove(out);
  session.finishProgress();
  if (stats.cancelled) throw Cancelled();
  if (!stats.error.empty()) throw Error(stats.error);
  int success = 0;
  for (const auto& f : track.faces) success += f.successCount();
  const double fps = seconds > 0 ? stats.frames / seconds : 0;
  char line[256];
  std::snprintf(line, sizeof line,
                "%-22s %4d frames in %6.2f s = %6.1f frames/s  (%d detections, %d landmark calls; "
                "decode %.2f s, plugin %.2f s; %d face frames)",
                label.c_str(), stats.frames, seconds, fps, stats.detectCalls, stats.landmarkCalls,
                stats.decodeSeconds, stats.pluginSeconds, success);
  session.say(line);
  return {{"frames", stats.frames},
          {"seconds", seconds},
          {"fps", fps},
          {"detect_calls", stats.detectCalls},
          {"landmark_calls", stats.landmarkCalls},
          {"decode_seconds", stats.decodeSeconds},
          {"plugin_seconds", stats.pluginSeconds},
          {"face_frames", success},
          {"every", every}};
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  nlohmann::json summary = {{"video", o.video},
                            {"plugin", o.plugin.name},
                            {"face", o.face},
                            {"cores", std::thread::hardware_concurrency()}};
  summary["follow"] =
      runOnce(session, o, o.every, "following (every " + std::to_string(o.every) + ")");
  if (!o.skipDetectAll)
    summary["detect_every_frame"] = runOnce(session, o, 1, "detection every frame");
  session.emitJson(summary);
  return kOk;
}

}  // namespace

void registerBenchTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app =
      benchGroup(app)->add_subcommand("track", "Tracking speed on a video (default Megamind.avi)");
  c->app->add_option("--video", o->video, "Video to track")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  c->app->add_option("--frames", o->frames, "Frames to use (0: all)")
      ->check(CLI::NonNegativeNumber);
  c->app->add_option("--every", o->every, "Re-detection interval when following")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->app->add_option("--face", o->face, "Face choice as for 'persona track'")
      ->capture_default_str();
  c->app->add_flag("--follow-only", o->skipDetectAll, "Skip the detection-on-every-frame run");
  addPluginOptions(c->app, o->plugin);
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
