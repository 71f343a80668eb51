// persona bench prep: scans per second of preprocessing on a database.
#include <chrono>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/parallel.h"

#include <sys/resource.h>
#include <unistd.h>
#include "persona/prep/preprocessor.h"

namespace persona::cli {

namespace {
struct Options {
  std::string db;
  std::string work;
};

// CPU seconds of the whole process (all threads): on a shared machine the wall clock also
// counts other people's work, the CPU time does not.
double cpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

int runPrep(Command& c, const Options& o) {
  Session session(c.common);
  const unsigned threads = c.common.threads ? c.common.threads : defaultThreadCount();
  const std::filesystem::path workDir =
      o.work.empty() ? std::filesystem::temp_directory_path() /
                           ("persona-bench-prep-" + std::to_string(::getpid()))
                     : std::filesystem::path(o.work);
  auto t0 = std::chrono::steady_clock::now();
  const ScanListing listing = listScans(o.db);
  const double listSeconds = secondsSince(t0);
  const Preprocessor preprocessor;
  t0 = std::chrono::steady_clock::now();
  const double cpu0 = cpuSeconds();
  const PrepSummary summary = preprocessDatabase(listing, WorkFolder(workDir), preprocessor, {},
                                                 threads, session.progress("prep"));
  const double prepSeconds = secondsSince(t0);
  const double prepCpu = cpuSeconds() - cpu0;
  session.finishProgress();
  if (o.work.empty()) std::filesystem::remove_all(workDir);
  const double n = static_cast<double>(summary.items.size());
  const double rate = prepSeconds > 0 ? n / prepSeconds : 0.0;
  session.say("prep: " + std::to_string(summary.items.size()) + " scans in " +
              std::to_string(prepSeconds) + " s on " + std::to_string(threads) + " threads = " +
              std::to_string(rate) + " scans/s, " + std::to_string(prepCpu > 0 ? n / prepCpu : 0.0) +
              " scans per CPU-second (" +
              std::to_string(summary.count(PrepItem::Outcome::Failed)) + " failed; listing " +
              std::to_string(listSeconds) + " s)");
  session.emitJson({{"threads", threads},
                    {"prep", {{"scans", summary.items.size()},
                              {"seconds", prepSeconds},
                              {"scans_per_second", rate},
                              {"cpu_seconds", prepCpu},
                              {"scans_per_cpu_second", prepCpu > 0 ? n / prepCpu : 0.0},
                              {"failed", summary.count(PrepItem::Outcome::Failed)}}},
                    {"listing_seconds", listSeconds}});
  return kOk;
}
}  // namespace

void registerBench(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto* bench = app.add_subcommand("bench", "Speed measurements (figures on stdout)");
  bench->require_subcommand(1);
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = bench->add_subcommand("prep", "Scans per second of preprocessing on a database");
  c->app->add_option("--db", o->db, "Database folder")->required()->check(CLI::ExistingDirectory);
  c->app->add_option("--work", o->work, "Keep the work folder here (default: a temporary one, removed)");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return runPrep(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
