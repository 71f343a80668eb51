// persona demo: the main job on built-in default data. It runs the tool's own subcommands,
// one process per stage (so every stage is exactly what a user would run by hand, and its
// log is kept), reuses a stage whose inputs, options and outputs are unchanged since its last
// successful run, and prints where the outputs are and the headline figures.
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/core/version.h"

extern char** environ;

namespace persona::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMegamind = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";

struct Options {
  std::string out = "persona-demo";
  std::string video = kMegamind;
  std::string actorTrack, userTrack;
  int actorFace = 0, userFace = 1;
  int subjects = 16, seed = 1, blend = 5;
  int pairActor = -1, pairUser = -1;  // -1: the first two subjects outside the database
  bool force = false;
};

// One step of the job: a subcommand line, the files it writes, and the stages and external
// files whose change makes it run again.
struct Stage {
  std::string name;  // also the log's and the stamp's file name
  std::string what;  // one line for the user
  std::vector<std::string> args;
  std::vector<fs::path> outputs;
  std::vector<std::string> after;  // names of stages it reads the outputs of
  std::vector<fs::path> externals;
};

std::string hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// Identity of an external input without reading it whole: path, size and mtime.
std::string fileIdentity(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return p.string() + ":missing";
  return p.string() + ":" + std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) +
         "." + std::to_string(st.st_mtim.tv_nsec);
}

std::uintmax_t sizeOr(const fs::path& p, std::uintmax_t fallback) {
  std::error_code ec;
  const auto s = fs::is_directory(p, ec) ? 0 : fs::file_size(p, ec);
  return ec ? fallback : s;
}

// The stamp of a stage that succeeded: the key it ran with and the outputs' sizes then.
// Valid when the key is the same and every output still exists with that size.
struct Stamps {
  fs::path dir;

  fs::path file(const std::string& stage) const { return dir / (stage + ".json"); }

  std::optional<std::string> validKey(const Stage& s) const {
    std::error_code ec;
    if (!fs::is_regular_file(file(s.name), ec)) return std::nullopt;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(readTextFile(file(s.name)));
      for (const auto& o : j.at("outputs")) {
        const fs::path p = o.at("path").get<std::string>();
        if (!fs::exists(p, ec) || sizeOr(p, UINTMAX_MAX) != o.at("size").get<std::uintmax_t>())
          return std::nullopt;
      }
      return j.at("key").get<std::string>();
    } catch (const std::exception&) {
      return std::nullopt;  // a damaged stamp only means the stage runs again
    }
  }

  void write(const Stage& s, const std::string& key) const {
    nlohmann::json outs = nlohmann::json::array();
    for (const auto& o : s.outputs) outs.push_back({{"path", o.string()}, {"size", sizeOr(o, 0)}});
    writeFileAtomic(
        file(s.name),
        nlohmann::json{{"stage", s.name}, {"key", key}, {"args", s.args}, {"outputs", outs}}.dump(
            1));
  }

  void remove(const Stage& s) const {
    std::error_code ec;
    fs::remove(file(s.name), ec);
  }
};

