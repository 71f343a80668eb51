// persona train: per-component features, PCA and classifiers from a preprocessing work
// folder; evaluation on held-out subjects; one model file.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/learn/train_work.h"

namespace persona::cli {

namespace {
struct Options {
  std::string work, out, report, classifier = "mlp", classes = "action";
  std::uint64_t seed = 1;
  std::string label;
  std::vector<std::string> compare;  // LABEL=REPORT.json
  TrainOptions train;
};

std::string pct(double v) {
  char b[16];
  std::snprintf(b, sizeof b, "%5.1f %%", 100.0 * v);
  return b;
}

int run(Command& c, Options& o) {
  Session session(c.common);
  o.train.kind = classifierKindFromString(o.classifier);
  o.train.seed = o.seed;
  o.train.classMapping = classMappingFromString(o.classes);
  o.train.threads = c.common.threads;
  o.train.database = o.work;
  o.train.check();
  std::vector<ComparedRun> compared;
  for (const auto& c : o.compare) {
    const auto eq = c.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InvalidArgument("expected LABEL=REPORT.json, got '" + c + "'", {}, -1, "--compare");
    compared.push_back(readComparedReport(c.substr(0, eq), c.substr(eq + 1)));
  }
  WorkFolderTraining trained = trainWorkFolder(o.work, o.train, session.progress("training"));
  for (const auto& w : trained.warnings) session.warn("warning: " + w);
  for (const auto& e : trained.readErrors) session.warn("error: " + e);
  const std::vector<std::string>& errors = trained.readErrors;
  const WorkState state = trained.state;
  TrainResult& r = trained.result;
  r.report.label = o.label;
  r.report.compared = compared;
  session.finishProgress();
  writeTrainOutputs(r, o.out, o.report);
  const std::string reportDir = o.report;
  for (const auto& n : r.report.notes) session.warn("note: " + n);
  session.say("trained on " + std::to_string(r.report.scans) +
              " scans: " + std::to_string(r.report.trainSubjects.size()) + " training, " +
              std::to_string(r.report.validationSubjects.size()) + " validation, " +
              std::to_string(r.report.testSubjects.size()) + " held-out subjects (" + o.classifier +
              ", seed " + std::to_string(o.seed) + ")");
  session.say("component    classes  PCA(thesis) variance  held-out   +accepted  level");
  // Without held-out scans there is no held-out figure: say so instead of a 0 % "NOT met".
  bool allMet = true, anyEvaluated = false;
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& e : r.report.components) {
    const double level = acceptanceLevel(e.component);
    const bool evaluated = e.evaluated();
    const bool met = evaluated && e.accuracy >= level;
    anyEvaluated = anyEvaluated || evaluated;
    allMet = allMet && (met || !evaluated);
    const std::string none = "      -";
    char line[200];
    std::snprintf(line, sizeof line, "%-12s %7zu  %3d (%2d)   %s   %s   %s  %s %s",
                  e.component.c_str(), e.classes.size(), e.pcaDimensions, e.thesisPcaDimensions,
                  pct(e.cumulativeVariance[e.pcaDimensions - 1]).c_str(),
                  evaluated ? pct(e.accuracy).c_str() : none.c_str(),
                  evaluated ? pct(e.acceptedAccuracy).c_str() : none.c_str(), pct(level).c_str(),
                  !evaluated ? "no held-out scans"
                  : met      ? "met"
                             : "NOT met");
    session.say(line);
    const nlohmann::json null;
    comps.push_back({{"component", e.component},
                     {"classes", e.classes.size()},
                     {"pca_dimensions", e.pcaDimensions},
                     {"variance_kept", e.cumulativeVariance[e.pcaDimensions - 1]},
                     {"accuracy", evaluated ? nlohmann::json(e.accuracy) : null},
                     {"accepted_accuracy", evaluated ? nlohmann::json(e.acceptedAccuracy) : null},
                     {"acceptance_level", level},
                     {"met", evaluated ? nlohmann::json(met) : null},
                     {"test_samples", e.testSamples},
                     {"unknown_rate", evaluated ? nlohmann::json(e.unknownRate) : null},
                     {"uncalibrated_unknown_rate",
                      evaluated ? nlohmann::json(e.uncalibratedUnknownRate) : null}});
  }
  {
    char b[200];
    std::snprintf(b, sizeof b, "interpretation: l1 = %.3f (requested %.3f, unknown target %.0f %%)",
                  r.model.thresholds.l1, o.train.thresholds.l1, 100.0 * o.train.unknownTarget);
    std::string line = b;
    for (const auto& e : r.report.components)
      if (e.evaluated())
        line += "; " + e.component + " unknown " + pct(e.unknownRate) + " (was " +
                pct(e.uncalibratedUnknownRate) + ")";
    session.say(line);
  }
  if (r.report.testSubjects.empty())
    session.say(
        "no held-out subjects (--test-fraction 0): there is no held-out accuracy, and the "
        "acceptance levels were not checked");
  char took[32];
  std::snprintf(took, sizeof took, "%.1f s", r.report.seconds);
  session.say("model: " + o.out +
              (reportDir.empty() ? "" : "; report: " + reportDir + "/report.html") + "; " + took);
  session.emitJson({{"model", o.out},
                    {"report", reportDir},
                    {"scans", r.report.scans},
                    {"test_subjects", r.report.testSubjects.size()},
                    {"components", comps},
                    {"l1", r.model.thresholds.l1},
                    {"emotion_agreement", r.model.thresholds.emotionAgreement},
                    {"acceptance_met", anyEvaluated ? nlohmann::json(allMet) : nlohmann::json()},
                    {"notes", r.report.notes},
                    {"read_errors", errors},
                    {"work_state", toString(state)},
                    {"seconds", r.report.seconds}});
  return errors.empty() ? kOk : kSomeFailed;
}
}  // namespace

