// persona import: a landmark track from another tracker's output (OpenFace, MediaPipe,
// ibug .pts sequences, face-api JSON).
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/text.h"
#include "persona/track/filter.h"
#include "persona/track/follow.h"
#include "persona/track/importers.h"

namespace persona::cli {

namespace {
struct Options {
  std::string from;
  std::string file;
  std::string out;
  double fps = 0;
  std::string size;
  std::string video;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  ImportOptions io;
  io.fps = o.fps;
  if (!o.size.empty()) {
    const auto parts = text::split(o.size, 'x');
    const auto w = parts.size() == 2 ? text::toLong(parts[0]) : std::nullopt;
    const auto h = parts.size() == 2 ? text::toLong(parts[1]) : std::nullopt;
    if (!w || !h || *w <= 0 || *h <= 0)
      throw InvalidArgument("expected WIDTHxHEIGHT, got '" + o.size + "'", {}, -1, "--size");
    io.width = static_cast<int>(*w);
    io.height = static_cast<int>(*h);
  }
  VideoInfo source;
  if (!o.video.empty()) {
    source = openVideo(o.video)->info();
    if (io.width == 0) io.width = source.width;
    if (io.height == 0) io.height = source.height;
    if (io.fps == 0) io.fps = source.fps;
  }
  const ImportKind kind = importKindFromName(o.from);
  Track track = importTrack(kind, o.file, io);
  if (!o.video.empty()) {
    track.video.path = source.path;
    track.video.width = source.width;
    track.video.height = source.height;
    track.video.frameCount = std::max(track.video.frameCount, source.frameCount);
    if (o.fps == 0) track.video.fps = source.fps;
  }
  writeTrack(o.out, track);
  nlohmann::json faces = nlohmann::json::array();
  int frames = 0;
  for (const auto& s : trackStats(track)) {
    frames = std::max(frames, s.frames);
    faces.push_back(
        {{"id", s.id}, {"label", s.label}, {"frames", s.frames}, {"success", s.success}});
    session.say(s.label + ": " + std::to_string(s.success) + "/" + std::to_string(s.frames) +
                " frames with landmarks");
  }
  session.say("wrote " + o.out + " (" + std::string(importKindName(kind)) + ", " +
              std::to_string(track.faces.size()) + " face(s))");
  session.emitJson({{"from", o.from},
                    {"file", o.file},
                    {"out", o.out},
                    {"frames", frames},
                    {"fps", track.video.fps},
                    {"faces", faces}});
  return kOk;
}
}  // namespace

void registerImport(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("import", "Convert another tracker's landmarks into a track");
  c->app
      ->add_option("--from", o->from,
                   "openface (CSV), mediapipe (JSON), pts (folder or list "
                   "of .pts files), faceapi (JSON)")
      ->required()
      ->check(CLI::IsMember({"openface", "mediapipe", "pts", "faceapi"}));
  c->app->add_option("file", o->file, "The file (or .pts folder/list) to import")
      ->required()
      ->check(CLI::ExistingPath);
  c->app->add_option("--out", o->out, "Track file to write (.json)")->required();
  c->app
      ->add_option("--fps", o->fps,
                   "Frame rate when the file has none (default: from "
                   "timestamps, else 30)")
      ->check(CLI::NonNegativeNumber);
  c->app->add_option("--size", o->size,
                     "Image size WIDTHxHEIGHT for normalised coordinates (MediaPipe)");
  c->app
      ->add_option("--video", o->video,
                   "The source video: its path, size and rate go into the track")
      ->check(CLI::ExistingFile);
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
