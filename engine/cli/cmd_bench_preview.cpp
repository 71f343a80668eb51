// persona bench preview: avatar deform + render speed (one core, 512 × 512) and the time of
// a whole preview video (Megamind's main-job drive by default).
#include <chrono>
#include <ctime>
#include <filesystem>

#include "commands_avatar.h"
#include "persona/avatar/preview.h"
#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/persona/pipeline.h"
#include "persona/synth/performance.h"

namespace persona::cli {

namespace {
struct Options {
  int frames = 300, size = 512;
  std::string persona = "build/demo/actor.persona.json";
  std::string keyframes = "build/demo/user.keyframes.json";
  std::string userVideo = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";
  std::string avatar, out;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
// Processor time of this process (the work is one thread): on a shared machine the wall
// clock also counts other processes' work.
double cpuNow() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

int run(Command& c, const Options& o) {
  Session session(c.common);
  const avatar::BoundAvatar ba = avatar::loadBoundAvatar(o.avatar);
  // Control masks of a generated performance (every class of the default script).
  const SyntheticPerformer performer(defaultPerformanceScript(), PerformanceOptions{});
  std::vector<Points3> masks;
  for (int i = 0; i < performer.frameCount(); i += std::max(1, performer.frameCount() / 60))
    masks.push_back(performer.frame(i).mask);
  auto t = Clock::now();
  const avatar::Deformer deformer(ba.avatar, ba.binding);
  const double setup = since(t);
  avatar::AvatarRenderer renderer(
      ba.avatar, avatar::faceCamera(ba.avatar, ba.binding, o.size, o.size), o.size, o.size);
  avatar::Vertices v;
  RgbImage img;
  double deformS = 0.0, renderS = 0.0;
  const double cpu0 = cpuNow();
  Progress progress = session.progress("deform + render");
  for (int i = 0; i < o.frames; ++i) {
    if (progress.cancelled()) throw Cancelled();
    t = Clock::now();
    deformer.deformInto(masks[static_cast<std::size_t>(i) % masks.size()], v);
    deformS += since(t);
    t = Clock::now();
    renderer.render(v, img);
    renderS += since(t);
    progress.report((i + 1.0) / o.frames, "frame " + std::to_string(i));
  }
  session.finishProgress();
  const double fps = o.frames / (deformS + renderS);
  const double cpuFps = o.frames / std::max(1e-9, cpuNow() - cpu0);
  session.say("avatar " + ba.meshPath + ": " + std::to_string(ba.avatar.vertexCount()) +
              " vertices, " + std::to_string(ba.avatar.triangles.rows()) +
              " triangles; deformer set up in " + text::formatDouble(setup) + " s");
  session.say("deform + render at " + std::to_string(o.size) + "x" + std::to_string(o.size) +
              ", one core: " + text::formatDouble(fps) + " frames/s (deform " +
              text::formatDouble(1000 * deformS / o.frames) + " ms, render " +
              text::formatDouble(1000 * renderS / o.frames) + " ms per frame), " +
              text::formatDouble(cpuFps) + " frames per CPU-second (goal >= 60)");
  nlohmann::json summary = {{"avatar", ba.meshPath},
                            {"vertices", ba.avatar.vertexCount()},
                            {"triangles", ba.avatar.triangles.rows()},
                            {"size", o.size},
                            {"frames", o.frames},
                            {"setup_seconds", setup},
                            {"deform_ms", 1000 * deformS / o.frames},
                            {"render_ms", 1000 * renderS / o.frames},
                            {"frames_per_second", fps},
                            {"frames_per_cpu_second", cpuFps},
                            {"goal_met", cpuFps >= 60.0}};
  // The whole preview of a drive, when its files are there.
  std::error_code ec;
  if (std::filesystem::is_regular_file(o.persona, ec) &&
      std::filesystem::is_regular_file(o.keyframes, ec)) {
    t = Clock::now();
    const Persona persona = readPersona(o.persona);
    const KeyframesSummary ks = readKeyframesSummary(o.keyframes);
    const DriveResult kf = readKeyframes(o.keyframes);
    const Track track = readKeyframesTrack(ks.trackPath, kf);
    checkKeyframesTrack(kf, track, o.keyframes);
    checkSamePersona(kf, persona, o.keyframes, o.persona);
    const double load = since(t);
    const double previewCpu0 = cpuNow();
    const std::filesystem::path out =
        o.out.empty() ? std::filesystem::temp_directory_path() / "persona-bench-preview.mp4"
                      : std::filesystem::path(o.out);
    avatar::PreviewInputs in;
    in.persona = &persona;
    in.keyframes = &kf;
    in.userTrack = &track;
    in.userVideo = o.userVideo;
    in.avatar = &ba;
    const avatar::PreviewSummary s = avatar::writePreview(in, out, {}, session.progress("preview"));
    session.finishProgress();
    const double previewCpu = cpuNow() - previewCpu0;
    if (o.out.empty()) std::filesystem::remove(out, ec);
    session.say("preview of " + std::to_string(s.frames) + " frames (" + std::to_string(s.width) +
                "x" + std::to_string(s.height) + "): " + text::formatDouble(s.seconds) +
                " s wall clock, " + text::formatDouble(previewCpu) + " CPU-seconds, plus " +
                text::formatDouble(load) + " s reading the files (goal < 30 s)");
    summary["preview"] = {{"frames", s.frames},        {"seconds", s.seconds},
                          {"cpu_seconds", previewCpu}, {"goal_met", previewCpu < 30.0},
                          {"load_seconds", load},      {"width", s.width},
                          {"height", s.height},        {"keyframes", o.keyframes}};
  } else {
    session.say("preview: skipped (" + o.keyframes + " or " + o.persona +
                " missing; packaging/setup.sh writes them)");
  }
  session.emitJson(summary);
  return kOk;
}
}  // namespace

void registerBenchPreview(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  CLI::App* bench = benchGroup(app);
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = bench->add_subcommand(
      "preview", "Avatar deform + render frames/s (one core) and a whole preview's time");
  c->app->add_option("--frames", o->frames, "Frames to deform and render")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  c->app->add_option("--size", o->size, "Image width and height (px)")
      ->capture_default_str()
      ->check(CLI::Range(16, 4096));
  c->app->add_option("--avatar", o->avatar, "Avatar mesh (default: the default avatar)");
  c->app->add_option("--persona", o->persona, "Persona of the timed preview")
      ->capture_default_str();
  c->app->add_option("--keyframes", o->keyframes, "Its keyframes")->capture_default_str();
  c->app->add_option("--user-video", o->userVideo, "The user's video")->capture_default_str();
  c->app->add_option("--out", o->out, "Keep the preview video here (default: a temporary file)");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
