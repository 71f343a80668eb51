// persona: the command-line tool over the engine, one subcommand per stage.
#include <iostream>

#include "commands.h"
#include "common.h"
#include "persona/core/error.h"
#include "persona/core/version.h"

int main(int argc, char** argv) {
  using namespace persona::cli;
  CLI::App app{"Persona: facial motion style transfer, from 3D scans to avatar keyframes",
               "persona"};
  app.set_version_flag("--version", PERSONA_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough(false);
  std::vector<std::unique_ptr<Command>> commands;
  for (Registrar r : allCommands()) r(app, commands);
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
      std::cerr << "persona " << c->app->get_name() << ": " << e.what() << std::endl;
      return kUsage;
    } catch (const persona::Error& e) {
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
