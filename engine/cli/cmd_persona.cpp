// persona build / prune / persona-info / drive: the actor's Persona from a track, and
// keyframes for an avatar from a user's track (method stages 2 and 3).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"
#include "persona/persona/evaluate.h"
#include "persona/persona/pipeline.h"
#include "persona/synth/performance.h"
#include "track_options.h"

namespace persona::cli {

namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::json removalJson(const PruneRemoval& r) {
  return {{"component", r.component},         {"class", r.label},       {"frame", r.source.frame},
          {"kept_frame", r.keptSource.frame}, {"distance", r.distance}, {"l3", r.l3}};
}

void sayRemovals(Session& s, const std::vector<PruneRemoval>& removed, bool dryRun) {
  for (const auto& r : removed)
    s.say(std::string(dryRun ? "would remove " : "removed ") + r.component + " " + r.label +
          " mask of frame " + std::to_string(r.source.frame) + ": MHD " + fmt("%.3f", r.distance) +
          " mm to the mask of frame " + std::to_string(r.keptSource.frame) +
          " is below l3 = " + fmt("%.3f", r.l3) + " mm");
}

// A face's neutral depth, for --json (shapeSummaryJson()).
nlohmann::json shapeSummary(const FaceShape& f) {
  return nlohmann::json::parse(shapeSummaryJson(f));
}

nlohmann::json personaSummary(const Persona& p) {
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& c : p.components) {
    nlohmann::json classes = nlohmann::json::array();
    for (const auto& k : c.classes) {
      double sum = 0;
      for (const auto& m : k.masks) sum += m.score;
      classes.push_back({{"class", k.label},
                         {"masks", k.masks.size()},
                         {"frames", k.framesClassified},
                         {"pruned", k.pruned},
                         {"mean_score", sum / static_cast<double>(k.masks.size())},
                         {"depth_subject", k.depthSubject}});
    }
    comps.push_back({{"component", c.component},
                     {"reference_distance", c.referenceDistance},
                     {"l3", p.prune.l3Fraction * c.referenceDistance},
                     {"classes", classes}});
  }
  return {{"model_identity", p.modelIdentity},
          {"model", p.modelPath},
          {"track", p.trackPath},
          {"video", p.trackVideo},
          {"face", p.face},
          {"frames", p.framesTotal},
          {"tracked", p.framesTracked},
          {"used", p.framesUsed},
          {"neutral", {{"rule", p.neutral.rule}, {"frames", p.neutral.frames}}},
          {"registration", p.registration},
          {"shape", shapeSummary(p.shape)},
          {"depth_policy", p.depthPolicy},
          {"depth_subjects", p.depthSubjects},
          {"pruning",
           {{"applied", p.prune.applied},
            {"l3_fraction", p.prune.l3Fraction},
            {"removed", p.prune.removed}}},
          {"masks", p.maskCount()},
          {"components", comps}};
}

void sayPersona(Session& s, const Persona& p) {
  s.say("Persona of face " + std::to_string(p.face) + " of " + p.trackPath + " (video " +
        (p.trackVideo.empty() ? std::string("unknown") : p.trackVideo) + "), model " +
        p.modelIdentity);
  s.say("frames " + std::to_string(p.framesTotal) + ", tracked " + std::to_string(p.framesTracked) +
        ", used " + std::to_string(p.framesUsed) + "; neutral: " + p.neutral.rule + " (" +
        std::to_string(p.neutral.frames.size()) + " frames); registration: " + p.registration +
        "; neutral depth: " + describeShape(p.shape) + "; depth offsets: " + p.depthPolicy +
        (p.depthSubjects > 1 ? " (" + std::to_string(p.depthSubjects) + " subjects averaged)"
                             : std::string()) +
        "; pruning: " +
        (p.prune.applied
             ? "l3 = " + fmt("%.3f", p.prune.l3Fraction) + " of the reference distance, " +
                   std::to_string(p.prune.removed) + " masks removed"
             : std::string("not applied")));
  for (const auto& c : p.components) {
    int masks = 0;
    for (const auto& k : c.classes) masks += static_cast<int>(k.masks.size());
    s.say(c.component + ": " + std::to_string(c.classes.size()) + " classes, " +
          std::to_string(masks) + " masks (l3 " +
          fmt("%.3f", p.prune.l3Fraction * c.referenceDistance) + " mm)");
    for (const auto& k : c.classes) {
      double sum = 0;
      for (const auto& m : k.masks) sum += m.score;
      s.say("  " + k.label + ": " + std::to_string(k.masks.size()) + " masks from " +
            std::to_string(k.framesClassified) + " frames (" + std::to_string(k.pruned) +
            " pruned), mean score " + fmt("%.3f", sum / static_cast<double>(k.masks.size())) +
            (k.depthSubject.empty() ? std::string() : ", depth from " + k.depthSubject));
    }
  }
}

