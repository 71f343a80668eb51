// Real video: persona neutral (a face's neutral frames by a robust rule), persona pose (head
// pose stored in a track), persona classify-track (every frame of a track classified),
// persona judge (agreement with frames labelled by a person, next to a geometric baseline)
// and persona bench classify-track. README.md, "Real video: pose, neutral, classify-track".
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "bench_model.h"
#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/persona/classify_track.h"
#include "persona/persona/pipeline.h"
#include "persona/prep/work_folder.h"

namespace persona::cli {

namespace {
std::string frames(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    s += (s.empty() ? "" : ", ") + std::to_string(v[i]) + (j > i ? "-" + std::to_string(v[j]) : "");
    i = j + 1;
  }
  return s;
}

nlohmann::json neutralJson(const NeutralEstimate& n) {
  return {{"rule", n.info.rule},      {"frames", n.info.frames}, {"confidence", n.confidence},
          {"plausible", n.plausible}, {"motion", n.motion},      {"lip_gap", n.lipGap},
          {"distance", n.distance},   {"warning", n.warning}};
}

void addNeutralOptions(CLI::App* a, std::string& neutral, std::string& registration) {
  a->add_option("--neutral", neutral,
                "auto (default: the calm, closed-mouth window nearest the face's median shape), "
                "first-second, or a frame index");
  a->add_option("--registration", registration,
                "3d (default: frames frontalised by their head pose) or 2d (similarity only)");
}

// ------------------------------------------------------------------ neutral
struct NeutralCli {
  std::string track, model, neutral = "auto", registration = "3d";
  int face = -1;
};

int runNeutral(Command& c, const NeutralCli& o) {
  Session session(c.common);
  const NeutralChoice choice = NeutralChoice::parse(o.neutral);
  const Registration mode = registrationFromString(o.registration);
  const Track track = readTrack(o.track);
  const Points2 reference = o.model.empty() ? standardReference() : readModel(o.model).reference;
  nlohmann::json faces = nlohmann::json::array();
  for (const FaceNeutral& face :
       estimateTrackNeutrals(track, o.track, reference, o.face, choice, mode)) {
    if (!face.estimate) {
      session.warn("warning: face " + std::to_string(face.id) + " has no tracked frame");
      faces.push_back({{"id", face.id}, {"label", face.label}, {"tracked", 0}});
      continue;
    }
    const NeutralEstimate& n = *face.estimate;
    if (!n.warning.empty()) session.warn("warning: " + n.warning);
    char b[256];
    std::snprintf(b, sizeof b,
                  "face %d (%s): %s neutral from frames %s; confidence %.2f (motion %.2f %%, lip "
                  "gap %.1f %%, distance to median %.1f %% of the eye-corner distance)%s",
                  face.id, face.label.c_str(), n.info.rule.c_str(), frames(n.info.frames).c_str(),
                  n.confidence, n.motion, n.lipGap, n.distance,
                  n.plausible ? "" : "; NOT a plausible neutral");
    session.say(b);
    nlohmann::json j = neutralJson(n);
    j["id"] = face.id;
    j["label"] = face.label;
    j["tracked"] = face.tracked;
    faces.push_back(j);
  }
  session.emitJson({{"track", o.track}, {"registration", o.registration}, {"faces", faces}});
  return kOk;
}

// ------------------------------------------------------------------ pose
struct PoseCli {
  std::string track, out;
  bool replace = false;
};

int runPose(Command& c, const PoseCli& o) {
  Session session(c.common);
  Track track = readTrack(o.track);
  int estimated = 0, kept = 0, failed = 0;
  for (auto& face : track.faces) {
    std::optional<HeadRotation> previous;
    for (auto& f : face.frames) {
      if (!f.success) {
        previous.reset();
        continue;
      }
      if (f.pose && !o.replace) {
        ++kept;
        previous = HeadRotation::fromEulerXYZ(
            f.pose->rotation, f.pose->translation.value_or(Eigen::Vector3d::Zero()));
        continue;
      }
      previous = estimateHeadPose(
          f.points, PinholeCamera::forImage(track.video.width, track.video.height, f.points),
          previous ? &*previous : nullptr);
      if (!previous) {
        ++failed;
        continue;
      }
      HeadPose p;
      p.rotation = previous->eulerXYZ();
      p.translation = previous->translation;
      f.pose = p;
      ++estimated;
    }
  }
  const std::string out = o.out.empty() ? o.track : o.out;
  writeTrack(out, track);
  session.say("wrote " + out + ": " + std::to_string(estimated) + " poses estimated, " +
              std::to_string(kept) + " kept from the track, " + std::to_string(failed) +
              " frames without a pose");
  session.emitJson({{"track", o.track},
                    {"out", out},
                    {"estimated", estimated},
                    {"kept", kept},
                    {"failed", failed}});
  return kOk;
}

// ------------------------------------------------------------------ classify-track
struct ClassifyCli {
  std::string model, track, out, csv, neutral = "auto", registration = "3d";
  int face = -1;
  double spread = 5.0;
};

ClassifyTrackOptions classifyOptions(int face, const std::string& neutral,
                                     const std::string& registration, double spread) {
  ClassifyTrackOptions co;
  co.face = face;
  co.neutral = NeutralChoice::parse(neutral);
  co.registration = registrationFromString(registration);
  co.neutralMaxSpread = spread;
  co.check();
  return co;
}

nlohmann::json componentSummary(const TrackClassification& r) {
  nlohmann::json comps = nlohmann::json::array();
  for (std::size_t k = 0; k < r.components.size(); ++k) {
    int tracked = 0, unknown = 0, composite = 0;
    std::map<std::string, int> classes;
    for (const auto& f : r.faces)
      for (const auto& fr : f.frames) {
        if (!fr.tracked) continue;
        ++tracked;
        const Interpretation& in = fr.components[k].interpretation;
        unknown += in.kind == Interpretation::Kind::Unknown;
        composite += in.kind == Interpretation::Kind::Composite;
        ++classes[in.kind == Interpretation::Kind::Unknown ? std::string("unknown") : in.label];
      }
    comps.push_back({{"component", r.components[k]},
                     {"frames", tracked},
                     {"unknown", unknown},
                     {"composite", composite},
                     {"classes", classes}});
  }
  return comps;
}

int runClassify(Command& c, const ClassifyCli& o) {
  Session session(c.common);
  const ClassifyTrackOptions co = classifyOptions(o.face, o.neutral, o.registration, o.spread);
  const Model model = readModel(o.model);
  const FrameClassifier fc(model, o.model);
  const Track track = readTrack(o.track);
  TrackClassification r = classifyTrack(fc, track, co, session.progress("classifying"));
  session.finishProgress();
  r.modelPath = o.model;
  r.trackPath = o.track;
  for (const auto& w : r.warnings) session.warn("warning: " + w);
  writeFileAtomic(o.out, serializeClassification(r));
  if (!o.csv.empty()) writeFileAtomic(o.csv, classificationCsv(r));
  const nlohmann::json comps = componentSummary(r);
  nlohmann::json faces = nlohmann::json::array();
  for (const auto& f : r.faces) {
    int tracked = 0;
    for (const auto& fr : f.frames) tracked += fr.tracked;
    nlohmann::json j = {
        {"id", f.id}, {"label", f.label}, {"frames", f.frames.size()}, {"tracked", tracked}};
    if (tracked) j["neutral"] = neutralJson(f.neutral);
    faces.push_back(j);
    session.say("face " + std::to_string(f.id) + " (" + f.label + "): " + std::to_string(tracked) +
                " of " + std::to_string(f.frames.size()) + " frames tracked" +
                (tracked ? ", neutral " + f.neutral.info.rule + " from frames " +
                               frames(f.neutral.info.frames)
                         : std::string()));
  }
  for (const auto& cj : comps) {
    std::string line = cj["component"].get<std::string>() + ": " +
                       std::to_string(cj["frames"].get<int>()) + " frames, " +
                       std::to_string(cj["unknown"].get<int>()) + " unknown, " +
                       std::to_string(cj["composite"].get<int>()) + " composite";
    session.say(line);
  }
  session.say("wrote " + o.out + (o.csv.empty() ? std::string() : " and " + o.csv));
  session.emitJson({{"out", o.out},
                    {"csv", o.csv},
                    {"registration", o.registration},
                    {"faces", faces},
                    {"components", comps},
                    {"warnings", r.warnings}});
  return kOk;
}

// ------------------------------------------------------------------ judge
struct JudgeCli {
  std::string labels, model, track, neutral = "auto", registration = "3d", work;
};

int runJudge(Command& c, const JudgeCli& o) {
  Session session(c.common);
  const ClassifyTrackOptions co = classifyOptions(-1, o.neutral, o.registration, 5.0);
  const std::vector<FrameLabel> labels = readFrameLabels(o.labels);
  const Model model = readModel(o.model);
  const FrameClassifier fc(model, o.model);
  const Track track = readTrack(o.track);
  const TrackClassification r = classifyTrack(fc, track, co, session.progress("classifying"));
  session.finishProgress();
  for (const auto& w : r.warnings) session.warn("warning: " + w);
  std::vector<std::string> open;
  if (!o.work.empty()) {
    std::vector<std::string> errors;
    const std::vector<ScanResult> scans = WorkFolder(o.work).loadAll(&errors);
    for (const auto& e : errors) session.warn("warning: " + e);
    open = classesWithLipsApart(scans);
    if (open.empty())
      throw DataError("no accepted neutral (N) scan with photo landmarks to measure closed lips on",
                      o.work, -1, "scans");
    std::string list;
    for (const auto& name : open) list += (list.empty() ? "" : ", ") + name;
    session.say("mouth open also for the classes whose scans in " + o.work +
                " have the lips apart: " + list);
  }
  const Judgement j = judgeClassification(r, labels, open);
  nlohmann::json rows = nlohmann::json::array();
  session.say(
      "attribute  split  frames  classify-track  baseline (threshold)  constant guess  unknown");
  auto pct = [](int n, int d) { return d > 0 ? 100.0 * n / d : 0.0; };
  for (const auto& a : j.rows) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "%-9s  %-5s  %6d  %13.1f %%  %6.1f %% (%+.2f %%)  %10.1f %% (%s)  %d",
                  a.attribute.c_str(), a.split.c_str(), a.frames, pct(a.classifier, a.frames),
                  pct(a.baseline, a.frames), a.threshold, pct(a.constant, a.frames),
                  a.majority.c_str(), a.unknown);
    session.say(b);
    rows.push_back({{"attribute", a.attribute},
                    {"split", a.split},
                    {"frames", a.frames},
                    {"classifier", pct(a.classifier, a.frames)},
                    {"baseline", pct(a.baseline, a.frames)},
                    {"baseline_threshold", a.threshold},
                    {"constant", pct(a.constant, a.frames)},
                    {"constant_label", a.majority},
                    {"unknown", a.unknown}});
  }
  if (j.untracked)
    session.warn("warning: " + std::to_string(j.untracked) +
                 " labelled frames have no tracked points in " + o.track + " (left out)");
  session.emitJson({{"labels", o.labels},
                    {"model", o.model},
                    {"track", o.track},
                    {"neutral", o.neutral},
                    {"registration", o.registration},
                    {"open_classes", open},
                    {"untracked", j.untracked},
                    {"rows", rows}});
  return kOk;
}

