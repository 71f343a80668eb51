// persona correct-track: a track with hand corrections of its landmarks applied
// (persona/track/corrections.h, what build and drive apply with --corrections).
#include "commands.h"
#include "persona/core/error.h"
#include "persona/track/corrections.h"
#include "persona/workspace/workspace.h"
#include "track_options.h"

namespace persona::cli {

namespace {
struct Options {
  std::string track, corrections, workspace, writeCorrections, out;
  int falloff = -1;  // -1: the corrections file's
};

// The studio's corrections of this track, as the studio's Build and Drive take them.
TrackCorrections workspaceCorrections(const Session& session, const Options& o,
                                      const Track& track) {
  const Workspace ws = Workspace::open(o.workspace, workspaceAuthor());
  std::vector<std::string> stale;
  TrackCorrections c = ws.currentTrackCorrections(o.track, track, &stale);
  for (const auto& s : stale)
    session.warn(o.workspace + ": " + o.track + ": correction left out, " + s);
  if (o.falloff >= 0) c.falloff = o.falloff;
  return c;
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  if (o.corrections.empty() == o.workspace.empty())
    throw InvalidArgument("give either --corrections or --workspace", {}, -1, "--corrections");
  const Track track = readTrack(o.track);
  const TrackCorrections corrections = o.workspace.empty()
                                           ? *correctionsOption(o.corrections, o.falloff)
                                           : workspaceCorrections(session, o, track);
  CorrectionSummary s;
  const Track corrected = correctTrack(track, corrections, &s);
  if (!o.writeCorrections.empty()) writeCorrections(o.writeCorrections, corrections);
  writeTrack(o.out, corrected);
  session.say(std::to_string(s.points) + " corrections on " + std::to_string(s.keyframes) +
              " keyframes moved points on " + std::to_string(s.frames) + " frames (falloff " +
              std::to_string(corrections.falloff) + " frames); wrote " + o.out);
  session.emitJson({{"track", o.track},
                    {"corrections", o.corrections},
                    {"workspace", o.workspace},
                    {"corrections_written", o.writeCorrections},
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
      ->check(CLI::ExistingFile);
  c->app
      ->add_option("--workspace", o->workspace,
                   "Instead of --corrections: the studio workspace's corrections of this track "
                   "(those that still fit it, as the studio's Build and Drive apply them)")
      ->check(CLI::ExistingFile);
  c->app->add_option("--write-corrections", o->writeCorrections,
                     "Also write the corrections applied to this file (for build/drive "
                     "--corrections)");
  addFalloffOption(c->app, o->falloff);
  c->app->add_option("--out", o->out, "Corrected track to write")->required();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
