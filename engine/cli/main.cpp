// persona: the command-line tool over the engine, one subcommand per stage.
#include <cctype>
#include <iostream>

#include "commands.h"
#include "commands_avatar.h"
#include "common.h"
#include "persona/core/error.h"
#include "persona/core/version.h"

namespace {
// An engine InvalidArgument names the options member ("restarts", "thresholds.l1"); on the
// command line the user knows it as a flag. camelCase → --kebab-case when the subcommand
// has such a flag ("handNoise2D" → --hand-noise-2d; an option whose flag is shorter than its
// member takes the member's spelling as a second name, "--smooth,--smooth-window", and is
// printed by its first), else the member name as it is.
std::string usageMessage(CLI::App& app, const persona::InvalidArgument& e) {
  std::string member = e.field();
  if (const auto dot = member.rfind('.'); dot != std::string::npos) member = member.substr(dot + 1);
  std::string flag = "--";
  for (std::size_t i = 0; i < member.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(member[i]);
    const bool boundary =
        i > 0 && (std::isupper(ch) ||
                  (std::isdigit(ch) && std::isalpha(static_cast<unsigned char>(member[i - 1]))));
    if (boundary && !(std::isupper(ch) && std::isdigit(static_cast<unsigned char>(member[i - 1]))))
      flag += '-';
    flag += static_cast<char>(std::tolower(ch));
  }
  const CLI::Option* option = member.empty() ? nullptr : app.get_option_no_throw(flag);
  if (!option) return e.what();
  return persona::formatError(e.message(), e.file(), e.line(), "--" + option->get_lnames().front());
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
