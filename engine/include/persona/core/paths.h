#pragma once
// Where the program runs from: a program run from inside its build tree finds the source
// tree's plugins and resources, an installed one never looks there.
#include <filesystem>

namespace persona {

// True when `path` is `dir` or lies below it (both made absolute and normalised first).
bool isWithinDirectory(const std::filesystem::path& path, const std::filesystem::path& dir);

}  // namespace persona
