#pragma once
// Finding a file another file names (a Persona's actor video and track, a track's video).
#include <filesystem>
#include <string>
#include <system_error>

namespace studio {

// 'name' as given when it exists, else beside 'folder'; empty when neither exists.
inline std::filesystem::path resolveBeside(const std::string& name,
                                           const std::filesystem::path& folder) {
  if (name.empty()) return {};
  std::error_code ec;
  const std::filesystem::path p(name);
  if (std::filesystem::exists(p, ec)) return std::filesystem::absolute(p);
  const std::filesystem::path beside = folder / p.filename();
  if (std::filesystem::exists(beside, ec)) return beside;
  if (p.is_relative() && std::filesystem::exists(folder / p, ec)) return folder / p;
  return {};
}

}  // namespace studio
