#pragma once
// A parametric subject's scans (learn/synthetic.h) as the frames of a video: its first
// neutral scan first, points as image pixels (4 px per mm, y down).
#include <vector>

#include "persona/learn/synthetic.h"

namespace persona::test {

// Image pixels of a scan's 68 points (subjectScansNeutralFirst gives the frame order).
inline Points2 scanPixels(const ScanResult& s) {
  Points2 p;
  for (int k = 0; k < ibug::kCount; ++k)
    p.emplace_back(300 + 4 * s.maskRegistered[k].x(), 350 - 4 * s.maskRegistered[k].y());
  return p;
}

}  // namespace persona::test
