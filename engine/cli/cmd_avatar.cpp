// persona avatar-make / avatar-bind / avatar-render: the default avatar from the generator's
// parametric face, a binding for a new mesh from picked points, and a deformed avatar drawn
// to a PNG without a display.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands_avatar.h"
#include "persona/avatar/default_avatar.h"
#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/mask/mask_topology.h"

namespace persona::cli {

namespace {
struct MakeOptions {
  std::string out = "resources/avatars";
  std::string name = "default";
  synth::HeadMeshOptions head;
};

int runMake(Command& c, const MakeOptions& o) {
  Session session(c.common);
  const std::filesystem::path mesh = std::filesystem::path(o.out) / (o.name + ".ply");
  auto [a, b] = avatar::makeParametricAvatar(o.head, mesh.filename().string());
  ensureDirectory(o.out);
  avatar::checkBinding(a, b, avatar::bindingPathFor(mesh).string());
  avatar::saveAvatar(mesh, a);
  avatar::writeBinding(avatar::bindingPathFor(mesh), b);
  session.say("wrote " + mesh.string() + " (" + std::to_string(a.vertexCount()) + " vertices, " +
              std::to_string(a.triangles.rows()) + " triangles) and " +
              avatar::bindingPathFor(mesh).string());
  session.emitJson({{"mesh", mesh.string()},
                    {"binding", avatar::bindingPathFor(mesh).string()},
                    {"vertices", a.vertexCount()},
                    {"triangles", a.triangles.rows()}});
  return kOk;
}

struct BindOptions {
  std::string mesh, points, out;
};

int runBind(Command& c, const BindOptions& o) {
  Session session(c.common);
  const avatar::Avatar a = avatar::loadAvatar(o.mesh);
  const avatar::PickedPoints picks = avatar::readPickedPoints(o.points);
  const avatar::BindFit fit =
      avatar::bindFromPicks(a, picks, std::filesystem::path(o.mesh).filename().string());
  const avatar::Binding& b = fit.binding;
  avatar::checkBinding(a, b, o.out);
  avatar::writeBinding(o.out, b);
  auto mm = [](double v) {
    char s[32];
    std::snprintf(s, sizeof s, "%.3g", v);
    return std::string(s);
  };
  session.say("wrote " + o.out + ": " + std::to_string(b.controls.size()) + " controls on " +
              o.mesh + " from " + std::to_string(picks.ibug.size()) + " picked points (scale " +
              mm(b.avatarFromMask.scale) + ")");
  session.say("  similarity residual at the picks: rms " + mm(fit.similarityRms) + ", max " +
              mm(fit.similarityMax) + " (point " + std::to_string(fit.similarityMaxPoint) + ")");
  session.say("  warp miss at the picks: " + mm(fit.warpMax));
  session.say("  warped controls moved onto the surface: mean " + mm(fit.projectionMean) +
              ", max " + mm(fit.projectionMax) + " (control " +
              std::to_string(fit.projectionMaxControl) + "); " + std::to_string(fit.alongDepth) +
              " along the depth axis, the others to the closest point");
  session.say("  picked points off the surface: max " + mm(fit.pickedOffSurfaceMax) + " (point " +
              std::to_string(fit.pickedOffSurfaceMaxPoint) + ")");
  session.emitJson({{"binding", o.out},
                    {"mesh", o.mesh},
                    {"controls", b.controls.size()},
                    {"picked", picks.ibug.size()},
                    {"scale", b.avatarFromMask.scale},
                    {"fit",
                     {{"similarity_rms", fit.similarityRms},
                      {"similarity_max", fit.similarityMax},
                      {"similarity_max_point", fit.similarityMaxPoint},
                      {"warp_max", fit.warpMax},
                      {"projection_mean", fit.projectionMean},
                      {"projection_max", fit.projectionMax},
                      {"projection_max_control", fit.projectionMaxControl},
                      {"projected_along_depth", fit.alongDepth},
                      {"picked_off_surface_max", fit.pickedOffSurfaceMax},
                      {"picked_off_surface_max_point", fit.pickedOffSurfaceMaxPoint}}}});
  return kOk;
}

struct RenderOptions {
  std::string avatar, binding, maskJson, out;
  int size = 512;
};

int runRender(Command& c, const RenderOptions& o) {
  Session session(c.common);
  const avatar::BoundAvatar ba = avatar::loadBoundAvatar(o.avatar, o.binding);
  const Points3 mask =
      o.maskJson.empty() ? MaskTopology::standard().neutral() : avatar::readControlMask(o.maskJson);
  const avatar::Deformer deformer(ba.avatar, ba.binding);
  avatar::AvatarRenderer renderer(
      ba.avatar, avatar::faceCamera(ba.avatar, ba.binding, o.size, o.size), o.size, o.size);
  RgbImage image;
  renderer.render(deformer.deform(mask), image);
  writePng(o.out, image);
  session.say("wrote " + o.out);
  session.emitJson({{"out", o.out},
                    {"avatar", ba.meshPath},
                    {"binding", ba.bindingPath},
                    {"mask", o.maskJson.empty() ? "K0" : o.maskJson},
                    {"size", o.size}});
  return kOk;
}
}  // namespace

void registerAvatar(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<MakeOptions>();
    c->app = app.add_subcommand(
        "avatar-make", "Make an avatar (mesh + binding) from the generator's parametric face");
    c->app->add_option("--out", o->out, "Folder for NAME.ply and NAME.binding.json")
        ->capture_default_str();
    c->app->add_option("--name", o->name, "File name stem")->capture_default_str();
    c->app
        ->add_option("--subject", o->head.subject,
                     "Generator subject whose face to use (-1: the rig's mean proportions)")
        ->capture_default_str();
    c->app->add_option("--seed", o->head.seed, "Generator seed (with --subject)")
        ->capture_default_str();
    c->app->add_option("--step", o->head.step, "Grid step of the face surface (mm)")
        ->capture_default_str();
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runMake(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<BindOptions>();
    c->app = app.add_subcommand("avatar-bind",
                                "Bind the control mask to a new mesh from a few picked points");
    c->app->add_option("--mesh", o->mesh, "Avatar mesh (OBJ, PLY, OFF, STL, glTF, GLB)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app
        ->add_option("--points", o->points,
                     "Picked points (persona-avatar-points JSON: the six stable points, mouth "
                     "corners 48, 54, outer eye corners 36, 45)")
        ->required()
        ->check(CLI::ExistingFile);
    c->app->add_option("--out", o->out, "Binding file to write")->required();
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runBind(self, *o); };
    commands.push_back(std::move(c));
  }
  {
    auto c = std::make_unique<Command>();
    auto o = std::make_shared<RenderOptions>();
    c->app = app.add_subcommand("avatar-render",
                                "Draw an avatar deformed by a control mask to a PNG (no display)");
    c->app->add_option("--avatar", o->avatar, "Avatar mesh (default: the default avatar)")
        ->check(CLI::ExistingFile);
    c->app->add_option("--binding", o->binding, "Binding (default: MESH's .binding.json)")
        ->check(CLI::ExistingFile);
    c->app
        ->add_option("--mask-json", o->maskJson,
                     "Control mask: JSON list of 95 [x, y, z] in K0's frame, or {\"mask\": ...} "
                     "(default: K0, the rest pose)")
        ->check(CLI::ExistingFile);
    c->app->add_option("--size", o->size, "Image width and height (px)")
        ->capture_default_str()
        ->check(CLI::Range(16, 8192));
    c->app->add_option("--out", o->out, "PNG file to write")->required();
    addCommonOptions(c->app, c->common);
    c->run = [o](Command& self) { return runRender(self, *o); };
    commands.push_back(std::move(c));
  }
}

}  // namespace persona::cli
