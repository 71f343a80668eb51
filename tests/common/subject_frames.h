#pragma once
// A parametric subject's scans (learn/synthetic.h) as the frames of a video: its first
// neutral scan first, points as image pixels (4 px per mm, y down).
#include <vector>

#include "persona/prep/scan_result.h"

namespace persona::test {

inline std::vector<const ScanResult*> neutralFirst(const std::vector<ScanResult>& scans,
                                                   int subject) {
  std::vector<const ScanResult*> own;
  for (const auto& s : scans)
    if (s.id.subject == subject) {
      if (s.className == "N" && own.empty())
        own.insert(own.begin(), &s);
      else
        own.push_back(&s);
    }
  return own;
}

inline Points2 scanPixels(const ScanResult& s) {
  Points2 p;
  for (int k = 0; k < ibug::kCount; ++k)
    p.emplace_back(300 + 4 * s.maskRegistered[k].x(), 350 - 4 * s.maskRegistered[k].y());
  return p;
}

}  // namespace persona::test
