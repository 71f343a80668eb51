// persona bench train: how long training the five components takes, and how long one
// frame takes to classify (goals: < 30 s, < 50 µs).
#include <chrono>
#include <cstdio>

#include "commands.h"
#include "persona/core/parallel.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/prep/work_folder.h"

namespace persona::cli {

namespace {
struct Options {
  std::string work, classifier = "mlp";
  int subjects = 105;
  int frames = 20000;
  std::uint64_t seed = 1;
  int restarts = 5;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  std::vector<ScanResult> results;
  std::string source;
  if (!o.work.empty()) {
    results = WorkFolder(o.work).loadAll(nullptr, session.progress("reading"));
    source = o.work;
  } else {
    SyntheticLandmarkOptions so;
    so.subjects = o.subjects;
    so.seed = o.seed;
    results = syntheticLandmarkResults(so);
    source = "parametric landmarks, " + std::to_string(o.subjects) + " subjects";
  }
  TrainOptions to;
  to.kind = classifierKindFromString(o.classifier);
  to.seed = o.seed;
  to.restarts = o.restarts;
  to.threads = c.common.threads;
  to.database = source;
  const auto t0 = std::chrono::steady_clock::now();
  const TrainResult r = train(results, to, session.progress("training"));
  const double trainSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  session.finishProgress();

  // Classification of frames: the dataset's scans against their subjects' neutrals.
  const Dataset d = buildDataset(results);
  const FrameClassifier fc(r.model);
  std::vector<double> scores;
  const std::size_t n = d.scans.size();
  const int frames = std::max(1, o.frames);
  double checksum = 0.0;
  const auto c0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    const auto& s = d.scans[static_cast<std::size_t>(f) % n];
    const Points2& neutral = d.neutrals.at(s.id.subject);
    for (std::size_t k = 0; k < r.model.components.size(); ++k) {
      fc.componentScores(k, s.points, neutral, scores);
      checksum += scores[0];
    }
  }
  const double perFrameUs =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count() /
      frames;
  // The full path with interpretation and result objects, as `persona classify` runs it.
  const int fullFrames = std::max(1, frames / 10);
  const auto f0 = std::chrono::steady_clock::now();
  for (int f = 0; f < fullFrames; ++f) {
    const auto& s = d.scans[static_cast<std::size_t>(f) % n];
    checksum += fc.classifyRegistered(s.points, d.neutrals.at(s.id.subject)).size();
  }
  const double fullUs =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - f0).count() /
      fullFrames;

  char line[256];
  session.say("data: " + source + ", " + std::to_string(r.report.scans) + " scans; classifier " +
              o.classifier + ", " + std::to_string(o.restarts) + " restarts, " +
              std::to_string(c.common.threads ? c.common.threads : defaultThreadCount()) +
              " threads");
  std::snprintf(line, sizeof line, "training, %zu components:   %8.2f s   (goal < 30 s: %s)",
                r.model.components.size(), trainSeconds, trainSeconds < 30 ? "met" : "NOT met");
  session.say(line);
  for (const auto& e : r.report.components) {
    std::snprintf(line, sizeof line, "  %-12s %8.2f s  held-out accuracy %.1f %%",
                  e.component.c_str(), e.seconds, 100 * e.accuracy);
    session.say(line);
  }
  std::snprintf(line, sizeof line, "classify one frame (scores): %8.2f us  (goal < 50 us: %s)",
                perFrameUs, perFrameUs < 50 ? "met" : "NOT met");
  session.say(line);
  std::snprintf(line, sizeof line, "classify one frame (+interpretation): %8.2f us", fullUs);
  session.say(line);
  nlohmann::json comps = nlohmann::json::object();
  for (const auto& e : r.report.components) comps[e.component] = e.seconds;
  session.emitJson({{"data", source},
                    {"scans", r.report.scans},
                    {"classifier", o.classifier},
                    {"restarts", o.restarts},
                    {"training_seconds", trainSeconds},
                    {"component_seconds", comps},
                    {"classify_us_per_frame", perFrameUs},
                    {"classify_full_us_per_frame", fullUs},
                    {"frames", frames},
                    {"goals_met", trainSeconds < 30 && perFrameUs < 50},
                    {"checksum", checksum}});
  return kOk;
}
}  // namespace

void registerBenchTrain(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  CLI::App* bench = benchGroup(app);
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app =
      bench->add_subcommand("train", "Time training the five components and classifying a frame");
  c->app
      ->add_option("--work", o->work,
                   "Preprocessing work folder (default: parametric landmark data)")
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--subjects", o->subjects, "Subjects of the parametric data")
      ->capture_default_str();
  c->app->add_option("--classifier", o->classifier, "mlp or svm")
      ->check(CLI::IsMember({"mlp", "svm"}))
      ->capture_default_str();
  c->app->add_option("--seed", o->seed, "Seed")->capture_default_str();
  c->app->add_option("--restarts", o->restarts, "Random restarts per network")
      ->capture_default_str();
  c->app->add_option("--frames", o->frames, "Frames classified for the timing")
      ->capture_default_str();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
