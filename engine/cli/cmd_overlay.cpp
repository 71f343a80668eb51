// persona overlay: the video (or frame images) with a track's landmarks drawn on it.
#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/text.h"
#include "persona/persona/classify_track.h"
#include "persona/track/overlay.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string file;
  std::string out;
  std::string video;
  std::string classes;
  std::vector<std::string> frames;
  bool smooth = false;
  OneEuroOptions filter;
};

// "12", "10-20" or "10-20:5" (every 5th).
void parseFrames(const std::string& spec, std::vector<int>& out) {
  const auto colon = spec.find(':');
  const std::string range = spec.substr(0, colon);
  long step = 1;
  if (colon != std::string::npos) {
    const auto s = text::toLong(spec.substr(colon + 1));
    if (!s || *s <= 0) throw InvalidArgument("bad step in '" + spec + "'", {}, -1, "--frames");
    step = *s;
  }
  const auto dash = range.find('-');
  const auto a = text::toLong(range.substr(0, dash));
  const auto b = dash == std::string::npos ? a : text::toLong(range.substr(dash + 1));
  if (!a || !b || *a < 0 || *b < *a)
    throw InvalidArgument("expected N, A-B or A-B:STEP, got '" + spec + "'", {}, -1, "--frames");
  for (long i = *a; i <= *b; i += step) out.push_back(static_cast<int>(i));
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  Track track = readTrack(o.file);
  if (o.smooth) track = smoothTrack(track, o.filter);
  OverlayOptions oo;
  for (const auto& f : o.frames) parseFrames(f, oo.frames);
  if (!o.classes.empty()) oo.captions = readClassificationCaptions(o.classes);
  const int n = writeOverlay(track, o.video, o.out, oo, session.progress("overlay"));
  session.finishProgress();
  const bool video = isVideoPath(o.out);
  session.say("wrote " + std::to_string(n) + " frame(s) to " + o.out);
  session.emitJson({{"out", o.out},
                    {"kind", video ? "video" : "png"},
                    {"frames_written", n},
                    {"classes", o.classes},
                    {"smoothed", o.smooth}});
  return kOk;
}
}  // namespace

void registerOverlay(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("overlay",
                              "Draw a track's landmarks over its video (PNG frames or a video)");
  c->app->add_option("track", o->file, "Track file")->required()->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Folder for frame_NNNNNN.png, or a video file (.avi, .mp4)")
      ->required();
  c->app->add_option("--video", o->video, "Source video (default: the one named in the track)")
      ->check(CLI::ExistingFile);
  c->app->add_option("--frames", o->frames,
                     "Frames to draw: N, A-B or A-B:STEP (repeatable; default all)");
  c->app
      ->add_option("--classes", o->classes,
                   "Also draw the mouth and brow classes of a persona classify-track file")
      ->check(CLI::ExistingFile);
  addSmoothingOptions(c->app, o->smooth, o->filter, "Draw the");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
