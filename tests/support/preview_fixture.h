#pragma once
// The inputs of the studio's Preview mode, made the way tests/cli/test_cli_preview.cpp makes
// them: a model trained on parametric landmark data, two synthetic performances of one
// script rendered to video (`persona synth-performance`), the actor's Persona and the user's
// keyframes (`persona build`, `persona drive`), and a workspace naming them. Used by
// test_cli_preview, the studio's preview tests and bench_studio_preview.
#include <QString>
#include <filesystem>

#include "persona/core/files.h"
#include "persona/learn/synthetic.h"
#include "persona/prep/work_folder.h"
#include "persona/track/follow.h"
#include "persona/workspace/workspace.h"
#include "support/test_support.h"

namespace persona::test {

struct PreviewFixture {
  std::filesystem::path dir, model, persona, keyframes, actorTrack, userTrack, actorVideo,
      userVideo, workspace;
};

// Makes the fixture in `dir` (a workspace `preview.persona-ws` naming the model, Persona,
// keyframes, both tracks and videos). `error` says what failed; false then.
inline bool makePreviewFixture(const std::filesystem::path& dir, PreviewFixture& f,
                               QString& error) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  f.dir = dir;
  auto p = [&](const std::string& name) { return dir / name; };
  auto run = [&](const QStringList& args) {
    const auto r = runCli(args);
    if (r.exitCode != 0) error = args.join(' ') + ": " + r.err;
    return r.exitCode == 0;
  };
  SyntheticLandmarkOptions so;
  so.subjects = 10;
  so.magnitude = 1.5;
  so.fullMask = true;
  const WorkFolder work(p("work"));
  for (const auto& s : syntheticLandmarkResults(so)) {
    ensureDirectory(work.scanFile(s.id).parent_path());
    writeScanResult(work.scanFile(s.id), s);
  }
  f.model = p("model.json");
  if (!run({"train", "--work", q(p("work")), "--out", q(f.model), "--restarts", "1", "--max-epochs",
            "200", "--seed", "3", "--quiet"}))
    return false;
  writeFileAtomic(
      p("script.json"),
      R"({"fps": 10, "events": [)"
      R"({"class": "LFAU_12", "onset": 1.0, "apex": 1.3, "offset": 1.8, "end": 2.0},)"
      R"({"class": "LFAU_27", "onset": 2.2, "apex": 2.6, "offset": 3.0, "end": 3.3},)"
      R"({"class": "E_SURPRISE", "onset": 3.5, "apex": 3.8, "offset": 4.2, "end": 4.5}]})");
  for (const auto& [subject, stem] : {std::pair{3, "actor"}, std::pair{6, "user"}})
    if (!run({"synth-performance", "--subject", QString::number(subject), "--script",
              q(p("script.json")), "--out-track", q(p(std::string(stem) + ".track.json")),
              "--video", q(p(std::string(stem) + ".avi")), "--quiet"}))
      return false;
  f.actorTrack = p("actor.track.json");
  f.userTrack = p("user.track.json");
  f.actorVideo = p("actor.avi");
  f.userVideo = p("user.avi");
  f.persona = p("actor.persona.json");
  if (!run({"build", "--model", q(f.model), "--track", q(f.actorTrack), "--out", q(f.persona),
            "--quiet"}))
    return false;
  f.keyframes = p("user.keyframes.json");
  // Unsmoothed driving (--smooth 1): the committed preview baselines and the frames with a
  // class but no mask that the tests look for were made from it.
  if (!run({"drive", "--model", q(f.model), "--persona", q(f.persona), "--track", q(f.userTrack),
            "--smooth", "1", "--out", q(f.keyframes), "--quiet"}))
    return false;
  f.workspace = p("preview.persona-ws");
  fs::remove(f.workspace);
  Workspace ws = Workspace::create(f.workspace, "fixture");
  ws.addSource(SourceKind::Model, f.model);
  ws.addSource(SourceKind::Persona, f.persona);
  ws.addSource(SourceKind::Keyframes, f.keyframes);
  ws.addSource(SourceKind::Track, f.actorTrack);
  ws.addSource(SourceKind::Track, f.userTrack);
  ws.addSource(SourceKind::Video, f.actorVideo);
  ws.addSource(SourceKind::Video, f.userVideo);
  return true;
}

// Frame 'index' of a video decoded in order from the start (empty past the end).
inline RgbImage decodeVideoFrame(const std::filesystem::path& video, int index) {
  auto r = openVideo(video);
  RgbImage f;
  for (int i = 0; i <= index; ++i)
    if (!r->read(f)) return {};
  return f;
}

}  // namespace persona::test