// The options build, drive and evaluate share about the face (addFaceOptions()).
struct FaceCli {
  int face = -1;
  std::string neutral = "first-second";
  double spread = 5.0;
  std::string registration = "2d", shape = "auto";
};

// ------------------------------------------------------------------ build
struct BuildCli : FaceCli {
  std::string model, track, out, depth = "per-class-subject";
  double l3 = 0.05;
  bool noPrune = false, noMerge = false;
  int smooth = 5;
  int depthSubjects = BuildOptions{}.depthSubjects;
  std::string corrections;
  int falloff = -1;
};

int runBuild(Command& c, const BuildCli& o) {
  Session session(c.common);
  BuildOptions bo;
  bo.face = o.face;
  bo.neutral = NeutralChoice::parse(o.neutral);
  bo.neutralMaxSpread = o.spread;
  bo.registration = registrationFromString(o.registration);
  bo.shape = shapeSourceFromString(o.shape);
  bo.depth = depthPolicyFromString(o.depth);
  bo.depthSubjects = o.depthSubjects;
  bo.prune = !o.noPrune;
  bo.l3Fraction = o.l3;
  bo.mergePruned = !o.noMerge;
  bo.smoothWindow = o.smooth;
  bo.trackPath = o.track;
  bo.modelPath = o.model;
  const auto corrections = correctionsOption(o.corrections, o.falloff);
  const BuildResult r = buildPersonaFromFiles(o.model, o.track, bo, session.progress("building"),
                                              corrections ? &*corrections : nullptr);
  session.finishProgress();
  for (const auto& w : r.warnings) session.warn("warning: " + w);
  writePersona(o.out, r.persona);
  sayRemovals(session, r.removed, false);
  sayPersona(session, r.persona);
  session.say("wrote " + o.out);
  nlohmann::json removed = nlohmann::json::array();
  for (const auto& x : r.removed) removed.push_back(removalJson(x));
  nlohmann::json j = personaSummary(r.persona);
  j["out"] = o.out;
  j["warnings"] = r.warnings;
  j["unknown_component_frames"] = r.unknownFrames;
  j["removed"] = removed;
  session.emitJson(j);
  return kOk;
}

// ------------------------------------------------------------------ prune
struct PruneCli {
  std::string persona, out;
  double l3 = 0.05;
  bool dryRun = false;
};

int runPrune(Command& c, const PruneCli& o) {
  Session session(c.common);
  Persona p = readPersona(o.persona);
  const int before = p.maskCount();
  const auto removed = prunePersona(p, o.l3, o.dryRun);
  sayRemovals(session, removed, o.dryRun);
  const std::string out = o.out.empty() ? o.persona : o.out;
  if (!o.dryRun) writePersona(out, p);
  session.say(std::to_string(removed.size()) + " of " + std::to_string(before) + " masks " +
              (o.dryRun ? "would be removed (dry run, nothing written)" : "removed; wrote " + out));
  nlohmann::json list = nlohmann::json::array();
  for (const auto& x : removed) list.push_back(removalJson(x));
  session.emitJson({{"persona", o.persona},
                    {"out", o.dryRun ? "" : out},
                    {"dry_run", o.dryRun},
                    {"l3_fraction", o.l3},
                    {"masks_before", before},
                    {"masks_after", o.dryRun ? before : p.maskCount()},
                    {"removed", list}});
  return kOk;
}

// ------------------------------------------------------------------ persona-info
int runInfo(Command& c, const std::string& file) {
  Session session(c.common);
  const Persona p = readPersona(file);
  sayPersona(session, p);
  nlohmann::json j = personaSummary(p);
  j["file"] = file;
  session.emitJson(j);
  return kOk;
}

