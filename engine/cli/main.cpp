// persona: the command-line tool over the engine, one subcommand per stage.
#include <algorithm>
#include <iostream>

#include "commands.h"
#include "commands_avatar.h"
#include "common.h"
#include "persona/core/error.h"
#include "persona/core/text.h"
#include "persona/core/version.h"

namespace {
// An engine InvalidArgument names the options member ("restarts", "thresholds.l1",
// "augment.lipClosure"); on the command line the user knows it as a flag. camelCase →
// --kebab-case when the subcommand has such a flag, tried for the whole path first
// ("augment.lipClosure" → --augment-lip-closure), then for its last member ("thresholds.l1"
// → --l1; "handNoise2D" → --hand-noise-2d; an option whose flag is shorter than its member
// takes the member's spelling as a second name, "--smooth,--smooth-window", and is printed by
// its first), else the member name as it is.
std::string usageMessage(CLI::App& app, const persona::InvalidArgument& e) {
  const std::string path = e.field();
  if (path.empty()) return e.what();
  std::string whole = path;
  std::replace(whole.begin(), whole.end(), '.', '-');
  const auto dot = path.rfind('.');
  for (const std::string& member :
       {whole, dot == std::string::npos ? path : path.substr(dot + 1)}) {
    if (const CLI::Option* option =
            app.get_option_no_throw("--" + persona::text::separateWords(member, '-')))
      return persona::formatError(e.message(), e.file(), e.line(),
                                  "--" + option->get_lnames().front());
  }
  return e.what();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace persona::cli;
  CLI::App app{"Persona: facial motion style transfer, from 3D scans to avatar keyframes",
               "persona"};
  app.set_version_flag("--version", PERSONA_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough(false);
  std::vector<std::unique_ptr<Command>> commands;
  for (Registrar r : allCommands()) r(app, commands);
  for (Registrar r : avatarCommands()) r(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  }
  for (auto& c : commands) {
    if (!c->app->parsed()) continue;
    try {
      return c->run(*c);
    } catch (const persona::Cancelled&) {
      std::cerr << "persona " << c->app->get_name() << ": cancelled" << std::endl;
      return kCancelled;
    } catch (const persona::InvalidArgument& e) {
      // Only values of the command line reach the engine's option checks.
      std::cerr << "persona " << c->app->get_name() << ": " << usageMessage(*c->app, e)
                << std::endl;
      return kUsage;
    } catch (const persona::Error& e) {
      // DataError, FormatError, IoError, PluginError: the command could not do its work.
      std::cerr << "persona " << c->app->get_name() << ": " << e.what() << std::endl;
      return kFailed;
    } catch (const std::exception& e) {
      std::cerr << "persona " << c->app->get_name() << ": internal error: " << e.what()
                << std::endl;
      return kFailed;
    }
  }
  return kUsage;
}
