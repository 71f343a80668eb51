// persona classify: one landmark frame through a trained model, per component.
#include <cstdio>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/pts.h"
#include "persona/learn/model.h"

namespace persona::cli {

namespace {
struct Options {
  std::string model, pts, neutral;
  bool registered = false;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  const Model model = readModel(o.model);
  const FrameClassifier fc(model, o.model);
  const Points2 pts = readPts(o.pts);
  const Points2 neutral = readPts(o.neutral);
  if (!o.registered)
    for (const auto& [frame, file] : {std::pair{&pts, &o.pts}, std::pair{&neutral, &o.neutral}}) {
      try {
        registerToReference(*frame, model.reference);
      } catch (const DataError& e) {
        throw DataError(e.message(), *file);  // name the frame that cannot be used
      }
    }
  const auto results =
      o.registered ? fc.classifyRegistered(pts, neutral) : fc.classifyImage(pts, neutral);
  nlohmann::json comps = nlohmann::json::array();
  for (const auto& r : results) {
    const auto& in = r.interpretation;
    std::string line = r.component + ": " + std::string(toString(in.kind));
    if (!in.label.empty()) line += " " + in.label;
    char b[64];
    if (in.first >= 0) {
      std::snprintf(b, sizeof b, "  (%s %.3f", r.classes[in.first].c_str(), r.scores[in.first]);
      line += b;
      if (in.second >= 0) {
        std::snprintf(b, sizeof b, ", %s %.3f", r.classes[in.second].c_str(), r.scores[in.second]);
        line += b;
      }
      line += ")";
    }
    if (in.agreed) line += "  by emotion agreement";
    session.say(line);
    nlohmann::json scores = nlohmann::json::object();
    for (std::size_t k = 0; k < r.classes.size(); ++k) scores[r.classes[k]] = r.scores[k];
    comps.push_back({{"component", r.component},
                     {"kind", toString(in.kind)},
                     {"label", in.label},
                     {"first", in.first >= 0 ? r.classes[in.first] : ""},
                     {"second", in.second >= 0 ? r.classes[in.second] : ""},
                     {"agreed", in.agreed},
                     {"scores", scores}});
  }
  session.emitJson(
      {{"model", o.model}, {"pts", o.pts}, {"neutral", o.neutral}, {"components", comps}});
  return kOk;
}
}  // namespace

void registerClassify(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app =
      app.add_subcommand("classify", "Classify one 68-point landmark frame with a trained model");
  c->app->add_option("--model", o->model, "Model file (persona train --out)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--pts", o->pts, "The frame's 68 iBUG points (.pts, image pixels)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--neutral", o->neutral, "The same person's neutral frame (.pts)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_flag("--registered", o->registered,
                   "The .pts files already hold mask-frame x, y (mm, y up): no registration");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
