// persona correct-track: a track with hand corrections of its landmarks applied
// (persona/track/corrections.h, what build and drive apply with --corrections).
#include "commands.h"
#include "persona/track/corrections.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string track, corrections, out;
  int falloff = -1;  // -1: the corrections file's
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  const Track track = readTrack(o.track);
  const TrackCorrections corrections = *correctionsOption(o.corrections, o.falloff);
  CorrectionSummary s;
  const Track corrected = correctTrack(track, corrections, &s);
  writeTrack(o.out, corrected);
  session.say(std::to_string(s.points) + " corrections on " + std::to_string(s.keyframes) +
              " keyframes moved points on " + std::to_string(s.frames) + " frames (falloff " +
              std::to_string(corrections.falloff) + " frames); wrote " + o.out);
  session.emitJson({{"track", o.track},
                    {"corrections", o.corrections},
                    {"out", o.out},
                    {"falloff", corrections.falloff},
                    {"points", s.points},
                    {"keyframes", s.keyframes},
                    {"frames_changed", s.frames}});
  return kOk;
}
}  // namespace

void registerCorrectTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand(
      "correct-track",
      "Apply hand corrections of landmarks on keyframes to a track (interpolated between "
      "keyframes, fading out beyond them)");
  c->app->add_option("--track", o->track, "Track file")->required()->check(CLI::ExistingFile);
  c->app
      ->add_option("--corrections", o->corrections,
                   "Corrections file (persona-track-corrections, version 1)")
      ->required()
      ->check(CLI::ExistingFile);
  addFalloffOption(c->app, o->falloff);
  c->app->add_option("--out", o->out, "Corrected track to write")->required();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
