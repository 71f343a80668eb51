// persona preview: the side-by-side video of a drive (user, actor, avatar, timeline).
#include "commands_avatar.h"
#include "persona/avatar/preview.h"
#include "persona/core/error.h"
#include "persona/core/text.h"
#include "persona/persona/pipeline.h"
#include "persona/track/overlay.h"

namespace persona::cli {

namespace {
struct Options {
  std::string persona, keyframes, userVideo, actorVideo, track, avatar, binding, out;
  avatar::PreviewOptions preview;
  std::string frames;
};

int run(Command& c, Options o) {
  Session session(c.common);
  const Persona persona = readPersona(o.persona);
  const KeyframesSummary ks = readKeyframesSummary(o.keyframes);
  const std::string trackPath = o.track.empty() ? ks.trackPath : o.track;
  if (trackPath.empty())
    throw InvalidArgument("the keyframes name no user track: give --track", {}, -1, "track");
  const DriveResult kf = readKeyframes(o.keyframes);
  const Track track = readKeyframesTrack(trackPath, kf);
  checkKeyframesTrack(kf, track, o.keyframes);
  checkSamePersona(kf, persona, o.keyframes, o.persona);
  const avatar::BoundAvatar ba = avatar::loadBoundAvatar(o.avatar, o.binding);
  if (!o.frames.empty()) {
    const auto dash = o.frames.find('-');
    const auto a = text::toLong(o.frames.substr(0, dash));
    const auto b = dash == std::string::npos ? a : text::toLong(o.frames.substr(dash + 1));
    if (!a || !b || *a < 0 || *b < *a)
      throw InvalidArgument("expected N or A-B, got '" + o.frames + "'", {}, -1, "--frames");
    for (long i = *a; i <= *b; ++i) o.preview.frames.push_back(static_cast<int>(i));
  }
  avatar::PreviewInputs in;
  in.persona = &persona;
  in.keyframes = &kf;
  in.userTrack = &track;
  in.userVideo = o.userVideo;
  in.actorVideo = o.actorVideo;
  in.avatar = &ba;
  const avatar::PreviewSummary s =
      avatar::writePreview(in, o.out, o.preview, session.progress("preview"));
  session.finishProgress();
  session.say((s.cancelled ? "cancelled: kept " : "wrote ") + std::to_string(s.frames) +
              " frame(s) of " + std::to_string(s.width) + "x" + std::to_string(s.height) + " to " +
              o.out + " in " + text::formatDouble(s.seconds) + " s");
  session.emitJson({{"out", o.out},
                    {"kind", isVideoPath(o.out) ? "video" : "png"},
                    {"frames_written", s.frames},
                    {"width", s.width},
                    {"height", s.height},
                    {"keyframes", kf.keyframeCount()},
                    {"avatar", ba.meshPath},
                    {"cancelled", s.cancelled},
                    {"seconds", s.seconds}});
  return s.cancelled ? kCancelled : kOk;
}
}  // namespace

void registerPreview(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand(
      "preview", "Side-by-side video of a drive: user, actor's source frame, avatar, timeline");
  c->app->add_option("--persona", o->persona, "The actor's Persona")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--keyframes", o->keyframes, "Keyframes from persona drive with that Persona")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--user-video", o->userVideo, "The user's video (the track's source)")
      ->required();
  c->app->add_option("--actor-video", o->actorVideo, "The actor's video (default: the Persona's)");
  c->app->add_option("--track", o->track, "The user's track (default: the one the keyframes name)");
  c->app->add_option("--avatar", o->avatar, "Avatar mesh (default: the default avatar)")
      ->check(CLI::ExistingFile);
  c->app->add_option("--binding", o->binding, "Its binding (default: MESH's .binding.json)")
      ->check(CLI::ExistingFile);
  c->app
      ->add_option("--out", o->out, "Video file (.mp4, .avi, .mov, .mkv) or folder for PNG frames")
      ->required();
  c->app->add_flag("--avatar-only", o->preview.avatarOnly, "Only the avatar and the timeline");
  c->app->add_flag("--compare-user-mask", o->preview.compareUserMask,
                   "Also the avatar driven by the user's own mask K_U, beside the Persona's");
  c->app->add_option("--height", o->preview.paneHeight, "Pane height (px)")->capture_default_str();
  c->app->add_option("--blend", o->preview.blend, "Blend window of the dense masks (frames)")
      ->capture_default_str();
  c->app->add_option("--frames", o->frames, "Only these user frames: N or A-B");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
