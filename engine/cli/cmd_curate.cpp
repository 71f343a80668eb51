// persona curate: one curation edit of a Persona (persona/curate.h), the same edit the
// studio's Persona mode makes, with the same result.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/persona/curate.h"

namespace persona::cli {

namespace {
struct CurateCli {
  std::string op, persona, out, component, label, to;
  std::vector<int> masks;
  double l3 = 0.0;
  bool dryRun = false;
};

int runCurate(Command& c, const CurateCli& o) {
  Session session(c.common);
  CurationEdit e;
  e.op = curationOpFromString(o.op);
  e.component = o.component;
  e.label = o.label;
  e.masks = o.masks;
  e.target = o.to;
  e.l3Fraction = o.l3;
  if (e.op != CurationEdit::Op::Prune) {
    if (e.component.empty())
      throw InvalidArgument(o.op + " needs --component", {}, -1, "component");
    if (e.label.empty()) throw InvalidArgument(o.op + " needs --class", {}, -1, "class");
  }
  Persona p = readPersona(o.persona);
  const int before = p.maskCount();
  const CurationResult r = applyCuration(p, e);
  for (const auto& x : r.removed) {
    char line[256];
    std::snprintf(line, sizeof line, "%s %s %s mask of frame %d: MHD %.3f mm to frame %d < %.3f mm",
                  o.dryRun ? "would remove" : "removed", x.component.c_str(), x.label.c_str(),
                  x.source.frame, x.distance, x.keptSource.frame, x.l3);
    session.say(line);
  }
  const std::string out = o.out.empty() ? o.persona : o.out;
  if (!o.dryRun) writePersona(out, p);
  session.say((o.dryRun ? "would have " : "") + r.description +
              (o.dryRun ? " (dry run, nothing written)" : "; wrote " + out));
  nlohmann::json removed = nlohmann::json::array();
  for (const auto& x : r.removed)
    removed.push_back({{"component", x.component},
                       {"class", x.label},
                       {"frame", x.source.frame},
                       {"kept_frame", x.keptSource.frame},
                       {"distance", x.distance},
                       {"l3", x.l3}});
  session.emitJson({{"persona", o.persona},
                    {"out", o.dryRun ? "" : out},
                    {"dry_run", o.dryRun},
                    {"edit", nlohmann::json::parse(serializeCurationEdit(e))},
                    {"description", r.description},
                    {"masks_before", before},
                    {"masks_after", p.maskCount()},
                    {"removed", removed}});
  return kOk;
}
}  // namespace

void registerCurate(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<CurateCli>();
  c->app = app.add_subcommand(
      "curate", "Edit a Persona by hand: delete-mask, move-mask, merge, split, prefer, prune");
  c->app
      ->add_option("op", o->op,
                   "delete-mask (--mask I), move-mask (--mask I --to CLASS), merge (--to "
                   "CLASS), split (--mask I,J.. --to NEW), prefer (--mask I, or none to "
                   "clear), prune (--l3 F)")
      ->required();
  c->app->add_option("--persona", o->persona, "Persona file")->required()->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Write here instead of over the Persona file");
  c->app->add_option("--component", o->component, "Component (eyes, brows, mouth, ...)");
  c->app->add_option("--class", o->label, "The class edited (\"LFAU_12\", \"LFAU_26/LFAU_27\")");
  c->app->add_option("--mask", o->masks, "Mask index in the class (frame order), from 0")
      ->delimiter(',');
  c->app->add_option("--to", o->to,
                     "move-mask, merge: the existing class the masks go to; split: the new "
                     "class's label");
  c->app->add_option("--l3", o->l3, "prune: fraction of the mouth-/eye-corner distance");
  c->app->add_flag("--dry-run", o->dryRun, "Print what the edit would do, write nothing");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return runCurate(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
