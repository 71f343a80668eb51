// persona mask-standard: (re)generates the standard control mask K0 of resources/masks/
// from a mean face (68 iBUG points in 3D). See resources/masks/README.md.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/mask/mask_topology.h"

namespace persona::cli {

namespace {
struct Options {
  std::string meanFace;
  std::string out;
};

// 68 lines "x y z"; blank lines and '#' comments ignored.
Points3 readMeanFace(const std::filesystem::path& path) {
  const std::string content = readTextFile(path);
  Points3 out;
  std::size_t begin = 0;
  long lineNo = 0;
  while (begin <= content.size()) {
    const std::size_t end = std::min(content.find('\n', begin), content.size());
    ++lineNo;
    const auto line = text::trim(std::string_view(content).substr(begin, end - begin));
    begin = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const auto parts = text::splitBlanks(line);
    if (parts.size() != 3) throw FormatError("expected 'x y z'", path, lineNo);
    Point3 p;
    for (int k = 0; k < 3; ++k) {
      const auto v = text::toDouble(parts[k]);
      if (!v || !std::isfinite(*v)) throw FormatError("not a finite number", path, lineNo);
      p[k] = *v;
    }
    out.push_back(p);
  }
  if (out.size() != static_cast<std::size_t>(ibug::kCount))
    throw FormatError("expected 68 points, found " + std::to_string(out.size()), path);
  return out;
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  const MaskTopology mask = buildStandardMask(readMeanFace(o.meanFace));
  const std::filesystem::path dir(o.out);
  ensureDirectory(dir);
  mask.save(dir / "standard_mask.obj", dir / "standard_mask.json");
  int derived = 0;
  for (const auto& v : mask.vertices()) derived += v.derived() ? 1 : 0;
  session.say("standard mask: " + std::to_string(mask.vertexCount()) + " vertices (" +
              std::to_string(derived) + " derived), " + std::to_string(mask.triangles().size()) +
              " triangles -> " + (dir / "standard_mask.obj").string());
  session.emitJson({{"vertices", mask.vertexCount()},
                    {"derived", derived},
                    {"triangles", mask.triangles().size()},
                    {"mesh", (dir / "standard_mask.obj").string()},
                    {"labels", (dir / "standard_mask.json").string()}});
  return kOk;
}
}  // namespace

void registerMaskStandard(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand("mask-standard",
                              "Generate the standard control mask K0 (mesh + vertex labels) from a mean face");
  c->app->add_option("--mean-face", o->meanFace, "68 lines 'x y z' (mm, scan frame)")
      ->required()
      ->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Folder for standard_mask.obj and standard_mask.json")
      ->required();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
