#pragma once
// A parametric subject's scans imported as a landmark track through the CLI: its neutral held
// for `hold` frames, then every scan (subjectScansNeutralFirst order) as a .pts frame, at 30 fps.
#include <filesystem>
#include <string>
#include <vector>

#include "common/subject_frames.h"
#include "persona/core/pts.h"
#include "support/test_support.h"

namespace persona::test {

inline std::filesystem::path importSubjectTrack(const std::vector<ScanResult>& scans, int subject,
                                                const std::filesystem::path& folder,
                                                const std::string& name, int hold) {
  const std::filesystem::path dir = folder / name;
  std::filesystem::create_directories(dir);
  const std::vector<const ScanResult*> own = subjectScansNeutralFirst(scans, subject);
  int i = 0;
  auto write = [&](const ScanResult& s) {
    writePts(dir / ("f" + std::to_string(i++) + ".pts"), scanPixels(s));
  };
  for (int h = 1; h < hold; ++h) write(*own.front());
  for (const auto* s : own) write(*s);
  const std::filesystem::path track = folder / (name + ".track.json");
  const auto r = runCli({"import", "--from", "pts", q(dir), "--out", q(track), "--fps", "30"});
  if (r.exitCode != 0) qWarning("%s", qPrintable(r.err));
  return track;
}

}  // namespace persona::test
