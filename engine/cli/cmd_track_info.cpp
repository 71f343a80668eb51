// persona track-info: what a track holds: frames, faces, success rate, jitter.
#include <cstdio>

#include "commands.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string file;
  bool smooth = false;
  OneEuroOptions filter;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  Track track = readTrack(o.file);
  if (o.smooth) track = smoothTrack(track, o.filter);
  nlohmann::json faces = nlohmann::json::array();
  session.say(o.file + ": " + track.tracker + " track of " +
              std::to_string(track.video.frameCount) + " video frames (" +
              std::to_string(track.video.width) + "x" + std::to_string(track.video.height) + ", " +
              std::to_string(track.video.fps).substr(0, 6) + " fps), " +
              std::to_string(track.faces.size()) + " face(s)" + (o.smooth ? ", smoothed" : ""));
  if (!track.incomplete.empty()) session.say("incomplete: " + track.incomplete);
  for (const auto& s : trackStats(track)) {
    faces.push_back({{"id", s.id},
                     {"label", s.label},
                     {"frames", s.frames},
                     {"success", s.success},
                     {"success_rate", s.successRate},
                     {"detected", s.detected},
                     {"followed", s.followed},
                     {"imported", s.imported},
                     {"mean_confidence", s.meanConfidence},
                     {"jitter", s.jitter},
                     {"jitter_samples", s.jitterSamples}});
    char line[256];
    std::snprintf(line, sizeof line,
                  "  %s (id %d): %d/%d frames with landmarks (%.1f%%), mean confidence %.2f, "
                  "jitter %.2f%% of eye distance",
                  s.label.c_str(), s.id, s.success, s.frames, 100 * s.successRate, s.meanConfidence,
                  s.jitter);
    session.say(line);
  }
  session.emitJson({{"file", o.file},
                    {"tracker", track.tracker},
                    {"version", Track::kFormatVersion},
                    {"video",
                     {{"path", track.video.path},
                      {"fps", track.video.fps},
                      {"width", track.video.width},
                      {"height", track.video.height},
                      {"frame_count", track.video.frameCount}}},
                    {"smoothed", o.smooth},
                    {"complete", track.incomplete.empty()},
                    {"faces", faces}});
  return kOk;
}
}  // namespace

void registerTrackInfo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app =
      app.add_subcommand("track-info", "Summarise a track: frames, faces, success rate, jitter");
  c->app->add_option("track", o->file, "Track file")->required()->check(CLI::ExistingFile);
  addSmoothingOptions(c->app, o->smooth, o->filter, "Measure the");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