// ------------------------------------------------------------------ drive
struct DriveCli : FaceCli {
  std::string model, persona, track, out, csv, match = "retargeted";
  int blend = 0, smooth = 5;
  std::string corrections;
  int falloff = -1;
};

// The drive options of drive and evaluate, checked.
DriveOptions driveOptions(const FaceCli& f, const std::string& match, int smooth,
                          const std::string& persona, const std::string& track) {
  DriveOptions d;
  d.registration = registrationFromString(f.registration);
  d.shape = shapeSourceFromString(f.shape);
  d.smoothWindow = smooth;
  d.face = f.face;
  d.neutral = NeutralChoice::parse(f.neutral);
  d.neutralMaxSpread = f.spread;
  d.match = matchFromString(match);
  d.personaPath = persona;
  d.trackPath = track;
  d.check();
  return d;
}

// Drives from the files (persona/persona/pipeline.h) with the CLI's progress and warnings, for
// drive and evaluate.
DrivenFiles driveFiles(Session& session, const std::string& modelPath,
                       const std::string& personaPath, const std::string& trackPath,
                       const DriveOptions& d, const TrackCorrections* corrections = nullptr) {
  DrivenFiles out = driveFromFiles(modelPath, personaPath, trackPath, d,
                                   session.progress("driving"), corrections);
  session.finishProgress();
  for (const auto& w : out.result.warnings) session.warn("warning: " + w);
  return out;
}

int runDrive(Command& c, const DriveCli& o) {
  Session session(c.common);
  const DriveOptions d = driveOptions(o, o.match, o.smooth, o.persona, o.track);
  if (o.blend < 0) throw InvalidArgument("--blend must be 0 (off) or a number of frames");
  const auto corrections = correctionsOption(o.corrections, o.falloff);
  const DrivenFiles dr =
      driveFiles(session, o.model, o.persona, o.track, d, corrections ? &*corrections : nullptr);
  const Persona& persona = dr.persona;
  const DriveResult& r = dr.result;
  writeKeyframes(o.out, r);
  if (!o.csv.empty()) writeFileAtomic(o.csv, denseCsv(r, densify(r, persona, o.blend)));
  // Summary: per component, matched frames, fallbacks, classes used.
  int tracked = 0;
  for (const auto& f : r.frames) tracked += f.tracked;
  nlohmann::json comps = nlohmann::json::array();
  session.say(std::to_string(r.frames.size()) + " frames, " + std::to_string(tracked) +
              " tracked, " + std::to_string(r.keyframeCount()) +
              " keyframes (match: " + std::string(toString(r.match)) +
              ", registration: " + std::string(toString(r.registration)) +
              "; the user's neutral depth: " + describeShape(r.userShape) + ")");
  for (std::size_t k = 0; k < r.components.size(); ++k) {
    int known = 0, matched = 0, fallback = 0;
    const int switches = classSwitches(r, k);
    std::map<std::string, int> used;
    for (const auto& f : r.frames) {
      if (!f.tracked) continue;
      const DrivenComponent& dc = f.components[k];
      known += dc.kind != Interpretation::Kind::Unknown;
      if (!dc.matched()) continue;
      ++matched;
      fallback += dc.fallback;
      ++used[dc.matchedClass];
    }
    std::string top;
    for (const auto& [cls, n] : used)
      top += (top.empty() ? "" : ", ") + cls + " " + std::to_string(n);
    session.say(r.components[k] + ": " + std::to_string(known) + " classified, " +
                std::to_string(matched) + " matched (" + std::to_string(fallback) +
                " by fallback), " + std::to_string(switches) + " class switches" +
                (top.empty() ? std::string() : ": " + top));
    comps.push_back({{"component", r.components[k]},
                     {"classified", known},
                     {"matched", matched},
                     {"fallback", fallback},
                     {"switches", switches},
                     {"classes", used}});
  }
  session.say("wrote " + o.out + (o.csv.empty() ? std::string() : " and " + o.csv));
  session.emitJson({{"out", o.out},
                    {"csv", o.csv},
                    {"frames", r.frames.size()},
                    {"tracked", tracked},
                    {"keyframes", r.keyframeCount()},
                    {"match", toString(r.match)},
                    {"blend", o.blend},
                    {"neutral", {{"rule", r.neutral.rule}, {"frames", r.neutral.frames}}},
                    {"registration", toString(r.registration)},
                    {"user_shape", shapeSummary(r.userShape)},
                    {"warnings", r.warnings},
                    {"components", comps}});
  return kOk;
}
// ------------------------------------------------------------------ evaluate
struct EvaluateCli : FaceCli {
  std::string model, persona, track, userTruth, actorTruth, out, match = "retargeted";
  int smooth = 5;
};

