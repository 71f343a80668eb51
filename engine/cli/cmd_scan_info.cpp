// persona scan-info: reads scans through the Bosphorus readers and reports what they hold.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/scan/bosphorus.h"

namespace persona::cli {

namespace {
struct Options {
  std::vector<std::string> files;
};

int run(Command& c, const Options& o) {
  Session session(c.common);
  nlohmann::json out = nlohmann::json::array();
  int failures = 0;
  for (const auto& f : o.files) {
    const std::filesystem::path p(f);
    nlohmann::json item{{"file", f}};
    try {
      const auto ext = p.extension().string();
      if (ext == ".bnt") {
        const BntGrid g = readBnt(p);
        item["rows"] = g.rows;
        item["cols"] = g.cols;
        item["zmin"] = g.zmin;
        item["image"] = g.imageName;
        item["valid_points"] = g.validCount();
        item["holes"] = g.size() - g.validCount();
        session.say(f + ": " + std::to_string(g.rows) + "x" + std::to_string(g.cols) + " grid, " +
                    std::to_string(g.validCount()) + " valid points, image " + g.imageName);
      } else if (ext == ".lm2") {
        const auto lm = readLm2(p);
        int n = 0;
        for (const auto& q : lm) n += q ? 1 : 0;
        item["landmarks"] = n;
        session.say(f + ": " + std::to_string(n) + " 2D landmarks");
      } else if (ext == ".lm3") {
        const auto lm = readLm3(p);
        int n = 0;
        for (const auto& q : lm.points) n += q ? 1 : 0;
        item["landmarks"] = n;
        item["info"] = lm.info;
        session.say(f + ": " + std::to_string(n) + " 3D landmarks");
      } else {
        throw InvalidArgument("unknown file kind (expected .bnt, .lm2 or .lm3)", f);
      }
      item["ok"] = true;
    } catch (const Error& e) {
      ++failures;
      item["ok"] = false;
      item["error"] = e.what();
      session.warn(std::string("error: ") + e.what());
    }
    out.push_back(item);
  }
  session.emitJson({{"files", out}, {"failed", failures}});
  return failures ? kSomeFailed : kOk;
}
}  // namespace

void registerScanInfo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app =
      app.add_subcommand("scan-info", "Read Bosphorus .bnt/.lm2/.lm3 files and summarise them");
  c->app->add_option("files", o->files, "Files to read")->required()->check(CLI::ExistingFile);
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
