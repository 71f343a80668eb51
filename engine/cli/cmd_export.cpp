// persona export: keyframes (persona drive) as files for animation tools — glTF 2.0 (.gltf,
// .glb) of a mesh driven by the control mask, MPEG-4 FAP text, or the dense CSV.
#include <filesystem>

#include "commands.h"
#include "persona/avatar/default_avatar.h"
#include "persona/avatar/mesh_deformer.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/export/fap.h"
#include "persona/export/keyframe_export.h"

namespace persona::cli {

namespace {
struct ExportCli {
  std::string persona, keyframes, format, out, mesh = "standard-mask", morph = "persona-masks";
  std::string avatar, binding;
  int blend = 0;
  bool allMasks = false;
};

// --format, or the output's extension when it is left out.
std::string formatOf(const ExportCli& o) {
  std::string f = o.format;
  if (f.empty()) {
    f = std::filesystem::path(o.out).extension().string();
    if (!f.empty()) f = f.substr(1);
  }
  if (f != "gltf" && f != "glb" && f != "fap" && f != "csv")
    throw InvalidArgument("--format must be gltf, glb, fap or csv" +
                          (o.format.empty() ? " (or --out end in .gltf, .glb, .fap or .csv)"
                                            : ", not '" + o.format + "'"));
  return f;
}

int runExport(Command& c, const ExportCli& o) {
  Session session(c.common);
  const std::string format = formatOf(o);
  if (o.mesh != "standard-mask" && o.mesh != "avatar")
    throw InvalidArgument("--mesh must be standard-mask (the control mask K0) or avatar, not '" +
                          o.mesh + "'");
  if (o.blend < 0) throw InvalidArgument("--blend must be 0 (off) or a number of frames");
  KeyframeSceneOptions so;
  so.mode = morphModeFromString(o.morph);
  so.blendWindow = o.blend;
  so.allMasks = o.allMasks;
  so.check();

  const Persona persona = readPersona(o.persona);
  const DriveResult keys = readKeyframes(o.keyframes);
  checkSamePersona(keys, persona, o.keyframes, o.persona);
  nlohmann::json j = {{"out", o.out},
                      {"format", format},
                      {"persona", o.persona},
                      {"keyframes", o.keyframes},
                      {"frames", keys.frames.size()},
                      {"keyframe_count", keys.keyframeCount()},
                      {"blend", o.blend}};
  std::string what;
  if (format == "csv") {
    writeFileAtomic(o.out, denseCsv(keys, densify(keys, persona, o.blend)));
    what = std::to_string(keys.frames.size()) + " frames of dense CSV";
  } else if (format == "fap") {
    const double fps = fapFrameRate(keys);
    const Fapu fapu = fapuOf(persona.neutral.mask);
    writeFileAtomic(o.out, serializeFap(densify(keys, persona, o.blend), persona.neutral.mask, fps,
                                        std::filesystem::path(o.out).stem().string()));
    nlohmann::json faps = nlohmann::json::array();
    for (const auto& d : supportedFaps()) faps.push_back(d.number);
    j["fps"] = fps;
    j["faps"] = faps;
    j["fapu"] = {{"ES0", fapu.es0},
                 {"ENS0", fapu.ens0},
                 {"MNS0", fapu.mns0},
                 {"MW0", fapu.mw0},
                 {"IRISD0", fapu.irisd0}};
    what = std::to_string(keys.frames.size()) + " frames of " +
           std::to_string(supportedFaps().size()) + " MPEG-4 FAPs at " + std::to_string(fps) +
           " frames/s";
  } else {
    std::unique_ptr<MeshDeformer> deformer;
    if (o.mesh == "avatar") {
      const avatar::BoundAvatar ba = avatar::loadBoundAvatar(o.avatar, o.binding);
      deformer = std::make_unique<avatar::AvatarMeshDeformer>(
          ba.avatar, ba.binding, persona.neutral.mask,
          "avatar " + std::filesystem::path(ba.meshPath).filename().string());
    } else {
      deformer = std::make_unique<StandardMaskDeformer>(persona.neutral.mask);
    }
    const MeshDeformer& mesh = *deformer;
    const KeyframeScene ks =
        keyframeScene(keys, persona, mesh, so, session.progress("deforming the mesh"));
    session.finishProgress();
    writeFileAtomic(o.out, serializeGltf(ks.scene, format == "glb" ? GltfContainer::Binary
                                                                   : GltfContainer::Text));
    j["mesh"] = {{"name", mesh.name()},
                 {"vertices", ks.scene.positions.size()},
                 {"triangles", ks.scene.triangles.size()}};
    j["morph"] = toString(so.mode);
    j["targets"] = ks.scene.targets.size();
    j["animation_keys"] = ks.scene.animations.empty() ? 0 : ks.scene.animations[0].times.size();
    what = mesh.name() + " mesh (" + std::to_string(ks.scene.positions.size()) + " vertices), " +
           std::to_string(ks.scene.targets.size()) + " morph targets (" +
           std::string(toString(so.mode)) + "), " + std::to_string(ks.frames) + " animated frames";
  }
  session.say("wrote " + o.out + ": " + what);
  session.emitJson(j);
  return kOk;
}
}  // namespace

void registerExport(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<ExportCli>();
  c->app = app.add_subcommand(
      "export",
      "Keyframes for animation tools: glTF 2.0 (.gltf/.glb) morph animation, MPEG-4 FAP, CSV");
  c->app->add_option("--persona", o->persona, "The Persona the keyframes were driven from")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--keyframes", o->keyframes, "Keyframes file (persona drive --out)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--format", o->format,
                     "gltf, glb, fap or csv (default: from the extension of --out)");
  c->app->add_option("--out", o->out, "File to write")->required();
  c->app->add_option("--mesh", o->mesh,
                     "glTF: the mesh the mask drives: standard-mask (K0, 95 vertices) or avatar "
                     "(--avatar, default: the default avatar)");
  c->app->add_option("--avatar", o->avatar,
                     "--mesh avatar: avatar mesh (default: the default avatar)");
  c->app->add_option("--binding", o->binding,
                     "--mesh avatar: its binding (default: MESH's .binding.json)");
  c->app->add_option("--morph", o->morph,
                     "glTF: persona-masks (a morph target per Persona mask, weights animated) or "
                     "per-frame (a target per frame)");
  c->app->add_flag("--all-masks", o->allMasks,
                   "glTF persona-masks: a target for every mask of the Persona, not only the "
                   "ones the keyframes use");
  c->app->add_option("--blend", o->blend,
                     "Average the dense masks over this many frames, as drive --blend (0: off)");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return runExport(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