// Runs this very program with `args`, stdout into `log`, stderr shared (progress bars and
// warnings reach the user). Returns the exit code (128 + signal when killed).
int runSelf(const std::vector<std::string>& args, const fs::path& log) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot find the running program (/proc/self/exe): " + ec.message());
  std::vector<std::string> argv{self.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError("cannot start " + self.string() + ": " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw IoError(std::string("waiting for a stage: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::vector<Stage> plan(const Options& o, const std::vector<std::string>& childCommon) {
  const fs::path d = o.out;
  const std::string db = (d / "db").string(), work = (d / "work").string(),
                    model = (d / "model.json").string();
  const int pa = o.pairActor >= 0 ? o.pairActor : o.subjects;
  const int pu = o.pairUser >= 0 ? o.pairUser : o.subjects + 1;
  const bool trackVideo = o.actorTrack.empty() || o.userTrack.empty();
  const std::string videoTrack = (d / "video.track.json").string();
  const std::string actorTrack = o.actorTrack.empty() ? videoTrack : o.actorTrack;
  const std::string userTrack = o.userTrack.empty() ? videoTrack : o.userTrack;
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), childCommon.begin(), childCommon.end());
    return a;
  };
  std::vector<Stage> s;
  s.push_back({"synth",
               "synthetic FACS scan database",
               with({"synth", "--out", db, "--subjects", std::to_string(o.subjects), "--seed",
                     std::to_string(o.seed), "--force"}),
               {d / "db" / "database.json"},
               {},
               {}});
  s.push_back({"prep",
               "preprocessing to control masks",
               with({"prep", "--db", db, "--out", work}),
               {d / "work" / "summary.json"},
               {"synth"},
               {}});
  s.push_back({"train",
               "action-unit classifiers",
               with({"train", "--work", work, "--out", model, "--report", (d / "report").string()}),
               {model, d / "report" / "report.json", d / "report" / "report.html"},
               {"prep"},
               {}});
  std::vector<std::string> trackDeps;
  if (trackVideo) {
    s.push_back({"track",
                 "landmarks of " + fs::path(o.video).filename().string(),
                 with({"track", o.video, "--out", videoTrack, "--face", "identity"}),
                 {videoTrack},
                 {},
                 {o.video}});
    s.push_back(
        {"overlay",
         "an overlay frame of the track",
         with({"overlay", videoTrack, "--out", (d / "overlay").string(), "--frames", "120-120:1"}),
         {d / "overlay"},
         {"track"},
         {}});
    trackDeps.push_back("track");
  }
  std::vector<fs::path> actorExt, userExt;
  if (!o.actorTrack.empty()) actorExt.push_back(o.actorTrack);
  if (!o.userTrack.empty()) userExt.push_back(o.userTrack);
  auto deps = [&](std::vector<std::string> a, bool needsTrack) {
    if (needsTrack) a.insert(a.end(), trackDeps.begin(), trackDeps.end());
    return a;
  };
  const std::string persona = (d / "actor.persona.json").string();
  s.push_back({"build",
               "the actor's Persona (face " + std::to_string(o.actorFace) + ")",
               with({"build", "--model", model, "--track", actorTrack, "--face",
                     std::to_string(o.actorFace), "--out", persona}),
               {persona},
               deps({"train"}, o.actorTrack.empty()),
               actorExt});
  s.push_back({"persona-info",
               "the Persona's summary",
               with({"persona-info", persona}),
               {},
               {"build"},
               {}});
  const std::string keyframes = (d / "user.keyframes.json").string();
  const std::string dense = (d / "user.keyframes.csv").string();
  std::vector<fs::path> driveExt = userExt;
  s.push_back({"drive",
               "keyframes from the user (face " + std::to_string(o.userFace) + ")",
               with({"drive", "--model", model, "--persona", persona, "--track", userTrack,
                     "--face", std::to_string(o.userFace), "--out", keyframes, "--csv", dense,
                     "--blend", std::to_string(o.blend)}),
               {keyframes, dense},
               deps({"build"}, o.userTrack.empty()),
               driveExt});
  if (o.userTrack.empty()) {
    // What the keyframes are for: the default avatar moving, beside the user's video and the
    // actor frames the Persona chose (the user's frames come from --video).
    const std::string preview = (d / "preview.mp4").string();
    s.push_back({"preview",
                 "the user, the actor frames chosen and the avatar, side by side",
                 with({"preview", "--persona", persona, "--keyframes", keyframes, "--user-video",
                       o.video, "--blend", std::to_string(o.blend), "--out", preview}),
                 {preview},
                 {"drive"},
                 {o.video}});
  }
  // The synthetic pair: two subjects outside the training database perform the same
  // script; the actor's Persona is driven by the user and measured against the actor's truth.
  const fs::path pd = d / "pair";
  auto perform = [&](const std::string& who, int subject) {
    const std::string base = (pd / who).string();
    s.push_back({"perform-" + who,
                 "synthetic performance of subject " + std::to_string(subject) + " (" + who + ")",
                 with({"synth-performance", "--subject", std::to_string(subject), "--seed",
                       std::to_string(o.seed), "--out-track", base + ".track.json", "--truth",
                       base + ".truth.json"}),
                 {base + ".track.json", base + ".truth.json"},
                 {},
                 {}});
  };
  perform("actor", pa);
  perform("user", pu);
  const std::string pairPersona = (pd / "actor.persona.json").string();
  s.push_back({"pair-build",
               "the synthetic actor's Persona",
               with({"build", "--model", model, "--track", (pd / "actor.track.json").string(),
                     "--out", pairPersona}),
               {pairPersona},
               {"train", "perform-actor"},
               {}});
  s.push_back({"evaluate",
               "style transfer on the synthetic pair",
               with({"evaluate", "--model", model, "--persona", pairPersona, "--user-track",
                     (pd / "user.track.json").string(), "--user-truth",
                     (pd / "user.truth.json").string(), "--actor-truth",
                     (pd / "actor.truth.json").string(), "--out", (pd / "evaluation").string()}),
               {pd / "evaluation" / "evaluation.json", pd / "evaluation" / "evaluation.html"},
               {"pair-build", "perform-user"},
               {}});
  return s;
}

