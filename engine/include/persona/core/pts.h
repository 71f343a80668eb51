#pragma once
// The ibug .pts landmark format: "version: 1", "n_points: N", "{", N lines "x y", "}".
#include <filesystem>

#include "persona/core/landmarks.h"

namespace persona {

// Reads a .pts file. expectedCount > 0: any other point count is a FormatError naming the
// file. Coordinates must be finite and within ±kMaxPtsCoordinate: a landmark a million
// pixels (or millimetres) away is a corrupt file, and would make every class score alike.
inline constexpr double kMaxPtsCoordinate = 1e6;
Points2 readPts(const std::filesystem::path& path, int expectedCount = ibug::kCount);
Points2 parsePts(const std::string& text, const std::string& fileNameForErrors,
                 int expectedCount = ibug::kCount);
std::string formatPts(const Points2& points);
void writePts(const std::filesystem::path& path, const Points2& points);

}  // namespace persona
