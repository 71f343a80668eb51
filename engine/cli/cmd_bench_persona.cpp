// persona bench build / bench drive: frames per second of building a Persona from a landmark
// track and of driving it (tracking excluded), on one core (goals: >= 2,000 and >= 5,000).
// Without inputs both run on parametric landmark data: a model trained on synthetic subjects
// (learn/synthetic.h, with full masks so depth samples exist), an actor's and a user's track
// made of two held-out subjects' scans repeated as frames. Then the same on all cores: one run
// per hardware thread in parallel (wall clock).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <vector>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/parallel.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"

namespace persona::cli {

namespace {
struct Options {
  std::string model, track, persona;
  int face = -1, frames = 20000, subjects = 12, repeat = 1;
  std::string neutral = "first-second";
  std::uint64_t seed = 1;
};

// A track of 'frames' frames cycling over a subject's scans (its first neutral scan first,
// held for the first second so the first-second neutral is that scan), as image pixels.
Track subjectTrack(const std::vector<ScanResult>& scans, int subject, int frames) {
  const std::vector<const ScanResult*> own = subjectScansNeutralFirst(scans, subject);
  Track t;
  t.tracker = "bench";
  t.video.fps = 30;
  FaceTrack f;
  for (int i = 0; i < frames; ++i) {
    const ScanResult& s = *own[i < 30 ? 0 : static_cast<std::size_t>(i) % own.size()];
    TrackFrame tf;
    tf.index = i;
    tf.time = i / 30.0;
    tf.success = true;
    tf.confidence = 1;
    for (int k = 0; k < ibug::kCount; ++k)
      tf.points.emplace_back(300 + 4 * s.maskRegistered[k].x(), 350 - 4 * s.maskRegistered[k].y());
    f.frames.push_back(std::move(tf));
  }
  t.faces.push_back(std::move(f));
  return t;
}

struct Fixture {
  Model model;
  Track actor, user;
  std::string source;
};

Fixture syntheticFixture(const Options& o, Session& session) {
  SyntheticLandmarkOptions so;
  so.subjects = o.subjects;
  so.seed = o.seed;
  so.fullMask = true;
  const auto scans = syntheticLandmarkResults(so);
  TrainOptions to;
  to.seed = o.seed;
  to.restarts = 1;
  to.maxEpochs = 200;
  to.database = "parametric landmarks";
  Fixture fx;
  fx.model = train(scans, to, session.progress("training the bench model")).model;
  session.finishProgress();
  std::vector<int> test;
  for (const auto& s : fx.model.provenance.testSubjects) test.push_back(std::stoi(s.substr(2)));
  if (test.size() < 2)
    throw InvalidArgument("--subjects too small: two held-out subjects are needed");
  fx.actor = subjectTrack(scans, test[0], o.frames);
  fx.user = subjectTrack(scans, test[1], o.frames);
  fx.source = "parametric landmarks, " + std::to_string(o.subjects) + " subjects";
  return fx;
}

// Wall clock and process CPU time of the timed work (one thread): on a shared machine the
// wall clock also counts other processes' work, the CPU time does not, so the goal is judged
// on frames per CPU-second.
struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  double wallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double cpuSeconds() const { return static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

nlohmann::json figures(const char* what, int frames, const Timer& t, double goal,
                       Session& session) {
  const double s = t.wallSeconds(), c = t.cpuSeconds();
  const double fps = s > 0 ? frames / s : 0.0, cpuFps = c > 0 ? frames / c : 0.0;
  char b[256];
  std::snprintf(b, sizeof b,
                "%s: %d frames in %.3f s (%.3f CPU-s, one thread) = %.0f frames/s, %.0f frames per "
                "CPU-second (goal >= %.0f: %s)",
                what, frames, s, c, fps, cpuFps, goal, cpuFps >= goal ? "met" : "NOT met");
  session.say(b);
  return {{"frames", frames},
          {"seconds", s},
          {"cpu_seconds", c},
          {"frames_per_second", fps},
          {"frames_per_cpu_second", cpuFps},
          {"goal", goal},
          {"goal_met", cpuFps >= goal}};
}

// All cores: the same work once per hardware thread, the runs in parallel (independent tracks,
// as a studio or a batch would build several Personas at once); the figure is wall clock.
// 'run' does one run and returns its frames.
nlohmann::json allCores(const char* what, int repeat, const std::function<int()>& run,
                        Session& session) {
  const unsigned threads = defaultThreadCount();
  const std::size_t runs = static_cast<std::size_t>(threads) * std::max(1, repeat);
  std::vector<int> frames(runs, 0);
  const Timer timer;
  parallelFor(
      runs, [&](std::size_t i) { frames[i] = run(); }, threads);
  const double s = timer.wallSeconds();
  long total = 0;
  for (int f : frames) total += f;
  const double fps = s > 0 ? static_cast<double>(total) / s : 0.0;
  char b[256];
  std::snprintf(b, sizeof b,
                "%s, all %u cores: %ld frames in %.3f s (%zu runs in parallel) = %.0f frames/s "
                "wall clock",
                what, threads, total, s, runs, fps);
  session.say(b);
  return {{"threads", threads}, {"frames", total}, {"seconds", s}, {"frames_per_second", fps}};
}

int runBuild(Command& c, const Options& o) {
  Session session(c.common);
  Fixture fx;
  if (!o.model.empty() || !o.track.empty()) {
    if (o.model.empty() || o.track.empty())
      throw InvalidArgument("--model and --track go together");
    fx.model = readModel(o.model);
    fx.actor = readTrack(o.track);
    fx.source = o.track;
  } else {
    fx = syntheticFixture(o, session);
  }
  const FrameClassifier fc(fx.model, o.model);
  BuildOptions bo;
  bo.face = o.face;
  bo.neutral = NeutralChoice::parse(o.neutral);
  int frames = 0, masks = 0;
  const Timer timer;
  for (int r = 0; r < std::max(1, o.repeat); ++r) {
    const BuildResult br = buildPersona(fc, fx.actor, bo);
    frames += br.persona.framesTotal;
    masks = br.persona.maskCount();
  }
  nlohmann::json j = figures("build", frames, timer, 2000, session);
  j["all_cores"] = allCores(
      "build", o.repeat, [&] { return buildPersona(fc, fx.actor, bo).persona.framesTotal; },
      session);
  j["data"] = fx.source;
  j["masks"] = masks;
  session.emitJson(j);
  return kOk;
}

int runDrive(Command& c, const Options& o) {
  Session session(c.common);
  Fixture fx;
  Persona persona;
  if (!o.model.empty() || !o.track.empty() || !o.persona.empty()) {
    if (o.model.empty() || o.track.empty() || o.persona.empty())
      throw InvalidArgument("--model, --persona and --track go together");
    fx.model = readModel(o.model);
    fx.user = readTrack(o.track);
    persona = readPersona(o.persona);
    fx.source = o.track;
  } else {
    fx = syntheticFixture(o, session);
  }
  const FrameClassifier fc(fx.model, o.model);
  if (o.persona.empty()) {
    BuildOptions bo;
    persona = buildPersona(fc, fx.actor, bo).persona;
  }
  DriveOptions d;
  d.face = o.face;
  d.neutral = NeutralChoice::parse(o.neutral);
  int frames = 0, keys = 0;
  const Timer timer;
  for (int r = 0; r < std::max(1, o.repeat); ++r) {
    const DriveResult dr = drive(fc, persona, fx.user, d);
    frames += static_cast<int>(dr.frames.size());
    keys = dr.keyframeCount();
  }
  nlohmann::json j = figures("drive", frames, timer, 5000, session);
  j["all_cores"] = allCores(
      "drive", o.repeat,
      [&] { return static_cast<int>(drive(fc, persona, fx.user, d).frames.size()); }, session);
  j["data"] = fx.source;
  j["persona_masks"] = persona.maskCount();
  j["keyframes"] = keys;
  session.emitJson(j);
  return kOk;
}

void common(CLI::App* a, Options& o) {
  a->add_option("--model", o.model, "Model file (default: one trained on parametric landmarks)");
  a->add_option("--track", o.track, "A landmark track to time on");
  a->add_option("--face", o.face, "Face id in the track");
  a->add_option("--neutral", o.neutral, "'first-second' or a frame index");
  a->add_option("--frames", o.frames, "Frames of the parametric tracks (default 20000)");
  a->add_option("--subjects", o.subjects,
                "Parametric subjects to train the bench model on (default 12)");
  a->add_option("--repeat", o.repeat, "Runs to time (default 1)");
  a->add_option("--seed", o.seed, "Seed of the parametric data");
}
}  // namespace

void registerBenchPersona(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  CLI::App* bench = benchGroup(app);
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<Options>();
    c->app =
        bench->add_subcommand("build", "Frames/second of building a Persona from a landmark track");
    common(c->app, *o);
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runBuild(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<Options>();
    c->app =
        bench->add_subcommand("drive", "Frames/second of driving a Persona from a landmark track");
    common(c->app, *o);
    c->app->add_option("--persona", o->persona, "Persona file (with --model and --track)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runDrive(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
