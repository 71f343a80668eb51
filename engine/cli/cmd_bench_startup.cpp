// persona bench startup: what one start of `persona` costs. Runs `persona --help` N times
// (wall clock and CPU time per start, the CPU time counting the dynamic loader's work), counts
// the shared libraries a start loads, and what each lazily loaded engine module adds when a
// command needs it.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <set>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/module.h"

extern char** environ;

namespace persona::cli {

namespace {
// Shared objects mapped into this process now (from /proc/self/maps).
std::size_t loadedLibraries() {
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> files;
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string file = line.substr(slash);
    if (file.find(".so") != std::string::npos) files.insert(file);
  }
  return files.size();
}

double childCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Runs `exe --help` with stdout and stderr to /dev/null; its exit status.
int runHelp(const std::string& exe) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::string a0 = exe, a1 = "--help";
  char* argv[] = {a0.data(), a1.data(), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError("cannot start: " + std::string(std::strerror(rc)), exe);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

int run(Command& c, int runs) {
  Session session(c.common);
  const std::size_t atStart = loadedLibraries();
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot find this program: " + ec.message(), "/proc/self/exe");
  runHelp(exe.string());  // once to warm the page cache
  const double cpu0 = childCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < runs; ++k)
    if (runHelp(exe.string()) != 0) throw IoError("persona --help failed", exe);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = childCpuSeconds() - cpu0;
  char line[256];
  std::snprintf(line, sizeof line,
                "start-up: %d runs of persona --help: %.1f ms wall, %.1f ms CPU per start; %zu "
                "shared libraries loaded",
                runs, 1e3 * wall / runs, 1e3 * cpu / runs, atStart);
  session.say(line);
  nlohmann::json modules = nlohmann::json::object();
  std::size_t before = atStart;
  for (const auto& m : detail::engineModules()) {
    detail::loadModule(m);
    const std::size_t after = loadedLibraries();
    modules[m] = after - before;
    session.say("  module " + m + " (loaded only by the commands that need it): +" +
                std::to_string(after - before) + " shared libraries");
    before = after;
  }
  session.emitJson({{"runs", runs},
                    {"wall_ms_per_start", 1e3 * wall / runs},
                    {"cpu_ms_per_start", 1e3 * cpu / runs},
                    {"libraries_at_start", atStart},
                    {"module_libraries", modules}});
  return kOk;
}
}  // namespace

void registerBenchStartup(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  CLI::App* bench = benchGroup(app);
  auto c = std::make_unique<Command>();
  auto runs = std::make_shared<int>(20);
  c->app = bench->add_subcommand(
      "startup", "Time per start of persona (--help), shared libraries loaded, module costs");
  c->app->add_option("--runs", *runs, "Starts to time")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  addCommonOptions(c->app, c->common);
  c->run = [runs](Command& self) { return run(self, *runs); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