int runEvaluate(Command& c, const EvaluateCli& o) {
  Session session(c.common);
  const DriveOptions d = driveOptions(o, o.match, o.smooth, o.persona, o.track);
  // The truth files first: a wrong pair is found before any work.
  const PerformanceTruth userTruth = readPerformanceTruth(o.userTruth);
  const PerformanceTruth actorTruth = readPerformanceTruth(o.actorTruth);
  checkSameScript(actorTruth, userTruth);
  const DrivenFiles dr = driveFiles(session, o.model, o.persona, o.track, d);
  const DriveResult& r = dr.result;
  const EvaluationResult e = evaluate(r, dr.persona.shape, userTruth, actorTruth,
                                      classMappingFromString(dr.model.provenance.classMapping));
  writeEvaluation(o.out, e);
  auto line = [](const std::string& name, const EvaluationStats& s) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "%s: %d frames, accuracy %.1f %%, %d paired, MHD user %.3f mm, Persona %.3f mm, "
                  "mean ratio %.3f (ratio of means %.3f)",
                  name.c_str(), s.frames, 100 * s.accuracy(), s.paired, s.meanUser, s.meanPersona,
                  s.meanRatio, s.ratioOfMeans);
    return std::string(b);
  };
  for (const auto& k : e.classes)
    if (k.stats.paired > 0) session.say("  " + line(k.component + " " + k.label, k.stats));
  for (const auto& k : e.components)
    session.say(line(k.component, k.stats) + ", coverage " +
                std::to_string(static_cast<int>(std::lround(100 * k.coverage()))) + " %, " +
                std::to_string(k.switches) + " class switches");
  session.say(line("overall", e.overall));
  session.say(std::to_string(e.keyframes) + " keyframes of " + std::to_string(e.tracked) +
              " tracked frames; goal (mean ratio <= 0.5 overall, < 1 per class with >= " +
              std::to_string(EvaluationResult::kMinClassFrames) + " paired frames) " +
              (e.goalMet() ? "met" : "NOT met") + "; wrote " +
              (std::filesystem::path(o.out) / "evaluation.json").string() + " and evaluation.html");
  nlohmann::json j = nlohmann::json::parse(evaluationJson(e));
  j.erase("rows");
  j["out"] = o.out;
  session.emitJson(j);
  return kOk;
}

// --model and --persona of drive and evaluate.
void addModelPersonaOptions(CLI::App* a, std::string& model, std::string& persona) {
  a->add_option("--model", model, "Model file the Persona was built with")
      ->required()
      ->check(CLI::ExistingFile);
  a->add_option("--persona", persona, "The actor's Persona (persona build)")
      ->required()
      ->check(CLI::ExistingFile);
}

void addFaceOptions(CLI::App* a, FaceCli& f) {
  a->add_option("--registration", f.registration,
                "2d (a similarity on the stable points, for frontal video) or 3d (frontalised by "
                "the head pose first: the track's, or estimated; for a turning head)")
      ->capture_default_str();
  a->add_option("--shape", f.shape,
                "Neutral depth of the face's masks: auto (the face's own shape from its head "
                "turning when it turns enough, K0's otherwise), standard (K0's) or "
                "head-motion (the face's own, an error when the head does not turn)")
      ->capture_default_str();
  a->add_option("--face", f.face, "Face id in the track (default: its only face)");
  a->add_option("--neutral", f.neutral,
                "'first-second' (per-point median of the first second), 'auto' (the calm, "
                "closed-mouth window nearest the face's median shape: persona neutral) or a "
                "frame index");
  a->add_option("--neutral-spread,--neutral-max-spread", f.spread,
                "Warn when a point of a first-second frame is farther than this from its median "
                "(% of the eye-corner distance, default 5)");
}
}  // namespace