// ------------------------------------------------------------------ bench classify-track
struct BenchCli {
  std::string model, track;
  int frames = 20000, subjects = 12, repeat = 1;
  std::uint64_t seed = 1;
};

// Held-out parametric subjects' scans as frames of a head turning (±20° yaw, ±8° pitch, slow
// sines), projected by a pinhole camera: every frame needs its pose estimated.
Track turningTrack(const std::vector<ScanResult>& scans, const std::vector<int>& subjects,
                   int frames) {
  Track t;
  t.tracker = "bench";
  t.video = {"", 30.0, 640, 480, frames};
  for (int subject : subjects) {
    std::vector<const ScanResult*> own;
    for (const auto& s : scans)
      if (s.id.subject == subject && !s.maskRegistered.empty()) own.push_back(&s);
    FaceTrack f;
    f.id = static_cast<int>(t.faces.size());
    f.label = "bs" + std::to_string(subject);
    for (int i = 0; i < frames && !own.empty(); ++i) {
      const ScanResult& s = *own[static_cast<std::size_t>(i) % own.size()];
      const HeadRotation pose = HeadRotation::fromEulerXYZ(
          {0.14 * std::sin(i / 41.0), 0.35 * std::sin(i / 57.0), 0.05 * std::sin(i / 73.0)},
          {0, 0, 600});
      TrackFrame tf;
      tf.index = i;
      tf.time = i / 30.0;
      tf.success = true;
      tf.confidence = 1;
      for (int k = 0; k < ibug::kCount; ++k) {
        const Point3& m = s.maskRegistered[k];
        const Eigen::Vector3d x =
            pose.camera_from_head * Eigen::Vector3d(m.x(), -m.y(), -m.z()) + pose.translation;
        tf.points.emplace_back(320 + 640 * x.x() / x.z(), 240 + 640 * x.y() / x.z());
      }
      f.frames.push_back(std::move(tf));
    }
    t.faces.push_back(std::move(f));
  }
  return t;
}