std::string stageKey(const Stage& s, const std::map<std::string, std::string>& keys) {
  std::string text = std::string("persona ") + PERSONA_VERSION_STRING + "\n";
  for (const auto& a : s.args) text += a + "\n";
  for (const auto& a : s.after) text += "after " + a + " " + keys.at(a) + "\n";
  for (const auto& e : s.externals) text += "file " + fileIdentity(e) + "\n";
  return "fnv1a64:" + hex(text::fnv1a64(text));
}

nlohmann::json readJsonOr(const fs::path& p) {
  try {
    return nlohmann::json::parse(readTextFile(p));
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::string pct(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * f);
  return b;
}

std::string num(double v, const char* f = "%.3f") {
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The figures a user looks at first, read back from the stages' own output files.
nlohmann::json headline(const fs::path& d, Session& session) {
  nlohmann::json h = nlohmann::json::object();
  const nlohmann::json report = readJsonOr(d / "report" / "report.json");
  if (report.is_object() && report.contains("components")) {
    nlohmann::json acc = nlohmann::json::object();
    for (const auto& c : report["components"])
      if (c.contains("component") && c.value("test_samples", 0) > 0 && c["accuracy"].is_number())
        acc[c["component"].get<std::string>()] = c["accuracy"];
    if (!acc.empty()) {
      h["held_out_accuracy"] = acc;
      std::string line = "held-out accuracy:";
      for (const auto& [name, a] : acc.items()) line += " " + name + " " + pct(a.get<double>());
      session.say(line);
    }
  }
  const nlohmann::json kf = readJsonOr(d / "user.keyframes.json");
  if (kf.is_object() && kf.contains("user")) {
    const double tracked = kf["user"].value("tracked", 0.0);
    const double count = kf.value("keyframe_count", 0.0);
    h["keyframes"] = count;
    h["user_tracked_frames"] = tracked;
    h["keyframe_coverage"] = tracked > 0 ? count / tracked : 0.0;
    session.say("keyframes: " + num(count, "%.0f") + " of " + num(tracked, "%.0f") +
                " tracked user frames (coverage " + pct(tracked > 0 ? count / tracked : 0.0) + ")");
  }
  const nlohmann::json ev = readJsonOr(d / "pair" / "evaluation" / "evaluation.json");
  if (ev.is_object() && ev.contains("headline")) {
    const double ratio = ev["headline"].value("mean_ratio", -1.0);
    const bool met = ev.contains("goal") && ev["goal"].value("met", false);
    h["style_ratio"] = ratio;
    h["style_goal_met"] = met;
    h["pair_keyframe_coverage"] = ev.value("keyframe_coverage", 0.0);
    session.say("style transfer on the synthetic pair (" + ev.value("actor_subject", "?") +
                " as the actor, " + ev.value("user_subject", "?") +
                " as the user): mean MHD(K_P,K_A)/MHD(K_U,K_A) = " + num(ratio) +
                " (goal <= 0.5 and < 1 per class: " + (met ? "met" : "not met") +
                "), keyframe coverage " + pct(ev.value("keyframe_coverage", 0.0)));
  }
  return h;
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  const fs::path d = o.out;
  ensureDirectory(d / "logs");
  Stamps stamps{d / "stages"};
  ensureDirectory(stamps.dir);
  std::vector<std::string> childCommon;
  if (c.common.quiet || c.common.json) childCommon.push_back("--quiet");
  if (c.common.threads)
    childCommon.insert(childCommon.end(), {"-j", std::to_string(c.common.threads)});

  const std::vector<Stage> stages = plan(o, childCommon);
  std::map<std::string, std::string> keys;
  nlohmann::json report = nlohmann::json::array();
  const auto start = std::chrono::steady_clock::now();
  int index = 0;
  for (const Stage& s : stages) {
    ++index;
    const std::string key = stageKey(s, keys);
    keys[s.name] = key;
    const std::string head = "[" + std::to_string(index) + "/" + std::to_string(stages.size()) +
                             "] " + s.name + ": " + s.what;
    const fs::path log = d / "logs" / (s.name + ".log");
    const bool hasOutputs = !s.outputs.empty();
    if (!o.force && hasOutputs && stamps.validKey(s) == key) {
      session.say(head + " (reused)");
      report.push_back({{"stage", s.name}, {"status", "reused"}, {"log", log.string()}});
      continue;
    }
    for (const auto& e : s.externals) {
      std::error_code ec;
      if (!fs::is_regular_file(e, ec))
        throw DataError("stage '" + s.name + "' needs " + e.string() +
                        ", which is not a readable file" +
                        (e == kMegamind ? " (install Debian's opencv-doc, or give --video)" : ""));
    }
    session.say(head + " ...");
    stamps.remove(s);
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = runSelf(s.args, log);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc == kCancelled || session.cancelled()) {
      std::fprintf(stderr, "persona demo: stage '%s' was cancelled; finished stages are kept\n",
                   s.name.c_str());
      throw Cancelled();
    }
    // 1: a batch stage (prep) finished with some items failed; the rest is usable.
    if (rc != kOk && rc != kSomeFailed)
      throw DataError("stage '" + s.name + "' failed (exit " + std::to_string(rc) +
                      "): see its log " + log.string() + " and the message above");
    if (hasOutputs) stamps.write(s, key);
    if (rc == kSomeFailed)
      session.warn("stage '" + s.name + "' finished with some items failed: see " + log.string());
    report.push_back({{"stage", s.name},
                      {"status", rc == kOk ? "ran" : "ran_with_failures"},
                      {"seconds", seconds},
                      {"log", log.string()}});
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  session.say("demo: done in " + num(seconds, "%.0f") + " s. Outputs in " + d.string() + ":");
  session.say("  db/ (synthetic scans), work/ (preprocessing), model.json, report/report.html");
  if (o.actorTrack.empty() || o.userTrack.empty())
    session.say("  video.track.json and overlay/ (landmarks of " + o.video + ")");
  session.say("  actor.persona.json, user.keyframes.json, user.keyframes.csv" +
              std::string(o.userTrack.empty() ? ", preview.mp4 (user | actor | avatar)" : ""));
  session.say("  pair/ (synthetic actor and user), pair/evaluation/evaluation.html");
  session.say("  logs/ (each stage's output), stages/ (what a re-run may reuse)");
  const nlohmann::json h = headline(d, session);
  session.emitJson(
      {{"out", d.string()}, {"seconds", seconds}, {"stages", report}, {"headline", h}});
  return kOk;
}

}  // namespace

void registerDemo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "demo",
      "The main job on built-in defaults: a synthetic database, the classifiers, a real video's "
      "actor Persona driven by its other face, and a synthetic actor/user pair evaluated; "
      "re-running reuses every stage whose inputs did not change");
  sub->add_option("--out", o->out, "Folder of every output")->capture_default_str();
  sub->add_option("--video", o->video, "Video with two faces: the actor and the user")
      ->capture_default_str();
  sub->add_option("--actor-track", o->actorTrack,
                  "The actor's landmark track, instead of tracking --video");
  sub->add_option("--user-track", o->userTrack,
                  "The user's landmark track, instead of tracking --video");
  sub->add_option("--actor-face", o->actorFace, "Face id of the actor in its track")
      ->capture_default_str();
  sub->add_option("--user-face", o->userFace, "Face id of the user in its track")
      ->capture_default_str();
  sub->add_option("--subjects", o->subjects, "Subjects of the synthetic database")
      ->capture_default_str()
      ->check(CLI::Range(3, 999));
  sub->add_option("--seed", o->seed, "Seed of the synthetic database and performances")
      ->capture_default_str();
  sub->add_option("--blend", o->blend, "Frames over which the dense output blends masks")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  sub->add_option("--pair-actor", o->pairActor,
                  "Subject number of the synthetic actor (default: --subjects, the first one "
                  "outside the database)");
  sub->add_option("--pair-user", o->pairUser,
                  "Subject number of the synthetic user (default: --subjects + 1)");
  sub->add_flag("--force", o->force, "Run every stage again, reusing nothing");
  c->app = sub;
  addCommonOptions(sub, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
