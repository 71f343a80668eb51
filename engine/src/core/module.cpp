#include "persona/core/module.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>

#include "persona/core/error.h"
#include "persona/core/paths.h"

namespace persona::detail {

std::vector<std::filesystem::path> pathsFromEnvironment(const char* variable) {
  std::vector<std::filesystem::path> out;
  const char* env = std::getenv(variable);
  if (!env) return out;
  const std::string s = env;
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = std::min(s.find(':', b), s.size());
    if (e > b) out.emplace_back(s.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

std::vector<std::filesystem::path> moduleSearchPath() {
  std::vector<std::filesystem::path> out = pathsFromEnvironment("PERSONA_MODULE_PATH");
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return out;
  out.push_back(exe.parent_path().parent_path() / "lib" / "persona");
#ifdef PERSONA_BUILD_TREE_DIR
  if (isWithinDirectory(exe, PERSONA_BUILD_TREE_DIR))
    out.push_back(std::filesystem::path(PERSONA_BUILD_TREE_DIR) / "lib");
#endif
  return out;
}

std::vector<std::string> engineModules() { return {"video", "cloud"}; }

namespace {
std::mutex moduleMutex;
std::map<std::string, void*> loadedModules;

void* loadLocked(const std::string& name) {
  const std::string file = "libpersona_" + name + ".so";
  void*& handle = loadedModules[name];
  if (handle) return handle;
  std::string searched, why;
  for (const auto& dir : moduleSearchPath()) {
    searched += (searched.empty() ? "" : ", ") + dir.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dir / file, ec)) continue;
    handle = ::dlopen((dir / file).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle) return handle;
    why = ::dlerror();
  }
  throw IoError("cannot load the engine module " + file +
                    (why.empty() ? " (searched " + (searched.empty() ? "nothing" : searched) + ")"
                                 : ": " + why),
                file);
}
}  // namespace

void loadModule(const std::string& name) {
  const std::lock_guard<std::mutex> lock(moduleMutex);
  loadLocked(name);
}

void* moduleSymbol(const std::string& name, const char* symbol) {
  const std::lock_guard<std::mutex> lock(moduleMutex);
  void* f = ::dlsym(loadLocked(name), symbol);
  if (!f)
    throw IoError(std::string("the engine module lacks ") + symbol, "libpersona_" + name + ".so");
  return f;
}

}  // namespace persona::detail
