#pragma once
// What every subcommand of the `persona` tool shares: exit codes, the progress bar,
// Ctrl-C handling and the --json summary.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "persona/core/progress.h"

namespace persona::cli {

// Exit codes, documented in README.md ("Exit status").
enum Exit : int {
  kOk = 0,
  kSomeFailed = 1,   // batch finished but at least one item failed
  kUsage = 2,        // bad command line
  kFailed = 3,       // the command could not do its work (bad input, I/O)
  kCancelled = 130,  // Ctrl-C; what was done is kept
};

// Options every subcommand takes.
struct CommonOptions {
  bool json = false;     // print a machine-readable summary on stdout
  bool quiet = false;    // no progress bar
  unsigned threads = 0;  // 0: all cores
};

// A subcommand: registered on the app, run after parsing.
struct Command {
  CLI::App* app = nullptr;
  CommonOptions common;
  std::function<int(Command&)> run;
};

// Adds --json, --quiet and --threads to a subcommand.
void addCommonOptions(CLI::App* sub, CommonOptions& options);

// Who the command-line tool is, to a studio workspace it opens: $USER, else "persona".
std::string workspaceAuthor();

// Progress bar on stderr when it is a terminal (and not --quiet or --json to a pipe);
// cancellation flag set by SIGINT. One per command run.
class Session {
 public:
  explicit Session(const CommonOptions& options);
  ~Session();
  Progress progress(const std::string& label);
  bool cancelled() const;
  // Ends the bar line so that later output starts on a fresh line.
  void finishProgress();
  // Prints the summary as JSON on stdout when --json was given.
  void emitJson(const nlohmann::json& summary) const;
  // Human-readable line on stdout unless --json (then stderr, so stdout stays JSON).
  void say(const std::string& line) const;
  // Warnings and per-item errors go to stderr, always.
  void warn(const std::string& line) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using Registrar = void (*)(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);

// The `persona bench` group: benchmark subcommands register below it
// (`persona bench prep`, `persona bench track`, ...), each as a Command of its own.
CLI::App* benchGroup(CLI::App& app);

}  // namespace persona::cli
