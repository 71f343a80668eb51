// persona synth: writes a synthetic FACS scan database in the Bosphorus formats.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/synth/generator.h"

namespace persona::cli {

namespace {
struct Options {
  std::string out;
  std::string crop = "wide";
  SynthOptions synth;
  bool force = false;
};

int run(Command& c, Options& o) {
  Session session(c.common);
  o.synth.threads = c.common.threads;
  o.synth.crop = synthCropFromString(o.crop);
  const std::filesystem::path out(o.out);
  std::error_code ec;
  if (std::filesystem::exists(out / "database.json", ec) && !o.force)
    throw InvalidArgument("a database already exists there (use --force to overwrite)", o.out);
  const SynthSummary s = generateDatabase(out, o.synth, session.progress("synth"));
  session.finishProgress();
  session.say("synth: " + std::to_string(s.scans) + " scans of " + std::to_string(s.subjects) +
              " subjects in " + o.out + " (" + std::to_string(s.scans / std::max(1e-9, s.seconds)) +
              " scans/s)");
  session.emitJson({{"out", o.out},
                    {"subjects", s.subjects},
                    {"scans", s.scans},
                    {"seed", o.synth.seed},
                    {"seconds", s.seconds}});
  return kOk;
}
}  // namespace

void registerSynth(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "synth",
      "Generate a synthetic FACS scan database in the Bosphorus formats (.bnt .lm2 .lm3 .png), "
      "with .pts tracker landmarks and .truth.json ground truth per scan");
  sub->add_option("--out", o->out, "Database folder to write")->required();
  sub->add_option("--subjects", o->synth.subjects, "Number of subjects")->capture_default_str();
  sub->add_option("--seed", o->synth.seed, "Random seed (same seed: same bytes)")
      ->capture_default_str();
  sub->add_option("--pts-noise", o->synth.ptsNoise, "Tracker noise in .pts files (px, sd)")
      ->capture_default_str();
  sub->add_option("--hand-noise-2d", o->synth.handNoise2D, "Annotator noise in .lm2 (px, sd)")
      ->capture_default_str();
  sub->add_option("--hand-noise-3d", o->synth.handNoise3D, "Annotator noise in .lm3 (mm, sd)")
      ->capture_default_str();
  sub->add_option("--cell-size", o->synth.cellSize, "Depth grid spacing (mm)")
      ->capture_default_str();
  sub->add_option("--image-width", o->synth.imageWidth, "Photo width (px)")->capture_default_str();
  sub->add_option("--image-height", o->synth.imageHeight, "Photo height (px)")
      ->capture_default_str();
  sub->add_option("--crop", o->crop,
                  "Photo framing: bosphorus (tight as the real photos: forehead to chin, cheeks "
                  "cut, jaw points 0-2/14-16 mostly outside) or wide (the whole head)")
      ->capture_default_str()
      ->check(CLI::IsMember({"bosphorus", "wide"}));
  sub->add_option("--head-rotation", o->synth.headRotation,
                  "Per-scan head rotation, sd in degrees of yaw and pitch (roll 0.6x; 0: none)")
      ->capture_default_str();
  sub->add_option("--depth-noise", o->synth.depthNoise,
                  "Scanner depth noise on measured cells, mm sd (plus banding; 0: none)")
      ->capture_default_str();
  sub->add_option("--dropout", o->synth.dropoutRate, "Fraction of random hole cells")
      ->capture_default_str();
  sub->add_option("--missing-landmarks", o->synth.missingLandmarkRate,
                  "Probability that a landmark file lacks some labels")
      ->capture_default_str();
  sub->add_flag("!--no-excluded", o->synth.excludedScans,
                "Do not write the YR/O scans that readers must skip");
  sub->add_flag("--force", o->force, "Overwrite an existing database");
  c->app = sub;
  addCommonOptions(sub, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
