// persona build / prune / persona-info / drive: the actor's Persona from a track, and
// keyframes for an avatar from a user's track (method stages 2 and 3).
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"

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
          {"depth_policy", p.depthPolicy},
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
        std::to_string(p.neutral.frames.size()) + " frames); depth: " + p.depthPolicy +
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

// ------------------------------------------------------------------ build
struct BuildCli {
  std::string model, track, out, neutral = "first-second", depth = "per-class-subject";
  int face = -1;
  double l3 = 0.05, spread = 5.0;
  bool noPrune = false;
};

int runBuild(Command& c, const BuildCli& o) {
  Session session(c.common);
  BuildOptions bo;
  bo.face = o.face;
  bo.neutral = NeutralChoice::parse(o.neutral);
  bo.neutralMaxSpread = o.spread;
  bo.depth = depthPolicyFromString(o.depth);
  bo.prune = !o.noPrune;
  bo.l3Fraction = o.l3;
  bo.trackPath = o.track;
  bo.modelPath = o.model;
  bo.check();
  const Model model = readModel(o.model);
  const FrameClassifier fc(model, o.model);
  const Track track = readTrack(o.track);
  const BuildResult r = buildPersona(fc, track, bo, session.progress("building"));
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
struct DriveCli {
  std::string model, persona, track, out, csv, neutral = "first-second", match = "retargeted";
  int face = -1, blend = 0;
  double spread = 5.0;
};

int runDrive(Command& c, const DriveCli& o) {
  Session session(c.common);
  DriveOptions d;
  d.face = o.face;
  d.neutral = NeutralChoice::parse(o.neutral);
  d.neutralMaxSpread = o.spread;
  d.match = matchFromString(o.match);
  d.personaPath = o.persona;
  d.trackPath = o.track;
  d.check();
  if (o.blend < 0) throw InvalidArgument("--blend must be 0 (off) or a number of frames");
  const Model model = readModel(o.model);
  const Persona persona = readPersona(o.persona);
  checkSameModel(persona, modelIdentity(model), o.persona);
  const FrameClassifier fc(model, o.model);
  const Track track = readTrack(o.track);
  const DriveResult r = drive(fc, persona, track, d, session.progress("driving"));
  session.finishProgress();
  for (const auto& w : r.warnings) session.warn("warning: " + w);
  writeKeyframes(o.out, r);
  if (!o.csv.empty()) writeFileAtomic(o.csv, denseCsv(r, densify(r, persona, o.blend)));
  // Summary: per component, matched frames, fallbacks, classes used.
  int tracked = 0;
  for (const auto& f : r.frames) tracked += f.tracked;
  nlohmann::json comps = nlohmann::json::array();
  session.say(std::to_string(r.frames.size()) + " frames, " + std::to_string(tracked) +
              " tracked, " + std::to_string(r.keyframeCount()) +
              " keyframes (match: " + std::string(toString(r.match)) + ")");
  for (std::size_t k = 0; k < r.components.size(); ++k) {
    int known = 0, matched = 0, fallback = 0, switches = 0;
    std::map<std::string, int> used;
    std::string last;
    for (const auto& f : r.frames) {
      if (!f.tracked) continue;
      const DrivenComponent& dc = f.components[k];
      known += dc.kind != Interpretation::Kind::Unknown;
      if (!dc.matched()) continue;
      ++matched;
      fallback += dc.fallback;
      ++used[dc.matchedClass];
      if (!last.empty() && last != dc.matchedClass) ++switches;
      last = dc.matchedClass;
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
                    {"warnings", r.warnings},
                    {"components", comps}});
  return kOk;
}
void addFaceOptions(CLI::App* a, int& face, std::string& neutral, double& spread) {
  a->add_option("--face", face, "Face id in the track (default: its only face)");
  a->add_option("--neutral", neutral,
                "'first-second' (per-point median of the first second) or a frame index");
  a->add_option("--neutral-spread", spread,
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
    addFaceOptions(c->app, o->face, o->neutral, o->spread);
    c->app->add_option(
        "--depth", o->depth,
        "Depth offsets of lower-face masks: per-class-subject (one database subject per "
        "class) or nearest-scan (the thesis)");
    c->app->add_option("--l3", o->l3,
                       "Prune masks nearer than this fraction of the mouth-/eye-corner distance");
    c->app->add_flag("--no-prune", o->noPrune, "Keep every mask");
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
    c->app->add_option("--model", o->model, "Model file the Persona was built with")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--persona", o->persona, "The actor's Persona (persona build)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--track", o->track, "The user's track")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Keyframes file to write (JSON)")->required();
    c->app->add_option("--csv", o->csv, "Also write the dense per-frame output as CSV");
    c->app->add_option("--blend", o->blend,
                       "Average the dense masks over this many frames (0: off)");
    addFaceOptions(c->app, o->face, o->neutral, o->spread);
    c->app->add_option("--match", o->match,
                       "retargeted (the user's displacement on the actor's neutral) or direct (the "
                       "user's points, the thesis)");
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runDrive(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
