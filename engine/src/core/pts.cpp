#include "persona/core/pts.h"

#include <cmath>
#include <sstream>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"

namespace persona {

Points2 parsePts(const std::string& content, const std::string& file, int expectedCount) {
  std::istringstream in(content);
  std::string raw;
  long lineNo = 0;
  long declared = -1;
  bool inBody = false, closed = false;
  Points2 points;
  while (std::getline(in, raw)) {
    ++lineNo;
    const std::string_view line = text::trim(raw);
    if (line.empty()) continue;
    if (!inBody) {
      if (line.rfind("version:", 0) == 0) continue;
      if (line.rfind("n_points:", 0) == 0) {
        const auto n = text::toLong(line.substr(9));
        if (!n || *n < 0)
          throw FormatError("n_points is not a non-negative whole number", file, lineNo,
                            "n_points");
        declared = *n;
        continue;
      }
      if (line == "{") {
        inBody = true;
        continue;
      }
      throw FormatError("unexpected header line '" + std::string(line) + "'", file, lineNo);
    }
    if (line == "}") {
      closed = true;
      break;
    }
    const std::string field = "point " + std::to_string(points.size());
    const auto parts = text::splitBlanks(line);
    if (parts.size() != 2)
      throw FormatError("expected 'x y', got '" + std::string(line) + "'", file, lineNo, field);
    const auto x = text::toDouble(parts[0]);
    const auto y = text::toDouble(parts[1]);
    if (!x || !y)
      throw FormatError("not a number in '" + std::string(line) + "'", file, lineNo, field);
    if (!std::isfinite(*x) || !std::isfinite(*y))
      throw FormatError("coordinate is not finite", file, lineNo, field);
    if (std::abs(*x) > kMaxPtsCoordinate || std::abs(*y) > kMaxPtsCoordinate)
      throw FormatError("coordinate '" + std::string(line) + "' is implausible (beyond ±1e6)", file,
                        lineNo, field);
    points.emplace_back(*x, *y);
  }
  if (declared < 0) throw FormatError("missing 'n_points:' header", file);
  if (!inBody) throw FormatError("missing '{'", file);
  if (!closed) throw FormatError("missing '}' (truncated file?)", file, lineNo);
  if (static_cast<long>(points.size()) != declared)
    throw FormatError("n_points says " + std::to_string(declared) + " but the file has " +
                          std::to_string(points.size()) + " points",
                      file);
  if (expectedCount > 0 && declared != expectedCount)
    throw FormatError(
        "has " + std::to_string(declared) + " points, expected " + std::to_string(expectedCount),
        file, -1, "n_points");
  return points;
}

Points2 readPts(const std::filesystem::path& path, int expectedCount) {
  return parsePts(readTextFile(path, kMaxLandmarkFileBytes), path.string(), expectedCount);
}

std::string formatPts(const Points2& points) {
  std::string out = "version: 1\nn_points: " + std::to_string(points.size()) + "\n{\n";
  for (const auto& p : points)
    out += text::formatDouble(p.x()) + " " + text::formatDouble(p.y()) + "\n";
  out += "}\n";
  return out;
}

void writePts(const std::filesystem::path& path, const Points2& points) {
  writeFileAtomic(path, formatPts(points));
}

}  // namespace persona