int runBench(Command& c, const BenchCli& o) {
  Session session(c.common);
  Model model;
  Track track;
  std::string source;
  if (!o.model.empty() || !o.track.empty()) {
    if (o.model.empty() || o.track.empty())
      throw InvalidArgument("--model and --track go together");
    model = readModel(o.model);
    track = readTrack(o.track);
    source = o.track;
  } else {
    BenchModel b = trainBenchModel(o.subjects, o.seed, session);
    model = std::move(b.model);
    const auto& scans = b.scans;
    std::vector<int> test = b.testSubjects;
    if (test.empty()) throw InvalidArgument("--subjects too small: no held-out subject");
    test.resize(1);
    track = turningTrack(scans, test, o.frames);
    source = "parametric landmarks, a held-out subject turning its head";
  }
  const FrameClassifier fc(model);
  ClassifyTrackOptions co;
  int frames = 0;
  for (const auto& f : track.faces) frames += static_cast<int>(f.frames.size());
  const auto wall = std::chrono::steady_clock::now();
  const std::clock_t cpu = std::clock();
  std::size_t checksum = 0;
  for (int r = 0; r < o.repeat; ++r) {
    const TrackClassification tc = classifyTrack(fc, track, co);
    for (const auto& f : tc.faces)
      for (const auto& fr : f.frames)
        if (fr.tracked) checksum += static_cast<std::size_t>(fr.components[0].interpretation.first);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  const double cs = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  const int total = frames * o.repeat;
  const double fps = s > 0 ? total / s : 0, cpuFps = cs > 0 ? total / cs : 0;
  constexpr double kGoal = 20000;
  char b[300];
  std::snprintf(b, sizeof b,
                "classify-track (%s; 3D registration, poses estimated, auto neutral): %d frames in "
                "%.3f s (%.3f CPU-s, one thread) = %.0f frames/s, %.0f frames per CPU-second (goal "
                ">= %.0f: %s)",
                source.c_str(), total, s, cs, fps, cpuFps, kGoal,
                cpuFps >= kGoal ? "met" : "NOT met");
  session.say(b);
  session.emitJson({{"data", source},
                    {"frames", total},
                    {"seconds", s},
                    {"cpu_seconds", cs},
                    {"frames_per_second", fps},
                    {"frames_per_cpu_second", cpuFps},
                    {"goal", kGoal},
                    {"goal_met", cpuFps >= kGoal},
                    {"checksum", checksum}});
  return kOk;
}
}  // namespace