void registerPersona(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<BuildCli>();
    c->app = app.add_subcommand("build", "Build an actor's Persona from a landmark track");
    c->app->add_option("--model", o->model, "Model file (persona train --out)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--track", o->track, "The actor's track (persona track / import)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Persona file to write")->required();
    addFaceOptions(c->app, *o);
    c->app->add_option(
        "--depth", o->depth,
        "Depth offsets of lower-face masks: per-class-subject (one database subject per "
        "class) or nearest-scan (the thesis)");
    c->app->add_option("--depth-subjects", o->depthSubjects,
                       "per-class-subject: average the depth offsets of this many database "
                       "subjects of the class (default 1)");
    c->app->add_option("--l3", o->l3,
                       "Prune masks nearer than this fraction of the mouth-/eye-corner distance");
    c->app->add_flag("--no-prune", o->noPrune, "Keep every mask");
    c->app->add_flag("--no-merge", o->noMerge,
                     "Drop pruned masks (the thesis) instead of averaging each into the mask kept "
                     "against it");
    c->app->add_option("--smooth,--smooth-window", o->smooth,
                       "Average the actor's points over a centred window of this many frames "
                       "(odd, default 5; 1: no smoothing)");
    addCorrectionOptions(c->app, o->corrections, o->falloff);
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runBuild(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<PruneCli>();
    c->app = app.add_subcommand("prune", "Remove near-duplicate masks of a Persona (MHD below l3)");
    c->app->add_option("persona", o->persona, "Persona file")->required()->check(CLI::ExistingFile);
    c->app->add_option("--l3", o->l3, "Fraction of the mouth-/eye-corner distance (default 0.05)");
    c->app->add_option("--out", o->out, "Write here instead of over the Persona file");
    c->app->add_flag("--dry-run", o->dryRun, "Print what would be removed, write nothing");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runPrune(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto file = std::make_shared<std::string>();
    c->app = app.add_subcommand("persona-info", "Summarise a Persona file");
    c->app->add_option("persona", *file, "Persona file")->required()->check(CLI::ExistingFile);
    addCommonOptions(c->app, c->common);
    c->run = [file](Command& self) { return runInfo(self, *file); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<DriveCli>();
    c->app = app.add_subcommand(
        "drive", "Keyframes for an avatar from a user's track and an actor's Persona");
    addModelPersonaOptions(c->app, o->model, o->persona);
    c->app->add_option("--track", o->track, "The user's track")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Keyframes file to write (JSON)")->required();
    c->app->add_option("--csv", o->csv, "Also write the dense per-frame output as CSV");
    c->app->add_option("--blend", o->blend,
                       "Average the dense masks over this many frames (0: off)");
    addFaceOptions(c->app, *o);
    c->app->add_option("--match", o->match,
                       "retargeted (the user's displacement on the actor's neutral) or direct (the "
                       "user's points, the thesis)");
    c->app->add_option("--smooth,--smooth-window", o->smooth,
                       "Average the user's points over a centred window of this many frames "
                       "before classifying and matching (odd, default 5; 1: no smoothing)");
    addCorrectionOptions(c->app, o->corrections, o->falloff);
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runDrive(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<EvaluateCli>();
    c->app = app.add_subcommand(
        "evaluate",
        "Style transfer measured on synthetic performances: MHD of the Persona's and the user's "
        "masks to the actor's own");
    addModelPersonaOptions(c->app, o->model, o->persona);
    c->app->add_option("--user-track", o->track, "The user's track (synth-performance --out-track)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app
        ->add_option("--user-truth", o->userTruth,
                     "The user's truth file (synth-performance --truth)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--actor-truth", o->actorTruth, "The actor's truth file, same script")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Folder for evaluation.json and evaluation.html")
        ->required();
    addFaceOptions(c->app, *o);
    c->app->add_option("--match", o->match, "retargeted or direct (as drive)");
    c->app->add_option("--smooth,--smooth-window", o->smooth, "User smoothing window (as drive)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runEvaluate(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
