// persona bench prep: scans per second of the synthetic generator and of preprocessing.
// Without --db it generates a database (default 20 subjects) in a temporary folder first,
// timing that too; with --db it preprocesses the given database only.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/parallel.h"
#include "persona/prep/preprocessor.h"
#include "persona/synth/generator.h"

namespace persona::cli {

namespace {
struct Options {
  std::string db;
  std::string work;
  int subjects = 20;
  std::uint64_t seed = 1;
};

// CPU seconds of the whole process (all threads): on a shared machine the wall clock also
// counts other people's work, the CPU time does not.
double cpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = cpuSeconds();
  nlohmann::json figures(std::size_t scans) const {
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
    const double c = cpuSeconds() - cpu;
    const double n = static_cast<double>(scans);
    return {{"scans", scans},
            {"seconds", w},
            {"scans_per_second", w > 0 ? n / w : 0.0},
            {"cpu_seconds", c},
            {"scans_per_cpu_second", c > 0 ? n / c : 0.0}};
  }
};

std::string line(const char* what, const nlohmann::json& f, unsigned threads) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s: %d scans in %.2f s on %u threads = %.1f scans/s (%.1f scans per CPU-second)",
                what, f["scans"].get<int>(), f["seconds"].get<double>(), threads,
                f["scans_per_second"].get<double>(), f["scans_per_cpu_second"].get<double>());
  return buf;
}

int runPrep(Command& c, const Options& o) {
  Session session(c.common);
  const unsigned threads = c.common.threads ? c.common.threads : defaultThreadCount();
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("persona-bench-prep-" + std::to_string(::getpid()));
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{tmp};
  nlohmann::json out = {{"threads", threads}};
  std::filesystem::path db = o.db;
  if (db.empty()) {
    db = tmp / "db";
    SynthOptions so;
    so.subjects = o.subjects;
    so.seed = o.seed;
    so.threads = threads;
    so.check();
    const Timer t;
    const SynthSummary s = generateDatabase(db, so, session.progress("synth"));
    out["synth"] = t.figures(static_cast<std::size_t>(s.scans));
    out["synth"]["subjects"] = s.subjects;
    session.finishProgress();
    session.say(line("synth", out["synth"], threads));
  }
  const std::filesystem::path work = o.work.empty() ? tmp / "work" : std::filesystem::path(o.work);
  const Timer t;
  const ScanListing listing = listScans(db);
  const Preprocessor preprocessor;
  const PrepSummary summary = preprocessDatabase(listing, WorkFolder(work), preprocessor, {},
                                                 threads, session.progress("prep"));
  out["prep"] = t.figures(summary.items.size());
  out["prep"]["failed"] = summary.count(PrepItem::Outcome::Failed);
  out["prep"]["rejected"] = summary.count(PrepItem::Outcome::Rejected);
  session.finishProgress();
  session.say(line("prep", out["prep"], threads));
  if (out.contains("synth")) {
    const double total =
        out["synth"]["seconds"].get<double>() + out["prep"]["seconds"].get<double>();
    const double scans = out["prep"]["scans"].get<double>();
    out["total_seconds"] = total;
    // The 3-minute goal: a 105-subject database generated and preprocessed, extrapolated.
    const double perSubject = total / std::max(1, o.subjects);
    out["projected_105_subjects_seconds"] = perSubject * 105;
    session.say("synth + prep: " + std::to_string(total) + " s for " +
                std::to_string(static_cast<int>(scans)) + " scans; 105 subjects would take about " +
                std::to_string(static_cast<int>(perSubject * 105)) + " s");
  }
  session.emitJson(out);
  return kOk;
}
}  // namespace

// cmd_bench_startup.cpp: `persona bench startup`, registered with `bench prep`.
void registerBenchStartup(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);

void registerBench(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  registerBenchStartup(app, commands);
  CLI::App* bench = benchGroup(app);
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = bench->add_subcommand(
      "prep", "Scans per second of synth and prep on a generated database (or prep on --db)");
  c->app->add_option("--db", o->db, "Preprocess this database instead of generating one")
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--subjects", o->subjects, "Subjects of the generated database")
      ->capture_default_str()
      ->check(CLI::Range(1, 999));
  c->app->add_option("--seed", o->seed, "Seed of the generated database")->capture_default_str();
  c->app->add_option("--work", o->work, "Keep the work folder here (default: temporary, removed)");
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return runPrep(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
