#pragma once
// File helpers with the project's error conventions. Saves are atomic: the content goes
// to a temporary file beside the target, is flushed, then renamed over it, so a crash
// never leaves a half-written file under the real name.
#include <filesystem>
#include <string>
#include <string_view>

namespace persona {

std::string readTextFile(const std::filesystem::path& path);
std::string readBinaryFile(const std::filesystem::path& path);
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);
// Creates the directory and its parents; IoError naming it on failure.
void ensureDirectory(const std::filesystem::path& dir);

// Looks up a file compiled into the engine from resources/ (e.g. "masks/standard_mask.json").
// Throws InvalidArgument naming the resource when it does not exist.
std::string_view resource(const std::string& name);

}  // namespace persona
