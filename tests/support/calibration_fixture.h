#pragma once
// A tracker calibration for tests that track with a fake plugin: fitted on the generator's mean
// face at 24 positions (3 subjects), where the "tracker" puts every point 2 px right of the
// truth. Its map is the engine's own fit, so what it does to a track is what a real one does.
#include <string>
#include <vector>

#include "persona/track/calibration.h"

namespace persona::test {

inline TrackerCalibration fakeTrackerCalibration(const std::string& tracker) {
  std::vector<CalibrationSample> samples;
  for (int k = 0; k < 24; ++k) {
    CalibrationSample s;
    s.subject = k % 3;
    for (int i = 0; i < ibug::kCount; ++i) {
      const Point2 p = flipImageY(ibug::meanFace()[static_cast<std::size_t>(i)]);
      s.truth.push_back(4.0 * p + Point2(200 + k + 0.3 * ((i * 7 + k) % 5), 150));
      s.tracked.push_back(s.truth.back() + Point2(2.0, 0.0));
    }
    samples.push_back(s);
  }
  TrackerCalibration c = fitTrackerCalibration(samples);
  c.tracker = tracker;
  return c;
}

}  // namespace persona::test
