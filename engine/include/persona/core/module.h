#pragma once
// The engine's lazily loaded modules. Code that needs a heavy library (OpenCV
// videoio with FFmpeg and GStreamer; PCL's writers with VTK) lives in a shared module,
// libpersona_<name>.so, that is loaded the first time a command needs it, so that every other
// start of a program pays nothing for it (README, "Start-up time").
//
// Search order: the folders of PERSONA_MODULE_PATH (colon-separated); <prefix>/lib/persona
// beside an installed <prefix>/bin program; the build tree's lib/ for a program run from the
// build tree it was built in.
#include <filesystem>
#include <string>
#include <vector>

namespace persona::detail {

std::vector<std::filesystem::path> moduleSearchPath();

// Shared with the tracker-plugin search path (track/plugin.h): the folders of a
// colon-separated variable such as PERSONA_MODULE_PATH (none when unset; empty entries
// skipped).
std::vector<std::filesystem::path> pathsFromEnvironment(const char* variable);
// The modules the engine has ("video", "cloud").
std::vector<std::string> engineModules();
// Loads module 'name' now (IoError as below); for `persona bench startup`.
void loadModule(const std::string& name);
// The address of 'symbol' in module 'name' (loaded once, never unloaded). IoError naming the
// module file and the folders searched when it is missing or lacks the symbol.
void* moduleSymbol(const std::string& name, const char* symbol);

template <typename Function>
Function moduleFunction(const std::string& name, const char* symbol) {
  return reinterpret_cast<Function>(moduleSymbol(name, symbol));
}

}  // namespace persona::detail
