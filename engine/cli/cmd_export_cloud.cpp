// persona export-cloud: a scan's depth grid as a PCD or PLY point cloud for other tools.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/io/cloud_export.h"

namespace persona::cli {

namespace {
struct Options {
  std::string bnt, out;
  bool noColor = false;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  const BntGrid grid = readBnt(o.bnt);
  RgbImage image;
  if (!o.noColor) {
    const auto png = bntImagePath(o.bnt, grid);
    std::error_code ec;
    if (!std::filesystem::exists(png, ec))
      throw IoError("the scan's photo " + grid.imageName + " is missing (use --no-color)", png);
    image = readImage(png);
  }
  const CloudExportStats s = exportCloud(grid, o.noColor ? nullptr : &image, o.out);
  session.say("export-cloud: " + std::to_string(s.points) + " points (" + std::to_string(s.holes) +
              " holes) -> " + o.out);
  session.emitJson({{"out", o.out},
                    {"points", s.points},
                    {"holes", s.holes},
                    {"colored", s.colored},
                    {"rows", grid.rows},
                    {"cols", grid.cols}});
  return kOk;
}
}  // namespace

void registerExportCloud(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand(
      "export-cloud", "Write a scan's depth grid as a point cloud (.pcd organised, or .ply)");
  c->app->add_option("bnt", o->bnt, "Scan (.bnt)")->required()->check(CLI::ExistingFile);
  c->app->add_option("--out", o->out, "Point cloud file (.pcd or .ply)")->required();
  c->app->add_flag("--no-color", o->noColor, "Do not colour the points from the scan's photo");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