void registerTrain(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("train", "Train the per-component action-unit classifiers");
  c->app->add_option("--work", o->work, "Preprocessing work folder (persona prep --out)")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--out", o->out, "Model file to write")->required();
  c->app->add_option("--classifier", o->classifier, "mlp (the thesis's network) or svm")
      ->check(CLI::IsMember({"mlp", "svm"}))
      ->capture_default_str();
  c->app
      ->add_option("--component-classes", o->classes,
                   "action: only classes whose AUs move the component's points, the others "
                   "count as N; region: every class of the component's face region (the thesis)")
      ->check(CLI::IsMember({"region", "action"}))
      ->capture_default_str();
  c->app->add_option("--seed", o->seed, "Seed of every random choice")->capture_default_str();
  c->app->add_option("--restarts", o->train.restarts, "Random restarts per network (best kept)")
      ->capture_default_str();
  c->app->add_option("--report", o->report, "Folder for report.json and report.html");
  c->app
      ->add_option("--pca-variance", o->train.pcaVariance,
                   "Explained variance that chooses each PCA dimension")
      ->capture_default_str();
  c->app
      ->add_option("--test-fraction", o->train.testFraction,
                   "Fraction of subjects held out for evaluation (0: none)")
      ->capture_default_str();
  c->app
      ->add_option("--validation-fraction", o->train.validationFraction,
                   "Fraction of the other subjects used for early stopping")
      ->capture_default_str();
  c->app->add_option("--max-epochs", o->train.maxEpochs, "RPROP epochs per restart at most")
      ->capture_default_str();
  c->app->add_option("--l1", o->train.thresholds.l1, "Interpretation: unknown below this score")
      ->capture_default_str();
  c->app
      ->add_option("--l2", o->train.thresholds.l2,
                   "Interpretation: composite when runner-up > l2 x best")
      ->capture_default_str();
  c->app
      ->add_option("--emotion-agreement", o->train.thresholds.emotionAgreement,
                   "Interpretation: an emotion two other components read gains this much score "
                   "in a component (0: each component alone; docs/method.md departure 28)")
      ->capture_default_str();
  o->train.augment.copies = 0;  // not yet the default: README "Scan databases from a tracker"
  c->app
      ->add_option("--augment", o->train.augment.copies,
                   "Augmented copies of each training scan: head rotation re-projected through "
                   "its 3D points, scale/position jitter, tracker noise (0: none)")
      ->capture_default_str();
  c->app
      ->add_option("--augment-rotation", o->train.augment.rotation,
                   "Augmentation: sd of yaw and pitch in degrees (roll half)")
      ->capture_default_str();
  c->app
      ->add_option("--augment-noise", o->train.augment.noise,
                   "Augmentation: tracker noise sd per coordinate, fraction of the outer-eye "
                   "distance (default: face-api's measured still-video jitter)")
      ->capture_default_str();
  c->app
      ->add_option(
          "--augment-lip-closure", o->train.augment.lipClosure,
          "Augmentation: the inner-lip gaps shrink by up to this fraction, as a "
          "tracker's inner lips stay near closed on open mouths (needs --augment N; 0: none)")
      ->capture_default_str();
  c->app->add_flag("--mouth-nose", o->train.mouthNose,
                   "The mouth also takes the nose base 31-35 as features (tells AU 9 from AU 10 "
                   "on synthetic performances; lowers Megamind's mouth agreement: README)");
  c->app->add_option("--label", o->label, "This run's name in the report's comparison table");
  c->app->add_option("--compare", o->compare,
                     "LABEL=REPORT.json of another run, shown beside this one in report.html "
                     "(repeatable)");
  c->app
      ->add_option("--unknown-target", o->train.unknownTarget,
                   "Lower l1 until at most this fraction of each component's validation samples "
                   "is unknown (0: keep --l1)")
      ->capture_default_str();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