void registerRealVideo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<NeutralCli>();
    c->app = app.add_subcommand("neutral", "A track's neutral frames per face, with a confidence");
    c->app->add_option("TRACK", o->track, "Landmark track")->required()->check(CLI::ExistingFile);
    c->app->add_option("--face", o->face, "Only this face id (default: every face)");
    c->app
        ->add_option("--model", o->model,
                     "Register to this model's reference (default: the standard mask K0)")
        ->check(CLI::ExistingFile);
    addNeutralOptions(c->app, o->neutral, o->registration);
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runNeutral(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<PoseCli>();
    c->app = app.add_subcommand(
        "pose",
        "Store each frame's head pose (fitted on the nose and inner eye corners) in a track");
    c->app->add_option("TRACK", o->track, "Landmark track")->required()->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Write here (default: rewrite TRACK)");
    c->app->add_flag("--replace", o->replace,
                     "Estimate every pose, also where the tracker gave one (default: keep them)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runPose(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<ClassifyCli>();
    c->app = app.add_subcommand("classify-track",
                                "Classify every frame of a track: per component class, kind, "
                                "scores, pose and neutral (JSON, CSV)");
    c->app->add_option("TRACK", o->track, "Landmark track")->required()->check(CLI::ExistingFile);
    c->app->add_option("--model", o->model, "Model file (persona train --out)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Classification file (JSON)")->required();
    c->app->add_option("--csv", o->csv, "Also a CSV file, one row per face and frame");
    c->app->add_option("--face", o->face, "Only this face id (default: every face)");
    addNeutralOptions(c->app, o->neutral, o->registration);
    c->app->add_option("--neutral-spread", o->spread,
                       "first-second: warn when a point is farther than this from its median (% "
                       "of the eye-corner distance, default 5)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runClassify(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<JudgeCli>();
    c->app = app.add_subcommand("judge",
                                "Agreement of classify-track with frames labelled by a person, "
                                "next to a geometric baseline and a constant guess");
    c->app->add_option("--labels", o->labels, "Labels CSV (tests/data/megamind/labels.csv)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--model", o->model, "Model file")->required()->check(CLI::ExistingFile);
    c->app->add_option("--track", o->track, "The labelled video's track")
        ->required()
        ->check(CLI::ExistingFile);
    addNeutralOptions(c->app, o->neutral, o->registration);
    c->app
        ->add_option("--work", o->work,
                     "The prep folder the model was trained on: classes whose scans have the "
                     "lips apart also count as mouth open (default: only AU 25, 26, 27)")
        ->check(CLI::ExistingDirectory);
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runJudge(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<BenchCli>();
    c->app = benchGroup(app)->add_subcommand(
        "classify-track", "classify-track speed in frames/s on one core (tracking excluded)");
    c->app->add_option("--model", o->model, "Model file (with --track)")->check(CLI::ExistingFile);
    c->app->add_option("--track", o->track, "Track (with --model)")->check(CLI::ExistingFile);
    c->app->add_option("--frames", o->frames, "Frames of the generated track (default 20000)")
        ->check(CLI::Range(1, 10000000));
    c->app->add_option("--subjects", o->subjects, "Parametric subjects to train on (default 12)")
        ->check(CLI::Range(4, 200));
    c->app->add_option("--repeat", o->repeat, "Classify the track this many times (default 1)")
        ->check(CLI::Range(1, 1000));
    c->app->add_option("--seed", o->seed, "Seed of the parametric data (default 1)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runBench(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
